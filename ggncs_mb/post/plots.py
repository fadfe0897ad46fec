"""PNG plots of a results file: ground track, orbital elements, orbital energy, attitude, joints, entry, ...

Each plot has a test of the results (:data:`REQUIREMENTS`): what it needs (its channels, an
orbit) and, when that is missing, why it is not drawn. :func:`make_plots` draws the scenario's own
plot list, leaving out (and naming, with the reason) those a results file has no data for, so no
figure is empty and none fails on a missing channel.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; no display needed
import matplotlib.pyplot as plt
import numpy as np

from ..results import Results
from .attitude import rotational_kinetic_energy
from .docking_figures import docking_missing, plot_docking
from .entry_figures import descent_missing, entry_missing, plot_descent, plot_entry
from .figure_files import save_figure
from .gnc_figures import plot_pointing
from .orbit import ground_track, orbital_energy, osculating_elements, split_longitude
from .relative_figures import plot_relative, relative_missing
from .rendezvous_figures import plot_rendezvous, rendezvous_missing
from .riser_figures import plot_riser, riser_missing
from .time_axis import time_axis
from .world_map import world_outline_rings


class PlotUnavailableError(ValueError):
    """A plot asked for by name that the results file has no data for."""


def grid_and_legends(axes, fontsize: int = 7, ncol: int = 1) -> None:
    """A light grid on each panel, and a legend on each panel that has labelled lines."""
    for ax in axes:
        ax.grid(True, lw=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=fontsize, ncol=ncol)


def _hours(results: Results) -> np.ndarray:
    return results.time / 3600.0


def _has(results: Results, name: str, *channels: str) -> bool:
    return all(channel in results.channels[name] for channel in channels)


def _with(results: Results, *channels: str) -> list[str]:
    """The spacecraft that have all of ``channels``."""
    return [name for name in results.spacecraft_names if _has(results, name, *channels)]


def continuous_quaternions(q: np.ndarray) -> np.ndarray:
    """The quaternion history with the sign of each sample chosen so that consecutive samples have a
    non-negative dot product: q and -q are the same attitude, and the plot should not jump between them."""
    q = np.array(q, dtype=float, copy=True)
    if len(q) > 1:
        flips = np.einsum("ij,ij->i", q[1:], q[:-1]) < 0.0
        sign = np.concatenate([[1.0], np.where(np.cumsum(flips) % 2 == 1, -1.0, 1.0)])
        q *= sign[:, None]
    return q


def plot_ground_track(results: Results, path: Path) -> Path:
    models = results.models()
    planet, rotation = models.planet, models.rotation
    fig, ax = plt.subplots(figsize=(11, 5.8))
    if planet.name == "earth":
        for ring in world_outline_rings():
            ax.plot(ring[:, 0], ring[:, 1], color="0.6", lw=0.5)
    for name in _with(results, "position_I"):
        track = ground_track(results.time, results[f"{name}/position_I"], rotation, planet)
        lon, lat = split_longitude(np.degrees(track.longitude), np.degrees(track.latitude))
        ax.plot(lon, lat, lw=1.2, label=name)
        ax.plot(lon[0], lat[0], "o", color=ax.lines[-1].get_color(), ms=5)
    ax.set(xlim=(-180, 180), ylim=(-90, 90), xlabel="geodetic longitude [deg]", ylabel="geodetic latitude [deg]",
           xticks=np.arange(-180, 181, 30), yticks=np.arange(-90, 91, 30), aspect="equal",
           title=f"Ground track, {results.time[-1] / 3600:.4g} h from {results.metadata['epoch_utc']} UTC (o: start)")
    ax.grid(True, lw=0.3)
    if len(results.spacecraft_names) > 1:
        ax.legend(loc="lower left", fontsize=8)
    return save_figure(fig, path)


def plot_orbital_elements(results: Results, path: Path) -> Path:
    planet = results.models().planet
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    t, t_label = time_axis(results.time)
    for name in _with(results, "position_I", "velocity_I"):
        osc = osculating_elements(results[f"{name}/position_I"], results[f"{name}/velocity_I"], planet.gm)
        el = osc.elements
        series = [(el.a / 1e3, "semi-major axis [km]"), (el.e, "eccentricity [-]"),
                  (np.degrees(el.i), "inclination [deg]"), (np.degrees(np.unwrap(el.raan)), "RAAN [deg]"),
                  (np.degrees(np.unwrap(el.argp)), "argument of periapsis [deg]"),
                  (np.degrees(osc.mean_anomaly), "mean anomaly [deg]")]
        for ax, (values, label) in zip(axes.flat, series, strict=True):
            ax.plot(t, values, lw=1.0, label=name)
            ax.set_ylabel(label)
    for ax in axes[-1]:
        ax.set_xlabel(t_label)
    for ax in axes.flat:
        ax.grid(True, lw=0.3)
        ax.ticklabel_format(axis="y", useOffset=False)
        if len(results.spacecraft_names) > 1:  # several spacecraft: which line is which
            ax.legend(fontsize=7)
    fig.suptitle("Osculating orbital elements (inertial frame I)")
    return save_figure(fig, path)


def plot_energy(results: Results, path: Path) -> Path:
    gravity = results.models().gravity
    fig, ax = plt.subplots(figsize=(9, 4.5))
    t, t_label = time_axis(results.time)
    for name in _with(results, "position_I", "velocity_I"):
        energy = orbital_energy(results[f"{name}/position_I"], results[f"{name}/velocity_I"], gravity)
        ax.plot(t, (energy - energy[0]) / abs(energy[0]), lw=1.0, label=name)
    ax.set(xlabel=t_label, ylabel="(E - E0) / |E0| [-]",
           title="Relative change of the specific orbital energy (kinetic + potential, zonal terms included)")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    return save_figure(fig, path)


def _rigid_rotational_energy(results: Results, name: str) -> np.ndarray | None:
    """The rotational kinetic energy of a single rigid body (no multi-body channels), if it turns at the start."""
    if "kinetic_energy" in results.channels[name] or "inertia_B_kg_m2" not in results.spacecraft_attrs[name]:
        return None  # a multi-body spacecraft: the central body's own energy is not conserved
    energy = rotational_kinetic_energy(results[f"{name}/omega_B"],
                                       np.asarray(results.spacecraft_attrs[name]["inertia_B_kg_m2"]))
    return energy if energy[0] > 0 else None


def plot_attitude(results: Results, path: Path) -> Path:
    """Quaternion q_IB (its sign kept continuous), body rates and, for a rigid body turning at the
    start, the relative change of its rotational energy; only panels with data."""
    names = _with(results, "q_IB", "omega_B")
    energies = {name: e for name in names if (e := _rigid_rotational_energy(results, name)) is not None}
    rows = 3 if energies else 2
    fig, axes = plt.subplots(rows, 1, figsize=(9, 2.7 * rows + 0.6), sharex=True)
    t, t_label = time_axis(results.time)
    for name in names:
        q = continuous_quaternions(results[f"{name}/q_IB"])
        w = results[f"{name}/omega_B"]
        for k in range(4):
            axes[0].plot(t, q[:, k], lw=0.8, label=f"{name} q{k}")
        for k in range(3):
            axes[1].plot(t, np.degrees(w[:, k]), lw=0.8, label=f"{name} {'xyz'[k]}")
        if name in energies:
            axes[2].plot(t, (energies[name] - energies[name][0]) / energies[name][0], lw=0.8, label=name)
    axes[0].set_ylabel("q_IB [-] (sign continuous)")
    axes[1].set_ylabel("omega_B [deg/s]")
    if energies:
        axes[2].set_ylabel("(T - T0) / T0, rigid body [-]")
    axes[-1].set_xlabel(t_label)
    grid_and_legends(axes, ncol=4)
    fig.suptitle("Attitude of B relative to I")
    return save_figure(fig, path)


def plot_altitude(results: Results, path: Path) -> Path:
    """Geodetic altitude and its orbit-by-orbit mean (the decay), against time."""
    fig, ax = plt.subplots(figsize=(9, 4.5))
    planet = results.models().planet
    t, t_label = time_axis(results.time)
    for name in _with(results, "position_I"):
        if "altitude" in results.channels[name]:
            altitude = results[f"{name}/altitude"][:, 0]
        else:
            rotation = results.models().rotation
            altitude = ground_track(results.time, results[f"{name}/position_I"], rotation, planet).altitude
        ax.plot(t, altitude / 1e3, lw=0.6, label=f"{name}")
        r = np.linalg.norm(results[f"{name}/position_I"], axis=1)
        period = 2 * np.pi * np.sqrt(np.mean(r) ** 3 / planet.gm)
        window = max(1, int(np.rint(period / np.median(np.diff(results.time)))))
        if len(altitude) > window:
            mean = np.convolve(altitude, np.ones(window) / window, mode="valid")
            ax.plot(t[window // 2: window // 2 + len(mean)], mean / 1e3, lw=1.6,
                    label=f"{name}, mean over an orbit")
    ax.set(xlabel=t_label, ylabel="altitude [km]", title="Geodetic altitude")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    return save_figure(fig, path)


def plot_eclipse(results: Results, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(9, 3.5))
    t, t_label = time_axis(results.time)
    for name in _with(results, "eclipse"):
        ax.plot(t, results[f"{name}/eclipse"][:, 0], lw=0.9, label=name)
    ax.set(xlabel=t_label, ylabel="illumination [-]", ylim=(-0.05, 1.05),
           title="Eclipse history (1: sunlit, 0: umbra)")
    grid_and_legends([ax], fontsize=8)
    return save_figure(fig, path)


def _perturbation_channels(results: Results, name: str) -> list[str]:
    return [c for c in results.channels[name] if c.startswith(("force_", "torque_"))
            and np.any(np.linalg.norm(results[f"{name}/{c}"], axis=1) > 0)]


def plot_perturbations(results: Results, path: Path) -> Path:
    """Magnitudes of the held perturbing forces and torques (those that are not zero throughout)."""
    channels = {name: _perturbation_channels(results, name) for name in results.spacecraft_names}
    kinds = [k for k in ("force_", "torque_") if any(c.startswith(k) for cs in channels.values() for c in cs)]
    fig, axes = plt.subplots(len(kinds), 1, figsize=(9, 3.5 * len(kinds)), sharex=True, squeeze=False)
    t, t_label = time_axis(results.time)
    for ax, kind in zip(axes[:, 0], kinds, strict=True):
        for name, names in channels.items():
            for channel in (c for c in names if c.startswith(kind)):
                label = f"{name} {channel.split('_', 1)[1].rsplit('_', 1)[0]}"
                ax.semilogy(t, np.linalg.norm(results[f"{name}/{channel}"], axis=1), lw=0.8, label=label)
        ax.set_ylabel("force [N]" if kind == "force_" else "torque [N m]")
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=7)
    axes[0, 0].set_title("Perturbing forces and torques (held values)")
    axes[-1, 0].set_xlabel(t_label)
    return save_figure(fig, path)


NODE_POWERS = ("kinetic_energy", "power_external", "power_elastic", "power_damping")
TREE_POWERS = ("kinetic_energy_about_com", "power_external", "power_joints")


def plot_power_balance(results: Results, path: Path) -> Path:
    """Seed Fig. 12: the powers of the loads and the residual of the power balance.

    Node build: dT/dt (central differences of the stored kinetic energy) against P_external +
    P_elastic + P_damping. Kinematic tree: dT/dt of the motion about the centre of mass against
    P_external + P_joints (springs, dampers, drives, wheel motors). Their difference,
    ΔP = dT/dt − ΣP, says how well the equations of motion are solved (and how well central
    differences of sampled energies represent dT/dt).
    """
    fig, (ax, ax_res) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    t = results.time
    t_plot, t_label = time_axis(t)
    sums = set()
    for name in results.spacecraft_names:
        if _has(results, name, *NODE_POWERS):
            kinetic, powers = "kinetic_energy", {"P_external": "power_external", "P_elastic": "power_elastic",
                                                 "P_damping": "power_damping"}
        elif _has(results, name, *TREE_POWERS):
            kinetic, powers = "kinetic_energy_about_com", {"P_external": "power_external", "P_joints": "power_joints"}
        else:
            continue
        d_kinetic = np.gradient(results[f"{name}/{kinetic}"][:, 0], t)
        total = np.zeros_like(t)
        for label, channel in powers.items():
            p = results[f"{name}/{channel}"][:, 0]
            total += p
            ax.plot(t_plot, p, lw=0.9, label=f"{name} {label}")
        ax.plot(t_plot, d_kinetic, "--", lw=0.9, label=f"{name} dT/dt")
        sums.add(" + ".join(powers))
        ax_res.plot(t_plot, d_kinetic - total, lw=0.8, label=f"{name} ΔP")
    balance = " or ".join(sorted(sums))
    ax.set(ylabel="power [W]", title=f"Power balance: dT/dt = {balance}")
    ax_res.set(ylabel="ΔP [W]", xlabel=t_label,
               title=f"ΔP = dT/dt − ({balance}); dT/dt by central differences of the sampled T")
    grid_and_legends([ax, ax_res])
    return save_figure(fig, path)


def _modal_channels(results: Results, name: str) -> list[str]:
    return [c for c in results.channels[name] if c.startswith("modal_") and not c.startswith("modal_rate_")]


def plot_elastic(results: Results, path: Path) -> Path:
    """Seed Fig. 13: elastic energy, elastic and damping power (where output), and the modal coordinates."""
    with_energy = bool(_with(results, "elastic_energy"))
    with_power = bool(_with(results, "power_elastic", "power_damping"))
    with_modal = any(_modal_channels(results, name) for name in results.spacecraft_names)
    panels = [p for p, present in (("energy", with_energy), ("power", with_power), ("modal", with_modal)) if present]
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.7 * len(panels) + 0.6), sharex=True, squeeze=False)
    ax_of = dict(zip(panels, axes[:, 0], strict=True))
    t, t_label = time_axis(results.time)
    for name in results.spacecraft_names:
        channels = results.channels[name]
        if "elastic_energy" in channels:
            ax_of["energy"].plot(t, results[f"{name}/elastic_energy"][:, 0], lw=0.9, label=f"{name} elastic potential")
            if "kinetic_energy_elastic" in channels:
                ax_of["energy"].plot(t, results[f"{name}/kinetic_energy_elastic"][:, 0], lw=0.9,
                                     label=f"{name} kinetic, modal rates")
        if "power_elastic" in channels and "power_damping" in channels:
            ax_of["power"].plot(t, results[f"{name}/power_elastic"][:, 0], lw=0.9, label=f"{name} elastic")
            ax_of["power"].plot(t, results[f"{name}/power_damping"][:, 0], lw=0.9, label=f"{name} damping")
        for channel in _modal_channels(results, name):
            q = results[f"{name}/{channel}"]
            for k in range(q.shape[1]):
                ax_of["modal"].plot(t, q[:, k], lw=0.7, label=f"{channel.removeprefix('modal_')} {k + 1}")
    labels = {"energy": "energy [J]", "power": "power [W]", "modal": "modal coordinates [-]"}
    for panel, ax in ax_of.items():
        ax.set_ylabel(labels[panel])
        ax.grid(True, lw=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6, ncol=3)
    axes[-1, 0].set_xlabel(t_label)
    fig.suptitle("Elastic energy and power of the flexible appendages")
    return save_figure(fig, path)


def _joint_names(results: Results, name: str) -> list[str]:
    return [c.removeprefix("joint_angle_") for c in results.channels[name] if c.startswith("joint_angle_")]


def drive_references(results: Results, name: str, t: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(angle rad, rate rad/s) histories each driven joint of spacecraft ``name`` is commanded to
    follow (the drive's profile, evaluated at the output times; the drive holds it over its
    update interval)."""
    from ..bodies.drive_profile import drive_reference

    scenario = results.scenario()
    instance = next((sc for sc in scenario.spacecraft if sc.name == name), None)
    if instance is None:
        return {}
    out = {}
    for app in scenario.vehicle_of(instance).appendages:
        if app.joint.state == "driven" and app.joint.drive is not None:
            start = float(np.radians(app.joint.angle_deg))
            values = np.array([drive_reference(app.joint.drive, start, float(s)) for s in t])
            out[app.name] = (values[:, 0], values[:, 1])
    return out


