"""The riser plot: each parachute canopy body's swing and riser tension (``ggncs_mb/bodies/canopy.py``,
channels ``parachute_<name>_*`` of the spacecraft that carries it).

Panels: the swing angle (deg) between the riser (lander to canopy) and the lander's air-relative
velocity reversed, and between the riser and the local (geocentric) vertical; how the payload hangs
(the angle between the riser and its arm to the attachment point) and the canopy's tilt on the
riser; the riser tension (N); the payload's and the canopy's air speeds (m/s). Drawn from the
canopy's deployment on (the first sample with the riser connected: the swing angles are NaN before it
and after a release).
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

SUFFIX = "_riser_tension"


def canopies(results: Results) -> list[tuple[str, str]]:
    """(spacecraft, parachute) of every canopy body in the results."""
    return [(name, channel[len("parachute_"):-len(SUFFIX)]) for name in results.spacecraft_names
            for channel in results.channels[name] if channel.startswith("parachute_") and channel.endswith(SUFFIX)]


def riser_missing(results: Results) -> str | None:
    """Why the riser plot cannot be drawn (None: it can)."""
    found = canopies(results)
    if not found:
        return "no parachute canopy body (no parachute_<name>_riser_tension channel)"
    if not any(np.isfinite(results[f"{owner}/parachute_{chute}_swing_angle"]).any() for owner, chute in found):
        return "no canopy deployed in this run (its riser never connected)"
    return None


def plot_riser(results: Results, path: Path) -> Path:
    fig, (ax_swing, ax_hang, ax_tension, ax_speed) = plt.subplots(4, 1, figsize=(10, 11), sharex=True)
    t, t_label = time_axis(results.time)
    for owner, chute in canopies(results):
        prefix = f"{owner}/parachute_{chute}_"
        connected = np.isfinite(results[prefix + "swing_angle"][:, 0])
        start = int(np.argmax(connected)) if connected.any() else len(t)
        shown = slice(start, None)
        ax_swing.plot(t[shown], np.degrees(results[prefix + "swing_angle"][shown, 0]), lw=0.8,
                      label=f"{chute}: riser to -v_rel of {owner} [deg]")
        ax_swing.plot(t[shown], np.degrees(results[prefix + "swing_angle_vertical"][shown, 0]), lw=0.8,
                      label=f"{chute}: riser to the local vertical [deg]")
        ax_hang.plot(t[shown], np.degrees(results[prefix + "payload_riser_angle"][shown, 0]), lw=0.8,
                     label=f"{owner}: riser to its arm to the attachment point [deg]")
        ax_hang.plot(t[shown], np.degrees(results[prefix + "canopy_tilt"][shown, 0]), lw=0.8,
                     label=f"{chute}: canopy axis to the riser [deg]")
        ax_tension.plot(t[shown], results[prefix + "riser_tension"][shown, 0], lw=0.8,
                        label=f"{chute} riser tension [N]")
        if "airspeed" in results.channels[owner]:
            ax_speed.plot(t[shown], results[f"{owner}/airspeed"][shown, 0], lw=0.8, label=f"{owner} air speed [m/s]")
        ax_speed.plot(t[shown], results[prefix + "canopy_airspeed"][shown, 0], lw=0.8, ls="--",
                      label=f"{chute} canopy air speed [m/s]")
    ax_swing.set_title("Parachute canopy on its riser")
    for ax in (ax_swing, ax_hang, ax_tension, ax_speed):
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7)
    ax_speed.set_xlabel(t_label)
    return figure_files.save_figure(fig, path)
