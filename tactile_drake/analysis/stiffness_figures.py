"""Figure of the stiffness run, like seed 001 Fig. 4: per object, the normal force of each
sensing element of the left finger (finger 1) against time, with the fingertip's
position (its closing target x_FG and the hand's rise)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from tactile_drake.analysis.signals import SENSORS, element_signal, truth  # noqa: E402
from tactile_drake.analysis.stiffness_metrics import compute, object_signals  # noqa: E402
from tactile_drake.experiments.run_directory import save_figure  # noqa: E402

SHOWN_FORCE_N = 0.01  # elements whose normal force never reaches this are not drawn
LEAD_S = 1.0  # time shown before the first contact


def _element_forces(ax, signals, metrics, scenario):
    name = SENSORS[0]
    t, F = element_signal(signals, name, "measured_forces")
    F_z = F[:, :, 2]
    ring = scenario.sensor.make_layout().ring_index
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, ring.max() + 1))
    shown = np.flatnonzero(F_z.max(axis=0) >= SHOWN_FORCE_N)
    for i in shown:
        ax.plot(t, F_z[:, i], color=colours[ring[i]], lw=0.8)
    for r in np.unique(ring[shown]):
        ax.plot([], [], color=colours[r], label=f"ring {r} elements")
    if metrics["classified_time_s"] is not None:
        ax.axvline(metrics["classified_time_s"], color="k", lw=0.6, ls="--",
                   label=f"classified: ΔF = {metrics['delta_F_N']:.3f} N")
    ax.set_ylabel("element normal force F_z [N]")
    twin = ax.twinx()
    tc = signals["finger_controller.fingertip_targets.t"]
    twin.plot(tc, signals["finger_controller.fingertip_targets"][:, 0] * 1e3, color="tab:red",
              label="fingertip target x_FG (finger 1)")
    t_truth, true = truth(signals)
    p_AG_FG = true.p_AG_FG
    twin.plot(t_truth, (p_AG_FG[0, 0] - p_AG_FG[:, 0]) * 1e3, color="tab:orange",
              label="hand rise -Δx_AG")
    twin.set_ylabel("fingertip position [mm]")
    lines, labels = ax.get_legend_handles_labels()
    lines2, labels2 = twin.get_legend_handles_labels()
    ax.legend(lines + lines2, labels + labels2, loc="upper left", fontsize=7)
    if metrics["contact_time_s"] is not None:
        ax.set_xlim(metrics["contact_time_s"] - LEAD_S, t[-1])


def plot(signals, scenario, figures_dir):
    metrics = compute(signals, scenario)["objects"]
    names = scenario.stiffness_experiment.objects
    fig, axes = plt.subplots(len(names), 1, figsize=(9, 3.6 * len(names)), squeeze=False)
    for ax, name in zip(axes[:, 0], names):
        m = metrics[name]
        _element_forces(ax, object_signals(signals, name), m, scenario)
        ax.set_title(f"{name}: classified {m['stiffness_class']} "
                     f"(expected {m['expected_class']})")
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle("Normal force distribution at the left finger and fingertip position")
    fig.tight_layout()
    save_figure(fig, figures_dir / "normal_force_distribution.png")
    plt.close(fig)
