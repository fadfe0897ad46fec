"""The closed loop's figure: pointing error, body rates, commanded and applied torques, wheel speeds."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from ..results import Results
from .figure_files import save_figure


def plot_pointing(results: Results, path: Path) -> Path:
    """Pointing error (log scale), body rates, torque asked for and applied, wheel speeds."""
    channels_of = results.channels
    wheels = {name: [c for c in channels_of[name] if c.startswith("wheel_speed_")] for name in results.spacecraft_names}
    rows = 4 if any(wheels.values()) else 3
    fig, axes = plt.subplots(rows, 1, figsize=(9, 2.4 * rows + 1), sharex=True)
    hours = results.time[-1] > 7200.0
    t = results.time / 3600.0 if hours else results.time
    for name in results.spacecraft_names:
        channels = channels_of[name]
        if "pointing_error" in channels:
            axes[0].semilogy(t, np.degrees(results[f"{name}/pointing_error"][:, 0]), lw=0.8, label=f"{name} pointing")
        if "attitude_knowledge_error" in channels:
            axes[0].semilogy(t, np.degrees(results[f"{name}/attitude_knowledge_error"][:, 0]), lw=0.6,
                             label=f"{name} knowledge")
        w = results[f"{name}/omega_B"]
        for k in range(3):
            axes[1].plot(t, np.degrees(w[:, k]), lw=0.8, label=f"{name} {'xyz'[k]}")
        if "gnc_torque_command_B" in channels:
            cmd = results[f"{name}/gnc_torque_command_B"]
            for k in range(3):
                axes[2].plot(t, cmd[:, k], lw=0.8, label=f"commanded {'xyz'[k]}")
        if "torque_actuators_B" in channels and not wheels[name]:
            applied = results[f"{name}/torque_actuators_B"]
            for k in range(3):
                axes[2].plot(t, applied[:, k], lw=0.6, ls="--", label=f"applied {'xyz'[k]}")
        for channel in wheels[name]:
            axes[3].plot(t, results[f"{name}/{channel}"][:, 0] * 30.0 / np.pi, lw=0.8,
                         label=channel.removeprefix("wheel_speed_"))
            torque = f"wheel_torque_{channel.removeprefix('wheel_speed_')}"
            if torque in channels:
                axes[2].plot(t, -results[f"{name}/{torque}"][:, 0], lw=0.5, ls="--",
                             label=f"-motor {channel.removeprefix('wheel_speed_')}")
    axes[0].set_ylabel("error [deg]")
    axes[1].set_ylabel("omega_B [deg/s]")
    axes[2].set_ylabel("torque [N m]")
    if rows == 4:
        axes[3].set_ylabel("wheel speed [rpm]")
    axes[-1].set_xlabel("time [h]" if hours else "time [s]")
    for ax in axes:
        ax.grid(True, lw=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6, ncol=4)
    fig.suptitle("Closed loop: pointing, rates, torques")
    return save_figure(fig, path)
