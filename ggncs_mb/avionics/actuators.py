"""Actuators: a command in, the force and torque really applied out (and the actuator's own state).

Every actuator has ``name``, ``period_s`` (its update interval; what it applies is held until the
next update) and ``apply(t, commands, truth) -> ActuatorOutput``. Physics that an actuator needs
from the world (the magnetic field at the magnetorquers, the wheel speeds) comes from the
``Truth``; the GNC never sees it. Default-constructed error models are ideal: the command is applied
exactly and no random number is drawn.

Left out, by name: thruster plume impingement, thrust rise and tail-off (a pulse is a rectangle),
propellant slosh and the tank's centre-of-mass shift (the tank sits at the spacecraft's centre of
mass), wheel Coulomb friction, imbalance and jitter (the wheels' viscous friction is in the
dynamics), magnetorquer residual dipole and hysteresis.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import lsq_linear

from ..frames.rotation import cross3
from .ports import ActuatorOutput, Commands, Truth

FloatArray = NDArray[np.float64]
STANDARD_GRAVITY = 9.80665  # m/s^2, defines specific impulse in seconds


@dataclass
class ActuatorErrors:
    """Error sources added to a 3-vector command, in the order a drive chain applies them:
    delay, scale factor, bias, noise, quantisation, saturation (per axis).

    Units are those of the command (N m for a torquer, A m^2 for a magnetorquer). ``delay_s`` is
    realised at the actuator's own update instants: the command applied at t is the newest one
    issued at or before t - delay.
    """

    bias: FloatArray = field(default_factory=lambda: np.zeros(3))
    scale_factor: FloatArray = field(default_factory=lambda: np.zeros(3))
    noise_std: float = 0.0
    delay_s: float = 0.0
    quantisation: float = 0.0
    saturation: float | None = None
    rng: np.random.Generator | None = None
    _queue: deque[tuple[float, FloatArray]] = field(default_factory=deque, repr=False)
    _current: FloatArray = field(default_factory=lambda: np.zeros(3), repr=False)  # until the first delayed one

    def __post_init__(self) -> None:
        self.bias = np.asarray(self.bias, dtype=float)
        self.scale_factor = np.asarray(self.scale_factor, dtype=float) * np.ones(3)
        for label, value in (("noise_std", self.noise_std), ("delay_s", self.delay_s),
                             ("quantisation", self.quantisation)):
            if value < 0.0:
                raise ValueError(f"{label} must not be negative, got {value}")
        if self.saturation is not None and self.saturation <= 0.0:
            raise ValueError(f"saturation must be positive, got {self.saturation}")
        if self.noise_std > 0.0 and self.rng is None:
            raise ValueError("a noisy actuator needs its random stream (rng)")

    def delayed(self, t: float, command: FloatArray) -> FloatArray:
        """The command to act on at t, given the newest one issued at t."""
        if self.delay_s == 0.0:
            return command
        self._queue.append((t, command))
        while self._queue and self._queue[0][0] <= t - self.delay_s + 1e-9:
            self._current = self._queue.popleft()[1]
        return self._current

    def apply(self, t: float, command: ArrayLike) -> FloatArray:
        """What the actuator really produces for ``command`` issued at t."""
        value = self.delayed(t, np.asarray(command, dtype=float))
        value = value * (1.0 + self.scale_factor) + self.bias
        if self.noise_std > 0.0:
            value = value + self.noise_std * self.rng.standard_normal(3)
        if self.quantisation > 0.0:
            value = np.round(value / self.quantisation) * self.quantisation
        if self.saturation is not None:
            value = np.clip(value, -self.saturation, self.saturation)
        return value


@dataclass
class Torquer:
    """A generic three-axis torque actuator: applies the commanded ``torque_B`` through its error
    model. Ideal by default: the ideal actuator of the seed's example 4.1."""

    name: str
    period_s: float
    errors: ActuatorErrors = field(default_factory=ActuatorErrors)

    def apply(self, t: float, commands: Commands, truth: Truth) -> ActuatorOutput:
        command = commands.torque_B if commands.torque_B is not None else np.zeros(3)
        return ActuatorOutput(torque_B=self.errors.apply(t, command))


