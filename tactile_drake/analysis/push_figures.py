"""Figure of the push run, like seed 001 Figs. 7-8: per finger, the dome's elements seen
along its pole (x_S, y_S), each loaded element's displacement under the push as an
arrow, and the force direction carried into S."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from tactile_drake.arm import geometry as geo  # noqa: E402
from tactile_drake.arm import frames  # noqa: E402
from tactile_drake.analysis.push_metrics import (LOADED_FORCE_N, compute,  # noqa: E402
                                                 element_displacements_under_push,
                                                 finger_pose)
from tactile_drake.experiments.run_directory import save_figure  # noqa: E402

LONGEST_ARROW_MM = 5.0  # on the plot


def _dome(ax, signals, scenario, finger):
    layout = scenario.sensor.make_layout()
    delta_E, F_z = element_displacements_under_push(signals, scenario, finger)
    delta_S = frames.element_vectors_to_S(delta_E, layout.theta, layout.phi)
    loaded = F_z >= LOADED_FORCE_N
    p = layout.p_SE * 1e3
    ax.scatter(p[:, 0], p[:, 1], s=8, color="lightgrey")
    ax.scatter(p[loaded, 0], p[loaded, 1], s=20 + 200 * F_z[loaded], color="tab:blue",
               alpha=0.5, label="loaded elements (size ∝ F_z)")
    um_per_mm = max(np.linalg.norm(delta_S[loaded], axis=1).max(initial=0.0) * 1e6, 1e-3) \
        / LONGEST_ARROW_MM
    ax.quiver(p[loaded, 0], p[loaded, 1], delta_S[loaded, 0] * 1e6, delta_S[loaded, 1] * 1e6,
              angles="xy", scale_units="xy", scale=um_per_mm, color="tab:red", width=0.006,
              label=f"centroid displacement (1 mm = {um_per_mm:.2g} µm)")
    R_AG_FG, joints = finger_pose(signals, finger, scenario.push.start_s)
    R_AG_S = frames.R_AG_S(R_AG_FG, geo.FINGER_MOUNT_ANGLES[finger], joints)
    u_S = R_AG_S.T @ np.asarray(scenario.push.direction_AG, dtype=float)
    u_S /= np.linalg.norm(u_S)
    ax.annotate("", xy=(-7.5 + 3 * u_S[0], -7.5 + 3 * u_S[1]), xytext=(-7.5, -7.5),
                arrowprops=dict(arrowstyle="->", color="k", lw=1.5))
    ax.text(-7.5, -10.5, "force direction (in S)", fontsize=7, ha="center")
    ax.set_aspect("equal")
    ax.set_xlim(-11, 11)
    ax.set_ylim(-11, 11)
    ax.set_xlabel("x_S [mm]")
    ax.set_ylabel("y_S [mm]")
    ax.legend(loc="upper left", fontsize=7)


def plot(signals, scenario, figures_dir):
    metrics = compute(signals, scenario)
    fig, axes = plt.subplots(1, len(geo.FINGER_NAMES), figsize=(11, 5.4))
    for ax, finger in zip(axes, geo.FINGER_NAMES):
        _dome(ax, signals, scenario, finger)
        ax.set_title(f"finger {finger}")
    where = scenario.push.where
    summary = (f"mean deviation from the force {metrics['mean_direction_deviation_deg']:.1f}°"
               if where == "center" and metrics["mean_direction_deviation_deg"] is not None
               else f"rotational coherence {metrics['rotational_coherence']}")
    fig.suptitle(f"Push at the {where} of the {scenario.scene.object} "
                 f"({scenario.push.applied_magnitude_N:g} N): element displacements; {summary}; "
                 f"object turned {metrics['object_rotation_deg']:.2f}°", fontsize=10)
    fig.tight_layout()
    save_figure(fig, figures_dir / "element_displacements.png")
    plt.close(fig)
