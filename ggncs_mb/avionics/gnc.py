"""The GNC interface, and the library GNC built from the navigation, guidance and control blocks.

The interface (what a user's own GNC class implements; see ``examples/custom_gnc.py``)::

    class MyGnc:
        def __init__(self, config: GncConfig): ...
        telemetry_channels: list[TelemetryChannel]           # fixed for the run
        def step(self, t: float, measurements: Mapping[str, list[Measurement]]) -> Commands: ...
        def telemetry(self) -> Mapping[str, ndarray]:         # one value per telemetry channel

``step`` is called every ``config.period_s`` seconds of simulated time. ``measurements`` holds, per
sensor name, the measurements that reached the computer since the previous step (oldest first,
each with the time it was taken; a sensor's delay has already passed), and, per reaction-wheel
assembly name, its tachometer speeds (rad/s, in the order of ``config.wheels``). The GNC never sees
the true state. What ``step`` returns is passed to the actuators (after the GNC's own delay).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from ..frames.quaternion import quat_error_angle, quat_multiply, quat_normalize
from ..frames.rotation import cross3
from .actuators import WheelSpec, torque_distribution
from .control import MomentumDumping, PidController, attitude_error
from .guidance import AttitudeReference, NadirPointing, NavigationState, Slew, rotation_matrix
from .mission import MissionManager
from .ports import Commands, Measurement, newest_valid
from .relative_navigation import FilteredRelativeNavigation, RelativeNavigationState
from .translation_gnc import TRANSLATION_CHANNELS

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class TelemetryChannel:
    name: str
    width: int
    unit: str
    description: str


@dataclass(frozen=True)
class GncConfig:
    """What a GNC is told about its spacecraft when it is built (the flight software's own data).

    ``sensors``: sensor name -> type ('gyro', 'star_tracker', ...); ``wheel_assemblies``: name ->
    its wheels; ``mass``, ``inertia_B``: the nominal mass properties (kg, kg m^2 about the centre of
    mass, B); ``mu``: the central body's gravitational parameter (m^3/s^2); ``parameters``: the
    scenario's ``[gnc.parameters]`` table, as given.
    """

    period_s: float
    mass: float
    inertia_B: FloatArray
    mu: float
    sensors: dict[str, str] = field(default_factory=dict)
    sensor_rates_hz: dict[str, float] = field(default_factory=dict)
    wheel_assemblies: dict[str, list[WheelSpec]] = field(default_factory=dict)
    actuators: dict[str, str] = field(default_factory=dict)
    parameters: dict[str, Any] = field(default_factory=dict)


@runtime_checkable
class GncAlgorithm(Protocol):
    telemetry_channels: list[TelemetryChannel]

    def step(self, t: float, measurements: Mapping[str, list[Measurement]]) -> Commands: ...

    def telemetry(self) -> Mapping[str, FloatArray]: ...


def interface_problems(cls: type) -> list[str]:
    """What a user's class lacks of the GNC interface (empty when it has it all)."""
    problems = []
    for name in ("step", "telemetry"):
        if not callable(getattr(cls, name, None)):
            problems.append(f"it has no method {name}()")
    return problems


def propagate_two_body(r_I: FloatArray, v_I: FloatArray, dt: float, mu: float, max_step: float = 10.0
                       ) -> tuple[FloatArray, FloatArray]:
    """Position and velocity after dt under point-mass gravity (classical RK4 steps of at most
    ``max_step`` s; over 1 s in LEO its error is far below a metre)."""
    def accel(r: FloatArray) -> FloatArray:
        return -mu * r / float(r @ r) ** 1.5

    n = max(1, math.ceil(abs(dt) / max_step))
    h = dt / n
    r, v = np.array(r_I, dtype=float), np.array(v_I, dtype=float)
    for _ in range(n):
        k1r, k1v = v, accel(r)
        k2r, k2v = v + 0.5 * h * k1v, accel(r + 0.5 * h * k1r)
        k3r, k3v = v + 0.5 * h * k2v, accel(r + 0.5 * h * k2r)
        k4r, k4v = v + h * k3v, accel(r + h * k3r)
        r = r + h / 6.0 * (k1r + 2 * k2r + 2 * k3r + k4r)
        v = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return r, v


@dataclass
class IdealAttitudeNavigation:
    """The attitude from the star tracker as measured, the rate from the gyro as measured; while the
    tracker gives nothing, the attitude is carried on with the measured rate."""

    star_tracker: str
    gyro: str
    q_IB: FloatArray | None = None
    omega_B: FloatArray = field(default_factory=lambda: np.zeros(3))
    t: float | None = None

    def update(self, t: float, measurements: Mapping[str, list[Measurement]]) -> None:
        rate = newest_valid(measurements.get(self.gyro, []))
        if rate is not None:
            self.omega_B = np.asarray(rate.value, dtype=float)
        fix = newest_valid(measurements.get(self.star_tracker, []))
        if fix is not None:
            self.q_IB, self.t = np.asarray(fix.value, dtype=float), fix.t
        if self.q_IB is not None and self.t is not None and t > self.t:
            self.q_IB = _rotate_by_rate(self.q_IB, self.omega_B, t - self.t)
            self.t = t


@dataclass
class FilteredAttitudeNavigation:
    """The multiplicative EKF (:class:`ggncs_mb.avionics.navigation.AttitudeFilter`) fed with every
    gyro sample (propagation) and star-tracker fix (update), in time order."""

    star_tracker: str
    gyro: str
    make_filter: Callable[[FloatArray, float], Any]  # (first attitude fix, its time) -> AttitudeFilter
    filter: Any = None
    omega_meas_B: FloatArray = field(default_factory=lambda: np.zeros(3))

    @property
    def q_IB(self) -> FloatArray | None:
        return None if self.filter is None else self.filter.q_IB

    @property
    def omega_B(self) -> FloatArray:
        return self.omega_meas_B if self.filter is None else self.filter.omega_B(self.omega_meas_B)

    def update(self, t: float, measurements: Mapping[str, list[Measurement]]) -> None:
        events = [(m.t, 0, m) for m in measurements.get(self.gyro, []) if m.valid]
        events += [(m.t, 1, m) for m in measurements.get(self.star_tracker, []) if m.valid]
        for time, kind, item in sorted(events, key=lambda e: (e[0], e[1])):
            if kind == 0:  # a gyro sample is the mean rate over the interval it ends
                self.omega_meas_B = np.asarray(item.value, dtype=float)
                if self.filter is not None and time > self.filter.t:
                    self.filter.propagate(time, self.omega_meas_B)
            elif self.filter is None:
                self.filter = self.make_filter(np.asarray(item.value, dtype=float), time)
            else:  # a fix older than the filter (a longer sensor delay) is taken as of the filter's time
                if time > self.filter.t:
                    self.filter.propagate(time, self.omega_meas_B)
                self.filter.update_attitude(np.asarray(item.value, dtype=float))
        if self.filter is not None and t > self.filter.t:
            self.filter.propagate(t, self.omega_meas_B)


@dataclass
class IdealOrbitNavigation:
    """The newest GPS fix carried to the present with point-mass gravity."""

    gps: str
    mu: float
    fix: tuple[float, FloatArray, FloatArray] | None = None
    r_I: FloatArray | None = None
    v_I: FloatArray | None = None

    def update(self, t: float, measurements: Mapping[str, list[Measurement]], specific_force_I: FloatArray | None
               ) -> None:
        newest = newest_valid(measurements.get(self.gps, []))
        if newest is not None:
            self.fix = (newest.t, newest.value[:3].copy(), newest.value[3:6].copy())
        if self.fix is not None:
            t_fix, r, v = self.fix
            self.r_I, self.v_I = propagate_two_body(r, v, t - t_fix, self.mu) if t > t_fix else (r, v)


@dataclass
class FilteredOrbitNavigation:
    """The position/velocity EKF (:class:`ggncs_mb.avionics.navigation.OrbitFilter`), propagated with
    the accelerometer's specific force and updated with each GPS fix."""

    gps: str
    make_filter: Callable[[FloatArray, FloatArray, float], Any]  # (r_I, v_I, t) -> OrbitFilter
    filter: Any = None

    @property
    def r_I(self) -> FloatArray | None:
        return None if self.filter is None else self.filter.r_I

    @property
    def v_I(self) -> FloatArray | None:
        return None if self.filter is None else self.filter.v_I

    def update(self, t: float, measurements: Mapping[str, list[Measurement]], specific_force_I: FloatArray | None
               ) -> None:
        for fix in measurements.get(self.gps, []):
            if not fix.valid:
                continue
            if self.filter is None:
                self.filter = self.make_filter(fix.value[:3], fix.value[3:6], fix.t)
                continue
            if fix.t > self.filter.t:
                self.filter.propagate(fix.t, specific_force_I)
            self.filter.update_gps(fix.value[:3], fix.value[3:6])
        if self.filter is not None and t > self.filter.t:
            self.filter.propagate(t, specific_force_I)


@dataclass
class Mode:
    """A mission mode: its guidance law and whether the wheels are unloaded magnetically."""

    name: str
    guidance: Any
    momentum_dumping: bool = False


@dataclass
class LibraryGnc:
    """Navigation, mission manager, guidance and control from the library, at one rate.

    Each step: navigation takes the new measurements; the mission manager fires its events; the
    current mode's guidance gives the reference; the PD/PID law gives the torque; with momentum
    dumping the magnetorquers' dipole takes momentum out of the wheels and the wheels are asked for
    the torque the magnetic one does not give.
    """

    config: GncConfig
    attitude_navigation: Any
    modes: dict[str, Mode]
    mission: MissionManager
    controller: PidController
    orbit_navigation: Any = None
    accelerometer: str | None = None
    magnetometer: str | None = None
    dumping: MomentumDumping | None = None
    commands: Commands = field(default_factory=Commands)
    reference: AttitudeReference | None = None
    telemetry_channels: list[TelemetryChannel] = field(default_factory=lambda: [
        TelemetryChannel("gnc_mode", 1, "-", "index of the mission mode"),
        TelemetryChannel("gnc_q_IR", 4, "-", "reference attitude from the guidance"),
        TelemetryChannel("gnc_q_IB_estimated", 4, "-", "attitude estimate of the navigation"),
        TelemetryChannel("gnc_omega_B_estimated", 3, "rad/s", "rate estimate of the navigation"),
        TelemetryChannel("gnc_attitude_error", 1, "rad", "estimated attitude against the reference"),
        TelemetryChannel("gnc_torque_command_B", 3, "N m", "torque asked of the actuators"),
        TelemetryChannel("gnc_dipole_command_B", 3, "A m^2", "dipole asked of the magnetorquers"),
        TelemetryChannel("gnc_position_I_estimated", 3, "m", "position estimate (NaN without orbit navigation)"),
        TelemetryChannel("gnc_velocity_I_estimated", 3, "m/s", "velocity estimate (NaN without orbit navigation)"),
    ])
    _field_B: FloatArray | None = None
    _specific_force_B: FloatArray | None = None
    # Relative navigation (None: none): IdealRelativeNavigation or FilteredRelativeNavigation. Its
    # estimate, set each step before the guidance runs (None until the first), is relative_nav_state.
    relative_navigation: Any = None
    relative_nav_state: RelativeNavigationState | None = None
    # Translational guidance and control (None: none), a TranslationGnc: from relative_nav_state to
    # Commands.force_B (ggncs_mb.avionics.translation_gnc)
    translation: Any = None
    # The docking_status sensor's name (None: none): its newest indicators are the mission manager's
    # docking_state and docking_failed
    docking_status: str | None = None
    _docking: FloatArray | None = None
    # The air_data sensor's name (None: none): its newest valid measurement gives the mission
    # manager's mach, altitude_m and dynamic_pressure_pa
    air_data: str | None = None
    _air_data: FloatArray | None = None

    def __post_init__(self) -> None:
        if isinstance(self.orbit_navigation, FilteredOrbitNavigation):
            self.telemetry_channels.append(TelemetryChannel(
                "gnc_orbit_covariance", 36, "m^2, m^2/s, m^2/s^2",
                "covariance of the orbit filter's error in [r_I, v_I], row by row (NaN before the first fix)"))
        if self.relative_navigation is not None:
            self.telemetry_channels += [
                TelemetryChannel("gnc_relative_position_L", 3, "m", "chaser relative to the target, in the target's "
                                 "LVLH frame (NaN before the first estimate)"),
                TelemetryChannel("gnc_relative_velocity_L", 3, "m/s", "its rate seen in the target's LVLH frame"),
                TelemetryChannel("gnc_relative_valid", 1, "-", "1 when a relative measurement was fused recently")]
        if self.translation is not None:
            self.telemetry_channels += [TelemetryChannel(*c) for c in TRANSLATION_CHANNELS]
        if isinstance(self.relative_navigation, FilteredRelativeNavigation):
            self.telemetry_channels.append(TelemetryChannel(
                "gnc_relative_covariance", 36, "m^2, m^2/s, m^2/s^2", "covariance of the relative filter's error in "
                "[rho_L, rhodot_L], row by row (NaN before the first measurement)"))

    @property
    def relative_target(self) -> str | None:
        """The spacecraft the relative navigation is relative to (None without one)."""
        return None if self.relative_navigation is None else self.relative_navigation.target

    def _thrust_specific_force_I(self, q_IB: FloatArray, specific_force_I: FloatArray | None) -> FloatArray | None:
        """The chaser's specific force for the relative navigation: the accelerometer's when there is
        one, else the force the GNC asked for last cycle over the nominal mass (the actuators' errors,
        the delay and the propellant burnt left out)."""
        if specific_force_I is not None:
            return specific_force_I
        force_B = self.commands.force_B
        if force_B is None or self.config.mass <= 0.0:
            return None
        return rotation_matrix(q_IB) @ (np.asarray(force_B, dtype=float) / self.config.mass)

    def _wheel_state(self, measurements: Mapping[str, list[Measurement]]) -> tuple[dict[str, float], FloatArray]:
        speeds: dict[str, float] = {}
        momentum = np.zeros(3)
        for name, wheels in self.config.wheel_assemblies.items():
            newest = newest_valid(measurements.get(name, []))
            if newest is None:
                continue
            for wheel, speed in zip(wheels, newest.value, strict=True):
                speeds[wheel.name] = float(speed)
                momentum += wheel.spin_inertia * float(speed) * wheel.axis_B
        return speeds, momentum

    def step(self, t: float, measurements: Mapping[str, list[Measurement]]) -> Commands:
        if self.magnetometer is not None:
            newest = newest_valid(measurements.get(self.magnetometer, []))
            if newest is not None:
                self._field_B = np.asarray(newest.value, dtype=float)
        if self.accelerometer is not None:
            newest = newest_valid(measurements.get(self.accelerometer, []))
            if newest is not None:
                self._specific_force_B = np.asarray(newest.value, dtype=float)
        self.attitude_navigation.update(t, measurements)
        q_IB = self.attitude_navigation.q_IB
        if q_IB is None:  # no attitude yet: ask for nothing
            self.commands = Commands(torque_B=np.zeros(3))
            return self.commands
        omega_B = self.attitude_navigation.omega_B
        specific_force_I = None
        if self._specific_force_B is not None:
            specific_force_I = rotation_matrix(q_IB) @ self._specific_force_B
        r_I = v_I = None
        if self.orbit_navigation is not None:
            self.orbit_navigation.update(t, measurements, specific_force_I)
            r_I, v_I = self.orbit_navigation.r_I, self.orbit_navigation.v_I
        if self.relative_navigation is not None:
            self.relative_nav_state = self.relative_navigation.update(
                t, measurements, r_I, v_I, q_IB=q_IB, C_IB=rotation_matrix(q_IB), omega_B=omega_B,
                specific_force_I=self._thrust_specific_force_I(q_IB, specific_force_I))
        speeds, wheel_momentum_B = self._wheel_state(measurements)
        nav = NavigationState(t, q_IB, omega_B, r_I, v_I, self._field_B, speeds)

        previous = self.reference
        quantities = {"rate_deg_s": math.degrees(float(np.linalg.norm(omega_B))),
                      "wheel_momentum_N_m_s": float(np.linalg.norm(wheel_momentum_B))}
        if previous is not None:
            quantities["attitude_error_deg"] = math.degrees(float(quat_error_angle(previous.q_IR, q_IB)))
        if self.translation is not None:
            quantities.update(self.translation.quantities(self.relative_nav_state, t))
        if self.docking_status is not None:
            newest = newest_valid(measurements.get(self.docking_status, []))
            if newest is not None:
                self._docking = np.asarray(newest.value, dtype=float)
            if self._docking is not None:
                quantities["docking_state"], quantities["docking_failed"] = (float(x) for x in self._docking)
        if self.air_data is not None:
            newest = newest_valid(measurements.get(self.air_data, []))
            if newest is not None:
                self._air_data = np.asarray(newest.value, dtype=float)
            if self._air_data is not None:  # [altitude, mach, q, ...]: ggncs_mb.avionics.sensors.AirData
                quantities["altitude_m"], quantities["mach"], quantities["dynamic_pressure_pa"] = (
                    float(x) for x in self._air_data[:3])
        if self.mission.update(t, quantities):
            guidance = self.modes[self.mission.mode].guidance
            if isinstance(guidance, Slew):
                guidance.start(t, previous.q_IR if previous is not None else q_IB)
        mode = self.modes[self.mission.mode]
        if nav.r_I is None and isinstance(mode.guidance, NadirPointing):  # no orbit estimate yet
            self.commands = Commands(torque_B=np.zeros(3))
            return self.commands
        self.reference = mode.guidance.reference(t, nav)
        torque_B = self.controller.torque(t, nav, self.reference, wheel_momentum_B if speeds else None)
        force_B = None
        if self.translation is not None:
            force_B = self.translation.force(t, self.mission.mode, self.relative_nav_state, rotation_matrix(q_IB).T)
        dipole_B = None
        if mode.momentum_dumping and self.dumping is not None and self._field_B is not None and speeds:
            dipole_B = self.dumping.dipole(wheel_momentum_B, self._field_B)
            # the wheels give what the magnetic torque does not (the command is the total torque)
            wheel_torque_B = torque_B - cross3(dipole_B, self._field_B)
            self.commands = Commands(torque_B=torque_B, dipole_B=dipole_B,
                                     wheel_torques=self._distribute(wheel_torque_B), force_B=force_B)
        else:
            self.commands = Commands(torque_B=torque_B, dipole_B=dipole_B, force_B=force_B)
        return self.commands

    def _distribute(self, torque_B: FloatArray) -> dict[str, float] | None:
        out: dict[str, float] = {}
        for wheels in self.config.wheel_assemblies.values():
            tau = torque_distribution(np.column_stack([w.axis_B for w in wheels])) @ torque_B
            out.update({w.name: float(v) for w, v in zip(wheels, tau, strict=True)})
        return out or None

    def telemetry(self) -> dict[str, FloatArray]:
        nan3, nan4 = np.full(3, np.nan), np.full(4, np.nan)
        nav = self.attitude_navigation
        q_IB = nav.q_IB if nav.q_IB is not None else nan4
        ref = self.reference
        orbit = self.orbit_navigation
        error = np.nan
        if ref is not None and nav.q_IB is not None:
            error = float(np.linalg.norm(attitude_error(nav.q_IB, nav.omega_B, ref)[0]))
        cmd = self.commands
        return {
            "gnc_mode": np.array([float(self.mission.index)]),
            "gnc_q_IR": ref.q_IR if ref is not None else nan4,
            "gnc_q_IB_estimated": q_IB,
            "gnc_omega_B_estimated": np.asarray(nav.omega_B, dtype=float),
            "gnc_attitude_error": np.array([error]),
            "gnc_torque_command_B": cmd.torque_B if cmd.torque_B is not None else nan3,
            "gnc_dipole_command_B": cmd.dipole_B if cmd.dipole_B is not None else nan3,
            "gnc_position_I_estimated": orbit.r_I if orbit is not None and orbit.r_I is not None else nan3,
            "gnc_velocity_I_estimated": orbit.v_I if orbit is not None and orbit.v_I is not None else nan3,
        } | self._orbit_covariance() | self._relative_telemetry() | (
            self.translation.telemetry() if self.translation is not None else {})

    def _relative_telemetry(self) -> dict[str, FloatArray]:
        if self.relative_navigation is None:
            return {}
        nan3 = np.full(3, np.nan)
        state = self.relative_nav_state
        out = {"gnc_relative_position_L": state.rho_L if state is not None else nan3,
               "gnc_relative_velocity_L": state.rhodot_L if state is not None else nan3,
               "gnc_relative_valid": np.array([1.0 if state is not None and state.valid else 0.0])}
        if isinstance(self.relative_navigation, FilteredRelativeNavigation):
            out["gnc_relative_covariance"] = (state.covariance.ravel() if state is not None
                                              and state.covariance is not None else np.full(36, np.nan))
        return out

    def _orbit_covariance(self) -> dict[str, FloatArray]:
        orbit = self.orbit_navigation
        if not isinstance(orbit, FilteredOrbitNavigation):
            return {}
        if orbit.filter is None:
            return {"gnc_orbit_covariance": np.full(36, np.nan)}
        return {"gnc_orbit_covariance": orbit.filter.covariance.ravel()}


def _rotate_by_rate(q_IB: FloatArray, omega_B: FloatArray, dt: float) -> FloatArray:
    """q_IB carried over dt at the constant body rate omega_B (exact exponential)."""
    angle = float(np.linalg.norm(omega_B)) * dt
    if angle == 0.0:
        return q_IB
    axis = omega_B / np.linalg.norm(omega_B)
    dq = np.concatenate([[math.cos(angle / 2.0)], math.sin(angle / 2.0) * axis])
    return quat_normalize(quat_multiply(q_IB, dq))
