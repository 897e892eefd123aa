"""Figures of an exploration run: like seed 002 Fig. 7, each finger's x position (its
dome surface, x_FG) against time with the elements' measured normal forces as dots; and
the contour reconstructed from the finger positions against the true profile."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from tactile_drake.analysis.exploration_metrics import (  # noqa: E402
    exploring_mask, finger_signals, true_centre_x_FG)
from tactile_drake.analysis.signals import SENSORS, element_signal  # noqa: E402
from tactile_drake.experiments.run_directory import save_figure  # noqa: E402

ELEMENTS_SHOWN = 17  # seed 002 Fig. 7 shows the central element and the first two rings


def _position_and_forces(ax, signals, finger, k, scenario):
    t = finger["t"]
    sign = 1.0 if k == 1 else -1.0  # finger 2's surface is at -surfaces[1]
    ax.plot(t, sign * finger["surfaces"][k - 1] * 1e3, color="k", lw=1.2,
            label=f"finger {k} surface x_FG (FK)")
    ax.set_ylabel("finger x position [mm]")
    twin = ax.twinx()
    name = SENSORS[k - 1]
    t_s, F = element_signal(signals, name, "measured_forces")
    F = F[:, :ELEMENTS_SHOWN, 2]
    for i in range(F.shape[1]):
        loaded = F[:, i] > 1e-3
        twin.scatter(t_s[loaded], F[loaded, i], s=2, alpha=0.6)
    c = scenario.exploration.controller
    for level in (c.lower_force, c.upper_force):
        twin.axhline(level, color="grey", lw=0.6, ls="--")
    twin.set_ylabel("element normal force [N] (dots)")
    ax.set_title(f"Finger {k}")
    ax.legend(loc="upper right", fontsize=7)


def plot(signals, scenario, figures_dir):
    finger = finger_signals(signals, scenario)
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(10, 6.5))
    for k, ax in zip((1, 2), axes):
        _position_and_forces(ax, signals, finger, k, scenario)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Exploration: finger x position and element normal forces "
                 "(seed 002 Fig. 7)")
    fig.tight_layout()
    save_figure(fig, figures_dir / "finger_x_and_normal_forces.png")
    plt.close(fig)

    profile = scenario.exploration.object.profile()
    mask = exploring_mask(finger, scenario)
    s_true = profile.sample_positions()
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(10, 6.5))
    s = finger["s"][mask] * 1e3
    centre = true_centre_x_FG(finger, scenario)[mask]
    ax = axes[0]
    ax.plot(s_true * 1e3, profile.width(s_true) * 1e3, color="tab:grey", lw=3,
            alpha=0.6, label="true width")
    ax.plot(s, finger["width"][mask] * 1e3, color="tab:blue", lw=1,
            label="reconstructed width x1 - x2 - 2R")
    ax.set_ylabel("width [mm]")
    ax.legend(fontsize=8)
    ax = axes[1]
    half = profile.half_width(finger["s"][mask])
    for k, (true, colour) in enumerate(((centre + half, "tab:red"),
                                        (centre - half, "tab:green")), start=1):
        sign = 1.0 if k == 1 else -1.0
        ax.plot(s, true * 1e3, color=colour, lw=3, alpha=0.35,
                label=f"true side, finger {k}")
        ax.plot(s, sign * finger["surfaces"][k - 1, mask] * 1e3, color=colour, lw=1,
                label=f"finger {k} surface")
    ax.set_ylabel("x_FG [mm]")
    ax.set_xlabel("position along the object s [mm]")
    ax.legend(fontsize=7, ncol=2)
    fig.suptitle("Contour reconstructed from the finger positions vs the true profile")
    fig.tight_layout()
    save_figure(fig, figures_dir / "contour_vs_profile.png")
    plt.close(fig)
