"""Attitude guidance: the reference frame R the body should follow, from the navigation estimate.

Each law has ``reference(t, nav) -> AttitudeReference``: the attitude q_IR of R and its angular
velocity omega_R (relative to I, in R). The controller drives B onto R.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..frames.orbital import lvlh_angular_velocity, lvlh_matrix
from ..frames.quaternion import matrix_to_quat, quat_conjugate, quat_from_axis_angle, quat_multiply, quat_normalize
from .profiles import trapezoid_duration, trapezoid_profile

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class NavigationState:
    """What the navigation believes at t: attitude q_IB, rate omega_B (rad/s, B), position r_I and
    velocity v_I (None without orbit navigation), the magnetic field in B (T) and the wheel speeds
    (rad/s, by name) when measured."""

    t: float
    q_IB: FloatArray
    omega_B: FloatArray
    r_I: FloatArray | None = None
    v_I: FloatArray | None = None
    field_B: FloatArray | None = None
    wheel_speeds: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class AttitudeReference:
    q_IR: FloatArray
    omega_R: FloatArray  # rad/s, R relative to I, in R
    alpha_R: FloatArray = field(default_factory=lambda: np.zeros(3))  # rad/s^2, its rate of change, in R


@dataclass
class InertialPointing:
    """Hold a fixed attitude q_IR in the inertial frame."""

    q_IR: FloatArray

    def reference(self, t: float, nav: NavigationState) -> AttitudeReference:
        return AttitudeReference(np.asarray(self.q_IR, dtype=float), np.zeros(3))


@dataclass
class NadirPointing:
    """Hold a fixed attitude q_LR relative to the local vertical / local horizontal frame L
    (z_L to nadir, y_L opposite the orbit normal; :mod:`ggncs_mb.frames.orbital`): the seed's
    look-down attitude. Needs the orbit estimate."""

    q_LR: FloatArray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))

    def reference(self, t: float, nav: NavigationState) -> AttitudeReference:
        if nav.r_I is None or nav.v_I is None:
            raise ValueError("nadir pointing needs an orbit estimate: give the GNC a position sensor")
        C_LI = lvlh_matrix(nav.r_I, nav.v_I)
        q_IL = matrix_to_quat(C_LI.T)
        q_IR = quat_multiply(q_IL, self.q_LR)
        omega_L = lvlh_angular_velocity(nav.r_I, nav.v_I)
        C_LR = rotation_matrix(self.q_LR)
        return AttitudeReference(quat_normalize(q_IR), C_LR.T @ omega_L)


@dataclass
class SunPointing:
    """Point the body axis ``axis_B`` at the Sun, with ``secondary_B`` as close as it can be to the
    orbit normal (or to I's z axis without an orbit estimate). ``sun_position_I(t)`` is the on-board
    Sun model (m, from the central body); the reference rate is left zero (the Sun moves 1 deg/day)."""

    sun_position_I: Callable[[float], FloatArray]
    axis_B: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    secondary_B: FloatArray = field(default_factory=lambda: np.array([0.0, 1.0, 0.0]))

    def reference(self, t: float, nav: NavigationState) -> AttitudeReference:
        r_I = nav.r_I if nav.r_I is not None else np.zeros(3)
        sun_I = np.asarray(self.sun_position_I(t), dtype=float) - r_I
        if nav.r_I is not None and nav.v_I is not None:
            normal_I = np.cross(nav.r_I, nav.v_I)
        else:
            normal_I = np.array([0.0, 0.0, 1.0])
        return AttitudeReference(two_vector_attitude(self.axis_B, self.secondary_B, sun_I, normal_I), np.zeros(3))


def two_vector_attitude(primary_B: ArrayLike, secondary_B: ArrayLike, primary_I: ArrayLike,
                        secondary_I: ArrayLike) -> FloatArray:
    """q_IR of the frame R in which ``primary_B`` points along ``primary_I`` exactly and
    ``secondary_B`` as near ``secondary_I`` as the first allows (TRIAD)."""
    def triad(a: ArrayLike, b: ArrayLike) -> FloatArray:
        a = np.asarray(a, dtype=float) / np.linalg.norm(a)
        c = np.cross(a, b)
        if np.linalg.norm(c) < 1e-9:  # parallel: any perpendicular will do
            c = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        c /= np.linalg.norm(c)
        return np.column_stack([a, c, np.cross(a, c)])

    C_IR = triad(primary_I, secondary_I) @ triad(primary_B, secondary_B).T
    return matrix_to_quat(C_IR)


@dataclass
class Slew:
    """Rest-to-rest eigen-axis slew from the attitude held when it starts to ``q_target_IR``.

    The angle follows a trapezoidal rate profile with ``max_rate`` (rad/s) and ``max_acceleration``
    (rad/s^2) about the single eigen-axis; after the slew the target is held.
    """

    q_target_IR: FloatArray
    max_rate: float
    max_acceleration: float
    _start: tuple[float, FloatArray, FloatArray, float] | None = None  # t0, q0, axis, angle

    def start(self, t: float, q_from_IR: ArrayLike) -> None:
        q_from = quat_normalize(q_from_IR)
        relative = quat_multiply(quat_conjugate(q_from), quat_normalize(self.q_target_IR))
        if relative[0] < 0.0:
            relative = -relative
        sin_half = float(np.linalg.norm(relative[1:]))
        angle = 2.0 * math.atan2(sin_half, relative[0])
        axis = relative[1:] / sin_half if sin_half > 0.0 else np.array([1.0, 0.0, 0.0])
        self._start = (t, q_from, axis, angle)

    @property
    def duration(self) -> float:
        if self._start is None:
            return 0.0
        return trapezoid_duration(self._start[3], self.max_rate, self.max_acceleration)

    def profile(self, tau: float) -> tuple[float, float, float]:
        """Angle (rad), rate (rad/s) and acceleration (rad/s^2) at time tau into the slew."""
        assert self._start is not None
        return trapezoid_profile(self._start[3], self.max_rate, self.max_acceleration, tau)

    def reference(self, t: float, nav: NavigationState) -> AttitudeReference:
        if self._start is None:
            self.start(t, nav.q_IB)
        t0, q0, axis, _ = self._start
        theta, rate, acceleration = self.profile(t - t0)
        return AttitudeReference(quat_multiply(q0, quat_from_axis_angle(axis, theta)), axis * rate,
                                 axis * acceleration)


def rotation_matrix(q: ArrayLike) -> FloatArray:
    """C of a unit quaternion (scalar first), in plain numpy for the per-cycle path."""
    q0, q1, q2, q3 = np.asarray(q, dtype=float)
    return np.array([
        [1 - 2 * (q2 * q2 + q3 * q3), 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
        [2 * (q1 * q2 + q0 * q3), 1 - 2 * (q1 * q1 + q3 * q3), 2 * (q2 * q3 - q0 * q1)],
        [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), 1 - 2 * (q1 * q1 + q2 * q2)],
    ])

