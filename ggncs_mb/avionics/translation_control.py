"""Relative-position control: the force that drives the chaser onto its translational reference.

With e = rho_L - rho_ref_L and the reference a CW solution under its feed-forward a_ff
(:mod:`ggncs_mb.avionics.translation_guidance`), the CW error dynamics are
d/dt [e, edot] = A [e, edot] + B (a - a_ff) with A, B of :func:`ggncs_mb.avionics.cw.cw_system_matrices`.

- ``pd``: a = a_ff - f(e, edot) - Kp e - Kd edot, where f is the CW free acceleration: the CW
  coupling of the error is cancelled, so each axis is the second-order system
  s^2 + 2 zeta w s + w^2 (gains from a natural frequency and a damping ratio).
- ``lqr``: a = a_ff - K [e, edot], K = R^-1 B^T P from the continuous algebraic Riccati equation
  of the CW model (scipy.linalg.solve_continuous_are), Q and R from Bryson's rule (the largest
  acceptable position error, velocity error and acceleration).

The force is m a, turned from L to B with the estimated attitude, each B axis limited to
``max_force_N`` (what the thrusters can give along it); the thrusters' allocation, PWM and minimum
impulse bit realise it. Left out: an integral term (a constant disturbance such as differential
drag leaves a small steady offset of a_dist / w^2), the mass's decrease as propellant burns (the
nominal mass is used).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import solve_continuous_are

from .cw import cw_system_matrices
from .translation_guidance import TranslationReference

FloatArray = NDArray[np.float64]


def pd_gains(natural_frequency_hz: float, damping_ratio: float) -> tuple[float, float]:
    """(Kp 1/s^2, Kd 1/s) of a unit-mass second-order loop with the frequency and damping asked for."""
    w = 2.0 * math.pi * natural_frequency_hz
    return w * w, 2.0 * damping_ratio * w


def lqr_gain(n: float, max_position_error_m: float, max_velocity_error_m_s: float,
             max_acceleration_m_s2: float) -> FloatArray:
    """The 3x6 LQR gain of the CW model (Bryson's rule weights)."""
    a, b = cw_system_matrices(n)
    q = np.diag([1.0 / max_position_error_m**2] * 3 + [1.0 / max_velocity_error_m_s**2] * 3)
    r = np.eye(3) / max_acceleration_m_s2**2
    p = solve_continuous_are(a, b, q, r)
    return np.linalg.solve(r, b.T @ p)


@dataclass
class TranslationController:
    """PD (with the CW coupling cancelled) or LQR on the CW model; see the module's docstring."""

    mass: float
    controller: str = "pd"
    natural_frequency_hz: float = 0.01
    damping_ratio: float = 0.9
    max_position_error_m: float = 1.0
    max_velocity_error_m_s: float = 0.01
    max_acceleration_m_s2: float = 1e-3
    max_force_N: float | None = None
    _lqr: dict[float, FloatArray] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if self.controller not in ("pd", "lqr"):
            raise ValueError(f"controller is 'pd' or 'lqr', got {self.controller!r}")

    def gain(self, n: float) -> FloatArray:
        """The 3x6 state-feedback gain K on [e, edot] (a - a_ff = -K [e, edot]) at mean motion n."""
        if self.controller == "lqr":
            key = round(n, 12)
            if key not in self._lqr:
                self._lqr[key] = lqr_gain(n, self.max_position_error_m, self.max_velocity_error_m_s,
                                          self.max_acceleration_m_s2)
            return self._lqr[key]
        kp, kd = pd_gains(self.natural_frequency_hz, self.damping_ratio)
        a, _ = cw_system_matrices(n)
        return np.hstack([kp * np.eye(3), kd * np.eye(3)]) + a[3:6, :]  # + the CW coupling, cancelled

    def acceleration_L(self, n: float, rho_L: FloatArray, rhodot_L: FloatArray,
                       reference: TranslationReference) -> FloatArray:
        """The specific force asked for (m/s^2, L), before any limit."""
        if not reference.feedback:
            return np.array(reference.accel_L, dtype=float)
        error = np.concatenate([np.asarray(rho_L, float) - reference.rho_L,
                                np.asarray(rhodot_L, float) - reference.rhodot_L])
        return reference.accel_L - self.gain(n) @ error

    def force_B(self, n: float, rho_L: FloatArray, rhodot_L: FloatArray, reference: TranslationReference,
                C_BL: FloatArray) -> FloatArray:
        """The force command on the chaser (N, B), each axis within ``max_force_N``."""
        force = C_BL @ (self.mass * self.acceleration_L(n, rho_L, rhodot_L, reference))
        if self.max_force_N is not None:
            force = np.clip(force, -self.max_force_N, self.max_force_N)
        return force

