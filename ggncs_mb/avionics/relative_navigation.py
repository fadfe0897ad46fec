"""Relative navigation: the chaser's position and velocity relative to a target spacecraft, in the
target's LVLH frame L.

The interface the guidance reads is :class:`RelativeNavigationState`; the library GNC sets it as
``LibraryGnc.relative_nav_state`` at each step, before its guidance runs (None until the first
estimate). Two navigations make it:

- :class:`IdealRelativeNavigation` (``relative_navigation = "ideal"``): the newest relative-GPS fix
  as measured, carried to the present at constant relative velocity in I (over one GNC period at
  1 km the neglected relative acceleration, ~3 n^2 rho, moves it by millimetres).
- :class:`FilteredRelativeNavigation` (``relative_navigation = "filter"``): the EKF
  :class:`RelativeNavigationFilter`, propagated with the chaser's specific force and updated with
  relative GPS and/or range/bearing.

Frame L (``ggncs_mb.frames.orbital``): z_L toward nadir (-r of the target), y_L opposite the target's
orbital angular momentum, x_L = y_L x z_L (along its velocity on a circular orbit). Its angular
velocity relative to I, in L, is omega_L = [0, -|h|/r^2, r (a . y_L)/|h|] (the last term, from the
out-of-plane part of the target's acceleration a, is J2's). The relative velocity is the rate seen
in L: rhodot_L = C_LI (v_c - v_t) - omega_L x rho_L.

The target's orbit on board is the chaser's own orbit estimate minus the relative estimate
(re-anchored each GNC step: see :meth:`FilteredRelativeNavigation.update`); no target ephemeris is
uplinked. Left out: the target's attitude (not estimated: a range/bearing to a point off the
target's centre is fused as if it were the centre), the target's own non-gravitational
acceleration (drag, thrust: a passive target), the uncertainty of the target's absolute orbit in
the relative covariance (it turns L by sigma_r/r, ~1e-6 rad with a 5 m GPS: 1 mm at 1 km), sensor
biases in the filter (not estimated), the Earth's occultation of the line of sight.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg.lapack import dpotrf, dpotrs

from ..frames.orbital import lvlh_frame
from ..frames.relative import relative_state_L as relative_state_of_deputy_L
from ..frames.rotation import cross3, skew
from .navigation import OrbitFilter, _accel, _gradient
from .ports import Measurement, newest_valid

FloatArray = NDArray[np.float64]

_I3 = np.eye(3)


@dataclass(frozen=True)
class RelativeNavigationState:
    """What the relative navigation believes at ``t`` (s).

    - ``rho_L``: position of the chaser relative to the target's centre of mass, in the target's
      LVLH frame L (m).
    - ``rhodot_L``: its rate of change seen in L (m/s), i.e. C_LI (v_c - v_t) - omega_L x rho_L.
    - ``C_LI``: the target's L (rows x_L, y_L, z_L in I components) at ``t``.
    - ``omega_L``: angular velocity of L relative to I, in L (rad/s).
    - ``r_target_I``, ``v_target_I``: the target's orbit as known on board (m, m/s, in I).
    - ``covariance``: 6x6 covariance of the error in [rho_L, rhodot_L] (m^2, m^2/s, m^2/s^2);
      None for the ideal navigation.
    - ``valid``: a measurement was fused within the navigation's ``stale_after_s``; False while it
      only coasts (target out of the field of view, say).
    """

    t: float
    rho_L: FloatArray
    rhodot_L: FloatArray
    C_LI: FloatArray
    omega_L: FloatArray
    r_target_I: FloatArray
    v_target_I: FloatArray
    covariance: FloatArray | None = None
    valid: bool = True


# ---------------------------------------------------------------------------------------------------
# frames and gravity
# ---------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GravityModel:
    """Central gravity as the flight software models it: point mass ``mu`` (m^3/s^2) and J2 ``j2``
    of reference radius ``radius`` (m) about the unit pole ``pole_I`` (j2 = 0: point mass)."""

    mu: float
    j2: float = 0.0
    radius: float = 0.0
    pole_I: tuple[float, float, float] = (0.0, 0.0, 1.0)

    @property
    def k(self) -> float:
        return 1.5 * self.j2 * self.mu * self.radius**2

    def acceleration(self, r_I: ArrayLike) -> FloatArray:
        """Gravitational acceleration (m/s^2, I) at ``r_I`` (m, I)."""
        x, y, z = (float(c) for c in r_I)
        return np.array(_accel(x, y, z, self.mu, self.k, *self.pole_I, 0.0, 0.0, 0.0))

    def gradient(self, r_I: ArrayLike) -> FloatArray:
        """Its gradient d(a_I)/d(r_I) (3x3, 1/s^2)."""
        x, y, z = (float(c) for c in r_I)
        return _gradient(x, y, z, self.mu, self.k, *self.pole_I)


def lvlh_transform(C_LI: FloatArray, omega_L: FloatArray) -> FloatArray:
    """T (6x6) with [rho_L, rhodot_L] = T [dr_I, dv_I]: [[C, 0], [-[omega_L x] C, C]]."""
    T = np.zeros((6, 6))
    T[:3, :3] = T[3:, 3:] = C_LI
    T[3:, :3] = -skew(omega_L) @ C_LI
    return T


def lvlh_transform_inverse(C_LI: FloatArray, omega_L: FloatArray) -> FloatArray:
    """T^-1 (6x6): [dr_I, dv_I] = T^-1 [rho_L, rhodot_L] = [[C^T, 0], [C^T [omega_L x], C^T]]."""
    Ti = np.zeros((6, 6))
    Ti[:3, :3] = Ti[3:, 3:] = C_LI.T
    Ti[3:, :3] = C_LI.T @ skew(omega_L)
    return Ti


def relative_state_L(r_chaser_I: ArrayLike, v_chaser_I: ArrayLike, r_target_I: ArrayLike, v_target_I: ArrayLike,
                     gravity: GravityModel | None = None) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(rho_L, rhodot_L, C_LI, omega_L) of a chaser relative to a target (all inputs m, m/s, in I);
    ``gravity`` gives the target's acceleration for omega_L's out-of-plane term (None: left out)."""
    a_t = None if gravity is None else gravity.acceleration(r_target_I)
    rho, rhodot = relative_state_of_deputy_L(r_target_I, v_target_I, r_chaser_I, v_chaser_I, a_t)
    return rho, rhodot, *lvlh_frame(r_target_I, v_target_I, a_t)


