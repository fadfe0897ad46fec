"""PNG plots of a results file: ground track, orbital elements, orbital energy, attitude."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; no display needed
import matplotlib.pyplot as plt
import numpy as np

from ..results import Results
from ..scenario.instantiate import make_epoch, make_gravity, make_planet, make_planet_rotation
from .attitude import rotational_kinetic_energy
from .figure_files import save_figure
from .gnc_figures import plot_pointing
from .orbit import ground_track, orbital_energy, osculating_elements, split_longitude
from .world_map import world_outline_rings


def _hours(results: Results) -> np.ndarray:
    return results.time / 3600.0


def plot_ground_track(results: Results, path: Path) -> Path:
    scenario = results.scenario()
    planet = make_planet(scenario)
    rotation = make_planet_rotation(scenario, make_epoch(scenario))
    fig, ax = plt.subplots(figsize=(11, 5.8))
    if planet.name == "earth":
        for ring in world_outline_rings():
            ax.plot(ring[:, 0], ring[:, 1], color="0.6", lw=0.5)
    for name in results.spacecraft_names:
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
    planet = make_planet(results.scenario())
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    hours = _hours(results)
    for name in results.spacecraft_names:
        osc = osculating_elements(results[f"{name}/position_I"], results[f"{name}/velocity_I"], planet.gm)
        el = osc.elements
        series = [(el.a / 1e3, "semi-major axis [km]"), (el.e, "eccentricity [-]"),
                  (np.degrees(el.i), "inclination [deg]"), (np.degrees(np.unwrap(el.raan)), "RAAN [deg]"),
                  (np.degrees(np.unwrap(el.argp)), "argument of periapsis [deg]"),
                  (np.degrees(osc.mean_anomaly), "mean anomaly [deg]")]
        for ax, (values, label) in zip(axes.flat, series, strict=True):
            ax.plot(hours, values, lw=1.0, label=name)
            ax.set_ylabel(label)
    for ax in axes[-1]:
        ax.set_xlabel("time [h]")
    for ax in axes.flat:
        ax.grid(True, lw=0.3)
        ax.ticklabel_format(axis="y", useOffset=False)
    fig.suptitle("Osculating orbital elements (inertial frame I)")
    return save_figure(fig, path)


def plot_energy(results: Results, path: Path) -> Path:
    gravity = make_gravity(results.scenario())
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for name in results.spacecraft_names:
        energy = orbital_energy(results[f"{name}/position_I"], results[f"{name}/velocity_I"], gravity)
        ax.plot(_hours(results), (energy - energy[0]) / abs(energy[0]), lw=1.0, label=name)
    ax.set(xlabel="time [h]", ylabel="(E - E0) / |E0| [-]",
           title="Relative change of the specific orbital energy (kinetic + potential, zonal terms included)")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    return save_figure(fig, path)


def plot_attitude(results: Results, path: Path) -> Path:
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    hours = _hours(results)
    for name in results.spacecraft_names:
        q = results[f"{name}/q_IB"]
        w = results[f"{name}/omega_B"]
        for k in range(4):
            axes[0].plot(hours, q[:, k], lw=0.8, label=f"{name} q{k}")
        for k in range(3):
            axes[1].plot(hours, np.degrees(w[:, k]), lw=0.8, label=f"{name} {'xyz'[k]}")
        inertia = np.asarray(results.spacecraft_attrs[name]["inertia_B_kg_m2"])
        energy = rotational_kinetic_energy(w, inertia)
        if energy[0] > 0:
            axes[2].plot(hours, (energy - energy[0]) / energy[0], lw=0.8, label=name)
    axes[0].set_ylabel("q_IB [-]")
    axes[1].set_ylabel("omega_B [deg/s]")
    axes[2].set_ylabel("rotational energy change [-]")
    axes[2].set_xlabel("time [h]")
    for ax in axes:
        ax.grid(True, lw=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, ncol=4)
    fig.suptitle("Attitude of B relative to I")
    return save_figure(fig, path)


def plot_altitude(results: Results, path: Path) -> Path:
    """Geodetic altitude and its orbit-by-orbit mean (the decay), against time."""
    fig, ax = plt.subplots(figsize=(9, 4.5))
    planet = make_planet(results.scenario())
    for name in results.spacecraft_names:
        if "altitude" in results.channels[name]:
            altitude = results[f"{name}/altitude"][:, 0]
        else:
            rotation = make_planet_rotation(results.scenario())
            altitude = ground_track(results.time, results[f"{name}/position_I"], rotation, planet).altitude
        ax.plot(_hours(results), altitude / 1e3, lw=0.6, label=f"{name}")
        r = np.linalg.norm(results[f"{name}/position_I"], axis=1)
        period = 2 * np.pi * np.sqrt(np.mean(r) ** 3 / planet.gm)
        window = max(1, int(np.rint(period / np.median(np.diff(results.time)))))
        if len(altitude) > window:
            mean = np.convolve(altitude, np.ones(window) / window, mode="valid")
            ax.plot(_hours(results)[window // 2: window // 2 + len(mean)], mean / 1e3, lw=1.6,
                    label=f"{name}, mean over an orbit")
    ax.set(xlabel="time [h]", ylabel="altitude [km]", title="Geodetic altitude")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    return save_figure(fig, path)


def plot_eclipse(results: Results, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(9, 3.5))
    for name in results.spacecraft_names:
        if "eclipse" in results.channels[name]:
            ax.plot(_hours(results), results[f"{name}/eclipse"][:, 0], lw=0.9, label=name)
    ax.set(xlabel="time [h]", ylabel="illumination [-]", ylim=(-0.05, 1.05),
           title="Eclipse history (1: sunlit, 0: umbra)")
    ax.grid(True, lw=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    return save_figure(fig, path)


def plot_perturbations(results: Results, path: Path) -> Path:
    """Magnitudes of the held perturbing forces and torques."""
    fig, (ax_f, ax_t) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for name in results.spacecraft_names:
        for channel in results.channels[name]:
            if not channel.startswith(("force_", "torque_")):
                continue
            values = np.linalg.norm(results[f"{name}/{channel}"], axis=1)
            if not np.any(values > 0):
                continue
            label = f"{name} {channel.split('_', 1)[1].rsplit('_', 1)[0]}"
            if channel.startswith("force_"):
                ax_f.semilogy(_hours(results), values, lw=0.8, label=label)
            elif channel.startswith("torque_"):
                ax_t.semilogy(_hours(results), values, lw=0.8, label=label)
    ax_f.set(ylabel="force [N]", title="Perturbing forces and torques (held values)")
    ax_t.set(ylabel="torque [N m]", xlabel="time [h]")
    for ax in (ax_f, ax_t):
        ax.grid(True, which="both", lw=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    return save_figure(fig, path)


def plot_power_balance(results: Results, path: Path) -> Path:
    """Seed Fig. 12: the powers of the loads and the residual of the power balance.

    dT/dt (central differences of the stored kinetic energy) against P_external + P_elastic +
    P_damping; their difference, Delta Power, says how well the equations of motion are solved.
    """
    fig, (ax, ax_res) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    t = results.time
    for name in results.spacecraft_names:
        if "kinetic_energy" not in results.channels[name]:
            continue
        kinetic = results[f"{name}/kinetic_energy"][:, 0]
        p_ext = results[f"{name}/power_external"][:, 0]
        p_el = results[f"{name}/power_elastic"][:, 0]
        p_d = results[f"{name}/power_damping"][:, 0]
        d_kinetic = np.gradient(kinetic, t)
        ax.plot(t, p_ext, lw=0.9, label=f"{name} P external")
        ax.plot(t, p_el, lw=0.9, label=f"{name} P elastic")
        ax.plot(t, p_d, lw=0.9, label=f"{name} P damping")
        ax.plot(t, d_kinetic, "--", lw=0.9, label=f"{name} dT/dt")
        ax_res.plot(t, d_kinetic - (p_ext + p_el + p_d), lw=0.8, label=f"{name} Delta Power")
    ax.set(ylabel="power [W]", title="Power balance: dT/dt = P_external + P_elastic + P_damping")
    ax_res.set(ylabel="Delta Power [W]", xlabel="time [s]")
    for a in (ax, ax_res):
        a.grid(True, lw=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7)
    return save_figure(fig, path)


def plot_elastic(results: Results, path: Path) -> Path:
    """Seed Fig. 13: elastic energy, elastic and damping power (where output), and the modal coordinates."""
    with_power = any("power_elastic" in results.channels[name] for name in results.spacecraft_names)
    fig, axes = plt.subplots(3 if with_power else 2, 1, figsize=(9, 8 if with_power else 6), sharex=True)
    energy_ax, modal_ax = axes[0], axes[-1]
    t = results.time
    for name in results.spacecraft_names:
        channels = results.channels[name]
        if "elastic_energy" in channels:
            energy_ax.plot(t, results[f"{name}/elastic_energy"][:, 0], lw=0.9, label=f"{name} elastic potential")
            energy_ax.plot(t, results[f"{name}/kinetic_energy_elastic"][:, 0], lw=0.9,
                           label=f"{name} kinetic, modal rates")
        if "power_elastic" in channels:
            axes[1].plot(t, results[f"{name}/power_elastic"][:, 0], lw=0.9, label=f"{name} elastic")
            axes[1].plot(t, results[f"{name}/power_damping"][:, 0], lw=0.9, label=f"{name} damping")
        for channel in channels:
            if channel.startswith("modal_") and not channel.startswith("modal_rate_"):
                q = results[f"{name}/{channel}"]
                for k in range(q.shape[1]):
                    modal_ax.plot(t, q[:, k], lw=0.7, label=f"{channel.removeprefix('modal_')} {k + 1}")
    energy_ax.set_ylabel("energy [J]")
    if with_power:
        axes[1].set_ylabel("power [W]")
    modal_ax.set(ylabel="modal coordinates [-]", xlabel="time [s]")
    for a in axes:
        a.grid(True, lw=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=6, ncol=3)
    fig.suptitle("Elastic energy and power of the flexible appendages")
    return save_figure(fig, path)


PLOTTERS = {
    "ground_track": plot_ground_track,
    "orbital_elements": plot_orbital_elements,
    "energy": plot_energy,
    "attitude": plot_attitude,
    "altitude": plot_altitude,
    "eclipse": plot_eclipse,
    "perturbations": plot_perturbations,
    "power_balance": plot_power_balance,
    "elastic": plot_elastic,
    "pointing": plot_pointing,
}


def make_plots(results: Results, out_dir: Path, names: list[str] | None = None) -> list[Path]:
    """Draw the named plots (default: all) into ``out_dir``; returns the files written."""
    out_dir.mkdir(parents=True, exist_ok=True)
    return [PLOTTERS[name](results, out_dir / f"{name}.png") for name in (names or list(PLOTTERS))]