def plot_joints(results: Results, path: Path) -> Path:
    """Joint angles, rates and torques of every moving joint; a driven joint's commanded angle and
    rate dashed beside its own, and its tracking error (angle minus drive reference) in a panel of
    its own."""
    references = {name: drive_references(results, name, results.time) if _joint_names(results, name) else {}
                  for name in results.spacecraft_names}
    driven = any(references.values())
    fig, axes = plt.subplots(4 if driven else 3, 1, figsize=(9, 10 if driven else 8), sharex=True)
    t, t_label = time_axis(results.time)
    for name in results.spacecraft_names:
        for joint in _joint_names(results, name):
            angle = results[f"{name}/joint_angle_{joint}"][:, 0]
            line, = axes[0].plot(t, np.degrees(angle), lw=0.9, label=f"{name} {joint}")
            color = line.get_color()
            if f"joint_rate_{joint}" in results.channels[name]:
                axes[1].plot(t, np.degrees(results[f"{name}/joint_rate_{joint}"][:, 0]), lw=0.9, color=color,
                             label=f"{name} {joint}")
            if f"joint_torque_{joint}" in results.channels[name]:
                axes[2].plot(t, results[f"{name}/joint_torque_{joint}"][:, 0], lw=0.9, color=color,
                             label=f"{name} {joint}")
            if joint in references[name]:
                reference, rate = references[name][joint]
                axes[0].plot(t, np.degrees(reference), "--", lw=0.9, color=color, label=f"{joint} drive reference")
                axes[1].plot(t, np.degrees(rate), "--", lw=0.9, color=color, label=f"{joint} drive reference")
                axes[3].plot(t, np.degrees(angle - reference), lw=0.9, color=color, label=f"{name} {joint}")
    axes[0].set_ylabel("joint angle [deg]")
    axes[1].set_ylabel("joint rate [deg/s]")
    axes[2].set_ylabel("joint torque [N m]")
    if driven:
        axes[3].set_ylabel("angle - drive reference [deg]")
    axes[-1].set_xlabel(t_label)
    grid_and_legends(axes, ncol=3)
    fig.suptitle("Joints: angle, rate, spring/damper/drive torque on the appendage (dashed: drive reference)")
    return save_figure(fig, path)


