"""Translational guidance of a chaser relative to a target, in the target's LVLH frame L.

Every law has ``start(t, rho_L, rhodot_L, n, previous)`` (called when its mission phase begins,
with the estimated relative state, the target's mean motion n in rad/s and the previous phase's
last reference or None), ``reference(t, n) -> TranslationReference`` and ``complete(t) -> bool``.
A reference is a point rho_ref_L (m), its velocity rhodot_ref_L (m/s) and the feed-forward
specific force accel_L (m/s^2) that makes the reference a solution of the CW equations
(:mod:`ggncs_mb.avionics.cw`): accel_L = rhoddot_ref - (CW free acceleration at the reference).
``feedback`` False (a CW transfer's coast and burns) tells the controller to add nothing to the
feed-forward.

Laws: a hold point; a straight line to a point at a given speed (along V-bar or R-bar, or any
line), with trapezoidal speed (its forced motion: Fehse 2003, section 3.3, straight-line approaches); a CW-targeted
two-impulse transfer to a point (impulses realised as short constant-acceleration burns); waypoints
joined by CW transfers. Left out: the burns' finite duration in the targeting (each impulse is
spread over whole GNC periods from its instant; its ~ a t_burn^2 / 2 displacement is left to the
next phase's feedback), mid-course corrections, safety ellipses and approach corridors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .cw import cw_propagate, cw_propagate_thrust, cw_two_impulse, free_acceleration_L
from .profiles import trapezoid_duration, trapezoid_profile

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class TranslationReference:
    """Where the chaser should be (m, L), how fast (m/s, L), and the feed-forward specific force
    (m/s^2, L); ``feedback`` False: apply the feed-forward alone."""

    rho_L: FloatArray
    rhodot_L: FloatArray
    accel_L: FloatArray
    feedback: bool = True


def _vec(value: ArrayLike) -> FloatArray:
    return np.asarray(value, dtype=float).reshape(3)


def _hold(n: float, point_L: FloatArray) -> TranslationReference:
    return TranslationReference(point_L, np.zeros(3), -free_acceleration_L(n, point_L, np.zeros(3)))


@dataclass
class HoldPoint:
    """Stay at ``point_L`` (m, L); off V-bar this takes a constant force (-3 n^2 z radially, n^2 y
    cross-track). Complete after ``duration_s`` (None: never)."""

    point_L: FloatArray
    duration_s: float | None = None
    _t0: float = 0.0

    def __post_init__(self) -> None:
        self.point_L = _vec(self.point_L)

    def start(self, t: float, rho_L: FloatArray, rhodot_L: FloatArray, n: float,
              previous: TranslationReference | None = None) -> None:
        self._t0 = t

    def reference(self, t: float, n: float) -> TranslationReference:
        return _hold(n, self.point_L)

    def complete(self, t: float) -> bool:
        return self.duration_s is not None and t - self._t0 >= self.duration_s - 1e-9


@dataclass
class StraightLineApproach:
    """Move along the straight line from where the phase starts (the previous reference's point,
    or the estimated position) to ``end_L`` at ``speed_m_s``, reaching it with a trapezoidal speed
    profile of acceleration ``acceleration_m_s2``, then hold ``end_L``. Along V-bar (a line along
    x_L) the forced motion needs 2 n xdot radially (z_L): 2 n |dx| of delta-v over the line whatever
    the speed (Fehse 2003, section 3.3, forced-motion straight-line V-bar approach), beside the 2 v
    of starting and stopping."""

    end_L: FloatArray
    speed_m_s: float
    acceleration_m_s2: float = 0.01
    _start_L: FloatArray = field(default_factory=lambda: np.zeros(3), repr=False)
    _t0: float = 0.0

    def __post_init__(self) -> None:
        self.end_L = _vec(self.end_L)
        if self.speed_m_s <= 0.0 or self.acceleration_m_s2 <= 0.0:
            raise ValueError("a straight-line approach needs a positive speed and acceleration")

    def start(self, t: float, rho_L: FloatArray, rhodot_L: FloatArray, n: float,
              previous: TranslationReference | None = None) -> None:
        self._t0 = t
        self._start_L = _vec(previous.rho_L if previous is not None else rho_L)

    @property
    def length_m(self) -> float:
        return float(np.linalg.norm(self.end_L - self._start_L))

    def profile(self, tau: float) -> tuple[float, float, float]:
        """Distance (m), speed (m/s) and acceleration (m/s^2) along the line tau seconds in."""
        return trapezoid_profile(self.length_m, self.speed_m_s, self.acceleration_m_s2, tau)

    @property
    def duration_s(self) -> float:
        return trapezoid_duration(self.length_m, self.speed_m_s, self.acceleration_m_s2)

    def reference(self, t: float, n: float) -> TranslationReference:
        length = self.length_m
        if length == 0.0:
            return _hold(n, self.end_L)
        u = (self.end_L - self._start_L) / length
        s, v, a = self.profile(t - self._t0)
        rho, rhodot = self._start_L + s * u, v * u
        return TranslationReference(rho, rhodot, a * u - free_acceleration_L(n, rho, rhodot))

    def complete(self, t: float) -> bool:
        return t - self._t0 >= self.duration_s - 1e-9


@dataclass
class CwTransfer:
    """A two-impulse transfer to ``point_L`` in ``duration_s``, targeted with the CW equations from
    the estimated relative state when the phase starts (:func:`ggncs_mb.avionics.cw.cw_two_impulse`).

    Each impulse dv is given as a constant acceleration dv / t_burn over the whole GNC periods
    (``period_s``) that ``max_acceleration_m_s2`` needs, from the impulse's instant; between the
    burns the chaser coasts (no feedback). The reference is the CW trajectory those burns give from
    the starting estimate (so that its difference from the estimate is the execution's and the
    model's error, not the burns' length); after the second burn the phase is complete and
    ``point_L`` is held.
    ``planned_dv_L`` holds the two impulses once the phase has started.
    """

    point_L: FloatArray
    duration_s: float
    period_s: float
    max_acceleration_m_s2: float
    planned_dv_L: tuple[FloatArray, FloatArray] | None = None
    _t0: float = 0.0
    _start: tuple[FloatArray, FloatArray] | None = field(default=None, repr=False)
    _after_burn: tuple[FloatArray, FloatArray] | None = field(default=None, repr=False)
    _at_second: tuple[FloatArray, FloatArray] | None = field(default=None, repr=False)
    _n: float = 0.0

    def __post_init__(self) -> None:
        self.point_L = _vec(self.point_L)
        if self.duration_s <= 0.0 or self.period_s <= 0.0 or self.max_acceleration_m_s2 <= 0.0:
            raise ValueError("a CW transfer needs a positive duration, GNC period and acceleration")

    def start(self, t: float, rho_L: FloatArray, rhodot_L: FloatArray, n: float,
              previous: TranslationReference | None = None) -> None:
        self._t0 = t
        rho, rhodot = _vec(rho_L), _vec(rhodot_L)
        self.planned_dv_L = cw_two_impulse(n, rho, rhodot, self.point_L, self.duration_s)
        self._start = (rho, rhodot)
        self._n = n
        dv1, _ = self.planned_dv_L
        burn = self.burn_s(dv1)
        self._after_burn = cw_propagate_thrust(n, burn, rho, rhodot, dv1 / burn) if burn > 0.0 else (rho, rhodot)
        coast = self.duration_s - burn
        self._at_second = (cw_propagate(n, coast, *self._after_burn) if coast >= 0.0 else self._after_burn)

    def burn_s(self, dv_L: FloatArray) -> float:
        """Length of the burn that gives dv: whole GNC periods at no more than the acceleration limit."""
        size = float(np.linalg.norm(dv_L))
        if size == 0.0:
            return 0.0
        return math.ceil(size / self.max_acceleration_m_s2 / self.period_s - 1e-9) * self.period_s

    def reference(self, t: float, n: float) -> TranslationReference:
        assert self._start is not None and self.planned_dv_L is not None, "start() the transfer first"
        tau = t - self._t0
        dv1, dv2 = self.planned_dv_L
        n = self._n  # the reference is the plan made at the start
        burn1, burn2 = self.burn_s(dv1), self.burn_s(dv2)
        if tau >= self.duration_s:
            if tau < self.duration_s + burn2 - 1e-9:
                accel = dv2 / burn2
                rho, rhodot = cw_propagate_thrust(n, tau - self.duration_s, *self._at_second, accel)
                return TranslationReference(rho, rhodot, accel, feedback=False)
            return _hold(n, self.point_L)
        if tau < burn1 - 1e-9:
            accel = dv1 / burn1
            rho, rhodot = cw_propagate_thrust(n, tau, *self._start, accel)
            return TranslationReference(rho, rhodot, accel, feedback=False)
        rho, rhodot = cw_propagate(n, tau - burn1, *self._after_burn)
        return TranslationReference(rho, rhodot, np.zeros(3), feedback=False)

    def complete(self, t: float) -> bool:
        if self.planned_dv_L is None:
            return False
        return t - self._t0 >= self.duration_s + self.burn_s(self.planned_dv_L[1]) - 1e-9


@dataclass
class WaypointTransfers:
    """CW transfers through ``points_L`` in turn, ``durations_s`` each, holding every waypoint for
    ``hold_s`` (feedback on) before the next transfer starts from the estimate there."""

    points_L: list[FloatArray]
    durations_s: list[float]
    period_s: float
    max_acceleration_m_s2: float
    hold_s: float = 0.0
    _legs: list[CwTransfer] = field(default_factory=list, repr=False)
    _leg: int = 0
    _leg_done_t: float | None = None
    _state: tuple[FloatArray, FloatArray] | None = None

    def __post_init__(self) -> None:
        if len(self.points_L) != len(self.durations_s) or not self.points_L:
            raise ValueError("waypoints need one transfer time per point, and at least one point")
        self._legs = [CwTransfer(p, d, self.period_s, self.max_acceleration_m_s2)
                      for p, d in zip(self.points_L, self.durations_s, strict=True)]

    def start(self, t: float, rho_L: FloatArray, rhodot_L: FloatArray, n: float,
              previous: TranslationReference | None = None) -> None:
        self._leg, self._leg_done_t = 0, None
        self._legs[0].start(t, rho_L, rhodot_L, n, previous)

    def observe(self, rho_L: FloatArray, rhodot_L: FloatArray) -> None:
        """The newest estimate, from which the next leg is targeted."""
        self._state = (_vec(rho_L), _vec(rhodot_L))

    def reference(self, t: float, n: float) -> TranslationReference:
        leg = self._legs[self._leg]
        if leg.complete(t):
            if self._leg_done_t is None:
                self._leg_done_t = t
            if self._leg + 1 < len(self._legs) and t - self._leg_done_t >= self.hold_s - 1e-9:
                self._leg += 1
                self._leg_done_t = None
                rho, rhodot = self._state if self._state is not None else (leg.point_L, np.zeros(3))
                self._legs[self._leg].start(t, rho, rhodot, n)
                leg = self._legs[self._leg]
        return leg.reference(t, n)

    @property
    def planned_dv_L(self) -> list[tuple[FloatArray, FloatArray]]:
        return [leg.planned_dv_L for leg in self._legs if leg.planned_dv_L is not None]

    def complete(self, t: float) -> bool:
        return self._leg == len(self._legs) - 1 and self._legs[-1].complete(t)