def chaser_state_I(rho_L: ArrayLike, rhodot_L: ArrayLike, r_target_I: ArrayLike, v_target_I: ArrayLike,
                   gravity: GravityModel | None = None) -> tuple[FloatArray, FloatArray]:
    """The chaser's r_I, v_I (m, m/s) from its state relative to the target in L (the inverse of
    :func:`relative_state_L`)."""
    a_t = None if gravity is None else gravity.acceleration(r_target_I)
    C_LI, omega_L = lvlh_frame(r_target_I, v_target_I, a_t)
    rho = np.asarray(rho_L, dtype=float)
    return (np.asarray(r_target_I, dtype=float) + C_LI.T @ rho,
            np.asarray(v_target_I, dtype=float) + C_LI.T @ (np.asarray(rhodot_L, dtype=float) + cross3(omega_L, rho)))


# ---------------------------------------------------------------------------------------------------
# ideal: relative GPS as measured
# ---------------------------------------------------------------------------------------------------


@dataclass
class IdealRelativeNavigation:
    """The newest relative-GPS fix ([r_t - r_c, v_t - v_c] in I) as measured, carried to the present
    at constant relative velocity; the target's orbit is the chaser's orbit estimate plus it.

    ``relative_gps``: the sensor's name; ``target``: the target spacecraft's name; ``gravity``: for
    the out-of-plane rate of L; ``stale_after_s``: ``valid`` turns False when the newest fix is older.
    """

    relative_gps: str
    target: str
    gravity: GravityModel
    stale_after_s: float = 60.0
    fix: tuple[float, FloatArray, FloatArray] | None = None
    state: RelativeNavigationState | None = None

    def update(self, t: float, measurements: Mapping[str, list[Measurement]], r_I: FloatArray | None,
               v_I: FloatArray | None, **_: Any) -> RelativeNavigationState | None:
        """The estimate at ``t`` from the chaser's own orbit estimate (r_I, v_I at t; None: none yet)."""
        newest = newest_valid(measurements.get(self.relative_gps, []))
        if newest is not None:
            self.fix = (newest.t, np.asarray(newest.value[:3], dtype=float), np.asarray(newest.value[3:6], dtype=float))
        if self.fix is None or r_I is None or v_I is None:
            return self.state
        t_fix, dr_tc, dv_tc = self.fix
        dr_tc = dr_tc + dv_tc * max(0.0, t - t_fix)
        r_t, v_t = np.asarray(r_I) + dr_tc, np.asarray(v_I) + dv_tc
        rho, rhodot, C_LI, omega_L = relative_state_L(r_I, v_I, r_t, v_t, self.gravity)
        self.state = RelativeNavigationState(t, rho, rhodot, C_LI, omega_L, r_t, v_t, None,
                                             t - t_fix <= self.stale_after_s)
        return self.state