def _orbit_missing(results: Results) -> str | None:
    if results.models().gravity is None:
        return "environment.gravity.model is 'none': a free-floating system has no orbit"
    if not _with(results, "position_I", "velocity_I"):
        return "no position_I/velocity_I channels"
    return None


def _elements_missing(results: Results) -> str | None:
    if (why := _orbit_missing(results)) is not None:
        return why
    for name in _with(results, "position_I", "velocity_I"):
        h = np.cross(results[f"{name}/position_I"], results[f"{name}/velocity_I"])
        if np.any(np.linalg.norm(h, axis=1) == 0.0):
            return f"{name}: a rectilinear state (r parallel to v) has no orbital plane"
    return None


def _needs(*channels: str) -> Callable[[Results], str | None]:
    def missing(results: Results) -> str | None:
        return None if _with(results, *channels) else f"no spacecraft has the channels {', '.join(channels)}"
    return missing


def _perturbations_missing(results: Results) -> str | None:
    if any(_perturbation_channels(results, name) for name in results.spacecraft_names):
        return None
    return "no force_/torque_ channel that is not zero throughout"


def _power_missing(results: Results) -> str | None:
    if _with(results, *NODE_POWERS) or _with(results, *TREE_POWERS):
        return None
    return ("no power channels (the node build's kinetic_energy, power_external, power_elastic, power_damping or "
            "the tree's kinetic_energy_about_com, power_external, power_joints)")