@dataclass
class Magnetorquers:
    """Three orthogonal torque rods along B's axes: the commanded dipole ``dipole_B`` (A m^2) through
    the error model (its saturation the rods' maximum dipole) gives the torque m x B_B with the true
    field at the spacecraft."""

    name: str
    period_s: float
    errors: ActuatorErrors = field(default_factory=ActuatorErrors)

    def dipole_B(self, t: float, commands: Commands) -> FloatArray:
        command = commands.dipole_B if commands.dipole_B is not None else np.zeros(3)
        return self.errors.apply(t, command)

    def apply(self, t: float, commands: Commands, truth: Truth) -> ActuatorOutput:
        dipole_B = self.dipole_B(t, commands)
        if truth.magnetic_field_I is None:
            return ActuatorOutput()
        field_B = truth.C_IB.T @ truth.magnetic_field_I
        return ActuatorOutput(torque_B=cross3(dipole_B, field_B))


@dataclass(frozen=True)
class WheelSpec:
    """A wheel as the assembly's electronics see it: name, unit spin axis in B, limits (None: none)."""

    name: str
    axis_B: FloatArray
    spin_inertia: float
    max_torque: float | None = None
    max_speed: float | None = None  # rad/s relative to the body


def pyramid_axes(count: int, cant_deg: float) -> FloatArray:
    """Unit spin axes (count, 3) of an N-wheel pyramid about B's z axis: wheel k at azimuth
    360 k / N deg, its axis tilted ``cant_deg`` from the x-y plane towards +z."""
    if count < 3:
        raise ValueError(f"a pyramid needs at least 3 wheels, got {count}")
    azimuth = 2.0 * math.pi * np.arange(count) / count
    cant = math.radians(cant_deg)
    return np.column_stack([math.cos(cant) * np.cos(azimuth), math.cos(cant) * np.sin(azimuth),
                            np.full(count, math.sin(cant))])


def torque_distribution(axes_B: FloatArray) -> FloatArray:
    """(N, 3) matrix taking a body torque T_B to the minimum-norm motor torques tau on N wheels with
    spin axes as the columns of ``axes_B``: -axes_B tau = T_B (a motor torque's reaction on the body)."""
    return -np.linalg.pinv(axes_B)


@dataclass
class ReactionWheelAssembly:
    """Reaction wheels (three orthogonal, a pyramid, any set that spans 3 axes) and their drive
    electronics.

    The commanded body torque T_B is distributed by the minimum-norm pseudo-inverse: the motor
    torques tau (on the rotors about their axes) solve -A tau = T_B with A the axes as columns. Each
    is limited to its wheel's torque; a wheel at its speed limit gets no torque that would speed it
    up further. When the GNC gives ``wheel_torques`` itself, those are used instead. The wheels'
    spin and the motor torque's reaction on the body are in the dynamics (the wheel momentum is part
    of the system's angular momentum); ``torque_B`` of the output is that reaction, for telemetry.
    """

    name: str
    period_s: float
    wheels: list[WheelSpec]
    errors: ActuatorErrors = field(default_factory=ActuatorErrors)

    def __post_init__(self) -> None:
        axes = self.axes_B
        if np.linalg.matrix_rank(axes, tol=1e-6) < 3:
            raise ValueError(f"the wheel axes of {self.name} do not span three axes: it cannot give any torque")
        self._distribution = torque_distribution(axes)

    @property
    def axes_B(self) -> FloatArray:
        """Spin axes as columns (3, N)."""
        return np.column_stack([w.axis_B for w in self.wheels])

    def motor_torques(self, t: float, commands: Commands, speeds: dict[str, float]) -> FloatArray:
        """Motor torque per wheel (N m, on the rotor) for the commands, within the limits."""
        if commands.wheel_torques is not None:
            tau = np.array([commands.wheel_torques.get(w.name, 0.0) for w in self.wheels])
        else:
            torque_B = commands.torque_B if commands.torque_B is not None else np.zeros(3)
            tau = self._distribution @ self.errors.apply(t, torque_B)
        for k, wheel in enumerate(self.wheels):
            if wheel.max_torque is not None:
                tau[k] = float(np.clip(tau[k], -wheel.max_torque, wheel.max_torque))
            speed = speeds.get(wheel.name, 0.0)
            if wheel.max_speed is not None and abs(speed) >= wheel.max_speed and tau[k] * speed > 0.0:
                tau[k] = 0.0
        return tau

    def apply(self, t: float, commands: Commands, truth: Truth) -> ActuatorOutput:
        tau = self.motor_torques(t, commands, truth.wheel_speeds)
        return ActuatorOutput(torque_B=-(self.axes_B @ tau),
                              wheel_torques={w.name: float(v) for w, v in zip(self.wheels, tau, strict=True)})

    def momentum_B(self, speeds: dict[str, float]) -> FloatArray:
        """The wheels' spin momentum relative to the body, in B (N m s), from their speeds."""
        return sum((w.spin_inertia * speeds.get(w.name, 0.0) * w.axis_B for w in self.wheels), np.zeros(3))