# ---------------------------------------------------------------------------------------------------
# the EKF
# ---------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class RangeBearingGeometry:
    """What the filter knows of a range/bearing sensor: its frame S in the chaser's B (``C_BS``,
    boresight z_S), its position from the chaser's centre of mass in B (``position_B``, m), whether
    it measures the range rate, and its noise: range ``sigma_range`` (m) plus ``range_fraction``
    of the range (added in quadrature), ``sigma_angle`` (rad, each angle), ``sigma_range_rate`` (m/s)."""

    C_BS: FloatArray = field(default_factory=lambda: np.eye(3))
    position_B: FloatArray = field(default_factory=lambda: np.zeros(3))
    range_rate: bool = False
    sigma_range: float = 0.01
    range_fraction: float = 0.0
    sigma_angle: float = 1e-4
    sigma_range_rate: float = 1e-3


def range_bearing_from_vector(u_S: FloatArray) -> tuple[float, float, float]:
    """(range m, azimuth rad, elevation rad) of the line-of-sight vector u_S in the sensor frame:
    u_S = range [cos(el) sin(az), sin(el), cos(el) cos(az)] (boresight z_S: az = el = 0)."""
    ux, uy, uz = (float(c) for c in u_S)
    return math.sqrt(ux * ux + uy * uy + uz * uz), math.atan2(ux, uz), math.atan2(uy, math.hypot(ux, uz))


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class RelativeNavigationFilter:
    """EKF of x = [rho_L (m), rhodot_L (m/s)]: the chaser relative to the target in the target's L.

    Dynamics: the full nonlinear relative motion of two orbits in the same central field (point mass
    plus J2 when the environment has it; at 1 km a Clohessy-Wiltshire model would be off by
    ~3 rho^2 n^2 / r ~ 5e-7 m/s^2, some centimetres over an orbit, and the approach is long): the
    state is turned into the two orbits in I, both are advanced by RK4 (the chaser with the specific
    force ``specific_force_I`` it feels, held over the interval; the target with gravity alone), and
    the chaser's is turned back into the target's new L. The target's orbit is the filter's own
    (:attr:`r_target_I`, :attr:`v_target_I`), re-anchored by :meth:`rebase`.

    Covariance: with d = [dr_I, dv_I] the relative state in I, d' = [dv, g(r_t + dr) - g(r_t) + f],
    whose Jacobian is F = [[0, I], [G(r_c), 0]] (G the gravity gradient at the chaser), discretised
    per sub-step as in ``OrbitFilter``, and mapped to L with the transforms T of the start and end
    frames (:func:`lvlh_transform`). Process noise: a white relative acceleration of density
    ``acceleration_psd`` (m^2/s^3), isotropic, Q_I = q [[h^3/3, h^2/2], [h^2/2, h]] per sub-step.

    Updates (Joseph form): relative GPS (:meth:`update_relative_gps`, linear) and range, azimuth,
    elevation and optionally range rate of the target's centre (:meth:`update_range_bearing`,
    linearised at the prediction, with the chaser's estimated attitude to turn the line of sight
    into L).
    """

    def __init__(self, rho_L: ArrayLike, rhodot_L: ArrayLike, r_target_I: ArrayLike, v_target_I: ArrayLike, *,
                 gravity: GravityModel, sigma_position: float = 10.0, sigma_velocity: float = 0.1,
                 covariance: ArrayLike | None = None, acceleration_psd: float = 1e-9, max_step: float = 10.0,
                 t0: float = 0.0) -> None:
        self._x = np.concatenate([np.asarray(rho_L, dtype=float), np.asarray(rhodot_L, dtype=float)])
        self._P = (np.array(covariance, dtype=float) if covariance is not None
                   else np.diag([sigma_position**2] * 3 + [sigma_velocity**2] * 3))
        self._r_t = np.asarray(r_target_I, dtype=float).copy()
        self._v_t = np.asarray(v_target_I, dtype=float).copy()
        self._gravity = gravity
        self._q = float(acceleration_psd)
        self._max_step = float(max_step)
        self._t = float(t0)
        self._innovation: FloatArray | None = None
        self._innovation_cov: FloatArray | None = None
        self._frame: tuple[FloatArray, FloatArray] | None = None

    # -- state -----------------------------------------------------------------------------------

    @property
    def t(self) -> float:
        return self._t

    @property
    def rho_L(self) -> FloatArray:
        return self._x[:3].copy()

    @property
    def rhodot_L(self) -> FloatArray:
        return self._x[3:].copy()

    @property
    def covariance(self) -> FloatArray:
        """Covariance (6x6) of the error in [rho_L (m), rhodot_L (m/s)]."""
        return self._P.copy()

    @property
    def r_target_I(self) -> FloatArray:
        return self._r_t.copy()

    @property
    def v_target_I(self) -> FloatArray:
        return self._v_t.copy()

    @property
    def last_innovation(self) -> FloatArray | None:
        return None if self._innovation is None else self._innovation.copy()

    @property
    def last_innovation_covariance(self) -> FloatArray | None:
        return None if self._innovation_cov is None else self._innovation_cov.copy()

    def frame(self) -> tuple[FloatArray, FloatArray]:
        """C_LI and omega_L of the target's L now (computed once per target state)."""
        if self._frame is None:
            self._frame = lvlh_frame(self._r_t, self._v_t, self._gravity.acceleration(self._r_t))
        return self._frame

    def state(self, valid: bool = True) -> RelativeNavigationState:
        C_LI, omega_L = self.frame()
        return RelativeNavigationState(self._t, self.rho_L, self.rhodot_L, C_LI, omega_L, self.r_target_I,
                                       self.v_target_I, self.covariance, valid)

    def rebase(self, r_target_I: ArrayLike, v_target_I: ArrayLike) -> None:
        """Take a new target orbit (m, m/s, I) at :attr:`t`, keeping the relative state in I: the state
        and covariance are re-expressed in the new L (exactly, by the transforms T)."""
        C0, w0 = self.frame()
        self._r_t = np.asarray(r_target_I, dtype=float).copy()
        self._v_t = np.asarray(v_target_I, dtype=float).copy()
        self._frame = None
        C1, w1 = self.frame()
        M = lvlh_transform(C1, w1) @ lvlh_transform_inverse(C0, w0)
        self._x = M @ self._x
        P = M @ self._P @ M.T
        self._P = 0.5 * (P + P.T)

    # -- propagation ----------------------------------------------------------------------------

    def propagate(self, t: float, specific_force_I: ArrayLike | None = None) -> None:
        """Advance from :attr:`t` to ``t`` (s) with the chaser's specific force (m/s^2, I) held."""
        dt = float(t) - self._t
        if dt < 0.0:
            raise ValueError(f"cannot propagate backwards from t={self._t} to t={t}")
        if dt == 0.0:
            return
        g = self._gravity
        mu, k, (px, py, pz) = g.mu, g.k, g.pole_I
        f = (0.0, 0.0, 0.0) if specific_force_I is None else tuple(float(c) for c in specific_force_I)
        C0, w0 = self.frame()
        Ti0 = lvlh_transform_inverse(C0, w0)
        d = Ti0 @ self._x
        r_c = self._r_t + d[:3]
        v_c = self._v_t + d[3:]
        P = Ti0 @ self._P @ Ti0.T
        n = max(1, math.ceil(dt / self._max_step - 1e-9))
        h = dt / n
        q = self._q
        Q = np.zeros((6, 6))
        Q[:3, :3] = (q * h**3 / 3.0) * _I3
        Q[:3, 3:] = Q[3:, :3] = (q * h**2 / 2.0) * _I3
        Q[3:, 3:] = (q * h) * _I3
        xc = [*r_c, *v_c]
        xt = [*self._r_t, *self._v_t]
        zero = (0.0, 0.0, 0.0)
        for _ in range(n):
            c0 = xc[:3]
            xc = _rk4(xc, h, mu, k, px, py, pz, f)
            xt = _rk4(xt, h, mu, k, px, py, pz, zero)
            G = _gradient(0.5 * (c0[0] + xc[0]), 0.5 * (c0[1] + xc[1]), 0.5 * (c0[2] + xc[2]), mu, k, px, py, pz)
            Gh2 = G * (h * h)
            Phi = np.empty((6, 6))
            Phi[:3, :3] = Phi[3:, 3:] = _I3 + 0.5 * Gh2
            Phi[:3, 3:] = h * (_I3 + Gh2 / 6.0)
            Phi[3:, :3] = h * (G + Gh2 @ G / 6.0)
            P = Phi @ P @ Phi.T + Q
        self._r_t = np.array(xt[:3])
        self._v_t = np.array(xt[3:])
        self._frame = None
        C1, w1 = self.frame()
        T1 = lvlh_transform(C1, w1)
        self._x = T1 @ (np.array(xc) - np.array(xt))
        P = T1 @ P @ T1.T
        self._P = 0.5 * (P + P.T)
        self._t = float(t)

    # -- updates --------------------------------------------------------------------------------

    def _update(self, nu: FloatArray, H: FloatArray, R: FloatArray) -> None:
        P = self._P
        S = H @ P @ H.T + R
        K = _spd_solve(S, H @ P).T  # P H^T S^-1, S and P symmetric
        self._x = self._x + K @ nu
        A = np.eye(6) - K @ H
        P_new = A @ P @ A.T + K @ R @ K.T
        self._P = 0.5 * (P_new + P_new.T)
        self._innovation, self._innovation_cov = nu, S

    def relative_gps_prediction(self) -> tuple[FloatArray, FloatArray]:
        """Predicted relative GPS [r_t - r_c, v_t - v_c] (I) and its Jacobian H (6x6) in x."""
        C, w = self.frame()
        H = -lvlh_transform_inverse(C, w)
        return H @ self._x, H

    def update_relative_gps(self, z: ArrayLike, R: ArrayLike) -> None:
        """Fuse a relative GPS fix z = [r_t - r_c (m), v_t - v_c (m/s)] in I taken at :attr:`t`;
        ``R`` its 6x6 noise covariance."""
        h, H = self.relative_gps_prediction()
        self._update(np.asarray(z, dtype=float) - h, H, np.asarray(R, dtype=float))

    def range_bearing_prediction(self, geometry: RangeBearingGeometry, C_IB: FloatArray, omega_B: FloatArray
                                 ) -> tuple[FloatArray, FloatArray]:
        """Predicted [range, azimuth, elevation(, range rate)] of the target's centre and its Jacobian
        in x, with the chaser's attitude C_IB and rate omega_B (rad/s, B) taken as known."""
        C_LI, w = self.frame()
        C_IL = C_LI.T
        rho, rhodot = self._x[:3], self._x[3:]
        C_SI = geometry.C_BS.T @ C_IB.T
        # line of sight from the sensor to the target's centre, in I
        u_I = -C_IL @ rho - C_IB @ geometry.position_B
        u_S = C_SI @ u_I
        rng, az, el = range_bearing_from_vector(u_S)
        ux, uy, uz = u_S
        s2 = ux * ux + uz * uz
        s = math.sqrt(s2)
        M = -C_SI @ C_IL  # d u_S / d rho
        d_range = (u_S / rng) @ M
        d_az = np.array([uz / s2, 0.0, -ux / s2]) @ M
        d_el = np.array([-ux * uy / s, s, -uz * uy / s]) / (rng * rng) @ M
        rows = [np.concatenate([d_range, np.zeros(3)]), np.concatenate([d_az, np.zeros(3)]),
                np.concatenate([d_el, np.zeros(3)])]
        pred = [rng, az, el]
        if geometry.range_rate:
            w_I = -C_IL @ (rhodot + cross3(w, rho)) - C_IB @ cross3(omega_B, geometry.position_B)
            rr = float(u_I @ w_I) / rng
            d_rho = (w_I / rng - rr * u_I / rng**2) @ (-C_IL) + (u_I / rng) @ (-C_IL @ skew(w))
            d_rhodot = (u_I / rng) @ (-C_IL)
            rows.append(np.concatenate([d_rho, d_rhodot]))
            pred.append(rr)
        return np.array(pred), np.array(rows)

    def range_bearing_noise(self, geometry: RangeBearingGeometry, predicted_range: float) -> FloatArray:
        """R of a range/bearing measurement at ``predicted_range`` (m)."""
        sr2 = geometry.sigma_range**2 + (geometry.range_fraction * predicted_range) ** 2
        diag = [sr2, geometry.sigma_angle**2, geometry.sigma_angle**2]
        if geometry.range_rate:
            diag.append(geometry.sigma_range_rate**2)
        return np.diag(diag)

    def update_range_bearing(self, z: ArrayLike, geometry: RangeBearingGeometry, C_IB: ArrayLike,
                             omega_B: ArrayLike | None = None, R: ArrayLike | None = None) -> None:
        """Fuse [range (m), azimuth (rad), elevation (rad)(, range rate m/s)] taken at :attr:`t`; the
        angle innovations are wrapped to [-pi, pi). ``R`` None: :meth:`range_bearing_noise`."""
        C_IB = np.asarray(C_IB, dtype=float)
        omega_B = np.zeros(3) if omega_B is None else np.asarray(omega_B, dtype=float)
        h, H = self.range_bearing_prediction(geometry, C_IB, omega_B)
        z = np.asarray(z, dtype=float)[: len(h)]
        nu = z - h
        nu[1], nu[2] = _wrap(nu[1]), _wrap(nu[2])
        R = self.range_bearing_noise(geometry, float(h[0])) if R is None else np.asarray(R, dtype=float)
        self._update(nu, H, R)