def _elastic_missing(results: Results) -> str | None:
    if _with(results, "elastic_energy") or any(_modal_channels(results, n) for n in results.spacecraft_names):
        return None
    return "no flexible appendage (no elastic_energy or modal_ channels)"


def _joints_missing(results: Results) -> str | None:
    if any(_joint_names(results, name) for name in results.spacecraft_names):
        return None
    return "no moving joint (no joint_angle_ channels)"


def _pointing_missing(results: Results) -> str | None:
    if _with(results, "pointing_error") or _with(results, "gnc_torque_command_B"):
        return None
    return "no closed loop (no pointing_error or gnc_torque_command_B channels)"


PLOTTERS: dict[str, Callable[[Results, Path], Path]] = {
    "ground_track": plot_ground_track,
    "orbital_elements": plot_orbital_elements,
    "energy": plot_energy,
    "attitude": plot_attitude,
    "altitude": plot_altitude,
    "eclipse": plot_eclipse,
    "perturbations": plot_perturbations,
    "power_balance": plot_power_balance,
    "elastic": plot_elastic,
    "joints": plot_joints,
    "pointing": plot_pointing,
    "rendezvous": plot_rendezvous,
    "relative": plot_relative,
    "docking": plot_docking,
    "riser": plot_riser,
    "entry": plot_entry,
    "descent": plot_descent,
}

