"""The relative-motion plot (seed Fig. 10): each deputy's path about its chief in the chief's LVLH frame."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; no display needed
import matplotlib.pyplot as plt

from ..results import Results
from . import figure_files

CHANNEL = "relative_position_L"


def deputies(results: Results) -> list[str]:
    """The spacecraft that have relative-motion channels."""
    return [name for name in results.spacecraft_names if CHANNEL in results.channels[name]]


def relative_missing(results: Results) -> str | None:
    """Why the relative plot cannot be drawn (None: it can)."""
    if deputies(results):
        return None
    return "no relative-motion channels (set [outputs] relative_to = \"CHIEF\" in the scenario)"


def plot_relative(results: Results, path: Path) -> Path:
    """Along-track against radial (up) and against cross-track (along the orbit normal), in km, of
    every deputy in its chief's LVLH frame L (rectilinear: x_L, -z_L, -y_L); o marks the start,
    + the chief at the origin."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2))
    chiefs = set()
    for name in deputies(results):
        channel = results.channel(name, CHANNEL)
        chiefs.add(channel.frame.removeprefix("L of "))
        rho = channel.values / 1e3
        for ax, (column, sign) in zip(axes, ((2, -1.0), (1, -1.0)), strict=True):
            line, = ax.plot(rho[:, 0], sign * rho[:, column], lw=1.0, label=name)
            ax.plot(rho[0, 0], sign * rho[0, column], "o", ms=4, color=line.get_color())
    for ax, what in zip(axes, ("radial, up (-z_L) [km]", "cross-track, orbit normal (-y_L) [km]"), strict=True):
        ax.plot(0.0, 0.0, "k+", ms=10)
        ax.set(xlabel="along-track (x_L) [km]", ylabel=what)
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8)
        ax.axis("equal")
    fig.suptitle(f"Relative motion about {', '.join(sorted(chiefs))} in its LVLH frame "
                 f"({results.time[-1] / 3600:.3g} h; o: start, +: chief)")
    return figure_files.save_figure(fig, path)
