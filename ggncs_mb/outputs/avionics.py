"""What the avionics of a spacecraft read from the run (its truth) and write to the results.

:func:`make_truth` samples the true state and surroundings the sensors and actuators see;
:func:`avionics_channels` and :func:`avionics_sample` give the measurement, GNC telemetry, applied
load and pointing channels at the output instants.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..avionics.ports import Truth
from ..avionics.sensors import Accelerometer, GpsReceiver, Gyro, Magnetometer, StarTracker, SunSensor
from ..environment.perturbations import BodyState, EnvironmentContext
from ..environment.radiation import eclipse_factor
from ..frames.quaternion import matrix_to_quat, quat_error_angle
from .channels import ChannelSpec

FloatArray = NDArray[np.float64]

NON_GRAVITATIONAL = ("drag", "srp")  # held perturbations an accelerometer feels

_SENSOR_CHANNELS = {
    Gyro: (3, "rad/s", "B", "measured body rate"),
    StarTracker: (4, "-", "B relative to I", "measured attitude quaternion"),
    SunSensor: (2, "rad", "S", "measured Sun angles alpha, beta"),
    Magnetometer: (3, "T", "B", "measured magnetic field"),
    GpsReceiver: (6, "m, m/s", "I", "measured position and velocity"),
    Accelerometer: (3, "m/s^2", "B", "measured specific force"),
}


def make_truth(built, sc, ctx: EnvironmentContext, state: BodyState) -> Truth:
    """The true state of spacecraft ``sc`` and its surroundings now, as its avionics see it (the Sun
    and the magnetic field only when a block due now reads them).

    ``built`` is the whole system: another spacecraft's true state is ``other.state(built.mbs)``
    for ``other`` in ``built.spacecraft`` (what relative sensors read)."""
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
    force_I = sum((load.force_I for load in sc.held_loads if load.perturbation.name in NON_GRAVITATIONAL),
                  np.zeros(3))
    if sc.actuator_load is not None:
        force_I = force_I + sc.actuator_load.force_I
    speeds = sc.build.wheel_speeds(built.mbs, ctx.t)
    return Truth(ctx.t, state.r_I, state.v_I, matrix_to_quat(state.C_IB), state.C_IB, state.omega_B,
                 state.C_IB.T @ force_I / sc.total_mass, sun_I, illumination, field_I,
                 built.planet.equatorial_radius, speeds, sc.total_mass)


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
    if loop.thrusters:
        specs.append(ChannelSpec("propellant_mass", 1, "kg", "", "propellant left in the thrusters' tanks"))
        specs.append(ChannelSpec("mass", 1, "kg", "", "total mass of the spacecraft"))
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
    if loop.thrusters:
        out["propellant_mass"] = np.array([sum(t.propellant_mass for t in loop.thrusters
                                               if np.isfinite(t.propellant_mass))])
        out["mass"] = np.array([sc.total_mass])
    return out