def _spd_solve(S: FloatArray, B: FloatArray) -> FloatArray:
    """S^-1 B for a symmetric positive-definite S, by LAPACK's Cholesky (potrf/potrs): a few
    microseconds on these sizes where numpy.linalg.solve's general path costs tens."""
    c, info = dpotrf(S, lower=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"innovation covariance not positive definite (potrf info {info})")
    x, info = dpotrs(c, B, lower=1)
    return x


_rk4 = OrbitFilter._rk4  # one classical Runge-Kutta step of an orbit [r, v] in plain floats


# ---------------------------------------------------------------------------------------------------
# the filter in the GNC
# ---------------------------------------------------------------------------------------------------


def propagate_orbit(r_I: ArrayLike, v_I: ArrayLike, dt: float, gravity: GravityModel,
                    specific_force_I: ArrayLike | None = None, max_step: float = 10.0) -> tuple[FloatArray, FloatArray]:
    """An orbit (m, m/s, I) carried over ``dt`` s (either sign) under ``gravity`` and a held specific
    force (m/s^2, I), by RK4 steps of at most ``max_step``."""
    x = [*(float(c) for c in r_I), *(float(c) for c in v_I)]
    if dt != 0.0:
        f = (0.0, 0.0, 0.0) if specific_force_I is None else tuple(float(c) for c in specific_force_I)
        n = max(1, math.ceil(abs(dt) / max_step - 1e-9))
        for _ in range(n):
            x = _rk4(x, dt / n, gravity.mu, gravity.k, *gravity.pole_I, f)
    return np.array(x[:3]), np.array(x[3:])


