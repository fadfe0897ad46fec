"""What the avionics of a spacecraft read from the run (its truth) and write to the results.

:func:`make_truth` samples the true state and surroundings the sensors and actuators see;
:func:`avionics_channels` and :func:`avionics_sample` give the measurement, GNC telemetry, applied
load and pointing channels at the output instants.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..avionics.ports import TargetTruth, Truth
from ..avionics.relative_navigation import relative_state_L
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
from ..environment.perturbations import BodyState, EnvironmentContext
from ..environment.radiation import eclipse_factor
from ..frames.quaternion import matrix_to_quat, quat_error_angle
from .channels import ChannelSpec

FloatArray = NDArray[np.float64]

# held perturbations an accelerometer feels (and a user load: its ``non_gravitational`` flag)
NON_GRAVITATIONAL = ("drag", "srp", "aerodynamics", "parachutes", "engines")

_SENSOR_CHANNELS = {
    Gyro: (3, "rad/s", "B", "measured body rate"),
    StarTracker: (4, "-", "B relative to I", "measured attitude quaternion"),
    SunSensor: (2, "rad", "S", "measured Sun angles alpha, beta"),
    Magnetometer: (3, "T", "B", "measured magnetic field"),
    GpsReceiver: (6, "m, m/s", "I", "measured position and velocity"),
    Accelerometer: (3, "m/s^2", "B", "measured specific force"),
    RelativeRangeBearing: (4, "m, rad, rad, m/s", "S", "measured range, azimuth, elevation, range rate (NaN if "
                                                       "not measured) of the target"),
    RelativeGps: (6, "m, m/s", "I", "measured position and velocity of the target from the spacecraft"),
    DockingStatus: (2, "-", "", "docking indicators: link state (0 free, 1 captured, 2 latched), failed capture"),
    AirData: (9, "m, -, Pa, m/s, rad, rad, rad, rad, -", "", "measured air data: altitude, Mach, dynamic pressure, "
              "airspeed, flight-path angle, angle of attack, sideslip, bank angle, load factor"),
}


def make_truth(built, sc, ctx: EnvironmentContext, state: BodyState) -> Truth:
    """The true state of spacecraft ``sc`` and its surroundings now, as its avionics see it (the Sun,
    the magnetic field and the flight parameters only when a block due now reads them).

    ``built`` is the whole system: another spacecraft's true state is ``other.state(built.mbs)``
    for ``other`` in ``built.spacecraft`` (what relative sensors read: :func:`target_truths`)."""
    needs_sun, needs_field = sc.avionics.environment_needs(ctx.t)
    sun_I = None
    illumination = 1.0
    if built.ephemeris is not None and needs_sun:
        r_sun_I = ctx.body_position_I("sun")
        sun_I = r_sun_I - state.r_I
        illumination = float(eclipse_factor(built.scenario.environment.solar_radiation.shadow, state.r_I, r_sun_I,
                                            built.planet.equatorial_radius))
    field_I = None
    probe = built.probe
    if probe is not None and probe.magnetic_field is not None and needs_field:
        field_I = ctx.C_FI.T @ probe.magnetic_field.field_F(ctx.C_FI @ state.r_I, ctx.decimal_year)
    force_I = non_gravitational_force_I(sc)
    speeds = sc.build.wheel_speeds(built.mbs, ctx.t)
    specific_force_B = state.C_IB.T @ force_I / sc.total_mass
    flight = None
    if probe is not None and probe.atmosphere is not None and sc.avionics.flight_needed(ctx.t):
        flight = flight_truth(built, sc, ctx.t, state, specific_force_B)
    return Truth(ctx.t, state.r_I, state.v_I, matrix_to_quat(state.C_IB), state.C_IB, state.omega_B,
                 specific_force_B, sun_I, illumination, field_I,
                 built.planet.equatorial_radius, speeds, sc.total_mass, target_truths(built, sc, ctx.t),
                 docking_indicators(built), flight)


def flight_truth(built, sc, t: float, state: BodyState, specific_force_B: FloatArray):
    """The flight parameters of spacecraft ``sc`` now (one sample), by the output channels' own
    :meth:`ggncs_mb.outputs.environment.FlightOutputs.parameters` with the same settings (its vehicle's
    reference length and nose radius): the truth of an air-data sensor. About 0.4 ms a call
    (measured 0.43 ms on 2026-12-22, the machine shared: numpy's per-call overhead in one sample of
    :func:`ggncs_mb.environment.flight.flight_parameters`), made only at the instants an air-data
    sensor samples (10 Hz over a 600 s entry: about 2.6 s)."""
    from .environment import FlightOutputs  # it imports this module

    flight = getattr(sc, "_flight_truth", None)
    if flight is None:
        flight = FlightOutputs.of(built, sc)
        sc._flight_truth = flight
    return flight.parameters(np.array([t]), state.r_I[None], state.v_I[None], state.C_IB[None],
                             np.asarray(specific_force_B, dtype=float)[None])


def non_gravitational_force_I(sc) -> FloatArray:
    """The non-gravitational force on spacecraft ``sc`` now (N, I): its held drag (or aerodynamic load),
    radiation pressure, parachutes, engines and user loads and its actuators' force, as held between
    their updates, and the pull of its parachute canopies' risers now (what an accelerometer feels)."""
    force_I = sum((load.force_I for load in sc.held_loads if load.perturbation.name in NON_GRAVITATIONAL
                   or getattr(load.perturbation, "non_gravitational", False)), np.zeros(3))
    for load in sc.held_loads:
        for canopy in getattr(load.perturbation, "canopies", {}).values():
            force_I = force_I + canopy.riser_force_on_payload_I()
    if sc.actuator_load is not None:
        force_I = force_I + sc.actuator_load.force_I
    return force_I