# why a plot cannot be drawn from a results file (None: it can)
REQUIREMENTS: dict[str, Callable[[Results], str | None]] = {
    "ground_track": _orbit_missing,
    "orbital_elements": _elements_missing,
    "energy": _orbit_missing,
    "attitude": _needs("q_IB", "omega_B"),
    "altitude": _orbit_missing,
    "eclipse": _needs("eclipse"),
    "perturbations": _perturbations_missing,
    "power_balance": _power_missing,
    "elastic": _elastic_missing,
    "joints": _joints_missing,
    "pointing": _pointing_missing,
    "rendezvous": rendezvous_missing,
    "relative": relative_missing,
    "docking": docking_missing,
    "riser": riser_missing,
    "entry": entry_missing,
    "descent": descent_missing,
}


def why_not(results: Results, name: str) -> str | None:
    """Why plot ``name`` cannot be drawn from ``results``; None when it can."""
    if results.time.size < 2:
        return "fewer than two samples"
    return REQUIREMENTS[name](results)


def make_plots(results: Results, out_dir: Path, names: list[str] | None = None,
               skipped: dict[str, str] | None = None, strict: bool = False) -> list[Path]:
    """Draw plots into ``out_dir``; returns the files written.

    ``names`` defaults to the scenario's own ``outputs.plots`` list. A plot the results have no
    data for is left out and goes into ``skipped`` (name: reason); with ``strict`` (plots asked
    for by name, ``ggncs plot --only``) it raises :class:`PlotUnavailableError` instead. A plot
    whose drawing raises goes into ``skipped`` too (with ``skipped`` given and not ``strict``), so
    that a run's other plots and CSV are still written beside its results file.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    if names is None:
        names = list(results.scenario().outputs.plots)
    reasons = {name: why for name in names if (why := why_not(results, name)) is not None}
    if strict and reasons:
        raise PlotUnavailableError("; ".join(f"plot {name!r} cannot be drawn: {why}" for name, why in reasons.items()))
    if skipped is not None:
        skipped.update(reasons)
    written = []
    for name in names:
        if name in reasons:
            continue
        try:
            written.append(PLOTTERS[name](results, out_dir / f"{name}.png"))
        except Exception as exc:  # a plot's bug must not hide the results file and the other plots
            if strict or skipped is None:
                raise
            skipped[name] = f"drawing it failed ({type(exc).__name__}: {exc})"
    return written