@dataclass(frozen=True)
class ThrusterSpec:
    """One thruster: where it acts (from the spacecraft's centre of mass, B, m) and the unit
    direction of the force it exerts on the spacecraft (B)."""

    position_B: FloatArray
    direction_B: FloatArray


@dataclass
class Thrusters:
    """A set of on/off thrusters driven by pulse-width modulation.

    Every control period (``period_s``) the commanded force and/or torque in B is allocated to the
    thrusters by bounded least squares (0 <= f_k <= thrust; scipy's ``lsq_linear``); each thruster's
    mean force gives its duty cycle and its on-time, rounded to the electronics' ``pwm_resolution_s``;
    on-times shorter than the minimum impulse bit's are dropped. Within the period a thruster is on
    from the period's start for its on-time, so the run updates this block every
    ``pwm_resolution_s``. Propellant flows at thrust / (Isp g0) while a thruster is on.
    ``command`` says which commands it follows: 'force', 'torque' or 'force_and_torque'.

    ``modulation = "proportional"`` makes them ideal throttled thrusters instead: each gives its
    allocated mean force steadily over the whole period (no PWM, no minimum impulse bit), the
    ideal actuator against which an impulsive manoeuvre's delta-v is checked.
    ``delta_v`` is what they have given so far: the integral of |F| / m over time (m/s), with F the
    total force they applied and m the spacecraft's true mass (from the truth), both held between
    their updates as the run holds them.
    """

    name: str
    period_s: float
    pwm_resolution_s: float
    thrust: float
    specific_impulse_s: float
    minimum_impulse_bit: float
    thrusters: list[ThrusterSpec]
    command: str = "force_and_torque"
    propellant_mass: float = math.inf  # kg left; inf: not tracked
    modulation: str = "pwm"
    delta_v: float = 0.0
    _applied: tuple[float, float, float] | None = field(default=None, repr=False)  # t, |F|, m of the last update
    _flow: float = field(default=0.0, repr=False)
    _mean_force: FloatArray = field(default_factory=lambda: np.zeros(0), repr=False)
    _on_until: FloatArray = field(default_factory=lambda: np.zeros(0), repr=False)
    _period_start: float = field(default=-math.inf, repr=False)
    firings: int = 0
    _last_t: float | None = field(default=None, repr=False)
    _firing_count: int = field(default=0, repr=False)

    def __post_init__(self) -> None:
        if self.command not in ("force", "torque", "force_and_torque"):
            raise ValueError(f"command must be force, torque or force_and_torque, got {self.command!r}")
        if self.modulation not in ("pwm", "proportional"):
            raise ValueError(f"modulation must be pwm or proportional, got {self.modulation!r}")
        for label, value in (("thrust", self.thrust), ("specific_impulse_s", self.specific_impulse_s),
                             ("pwm_resolution_s", self.pwm_resolution_s)):
            if value <= 0.0:
                raise ValueError(f"{label} must be positive, got {value}")
        if self.minimum_impulse_bit < 0.0:
            raise ValueError(f"minimum_impulse_bit must not be negative, got {self.minimum_impulse_bit}")
        self._on_until = np.full(len(self.thrusters), -math.inf)
        self._mean_force = np.zeros(len(self.thrusters))
        directions = np.column_stack([t.direction_B for t in self.thrusters])
        moments = np.column_stack([np.cross(t.position_B, t.direction_B) for t in self.thrusters])
        self._force_map = directions
        self._torque_map = moments

    @property
    def update_interval(self) -> float:
        return self.pwm_resolution_s if self.modulation == "pwm" else self.period_s

    @property
    def mass_flow_per_thruster(self) -> float:
        return self.thrust / (self.specific_impulse_s * STANDARD_GRAVITY)

    def allocate(self, force_B: FloatArray, torque_B: FloatArray) -> FloatArray:
        """Mean force per thruster (N) that best gives the wanted force and torque, within [0, thrust]."""
        rows, target = [], []
        if self.command in ("force", "force_and_torque"):
            rows.append(self._force_map)
            target.append(force_B)
        if self.command in ("torque", "force_and_torque"):
            rows.append(self._torque_map)
            target.append(torque_B)
        matrix = np.vstack(rows)
        wanted = np.concatenate(target)
        if not np.any(wanted):
            return np.zeros(len(self.thrusters))
        return lsq_linear(matrix, wanted, bounds=(0.0, self.thrust), method="bvls").x

    def on_times(self, mean_force: FloatArray) -> FloatArray:
        """On-time per thruster in one period: duty cycle, PWM resolution, minimum impulse bit."""
        on = np.round(mean_force / self.thrust * self.period_s / self.pwm_resolution_s) * self.pwm_resolution_s
        on = np.minimum(on, self.period_s)
        on[on * self.thrust < self.minimum_impulse_bit - 1e-12] = 0.0
        return on

    def is_period_start(self, t: float) -> bool:
        k = round(t / self.period_s)
        return abs(t - k * self.period_s) < 1e-9 and t > self._period_start + 1e-9

    def burn(self, t: float) -> None:
        """Take off the propellant the thrusters used since the previous update."""
        if self._last_t is not None and math.isfinite(self.propellant_mass):
            used = self._flow * (t - self._last_t)
            self.propellant_mass = max(0.0, self.propellant_mass - used)
        self._last_t = t

    def apply(self, t: float, commands: Commands, truth: Truth) -> ActuatorOutput:
        self.burn(t)
        if self._applied is not None and self._applied[2] > 0.0:
            t_prev, force_prev, mass_prev = self._applied
            self.delta_v += force_prev / mass_prev * (t - t_prev)
        output = self._output(t, commands)
        self._applied = (t, float(np.linalg.norm(output.force_B)), truth.mass)
        self._flow = output.mass_flow
        return output

    def _output(self, t: float, commands: Commands) -> ActuatorOutput:
        if self.propellant_mass <= 0.0:
            self._firing_count = 0
            return ActuatorOutput()
        if self.modulation == "proportional":
            if self.is_period_start(t):
                self._period_start = t
                force_B = commands.force_B if commands.force_B is not None else np.zeros(3)
                torque_B = commands.torque_B if commands.torque_B is not None else np.zeros(3)
                self._mean_force = self.allocate(np.asarray(force_B, float), np.asarray(torque_B, float))
            mean = self._mean_force
            return ActuatorOutput(force_B=self._force_map @ mean, torque_B=self._torque_map @ mean,
                                  mass_flow=float(mean.sum()) / (self.specific_impulse_s * STANDARD_GRAVITY))
        if self.is_period_start(t):
            self._period_start = t
            force_B = commands.force_B if commands.force_B is not None else np.zeros(3)
            torque_B = commands.torque_B if commands.torque_B is not None else np.zeros(3)
            on = self.on_times(self.allocate(np.asarray(force_B, float), np.asarray(torque_B, float)))
            self.firings += int(np.count_nonzero(on))
            self._on_until = np.where(on > 0.0, t + on, -math.inf)
        firing = self._on_until > t + 1e-9
        count = int(np.count_nonzero(firing))
        self._firing_count = count
        force_B = self.thrust * (self._force_map @ firing)
        torque_B = self.thrust * (self._torque_map @ firing)
        return ActuatorOutput(force_B=force_B, torque_B=torque_B, mass_flow=count * self.mass_flow_per_thruster)


def update_instants(period: float, duration: float) -> FloatArray:
    """0, period, 2 period, ... up to the duration."""
    return np.arange(math.floor(duration / period + 1e-9) + 1) * period