def docking_indicators(built) -> dict[str, tuple[float, float]]:
    """(state, failed) of each docking link of the run by name (:attr:`Truth.docking`): read from the
    link's state and its latest event, no solver call."""
    out = {}
    for built_link in getattr(built, "links", ()):
        link = built_link.link
        state = getattr(link, "state", None)
        if state is None:
            continue
        events = getattr(link, "events", [])
        failed = state == 0 and bool(events) and events[-1]["kind"] == "failed_capture"
        out[link.name] = (float(state), 1.0 if failed else 0.0)
    return out


def target_truths(built, sc, t: float) -> dict[str, TargetTruth]:
    """The true states of the spacecraft that ``sc``'s avionics look at now (relative sensors due,
    the relative navigation's target at a GNC cycle), by name."""
    out = {}
    for name in sc.avionics.targets_needed(t):
        s = next(other for other in built.spacecraft if other.name == name).state(built.mbs)
        out[name] = TargetTruth(s.r_I, s.v_I, matrix_to_quat(s.C_IB), s.C_IB, s.omega_B)
    return out


def relative_navigation_channels(loop) -> list[ChannelSpec]:
    """The truth-comparison channels of a GNC with relative navigation (none without one)."""
    if getattr(loop.gnc, "relative_target", None) is None:
        return []
    specs = [ChannelSpec("relative_navigation_error", 6, "m, m/s", "L of the target",
                         "relative estimate minus the truth at the GNC's latest cycle: [rho_L, rhodot_L]")]
    if "gnc_relative_covariance" in {c.name for c in loop.gnc.telemetry_channels}:
        specs.append(ChannelSpec("relative_navigation_nees", 1, "-", "",
                                 "normalised estimation error squared of the relative filter (chi-square, 6 dof)"))
    return specs


