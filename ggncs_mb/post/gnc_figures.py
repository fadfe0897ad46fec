"""The closed loop's figure: pointing error, body rates, commanded and applied torques, wheel speeds.

Two rules keep the figure readable:

- errors are floored at :data:`ERROR_FLOOR_RAD` (1e-12 rad) before the log axis: an ideal sensor's
  knowledge error is 0 (or round-off near 1e-45) and a pointing error is 0 before a manoeuvre; the
  floor is drawn as a dotted line and named in the legend;
- the y-limits of every panel come from the samples after the first :data:`TRANSIENT_FRACTION`
  (10 %) of the run: on the error's log axis their 1st to 99th percentile widened by a factor 3
  (a single round-off dip does not set it), on the linear axes their full range widened by 5 %.
  An acquisition transient at the start then does not squash the steady state; it may run off
  the axis, which the figure's title says.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from ..results import Results
from .figure_files import save_figure
from .time_axis import time_axis

ERROR_FLOOR_RAD = 1e-12
TRANSIENT_FRACTION = 0.1
PERCENTILES = (1.0, 99.0)


def robust_limits(t: np.ndarray, values: list[np.ndarray], log: bool = False) -> tuple[float, float] | None:
    """y-limits from the samples of ``values`` after the first 10 % of the time span: their 1st-99th
    percentile x/÷ 3 on a log axis, their range +-5 % on a linear one; None when there is nothing to bound."""
    if not values:
        return None
    after = t >= t[0] + TRANSIENT_FRACTION * (t[-1] - t[0])
    if np.count_nonzero(after) < 2:
        after = np.ones_like(t, dtype=bool)
    data = np.concatenate([np.asarray(v)[after].ravel() for v in values])
    data = data[np.isfinite(data)]
    if data.size == 0:
        return None
    if log:
        low, high = np.percentile(data, PERCENTILES)
        return float(low) / 3.0, float(high) * 3.0
    low, high = float(np.min(data)), float(np.max(data))
    margin = 0.05 * (high - low) or 0.05 * max(abs(high), 1e-12)
    return float(low - margin), float(high + margin)


def plot_pointing(results: Results, path: Path) -> Path:
    """Pointing and knowledge error (log scale, floored), body rates, torques asked for and
    applied, wheel speeds; only the panels there are data for."""
    channels_of = results.channels
    names = results.spacecraft_names
    wheels = {name: [c for c in channels_of[name] if c.startswith("wheel_speed_")] for name in names}
    has_error = any({"pointing_error", "attitude_knowledge_error"} & set(channels_of[n]) for n in names)
    has_torque = any({"gnc_torque_command_B", "torque_actuators_B"} & set(channels_of[n]) or wheels[n] for n in names)
    panels = ["error"] * has_error + ["rate"] + ["torque"] * has_torque + ["wheel"] * any(wheels.values())
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.4 * len(panels) + 1), sharex=True, squeeze=False)
    ax_of = dict(zip(panels, axes[:, 0], strict=True))
    t, t_label = time_axis(results.time)
    data: dict[str, list[np.ndarray]] = {panel: [] for panel in panels}

    def draw(panel: str, values: np.ndarray, *args, **kwargs) -> None:
        data[panel].append(values)
        ax_of[panel].plot(t, values, *args, **kwargs)

    floored = False
    for name in names:
        channels = channels_of[name]
        for channel, label, lw in (("pointing_error", "pointing", 0.8), ("attitude_knowledge_error", "knowledge", 0.6)):
            if channel in channels:
                error = results[f"{name}/{channel}"][:, 0]
                floored |= bool(np.any(error < ERROR_FLOOR_RAD))
                draw("error", np.degrees(np.maximum(error, ERROR_FLOOR_RAD)), lw=lw, label=f"{name} {label}")
        w = results[f"{name}/omega_B"]
        for k in range(3):
            draw("rate", np.degrees(w[:, k]), lw=0.8, label=f"{name} {'xyz'[k]}")
        if "gnc_torque_command_B" in channels:
            cmd = results[f"{name}/gnc_torque_command_B"]
            for k in range(3):
                draw("torque", cmd[:, k], lw=0.8, label=f"commanded {'xyz'[k]}")
        if "torque_actuators_B" in channels and not wheels[name]:
            applied = results[f"{name}/torque_actuators_B"]
            for k in range(3):
                draw("torque", applied[:, k], lw=0.6, ls="--", label=f"applied {'xyz'[k]}")
        for channel in wheels[name]:
            wheel = channel.removeprefix("wheel_speed_")
            draw("wheel", results[f"{name}/{channel}"][:, 0] * 30.0 / np.pi, lw=0.8, label=wheel)
            if f"wheel_torque_{wheel}" in channels:
                draw("torque", -results[f"{name}/wheel_torque_{wheel}"][:, 0], lw=0.5, ls="--", label=f"-motor {wheel}")
    if has_error:
        ax = ax_of["error"]
        ax.set_yscale("log")
        if floored:
            ax.axhline(np.degrees(ERROR_FLOOR_RAD), color="0.4", ls=":", lw=0.8,
                       label="floor 1e-12 rad (an ideal sensor's 0)")
        ax.set_ylabel("error [deg]")
    labels = {"rate": "omega_B [deg/s]", "torque": "torque [N m]", "wheel": "wheel speed [rpm]"}
    for panel, ax in ax_of.items():
        if panel in labels:
            ax.set_ylabel(labels[panel])
        limits = robust_limits(results.time, data[panel], log=panel == "error")
        if limits is not None and limits[1] > limits[0]:
            ax.set_ylim(*limits)
        ax.grid(True, lw=0.3, which="both" if panel == "error" else "major")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6, ncol=4)
    axes[-1, 0].set_xlabel(t_label)
    fig.suptitle("Closed loop: pointing, rates, torques\n(y-limits from the samples after the first 10 % of the run "
                 "(errors: 1st-99th percentile); an earlier transient may run off the axis)", fontsize=10)
    return save_figure(fig, path)
