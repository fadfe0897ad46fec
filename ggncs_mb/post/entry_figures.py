"""Figures of atmospheric flight (issue 13, seed Figs. 15 and 16), from the flight-parameter channels
(``ggncs_mb/environment/flight.py``) of a results file:

- ``entry``: altitude against the air-relative velocity, the angle of attack, sideslip and bank angle
  against time (seed Fig. 15), the Sutton-Graves stagnation-point heat flux with its heat load, and
  the load factor;
- ``descent``: altitude against Mach number (seed Fig. 16) with the parachute events marked, the
  parachutes' drag areas and the air-relative speed against time (a run with parachutes);
- :func:`descent_comparison`: the altitude-Mach curves of several results files on one figure (the
  seed's nominal and delayed cases), used by ``tools/descent_figure.py``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from ..results import Results
from . import figure_files
from .time_axis import time_axis

ENTRY_CHANNELS = ("altitude", "airspeed", "angle_of_attack", "sideslip", "bank_angle", "heat_flux", "load_factor")
DESCENT_CHANNELS = ("altitude", "mach", "airspeed")
EVENT_MARKERS = {"parachute_trigger": "o", "parachute_inflated": "s", "parachute_disreef": "D",
                 "parachute_release": "x"}


def _with(results: Results, channels: Sequence[str]) -> list[str]:
    return [n for n in results.spacecraft_names if all(c in results.channels[n] for c in channels)]


def entry_missing(results: Results) -> str | None:
    """Why the ``entry`` plot cannot be drawn (None: it can)."""
    if _with(results, ENTRY_CHANNELS):
        return None
    return "no spacecraft has the flight-parameter channels (an atmosphere is needed)"


def descent_missing(results: Results) -> str | None:
    """Why the ``descent`` plot cannot be drawn (None: it can)."""
    if not _with(results, DESCENT_CHANNELS):
        return "no spacecraft has the altitude, mach and airspeed channels (an atmosphere is needed)"
    if not any(_parachute_areas(results, name) for name in _with(results, DESCENT_CHANNELS)):
        return "no parachutes (no parachute_NAME_drag_area_m2 channels)"
    return None


def _parachute_areas(results: Results, name: str) -> list[str]:
    return sorted(c for c in results.channels[name] if c.startswith("parachute_") and c.endswith("_drag_area_m2"))


def _scalar(results: Results, name: str, channel: str) -> np.ndarray:
    return np.asarray(results[f"{name}/{channel}"], dtype=float)[:, 0]


def _height(results: Results, name: str) -> tuple[np.ndarray, str]:
    """(altitude in m, its axis label): above the MOLA areoid where the run has it (Mars: the surface
    its atmosphere and ground impact are given from), else geodetic."""
    if "altitude_areoid" in results.channels[name]:
        return _scalar(results, name, "altitude_areoid"), "altitude above the areoid [km]"
    return _scalar(results, name, "altitude"), "geodetic altitude [km]"


def plot_entry(results: Results, path: Path) -> Path:
    """Altitude-velocity, aerodynamic angles (seed Fig. 15), heat flux, heat load, load factor, Mach."""
    fig, axes = plt.subplots(3, 2, figsize=(12, 10))
    t, t_label = time_axis(results.time)
    height_label = "geodetic altitude [km]"
    for name in _with(results, ENTRY_CHANNELS):
        height, height_label = _height(results, name)
        axes[0, 0].plot(_scalar(results, name, "airspeed") / 1e3, height / 1e3, lw=1.0, label=name)
        for channel, style in (("angle_of_attack", "-"), ("sideslip", "--"), ("bank_angle", ":")):
            axes[0, 1].plot(t, np.degrees(_scalar(results, name, channel)), style, lw=0.8,
                            label=f"{name} {channel.replace('_', ' ')}")
        axes[1, 0].plot(t, _scalar(results, name, "heat_flux") / 1e4, lw=1.0, label=name)
        if "heat_load" in results.channels[name]:
            axes[1, 1].plot(t, _scalar(results, name, "heat_load") / 1e7, lw=1.0, label=name)
        axes[2, 0].plot(t, _scalar(results, name, "load_factor"), lw=1.0, label=name)
        if "mach" in results.channels[name]:
            axes[2, 1].plot(t, _scalar(results, name, "mach"), lw=1.0, label=name)
    axes[0, 0].set(xlabel="velocity relative to the atmosphere [km/s]", ylabel=height_label,
                   title="Altitude-velocity")
    axes[0, 1].set(xlabel=t_label, ylabel="angle [deg]", title="Angle of attack, sideslip, bank angle")
    axes[1, 0].set(xlabel=t_label, ylabel="heat flux [W/cm^2]", title="Sutton-Graves stagnation-point heat flux")
    axes[1, 1].set(xlabel=t_label, ylabel="heat load [kJ/cm^2]", title="Stagnation-point heat load")
    axes[2, 0].set(xlabel=t_label, ylabel="load factor [g]", title="Load factor (non-gravitational)")
    axes[2, 1].set(xlabel=t_label, ylabel="Mach number [-]", title="Mach number")
    for ax in axes.flat:
        ax.grid(True, lw=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="best")
    return figure_files.save_figure(fig, path)


def _mark_events(ax, results: Results, name: str, x: np.ndarray, y: np.ndarray) -> None:
    """A marker per parachute event (its kind's shape, open black) at the sample at or after it."""
    for event in results.events:
        marker = EVENT_MARKERS.get(str(event.get("kind", "")))
        if marker is None or event.get("spacecraft", name) != name:
            continue
        k = int(np.clip(np.searchsorted(results.time, event["time_s"]), 0, len(x) - 1))
        ax.plot(x[k], y[k], marker, color="k", ms=5, mfc="none")


def _event_legend(ax) -> None:
    for kind, marker in EVENT_MARKERS.items():
        ax.plot([], [], marker, color="k", ms=5, mfc="none", label=kind.replace("_", " "))


def plot_descent(results: Results, path: Path) -> Path:
    """Altitude against Mach number with the parachute events (seed Fig. 16); drag areas and speed."""
    fig, (ax, ax_area, ax_speed) = plt.subplots(1, 3, figsize=(15, 5))
    t, t_label = time_axis(results.time)
    height_label = "geodetic altitude [km]"
    for name in _with(results, DESCENT_CHANNELS):
        height, height_label = _height(results, name)
        mach, altitude = _scalar(results, name, "mach"), height / 1e3
        ax.plot(mach, altitude, lw=1.0, label=name)
        _mark_events(ax, results, name, mach, altitude)
        for channel in _parachute_areas(results, name):
            ax_area.plot(t, _scalar(results, name, channel), lw=1.0,
                         label=f"{name} {channel.removeprefix('parachute_').removesuffix('_drag_area_m2')}")
        ax_speed.plot(t, _scalar(results, name, "airspeed"), lw=1.0, label=name)
    _event_legend(ax)
    ax.set(xlabel="Mach number [-]", ylabel=height_label, title="Altitude-Mach")
    ax_area.set(xlabel=t_label, ylabel="drag area CD S [m^2]", title="Parachute drag areas")
    ax_speed.set(xlabel=t_label, ylabel="airspeed [m/s]", title="Speed relative to the atmosphere")
    for a in (ax, ax_area, ax_speed):
        a.grid(True, lw=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7, loc="best")
    return figure_files.save_figure(fig, path)


def descent_comparison(results: Sequence[Results], path: Path, labels: Sequence[str] | None = None,
                       max_altitude_km: float | None = None) -> Path:
    """The altitude-Mach curves of several runs on one figure (seed Fig. 16), with each run's impact
    speed in its label when it stopped on ground impact; ``max_altitude_km`` crops the view."""
    fig, ax = plt.subplots(figsize=(8, 6))
    height_label = "geodetic altitude [km]"
    for k, r in enumerate(results):
        for name in _with(r, DESCENT_CHANNELS):
            label = labels[k] if labels is not None else r.scenario().scenario.name
            stop = r.stop or {}
            if "impact_speed_m_s" in stop:
                label += f" (impact {stop['impact_speed_m_s']:.1f} m/s)"
            height, height_label = _height(r, name)
            mach, altitude = _scalar(r, name, "mach"), height / 1e3
            ax.plot(mach, altitude, lw=1.0, label=label)
            _mark_events(ax, r, name, mach, altitude)
    _event_legend(ax)
    if max_altitude_km is not None:
        ax.set_ylim(0.0, max_altitude_km)
        shown = [float(np.nanmax(_scalar(r, n, "mach")[_height(r, n)[0] <= max_altitude_km * 1e3]))
                 for r in results for n in _with(r, DESCENT_CHANNELS)
                 if np.any(_height(r, n)[0] <= max_altitude_km * 1e3)]
        if shown:
            ax.set_xlim(0.0, 1.05 * max(shown))
    ax.set(xlabel="Mach number [-]", ylabel=height_label, title="Altitude-Mach for the parachute timings")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    return figure_files.save_figure(fig, path)