def relative_navigation_sample(loop, telemetry: dict[str, FloatArray]) -> dict[str, FloatArray]:
    """Values of :func:`relative_navigation_channels`: the GNC's relative estimate against the true
    relative state of the truth it last ran on (the same instant), in the true L."""
    target = getattr(loop.gnc, "relative_target", None)
    if target is None:
        return {}
    truth = loop.gnc_truth
    estimate = np.concatenate([telemetry["gnc_relative_position_L"], telemetry["gnc_relative_velocity_L"]])
    error = np.full(6, np.nan)
    if truth is not None and target in truth.targets and np.all(np.isfinite(estimate)):
        t_state = truth.targets[target]
        gravity = getattr(loop.gnc.relative_navigation, "gravity", None)
        rho, rhodot, _, _ = relative_state_L(truth.r_I, truth.v_I, t_state.r_I, t_state.v_I, gravity)
        error = estimate - np.concatenate([rho, rhodot])
    out = {"relative_navigation_error": error}
    if "gnc_relative_covariance" in telemetry:
        P = telemetry["gnc_relative_covariance"].reshape(6, 6)
        nees = float(error @ np.linalg.solve(P, error)) if np.all(np.isfinite(error)) and np.all(np.isfinite(P)) \
            else np.nan
        out["relative_navigation_nees"] = np.array([nees])
    return out


def avionics_channels(sc) -> list[ChannelSpec]:
    loop = sc.avionics
    specs = []
    for item in loop.sensors:
        width, unit, frame, text = _SENSOR_CHANNELS[type(item.sensor)]
        specs.append(ChannelSpec(f"sensor_{item.sensor.name}", width, unit, frame,
                                 f"{text}, newest to reach the GNC (NaN: no output)"))
    specs.append(ChannelSpec("force_actuators_I", 3, "N", "I", "force of the actuators, held between updates"))
    specs.append(ChannelSpec("torque_actuators_B", 3, "N m", "B", "torque of the torquers, magnetorquers and "
                                                                  "thrusters (wheels: their motor torques)"))
    if loop.gnc is not None:
        specs += [ChannelSpec(c.name, c.width, c.unit, "", c.description) for c in loop.gnc.telemetry_channels]
        names = {c.name for c in loop.gnc.telemetry_channels}
        if "gnc_q_IR" in names:
            specs.append(ChannelSpec("pointing_error", 1, "rad", "", "true attitude against the GNC's reference"))
        if "gnc_q_IB_estimated" in names:
            specs.append(ChannelSpec("attitude_knowledge_error", 1, "rad", "",
                                     "true attitude against the navigation's estimate"))
        specs += relative_navigation_channels(loop)
    if loop.thrusters:
        specs.append(ChannelSpec("propellant_mass", 1, "kg", "", "propellant left in the thrusters' tanks"))
        specs.append(ChannelSpec("mass", 1, "kg", "", "total mass of the spacecraft"))
        specs.append(ChannelSpec("delta_v_thrusters", 1, "m/s", "", "delta-v the thrusters really gave: the integral "
                                 "of |F| / m over time, F their applied force (summed over thruster sets)"))
    return specs


def avionics_sample(sc, state: BodyState) -> dict[str, FloatArray]:
    loop = sc.avionics
    out: dict[str, FloatArray] = {}
    for item in loop.sensors:
        width = _SENSOR_CHANNELS[type(item.sensor)][0]
        newest = loop.latest.get(item.sensor.name)
        out[f"sensor_{item.sensor.name}"] = (np.asarray(newest.value, dtype=float)
                                             if newest is not None and newest.valid else np.full(width, np.nan))
    load = sc.actuator_load
    out["force_actuators_I"] = load.force_I
    out["torque_actuators_B"] = load.torque_B
    if loop.gnc is not None:
        telemetry = {key: np.atleast_1d(np.asarray(value, dtype=float)) for key, value in loop.gnc.telemetry().items()}
        out.update(telemetry)
        q_true = matrix_to_quat(state.C_IB)
        for channel, key in (("pointing_error", "gnc_q_IR"), ("attitude_knowledge_error", "gnc_q_IB_estimated")):
            if key in telemetry:
                q = telemetry[key]
                out[channel] = np.array([float(quat_error_angle(q, q_true)) if np.all(np.isfinite(q)) else np.nan])
        out.update(relative_navigation_sample(loop, telemetry))
    if loop.thrusters:
        out["propellant_mass"] = np.array([sum(t.propellant_mass for t in loop.thrusters
                                               if np.isfinite(t.propellant_mass))])
        out["mass"] = np.array([sc.total_mass])
        out["delta_v_thrusters"] = np.array([sum(t.delta_v for t in loop.thrusters)])
    return out
