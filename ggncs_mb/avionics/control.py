"""Attitude control laws: the torque that drives the body frame B onto the reference R.

The attitude error is the rotation of B relative to R, q_RB = conj(q_IR) q_IB, taken as the
small-angle vector dtheta_B = 2 sign(q0) q_vec (exact direction, 2 sin(angle/2) magnitude); the rate
error is domega_B = omega_B - C_BR omega_R.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..frames.quaternion import quat_conjugate, quat_multiply
from ..frames.rotation import cross3
from .guidance import AttitudeReference, NavigationState, rotation_matrix

FloatArray = NDArray[np.float64]


def attitude_error(q_IB: ArrayLike, omega_B: ArrayLike, reference: AttitudeReference) -> tuple[FloatArray, FloatArray]:
    """(dtheta_B rad, domega_B rad/s) of the body relative to the reference."""
    q_RB = quat_multiply(quat_conjugate(reference.q_IR), q_IB)
    sign = 1.0 if q_RB[0] >= 0.0 else -1.0
    dtheta_B = 2.0 * sign * q_RB[1:]
    C_RB = rotation_matrix(q_RB)
    domega_B = np.asarray(omega_B, dtype=float) - C_RB.T @ reference.omega_R
    return dtheta_B, domega_B


def gain_matrix(gain: ArrayLike) -> FloatArray:
    """A 3x3 gain from a scalar (the same on every axis), three diagonal values or a matrix."""
    gain = np.asarray(gain, dtype=float)
    if gain.ndim == 0:
        return float(gain) * np.eye(3)
    if gain.shape == (3,):
        return np.diag(gain)
    if gain.shape == (3, 3):
        return gain
    raise ValueError(f"a gain is a scalar, 3 values or a 3x3 matrix, got shape {gain.shape}")


def gains_from_bandwidth(inertia_B: ArrayLike, natural_frequency_hz: float, damping_ratio: float
                         ) -> tuple[FloatArray, FloatArray]:
    """Proportional and derivative gain matrices that give each axis of a rigid body of
    ``inertia_B`` the closed-loop natural frequency and damping ratio asked for."""
    inertia = np.asarray(inertia_B, dtype=float)
    wn = 2.0 * np.pi * natural_frequency_hz
    return inertia * wn**2, inertia * 2.0 * damping_ratio * wn


@dataclass
class PidController:
    """PD (``ki`` zero) or PID on the quaternion error, with gyroscopic feed-forward.

    torque_B = -Kp dtheta - Kd domega - Ki integral(dtheta) + I C_BR alpha_R + omega x (I omega + h_wheels)
    (the feed-forward of the reference's acceleration and the gyroscopic term only when
    ``inertia_B`` is given), each axis then limited to ``max_torque``.
    The integral stops growing while the output saturates (anti-windup) and is clamped to
    ``integral_limit`` (rad s).
    """

    kp: FloatArray
    kd: FloatArray
    ki: FloatArray = field(default_factory=lambda: np.zeros((3, 3)))
    max_torque: float | None = None
    inertia_B: FloatArray | None = None
    integral_limit: float = 1.0
    _integral: FloatArray = field(default_factory=lambda: np.zeros(3), repr=False)
    _last_t: float | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        self.kp, self.kd, self.ki = (gain_matrix(g) for g in (self.kp, self.kd, self.ki))

    def torque(self, t: float, nav: NavigationState, reference: AttitudeReference,
               wheel_momentum_B: FloatArray | None = None) -> FloatArray:
        """Commanded torque on the spacecraft, in B (N m)."""
        dtheta, domega = attitude_error(nav.q_IB, nav.omega_B, reference)
        dt = 0.0 if self._last_t is None else t - self._last_t
        self._last_t = t
        torque = -self.kp @ dtheta - self.kd @ domega - self.ki @ self._integral
        if self.inertia_B is not None:
            momentum = self.inertia_B @ nav.omega_B + (wheel_momentum_B if wheel_momentum_B is not None else 0.0)
            torque = torque + cross3(nav.omega_B, momentum)
            if np.any(reference.alpha_R):
                C_RB = rotation_matrix(quat_multiply(quat_conjugate(reference.q_IR), nav.q_IB))
                torque = torque + self.inertia_B @ (C_RB.T @ reference.alpha_R)
        saturated = False
        if self.max_torque is not None and np.any(np.abs(torque) > self.max_torque):
            torque = np.clip(torque, -self.max_torque, self.max_torque)
            saturated = True
        if np.any(self.ki) and not saturated:
            self._integral = np.clip(self._integral + dtheta * dt, -self.integral_limit, self.integral_limit)
        return torque


@dataclass
class MomentumDumping:
    """Magnetic unloading of the wheels: the dipole m = k (h x B) / |B|^2 gives the torque
    m x B = -k h (its part across B), which takes momentum h out of the wheels while the attitude
    controller holds the body. Each axis limited to ``max_dipole`` (A m^2)."""

    gain: float  # 1/s
    max_dipole: float | None = None

    def dipole(self, wheel_momentum_B: ArrayLike, field_B: ArrayLike) -> FloatArray:
        field_B = np.asarray(field_B, dtype=float)
        b2 = float(field_B @ field_B)
        if b2 == 0.0:
            return np.zeros(3)
        dipole = self.gain * np.cross(wheel_momentum_B, field_B) / b2
        if self.max_dipole is not None:
            dipole = np.clip(dipole, -self.max_dipole, self.max_dipole)
        return dipole
