"""Scenario sections -> avionics blocks: a spacecraft's sensors, actuators and GNC, and their loop.

Each block gets its own random stream, keyed by its path (``spacecraft/sensors/name``), from the
scenario's ``simulation.seed``.
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..avionics.actuators import (
    ActuatorErrors,
    Magnetorquers,
    ReactionWheelAssembly,
    Thrusters,
    ThrusterSpec,
    Torquer,
    WheelSpec,
)
from ..avionics.control import MomentumDumping, PidController, gain_matrix, gains_from_bandwidth
from ..avionics.gnc import (
    FilteredAttitudeNavigation,
    FilteredOrbitNavigation,
    GncConfig,
    IdealAttitudeNavigation,
    IdealOrbitNavigation,
    LibraryGnc,
    Mode,
    interface_problems,
)
from ..avionics.guidance import InertialPointing, NadirPointing, Slew, SunPointing
from ..avionics.loop import AvionicsLoop, ScheduledSensor
from ..avionics.mission import Event, MissionManager
from ..avionics.navigation import AttitudeFilter, OrbitFilter
from ..avionics.relative_navigation import (
    FilteredRelativeNavigation,
    GravityModel,
    IdealRelativeNavigation,
    RangeBearingGeometry,
    RelativeNavigationFilter,
)
from ..avionics.sensors import (
    Accelerometer,
    AirData,
    DockingStatus,
    GpsReceiver,
    Gyro,
    Magnetometer,
    RelativeGps,
    RelativeRangeBearing,
    StarTracker,
    SunSensor,
)
from ..avionics.streams import block_stream
from ..environment.gravity import ZonalGravity
from ..frames.quaternion import matrix_to_quat, quat_from_axis_angle, quat_multiply
from .avionics_schema import ARCSEC, DEG_PER_HOUR, CommandErrors, GncSection
from .instantiate_translation import make_translation
from .schema import Scenario, SpacecraftInstance, VehicleDefinition

NANOTESLA = 1e-9


class AvionicsBuildError(ValueError):
    """A block could not be made from its (schema-valid) section; the message names the field."""


def _misalignment(values: list[float]) -> np.ndarray:
    xy, xz, yx, yz, zx, zy = (1e-3 * v for v in values)
    return np.array([[0.0, xy, xz], [yx, 0.0, yz], [zx, zy, 0.0]])


def make_sensor(section: Any, rng: np.random.Generator, com_G: np.ndarray | None = None) -> Any:
    """The sensor block of a sensor section (SI parameters); ``com_G``: the spacecraft's centre of
    mass in G, from which a relative sensor's position is taken (None: at G's origin)."""
    kind = section.type
    if kind in ("relative_range_bearing", "relative_gps"):
        return make_relative_sensor(section, rng, com_G)
    if kind == "docking_status":
        return DockingStatus(section.name, link=section.link)
    if kind == "air_data":
        return AirData(rng, section.name, noise=section.noise.si(), bias=section.bias.si(),
                       mach_noise_fraction=section.mach_noise_fraction,
                       dynamic_pressure_noise_fraction=section.dynamic_pressure_noise_fraction,
                       min_dynamic_pressure=section.min_dynamic_pressure_pa)
    if kind == "gyro":
        return Gyro(rng, section.name, bias=np.asarray(section.bias_deg_h) * DEG_PER_HOUR,
                    angle_random_walk=math.radians(section.angle_random_walk_deg_rt_h) / 60.0,
                    bias_instability=section.bias_instability_deg_h * DEG_PER_HOUR,
                    bias_correlation_time_s=section.bias_correlation_time_s,
                    rate_random_walk=section.rate_random_walk_deg_h_rt_h * DEG_PER_HOUR / 60.0,
                    scale_factor=np.asarray(section.scale_factor_ppm) * 1e-6,
                    misalignment=_misalignment(section.misalignment_mrad),
                    quantisation=math.radians(section.quantisation_deg_s),
                    saturation=None if section.saturation_deg_s is None else math.radians(section.saturation_deg_s))
    if kind == "star_tracker":
        return StarTracker(rng, section.name, C_BS=section.orientation.matrix(),
                           noise_cross_boresight=section.noise_cross_boresight_arcsec * ARCSEC,
                           noise_about_boresight=section.noise_about_boresight_arcsec * ARCSEC,
                           sun_exclusion_angle=math.radians(section.sun_exclusion_deg) or None,
                           earth_exclusion_angle=math.radians(section.earth_exclusion_deg) or None)
    if kind == "sun_sensor":
        return SunSensor(rng, section.name, C_BS=section.orientation.matrix(),
                         fov_half_angle=math.radians(section.field_of_view_deg), noise=math.radians(section.noise_deg))
    if kind == "magnetometer":
        return Magnetometer(rng, section.name, bias=np.asarray(section.bias_nT) * NANOTESLA,
                            noise=section.noise_nT * NANOTESLA,
                            scale_factor=np.asarray(section.scale_factor_ppm) * 1e-6,
                            misalignment=_misalignment(section.misalignment_mrad),
                            quantisation=section.quantisation_nT * NANOTESLA,
                            saturation=None if section.saturation_nT is None else section.saturation_nT * NANOTESLA)
    if kind == "gps":
        return GpsReceiver(rng, section.name, position_noise=section.position_noise_m,
                           velocity_noise=section.velocity_noise_m_s)
    if kind == "accelerometer":
        return Accelerometer(rng, section.name, bias=section.bias_m_s2,
                             velocity_random_walk=section.velocity_random_walk_m_s_rt_s,
                             scale_factor=np.asarray(section.scale_factor_ppm) * 1e-6,
                             quantisation=section.quantisation_m_s2, saturation=section.saturation_m_s2)
    raise AvionicsBuildError(f"unknown sensor type {kind!r}")


def _errors(errors: CommandErrors, delay_s: float, saturation: float | None,
            rng: np.random.Generator) -> ActuatorErrors:
    return ActuatorErrors(bias=np.asarray(errors.bias, dtype=float), scale_factor=np.asarray(errors.scale_factor),
                          noise_std=errors.noise, delay_s=delay_s, quantisation=errors.quantisation,
                          saturation=saturation, rng=rng)


def wheel_specs(vehicle: VehicleDefinition) -> dict[str, WheelSpec]:
    """Every wheel of the vehicle as the drive electronics know it (axes in B: B's axes are G's)."""
    return {w.name: WheelSpec(w.name, w.axis_unit_G, w.spin_inertia_kg_m2, w.max_torque_N_m,
                              None if w.max_speed_rpm is None else w.max_speed_rpm * 2.0 * math.pi / 60.0)
            for w in vehicle.wheels}


def make_actuator(section: Any, vehicle: VehicleDefinition, com_G: np.ndarray, rng: np.random.Generator) -> Any:
    period = 1.0 / section.rate_hz
    kind = section.type
    if kind == "torquer":
        return Torquer(section.name, period, _errors(section.errors, section.delay_s, section.max_torque_N_m, rng))
    if kind == "magnetorquers":
        return Magnetorquers(section.name, period,
                             _errors(section.errors, section.delay_s, section.max_dipole_A_m2, rng))
    if kind == "reaction_wheels":
        specs = wheel_specs(vehicle)
        try:
            return ReactionWheelAssembly(section.name, period, [specs[name] for name in section.wheels],
                                         _errors(section.errors, section.delay_s, None, rng))
        except ValueError as exc:
            raise AvionicsBuildError(f"actuators.{section.name}.wheels: {exc}") from None
    if kind == "thrusters":
        if section.delay_s > 0.0:
            raise AvionicsBuildError(f"actuators.{section.name}.delay_s: thrusters take their command at each PWM "
                                     "period's start; a further delay is not modelled (give the GNC's delay_s)")
        thrusters = [ThrusterSpec(np.asarray(t.position_G_m, dtype=float) - com_G,
                                  np.asarray(t.direction_G, dtype=float) / np.linalg.norm(t.direction_G))
                     for t in section.thrusters]
        return Thrusters(section.name, period, section.pwm_resolution_s, section.thrust_N, section.specific_impulse_s,
                         section.minimum_impulse_bit_N_s, thrusters, section.command,
                         propellant_mass=section.propellant_kg if section.propellant_kg > 0.0 else math.inf,
                         modulation=section.modulation)
    raise AvionicsBuildError(f"unknown actuator type {kind!r}")


def _guidance(mode: Any, sun_position_I: Any) -> Any:
    q = matrix_to_quat(mode.target.matrix())
    if mode.guidance == "inertial":
        return InertialPointing(q)
    if mode.guidance == "nadir":
        return NadirPointing(q)
    if mode.guidance == "sun":
        return SunPointing(sun_position_I, np.asarray(mode.sun_axis_B, dtype=float))
    return Slew(q, math.radians(mode.max_rate_deg_s), math.radians(mode.max_acceleration_deg_s2))


def load_user_class(spec: str, base_dir: Path | None, field: str = "gnc.custom_class",
                    interface: Callable[[type], list[str]] = interface_problems, what: str = "the GNC interface",
                    module_prefix: str = "ggncs_user_gnc_") -> type:
    """The class named by 'module:Class' or 'file.py:Class' (a file relative to the scenario's folder);
    ``field`` names it in the messages, ``interface`` lists what it lacks of ``what``."""
    module_name, _, class_name = spec.rpartition(":")
    try:
        if module_name.endswith(".py"):
            path = Path(module_name)
            if not path.is_absolute() and base_dir is not None:
                path = base_dir / path
                if not path.resolve().is_relative_to(base_dir.resolve()):
                    raise AvionicsBuildError(f"{field}: {module_name!r} is outside the scenario's folder; "
                                             "give its absolute path to use it on purpose")
            if not path.is_file():
                raise AvionicsBuildError(f"{field}: no file {path}")
            loader_spec = importlib.util.spec_from_file_location(f"{module_prefix}{path.stem}", path)
            module = importlib.util.module_from_spec(loader_spec)
            sys.modules[loader_spec.name] = module
            loader_spec.loader.exec_module(module)
        else:
            module = importlib.import_module(module_name)
    except AvionicsBuildError:
        raise
    except Exception as exc:  # the user's module failed to import: say so, with its own message
        raise AvionicsBuildError(f"{field}: could not import {module_name!r}: {exc}") from None
    cls = getattr(module, class_name, None)
    if not isinstance(cls, type):
        raise AvionicsBuildError(f"{field}: {module_name!r} has no class {class_name!r}")
    problems = interface(cls)
    if problems:
        raise AvionicsBuildError(f"{field}: {spec} does not implement {what}: " + "; ".join(problems))
    return cls


def user_load_interface_problems(cls: type) -> list[str]:
    """What a user load's class lacks (empty when it has a ``load(t, state, flight)`` method)."""
    return [] if callable(getattr(cls, "load", None)) else ["it has no method load(t, state, flight)"]


def make_user_load(section, field: str, base_dir: Path | None):
    """A ``[[vehicles.NAME.user_loads]]`` table's held load (``field``: the table's path, for the
    messages): its class imported and built with the table's parameters."""
    from ..environment.user_load import UserLoad

    where = f"{field}.custom_class"
    cls = load_user_class(section.custom_class, base_dir, where, user_load_interface_problems,
                          "the user-load interface", "ggncs_user_load_")
    try:
        instance = cls(dict(section.parameters))
    except Exception as exc:
        raise AvionicsBuildError(f"{where}: {section.custom_class}({{parameters}}) failed: {exc}") from None
    return UserLoad(instance, where, section.force_frame, section.update_interval_s, f"user_{section.name}")


def make_gnc(gnc: GncSection, config: GncConfig, vehicle: VehicleDefinition, base_dir: Path | None,
             sun_position_I: Any, gravity: Any = None, com_G: np.ndarray | None = None) -> Any:
    """The GNC of a spacecraft; ``gravity`` is the environment's central-gravity block (None: no
    gravity), of which the orbit filter models the point mass and J2."""
    if gnc.custom_class is not None:
        cls = load_user_class(gnc.custom_class, base_dir)
        try:
            instance = cls(config)
        except Exception as exc:
            raise AvionicsBuildError(f"gnc.custom_class: {gnc.custom_class}({{config}}) failed: {exc}") from None
        if not hasattr(instance, "telemetry_channels"):
            raise AvionicsBuildError(f"gnc.custom_class: {gnc.custom_class} has no telemetry_channels")
        return instance
    sensors = {s.name: s for s in vehicle.sensors}
    nav = gnc.navigation
    if nav.attitude == "ideal":
        attitude = IdealAttitudeNavigation(nav.star_tracker, nav.gyro)
    else:
        make_filter = _attitude_filter_factory(nav, sensors[nav.gyro], sensors[nav.star_tracker])
        attitude = FilteredAttitudeNavigation(nav.star_tracker, nav.gyro, make_filter)
    orbit = None
    if nav.orbit == "ideal":
        orbit = IdealOrbitNavigation(nav.gps, config.mu)
    elif nav.orbit == "filter":
        accelerometer = sensors.get(nav.accelerometer) if nav.accelerometer else None
        orbit = FilteredOrbitNavigation(nav.gps, _orbit_filter_factory(nav, sensors[nav.gps], accelerometer, config,
                                                                       gravity))
    control = gnc.control
    if control.natural_frequency_hz is not None:
        kp, kd = gains_from_bandwidth(config.inertia_B, control.natural_frequency_hz, control.damping_ratio)
    else:
        kp, kd = gain_matrix(control.kp_N_m_rad), gain_matrix(control.kd_N_m_s_rad)
    controller = PidController(kp, kd, gain_matrix(control.ki_N_m_rad_s), control.max_torque_N_m,
                               config.inertia_B if control.gyroscopic_feedforward else None)
    modes = {m.name: Mode(m.name, _guidance(m, sun_position_I), m.momentum_dumping) for m in gnc.modes}
    events = [Event(e.to_mode, e.at_s, e.quantity, e.below, e.above, e.hold_s, e.from_mode) for e in gnc.events]
    mission = MissionManager([m.name for m in gnc.modes], gnc.initial_mode or gnc.modes[0].name, events)
    magnetorquers = [a for a in vehicle.actuators if a.type == "magnetorquers"]
    dumping = None
    if control.momentum_dumping_gain_1_s > 0.0:
        dumping = MomentumDumping(control.momentum_dumping_gain_1_s,
                                  magnetorquers[0].max_dipole_A_m2 if magnetorquers else None)
    relative = make_relative_navigation(gnc, sensors, config, gravity, com_G)
    return LibraryGnc(config, attitude, modes, mission, controller, orbit, nav.accelerometer, nav.magnetometer,
                      dumping, relative_navigation=relative, translation=make_translation(gnc, config),
                      docking_status=nav.docking_status, air_data=nav.air_data)


def make_relative_sensor(section: Any, rng: np.random.Generator, com_G: np.ndarray | None) -> Any:
    """A relative_range_bearing or relative_gps sensor block."""
    if section.type == "relative_gps":
        return RelativeGps(rng, section.name, target=section.target, position_noise=section.position_noise_m,
                           velocity_noise=section.velocity_noise_m_s, position_bias=section.position_bias_m,
                           velocity_bias=section.velocity_bias_m_s)
    position_B = np.asarray(section.position_G_m, dtype=float) - (np.zeros(3) if com_G is None else com_G)
    return RelativeRangeBearing(
        rng, section.name, target=section.target, C_BS=section.orientation.matrix(), position_B=position_B,
        target_point_B=section.target_point_m, range_noise=section.range_noise_m,
        range_noise_fraction=section.range_noise_fraction, angle_noise=math.radians(section.angle_noise_deg),
        range_bias=section.range_bias_m, angle_bias=np.radians(section.angle_bias_deg),
        fov_half_angle=math.radians(section.field_of_view_deg), min_range=section.min_range_m,
        max_range=section.max_range_m, range_rate=section.range_rate, range_rate_noise=section.range_rate_noise_m_s,
        range_rate_bias=section.range_rate_bias_m_s)


def onboard_gravity(mu: float, gravity: Any) -> GravityModel:
    """The central field as the flight software models it: the point mass and, when the
    environment's field is zonal or a harmonic expansion, its J2 about the same pole."""
    if isinstance(gravity, ZonalGravity):
        return GravityModel(mu, float(gravity.zonal_j.get(2, 0.0)), gravity.radius,
                            tuple(float(c) for c in gravity.pole_I))
    return GravityModel(mu)


def make_relative_navigation(gnc: GncSection, sensors: dict[str, Any], config: GncConfig, gravity: Any,
                             com_G: np.ndarray | None = None) -> Any:
    """The relative navigation of ``gnc`` (None when it has none). The filter's noise terms come from
    the sensors' sections (floors 1 mm, 1 um/s, 1 urad, so that an ideal sensor still gives a
    finite gain)."""
    if gnc.relative_navigation == "none":
        return None
    nav = gnc.navigation
    settings = nav.relative_filter
    model = onboard_gravity(config.mu, gravity)
    if gnc.relative_navigation == "ideal":
        return IdealRelativeNavigation(nav.relative_gps, gnc.target, model, settings.stale_after_s)
    gps_R = geometry = None
    if nav.relative_gps is not None:
        s = sensors[nav.relative_gps]
        gps_R = np.diag([max(s.position_noise_m, 1e-3) ** 2] * 3 + [max(s.velocity_noise_m_s, 1e-6) ** 2] * 3)
    if nav.range_bearing is not None:
        s = sensors[nav.range_bearing]
        # the bearing is turned into L with the attitude estimate: its error (at most the star
        # tracker's, the larger of its two axes) adds to the angle noise
        tracker = sensors[nav.star_tracker]
        attitude_sigma = max(tracker.noise_cross_boresight_arcsec, tracker.noise_about_boresight_arcsec) * ARCSEC
        angle_sigma = max(math.hypot(math.radians(s.angle_noise_deg), attitude_sigma), 1e-6)
        geometry = RangeBearingGeometry(
            s.orientation.matrix(), np.asarray(s.position_G_m, dtype=float) - (np.zeros(3) if com_G is None else com_G),
            s.range_rate, max(s.range_noise_m, 1e-3), s.range_noise_fraction, angle_sigma,
            max(s.range_rate_noise_m_s, 1e-6))
    psd = settings.acceleration_psd
    if nav.accelerometer is not None:
        psd += sensors[nav.accelerometer].velocity_random_walk_m_s_rt_s ** 2

    def make(rho_L: np.ndarray, rhodot_L: np.ndarray, r_t: np.ndarray, v_t: np.ndarray, t: float) -> Any:
        return RelativeNavigationFilter(rho_L, rhodot_L, r_t, v_t, gravity=model,
                                        sigma_position=settings.initial_position_sigma_m,
                                        sigma_velocity=settings.initial_velocity_sigma_m_s, acceleration_psd=psd,
                                        t0=t)

    latency = max(sensors[name].delay_s for name in (nav.relative_gps, nav.range_bearing) if name is not None)
    return FilteredRelativeNavigation(gnc.target, model, make, nav.relative_gps, nav.range_bearing, geometry, gps_R,
                                      settings.stale_after_s, latency)


def _attitude_filter_factory(nav: Any, gyro: Any, tracker: Any) -> Any:
    settings = nav.attitude_filter
    arw = max(math.radians(gyro.angle_random_walk_deg_rt_h) / 60.0, 1e-9)
    rrw = max(gyro.rate_random_walk_deg_h_rt_h * DEG_PER_HOUR / 60.0,
              # a bias instability is a slow drift the filter must follow: treat it as a random walk
              gyro.bias_instability_deg_h * DEG_PER_HOUR / math.sqrt(gyro.bias_correlation_time_s), 1e-12)
    cross = max(tracker.noise_cross_boresight_arcsec, 0.1) * ARCSEC
    about = max(tracker.noise_about_boresight_arcsec, 0.1) * ARCSEC
    C_BS = tracker.orientation.matrix()
    R_B = C_BS @ np.diag([cross**2, cross**2, about**2]) @ C_BS.T
    offset = np.radians(settings.initial_attitude_error_deg)

    def make(q_first_IB: np.ndarray, t: float) -> Any:
        q0 = q_first_IB
        if np.any(offset):
            q0 = quat_multiply(q_first_IB, quat_from_axis_angle(offset, float(np.linalg.norm(offset))))
        return AttitudeFilter(q0, np.zeros(3), sigma_attitude=math.radians(settings.initial_attitude_sigma_deg),
                              sigma_bias=settings.initial_bias_sigma_deg_h * DEG_PER_HOUR, gyro_arw=arw,
                              gyro_rrw=rrw, star_tracker_sigma=R_B, t0=t)

    return make


def _orbit_filter_factory(nav: Any, gps: Any, accelerometer: Any, config: GncConfig, gravity: Any) -> Any:
    """The orbit EKF's maker. Its gravity is the environment's central field to degree 2: the point
    mass and, when the environment's field is zonal or a harmonic expansion, its J2 about the same
    pole (J3 and up, the tesseral terms and every other perturbation are left to the
    unmodelled-acceleration noise)."""
    settings = nav.orbit_filter
    vrw = accelerometer.velocity_random_walk_m_s_rt_s if accelerometer is not None else 0.0
    model = onboard_gravity(config.mu, gravity)
    j2, radius, pole_I = model.j2, model.radius, model.pole_I

    def make(r_I: np.ndarray, v_I: np.ndarray, t: float) -> Any:
        return OrbitFilter(r_I, v_I, sigma_r=settings.initial_position_sigma_m,
                           sigma_v=settings.initial_velocity_sigma_m_s, mu=config.mu, j2=j2, radius=radius,
                           pole_I=pole_I, accel_vrw=vrw,
                           unmodelled_psd=settings.unmodelled_acceleration_psd,
                           gps_sigma_r=max(gps.position_noise_m, 1e-3), gps_sigma_v=max(gps.velocity_noise_m_s, 1e-6),
                           t0=t)

    return make


def make_avionics(scenario: Scenario, instance: SpacecraftInstance, vehicle: VehicleDefinition, mass: float,
                  inertia_B: np.ndarray, com_G: np.ndarray, mu: float, sun_position_I: Any,
                  gravity: Any = None) -> AvionicsLoop | None:
    """The avionics loop of one spacecraft, or None when it has no sensors, actuators or GNC.

    ``gravity``: the environment's central-gravity block, whose point mass and J2 the orbit filter
    models (see :func:`_orbit_filter_factory`)."""
    if not vehicle.sensors and not vehicle.actuators and instance.gnc is None:
        return None
    seed = scenario.simulation.seed
    sensors = [ScheduledSensor(make_sensor(s, block_stream(seed, f"{instance.name}/sensors/{s.name}"), com_G),
                               s.period_s, s.delay_s) for s in vehicle.sensors]
    actuators = [make_actuator(a, vehicle, com_G, block_stream(seed, f"{instance.name}/actuators/{a.name}"))
                 for a in vehicle.actuators]
    gnc = None
    period, delay = 0.1, 0.0
    if instance.gnc is not None:
        period, delay = 1.0 / instance.gnc.rate_hz, instance.gnc.delay_s
        assemblies = {a.name: a.wheels for a in actuators if isinstance(a, ReactionWheelAssembly)}
        config = GncConfig(period, mass, inertia_B, mu, {s.name: s.type for s in vehicle.sensors},
                           {s.name: s.rate_hz for s in vehicle.sensors}, assemblies,
                           {a.name: a.type for a in vehicle.actuators}, dict(instance.gnc.parameters))
        if instance.gnc.custom_class is not None and not scenario.user_code_allowed:
            raise AvionicsBuildError(f"spacecraft {instance.name}: gnc.custom_class {instance.gnc.custom_class!r} "
                                     "runs Python code; allow it with --allow-user-code (Python: "
                                     "load_scenario(..., allow_user_code=True))")
        gnc = make_gnc(instance.gnc, config, vehicle, scenario.base_dir, sun_position_I, gravity, com_G)
    return AvionicsLoop(sensors, gnc, period, delay, actuators)