@dataclass
class FilteredRelativeNavigation:
    """The EKF fed with every relative-GPS fix and range/bearing sample, in time order, propagated
    in between with the chaser's specific force.

    Delayed measurements: the filter itself is kept ``latency_s`` (the largest delay of its
    sensors) behind the GNC's time, so that a measurement, sampled at most that long before it
    reaches the GNC, always finds the filter at or before its sampling instant; the estimate at
    the GNC's time is a prediction of a copy. The held specific force over the last ``latency_s``
    is the newest one (its history is not kept).

    The target's orbit: re-anchored each step to the chaser's orbit estimate (carried to the
    filter's time under gravity and the held specific force) minus the relative estimate.

    ``make_filter(rho_L, rhodot_L, r_target_I, v_target_I, t)`` builds the EKF at the first
    measurement: from a relative-GPS fix (position and velocity), or from a range/bearing (position;
    the relative velocity in L taken as zero, the initial sigma covering it).
    """

    target: str
    gravity: GravityModel
    make_filter: Callable[..., RelativeNavigationFilter]
    relative_gps: str | None = None
    range_bearing: str | None = None
    geometry: RangeBearingGeometry | None = None
    gps_R: FloatArray | None = None
    stale_after_s: float = 60.0
    latency_s: float = 0.0
    filter: RelativeNavigationFilter | None = None
    last_fused: float | None = None
    state: RelativeNavigationState | None = None

    def _start(self, item: Measurement, kind: int, r_I: FloatArray, v_I: FloatArray, C_IB: FloatArray) -> None:
        """The filter at the first measurement's instant; ``r_I``, ``v_I``: the chaser there."""
        if kind == 0:
            r_t, v_t = r_I + item.value[:3], v_I + item.value[3:6]
            rho, rhodot, _, _ = relative_state_L(r_I, v_I, r_t, v_t, self.gravity)
        else:
            rng, az, el = (float(c) for c in item.value[:3])
            u_S = rng * np.array([math.cos(el) * math.sin(az), math.sin(el), math.cos(el) * math.cos(az)])
            geometry = self.geometry
            dr_tc = C_IB @ (geometry.C_BS @ u_S + geometry.position_B)
            r_t = r_I + dr_tc
            C_LI, omega_L = lvlh_frame(r_t, v_I, self.gravity.acceleration(r_t))
            rho, rhodot = C_LI @ -dr_tc, np.zeros(3)
            v_t = v_I - C_LI.T @ cross3(omega_L, rho)  # so that rhodot_L = 0
        self.filter = self.make_filter(rho, rhodot, r_t, v_t, item.t)

    def update(self, t: float, measurements: Mapping[str, list[Measurement]], r_I: FloatArray | None,
               v_I: FloatArray | None, q_IB: FloatArray | None = None, C_IB: FloatArray | None = None,
               omega_B: FloatArray | None = None, specific_force_I: FloatArray | None = None
               ) -> RelativeNavigationState | None:
        """The estimate at ``t``. ``r_I``, ``v_I``: the chaser's orbit estimate at t (needed to start
        and to re-anchor the target's orbit); ``C_IB``, ``omega_B``: its attitude and rate estimates
        (for range/bearing; those of ``t`` are used for a sample up to ``latency_s`` older);
        ``specific_force_I``: the chaser's specific force (m/s^2, I), held."""
        events = []
        if self.relative_gps is not None:
            events += [(m.t, 0, m) for m in measurements.get(self.relative_gps, []) if m.valid]
        if self.range_bearing is not None:
            events += [(m.t, 1, m) for m in measurements.get(self.range_bearing, []) if m.valid]
        have_orbit = r_I is not None and v_I is not None
        for time, kind, item in sorted(events, key=lambda e: (e[0], e[1])):
            if self.filter is None:
                if not have_orbit or (kind == 1 and C_IB is None):
                    continue
                self._start(item, kind, *propagate_orbit(r_I, v_I, time - t, self.gravity, specific_force_I), C_IB)
                self.last_fused = time
                continue
            if time > self.filter.t:
                self.filter.propagate(time, specific_force_I)
            # a sample older than the filter (a delay beyond latency_s) is taken as of the filter's time
            if kind == 0:
                self.filter.update_relative_gps(item.value[:6], self.gps_R)
            elif C_IB is not None:
                self.filter.update_range_bearing(item.value, self.geometry, C_IB, omega_B)
            self.last_fused = time
        f = self.filter
        if f is None:
            return None
        keep = max(f.t, t - self.latency_s)
        if keep > f.t:
            f.propagate(keep, specific_force_I)
        if have_orbit:  # the target's orbit: the chaser's estimate minus ours, at the filter's time
            r_c, v_c = propagate_orbit(r_I, v_I, f.t - t, self.gravity, specific_force_I)
            C_LI, omega_L = f.frame()
            d = lvlh_transform_inverse(C_LI, omega_L) @ np.concatenate([f.rho_L, f.rhodot_L])
            f.rebase(r_c - d[:3], v_c - d[3:])
        out = f
        if t > f.t:  # the prediction to now, of a copy (the filter's methods replace, never mutate, arrays)
            out = copy.copy(f)
            out.propagate(t, specific_force_I)
        self.state = out.state(self.last_fused is not None and t - self.last_fused <= self.stale_after_s)
        return self.state
