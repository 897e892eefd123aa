"""Figures of a transfer run, like seed 000 Figs. 9-10: the x_AG component of the slipping
element's centroid displacement and the fingertip's x_AG position against time, for all
motions and zoomed on the release; plus measured vs true normal force per finger."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
import numpy as np  # noqa: E402

from tactile_drake.analysis.signals import SENSORS, element_signal, truth  # noqa: E402
from tactile_drake.analysis.transfer_metrics import compute, slip_x_AG  # noqa: E402
from tactile_drake.experiments.run_directory import save_figure  # noqa: E402


def _bars(ax, x, height, width, **kwargs):
    """ax.bar(x, height, width, **kwargs) drawn as one PolyCollection: a run has a bar
    per sensor sample (1200 in 120 s), and ax.bar's one patch per bar took 1.4 s."""
    left, right = x - width / 2, x + width / 2
    zero = np.zeros_like(height)
    corners = np.stack([np.column_stack(c) for c in ((left, zero), (left, height),
                                                     (right, height), (right, zero))],
                       axis=1)
    ax.add_collection(PolyCollection(corners, linewidths=0, **kwargs))  # as bars: no edge
    ax.autoscale_view()


def _slip_and_position(ax, signals, scenario, window=None):
    t_slip, x_slip = slip_x_AG(signals, scenario, finger=1)
    t, true = truth(signals)
    x_tip = true.p_AG_S1[:, 0] * 1e3
    if window is not None:
        keep, keep_slip = (t >= window[0]) & (t <= window[1]), \
            (t_slip >= window[0]) & (t_slip <= window[1])
        t, x_tip, t_slip, x_slip = t[keep], x_tip[keep], t_slip[keep_slip], x_slip[keep_slip]
    _bars(ax, t_slip, x_slip * 1e3, width=0.08, color="tab:red",
          label="slip dx_AG of max-force slipping element")
    ax.axhline(scenario.finger_controller.slip_threshold_release * 1e6, color="grey", lw=0.6,
               ls="--")
    ax.axhline(-scenario.finger_controller.slip_threshold_release * 1e6, color="grey",
               lw=0.6, ls="--", label="threshold ±dr")
    ax.set_ylabel("centroid displacement x_AG [µm]")
    twin = ax.twinx()
    twin.plot(t, x_tip, color="tab:blue", label="fingertip x_AG (finger 1)")
    twin.set_ylabel("fingertip x_AG [mm] (down +)")
    twin.invert_yaxis()
    ax.set_xlabel("time [s]")
    lines = ax.get_legend_handles_labels()
    lines2 = twin.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], loc="lower left", fontsize=7)


def plot(signals, scenario, figures_dir):
    metrics = compute(signals, scenario)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    _slip_and_position(axes[0], signals, scenario)
    axes[0].set_title("All motions")
    release = metrics["release_time_s"]
    if release is not None:
        _slip_and_position(axes[1], signals, scenario, (release - 6.0, release + 3.0))
        axes[1].axvline(release, color="k", lw=0.8)
        axes[1].set_title(f"Release at {release:.2f} s")
    fig.suptitle(f"Transfer of {scenario.scene.object}: slip direction in AG and "
                 "fingertip position (finger 1)")
    fig.tight_layout()
    save_figure(fig, figures_dir / "slip_and_fingertip_x_AG.png")
    plt.close(fig)

    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(9, 5.5))
    t_truth, true = truth(signals)
    for k, (ax, name) in enumerate(zip(axes, SENSORS), start=1):
        t, F = element_signal(signals, name, "measured_forces")
        ax.plot(t, F[:, :, 2].sum(axis=1), label="measured ΣF_z")
        _, true_loads = element_signal(signals, name, "true_loads")
        ax.plot(t, true_loads[:, :, 2].sum(axis=1), "--", label="true Σ element normal")
        ax.plot(t_truth, np.linalg.norm(getattr(true, f"fn_W_dome{k}"), axis=1), ":",
                label="plant normal force on dome")
        ax.plot(t_truth, np.linalg.norm(getattr(true, f"f_W_dome{k}"), axis=1), ":",
                lw=0.6, label="plant |f| on dome (with friction)")
        ax.axhline(scenario.finger_controller.max_force, color="r", lw=0.6, label="F2")
        ax.set_ylabel(f"finger {k} normal force [N]")
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    save_figure(fig, figures_dir / "normal_forces.png")
    plt.close(fig)
