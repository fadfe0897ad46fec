"""The rendezvous plot: a chaser's approach in its target's LVLH frame, the delta-v it spent and
its control error, from the translational GNC's channels (:mod:`ggncs_mb.avionics.translation_gnc`).

Panels: along-track x_L (V-bar) against radial z_L (R-bar, drawn up: -z_L is away from the Earth)
of the estimated relative position, of the guidance's reference and, when the results have
relative-motion channels (``[outputs] relative_to``), of the truth, the target at the origin;
range against time (log); the delta-v the thrusters really gave and the one the GNC asked for;
the control error (estimate minus reference) in position and velocity, log scale. The estimate
against the truth is the navigation's (``relative_navigation_error``), not drawn here.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from ..results import Results
from . import figure_files
from .time_axis import time_axis

CHANNELS = ("gnc_relative_position_L", "gnc_rho_ref_L", "gnc_position_error_L", "gnc_velocity_error_L")
FLOOR = 1e-6  # m and m/s: the log axes' floor (an exact reference gives 0)


def chasers(results: Results) -> list[str]:
    """The spacecraft with translational GNC channels."""
    return [n for n in results.spacecraft_names if all(c in results.channels[n] for c in CHANNELS)]


def rendezvous_missing(results: Results) -> str | None:
    """Why the rendezvous plot cannot be drawn (None: it can)."""
    if not chasers(results):
        return "no spacecraft with translational guidance (no gnc_rho_ref_L channel)"
    return None


def plot_rendezvous(results: Results, path: Path) -> Path:
    names = chasers(results)
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
    ax_path, ax_range, ax_dv, ax_err = axes[0, 0], axes[0, 1], axes[1, 0], axes[1, 1]
    t, t_label = time_axis(results.time)
    for name in names:
        rho = results[f"{name}/gnc_relative_position_L"]
        ref = results[f"{name}/gnc_rho_ref_L"]
        ax_path.plot(rho[:, 0], -rho[:, 2], lw=0.9, label=f"{name} estimate")
        ax_path.plot(ref[:, 0], -ref[:, 2], lw=0.7, ls="--", label=f"{name} reference")
        if "relative_position_L" in results.channels[name]:  # the truth, with [outputs] relative_to
            truth = results[f"{name}/relative_position_L"]
            ax_path.plot(truth[:, 0], -truth[:, 2], lw=0.6, ls=":", label=f"{name} truth")
        ax_range.semilogy(t, np.maximum(np.linalg.norm(rho, axis=1), FLOOR), lw=0.9, label=name)
        channels = results.channels[name]
        if "delta_v_thrusters" in channels:
            ax_dv.plot(t, results[f"{name}/delta_v_thrusters"][:, 0], lw=0.9, label=f"{name} thrusters (applied)")
        if "gnc_delta_v_commanded" in channels:
            ax_dv.plot(t, results[f"{name}/gnc_delta_v_commanded"][:, 0], lw=0.7, ls="--",
                       label=f"{name} commanded")
        position = np.linalg.norm(results[f"{name}/gnc_position_error_L"], axis=1)
        velocity = np.linalg.norm(results[f"{name}/gnc_velocity_error_L"], axis=1)
        ax_err.semilogy(t, np.maximum(position, FLOOR), lw=0.9, label=f"{name} |position error| [m]")
        ax_err.semilogy(t, np.maximum(velocity, FLOOR), lw=0.7, label=f"{name} |velocity error| [m/s]")
    ax_path.plot([0.0], [0.0], "k*", ms=9, label="target")
    ax_path.set_xlabel("x_L along-track (V-bar) [m]")
    ax_path.set_ylabel("-z_L radial, up (R-bar down) [m]")
    ax_path.set_title("approach in the target's LVLH frame")
    ax_range.set_ylabel("range [m]")
    ax_dv.set_ylabel("delta-v spent [m/s]")
    ax_err.set_ylabel("control error, estimate - reference [m, m/s]")
    for ax in (ax_range, ax_dv, ax_err):
        ax.set_xlabel(t_label)
    for ax in axes.ravel():
        ax.grid(True, lw=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.suptitle("Rendezvous: approach, delta-v, control error (NaN until the first relative estimate)", fontsize=10)
    return figure_files.save_figure(fig, path)  # looked up at the call: tests may wrap it
