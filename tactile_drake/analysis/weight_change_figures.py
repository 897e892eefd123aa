"""Figure of the weight-change run, like seed 001 Fig. 6: the x_AG component (along
gravity) of every loaded element's centroid displacement of the right finger (finger 2)
and that fingertip's closing target x_FG against time, the pours marked; below it both
fingers' total measured normal force and the cup's true slip relative to the hand."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from tactile_drake.analysis.signals import (SENSORS, element_signal,  # noqa: E402
                                            relative_slip_mm)
from tactile_drake.analysis.weight_change_metrics import (compute,  # noqa: E402
                                                          element_displacements_AG)
from tactile_drake.experiments.run_directory import save_figure  # noqa: E402

RIGHT_FINGER = 2
SHOWN_FORCE_N = 0.02  # elements whose normal force never reaches this are not drawn


def _mark_pours(ax, pours, label=False):
    for time_s, volume_ml in pours:
        ax.axvline(time_s, color="tab:blue", lw=0.8, ls=":")
        if label:
            ax.annotate(f"+{volume_ml:g} ml", (time_s, 1.0), xycoords=("data", "axes fraction"),
                        xytext=(2, -10), textcoords="offset points", fontsize=7,
                        color="tab:blue")


def plot(signals, scenario, figures_dir):
    metrics = compute(signals, scenario)
    pours = scenario.weight_change.pours
    fig, (ax, ax_force) = plt.subplots(2, 1, sharex=True, figsize=(10, 7))

    t, d_AG = element_displacements_AG(signals, scenario, RIGHT_FINGER)
    _, F_z = element_signal(signals, SENSORS[RIGHT_FINGER - 1], "measured_forces")
    shown = np.flatnonzero(F_z[:, :, 2].max(axis=0) >= SHOWN_FORCE_N)
    for i in shown:
        ax.plot(t, d_AG[:, i, 0] * 1e6, lw=0.6)
    threshold = scenario.finger_controller.slip_threshold_grasp * 1e6
    ax.axhline(threshold, color="grey", lw=0.6, ls="--", label="±dr_G")
    ax.axhline(-threshold, color="grey", lw=0.6, ls="--")
    ax.set_ylabel(f"element dx_AG per sample [µm]\n({len(shown)} loaded elements, "
                  f"finger {RIGHT_FINGER})")
    _mark_pours(ax, pours, label=True)
    twin = ax.twinx()
    tc = signals["finger_controller.fingertip_targets.t"]
    twin.plot(tc, signals["finger_controller.fingertip_targets"][:, RIGHT_FINGER - 1] * 1e3,
              color="k", label=f"fingertip target x_FG (finger {RIGHT_FINGER})")
    twin.set_ylabel("fingertip x_FG [mm] (closing +)")
    lines, labels = ax.get_legend_handles_labels()
    lines2, labels2 = twin.get_legend_handles_labels()
    ax.legend(lines + lines2, labels + labels2, loc="lower left", fontsize=7)

    for k, name in enumerate(SENSORS, start=1):
        F = element_signal(signals, name, "measured_forces")[1][:, :, 2].sum(axis=1)
        ax_force.plot(t, F, label=f"finger {k} measured ΣF_z")
    ax_force.axhline(scenario.finger_controller.max_force, color="r", lw=0.6, label="F2")
    ax_force.set_ylabel("normal force [N]")
    _mark_pours(ax_force, pours)
    if metrics["grasp_ended_time_s"] is not None:
        slip_twin = ax_force.twinx()
        t_rel, slip = relative_slip_mm(signals, metrics["grasp_ended_time_s"], t[-1])
        slip_twin.plot(t_rel, slip, color="tab:purple", label="true slip (object vs fingertips)")
        slip_twin.set_ylabel("true slip while held [mm]")
        slip_twin.legend(loc="upper right", fontsize=7)
    ax_force.legend(loc="upper left", fontsize=7)
    ax_force.set_xlabel("time [s]")
    fig.suptitle(f"Sudden weight change of the {scenario.scene.object}: shear data and the "
                 "right fingertip's position")
    fig.tight_layout()
    save_figure(fig, figures_dir / "shear_and_fingertip_x.png")
    plt.close(fig)
