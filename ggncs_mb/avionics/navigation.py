"""Navigation filters: a multiplicative EKF for attitude and an EKF for the orbit.

:class:`AttitudeFilter` is the multiplicative extended Kalman filter (MEKF) of Lefferts, Markley and
Shuster (J. Guidance 5(5), 1982), in the form of Markley & Crassidis, *Fundamentals of Spacecraft
Attitude Determination and Control* (2014), ch. 6. It fuses a rate gyro (propagation) with a star
tracker (update). The estimate is the attitude quaternion ``q_IB`` (scalar first, ``C_IB`` takes B
components to I) and the gyro bias ``b_B``; the error state is ``[dtheta_B, db_B]`` with the
attitude error a rotation vector in B, defined by ``q_IB_true = q_IB_est * dq(dtheta_B)``.

Gyro model (all in B)::

    omega_meas_B = omega_B + b_B + eta_v,   d(b_B)/dt = eta_u,

with ``eta_v`` white of spectral density ``gyro_arw**2`` (angle random walk, rad/sqrt(s)) and
``eta_u`` white of density ``gyro_rrw**2`` (rate random walk, rad/s^1.5).

:class:`OrbitFilter` is an EKF for position and velocity in the inertial frame I, with point-mass
plus J2 gravity, the accelerometer's specific force as a known input held over each interval, and
GPS position/velocity updates.

Both filters use the Joseph form of the covariance update. Neither keeps module-level state nor
draws random numbers. The small vector helpers are written here with plain floats because the
scipy-based ones in ``ggncs_mb.frames.quaternion`` cost tens of microseconds per call.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

_I3 = np.eye(3)
_I3.setflags(write=False)
_I6 = np.eye(6)
_I6.setflags(write=False)


# ---------------------------------------------------------------------------------------------------
# small helpers
# ---------------------------------------------------------------------------------------------------


def _skew(w: FloatArray) -> FloatArray:
    """Cross-product matrix [w x], so that _skew(w) @ v == cross(w, v)."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _qmul(p: FloatArray, q: FloatArray) -> FloatArray:
    """Hamilton product p * q of two scalar-first quaternions."""
    p0, p1, p2, p3 = p
    q0, q1, q2, q3 = q
    return np.array(
        [
            p0 * q0 - p1 * q1 - p2 * q2 - p3 * q3,
            p0 * q1 + p1 * q0 + p2 * q3 - p3 * q2,
            p0 * q2 - p1 * q3 + p2 * q0 + p3 * q1,
            p0 * q3 + p1 * q2 - p2 * q1 + p3 * q0,
        ]
    )


def _quat_exp(theta: FloatArray) -> FloatArray:
    """Unit quaternion of the rotation vector ``theta`` (rad): [cos(|theta|/2), sin(|theta|/2) theta/|theta|]."""
    angle = math.sqrt(theta[0] * theta[0] + theta[1] * theta[1] + theta[2] * theta[2])
    half = 0.5 * angle
    # sin(x/2)/x by its series below 1e-4 rad, where the direct quotient loses digits
    s = math.sin(half) / angle if angle > 1e-4 else 0.5 - angle * angle / 48.0
    return np.array([math.cos(half), s * theta[0], s * theta[1], s * theta[2]])


def _quat_log(q: FloatArray) -> FloatArray:
    """Rotation vector (rad, |.| <= pi) of a unit quaternion; q and -q give the same vector."""
    q0, v = (q[0], q[1:]) if q[0] >= 0.0 else (-q[0], -q[1:])
    sin_half = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    if sin_half < 1e-8:
        return (2.0 / q0) * v  # 2 atan2(s, c)/s -> 2/c; the neglected term is O(s^2) ~ 1e-16
    return (2.0 * math.atan2(sin_half, q0) / sin_half) * v


def _joseph(P: FloatArray, K: FloatArray, H: FloatArray, R: FloatArray) -> FloatArray:
    """Joseph-form covariance update (I - K H) P (I - K H)^T + K R K^T, symmetrised."""
    A = _I6 - K @ H
    P_new = A @ P @ A.T + K @ R @ K.T
    return 0.5 * (P_new + P_new.T)


def _as_covariance3(value: float | ArrayLike, name: str) -> FloatArray:
    """3x3 covariance from a scalar standard deviation (isotropic) or a 3x3 covariance matrix."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return float(arr) ** 2 * np.eye(3)
    if arr.shape != (3, 3):
        raise ValueError(f"{name} must be a scalar sigma or a 3x3 covariance, got shape {arr.shape}")
    return 0.5 * (arr + arr.T)


# ---------------------------------------------------------------------------------------------------
# attitude: MEKF
# ---------------------------------------------------------------------------------------------------


def mekf_transition(omega_hat_B: ArrayLike, dt: float) -> FloatArray:
    """State-transition matrix (6x6) of the MEKF error state [dtheta_B, db_B] over ``dt`` (s).

    Exact for a constant estimated rate ``omega_hat_B`` (rad/s, in B): it is exp(F dt) with
    F = [[-[omega x], -I], [0, 0]], in the closed form of Markley & Crassidis (2014), ch. 6.
    """
    w = np.asarray(omega_hat_B, dtype=float)
    W = _skew(w)
    W2 = W @ W
    wn = math.sqrt(float(w @ w))
    theta = wn * dt
    if theta > 1e-3:
        c1 = math.sin(theta) / wn  # int_0^dt cos(w s) ds
        c2 = (1.0 - math.cos(theta)) / wn**2
        c3 = (theta - math.sin(theta)) / wn**3
    else:
        # series to the order where the truncation is below 1e-16 relative for theta <= 1e-3
        t2 = theta * theta
        c1 = dt * (1.0 - t2 / 6.0 + t2 * t2 / 120.0)
        c2 = dt * dt * (0.5 - t2 / 24.0 + t2 * t2 / 720.0)
        c3 = dt**3 * (1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0)
    Phi = np.eye(6)
    Phi[:3, :3] = _I3 - c1 * W + c2 * W2
    Phi[:3, 3:] = -dt * _I3 + c2 * W - c3 * W2
    return Phi


def mekf_process_noise(dt: float, gyro_arw: float, gyro_rrw: float) -> FloatArray:
    """Discrete process noise (6x6) of the MEKF error state over ``dt`` (s).

    The common closed form (Markley & Crassidis 2014, ch. 6; Crassidis & Junkins, *Optimal
    Estimation*, ch. 7)::

        Q = [[(arw^2 dt + rrw^2 dt^3/3) I, -(rrw^2 dt^2/2) I],
             [-(rrw^2 dt^2/2) I,            (rrw^2 dt) I   ]]

    It is exact for zero rate and neglects the rotation of the noise by the body rate during ``dt``,
    a relative error of order |omega| dt in the bias-driven terms only.
    """
    va, vr = gyro_arw**2, gyro_rrw**2
    Q = np.zeros((6, 6))
    Q[:3, :3] = (va * dt + vr * dt**3 / 3.0) * _I3
    Q[:3, 3:] = Q[3:, :3] = -(vr * dt**2 / 2.0) * _I3
    Q[3:, 3:] = (vr * dt) * _I3
    return Q


class AttitudeFilter:
    """Multiplicative EKF for attitude ``q_IB`` and gyro bias ``b_B`` from a rate gyro and a star tracker.

    Error state ``[dtheta_B (rad), db_B (rad/s)]``, both in B, with ``q_true = q_est * dq(dtheta_B)``
    and ``b_true = b_est + db_B``. Covariance 6x6 of that error state.

    Args:
        q_IB: initial attitude estimate (scalar first; normalised here).
        bias_B: initial gyro bias estimate (rad/s, in B).
        sigma_attitude: initial attitude standard deviation per axis (rad).
        sigma_bias: initial bias standard deviation per axis (rad/s).
        gyro_arw: gyro angle random walk (rad/sqrt(s)), the density of the rate white noise.
        gyro_rrw: gyro rate random walk (rad/s^1.5), the density of the bias drift.
        star_tracker_sigma: star tracker noise: a scalar standard deviation per axis (rad), or a 3x3
            covariance (rad^2) of the small-angle error in B, ``q_meas = q_true * dq(v_B)``.
        t0: time of the initial estimate (s).
    """

    def __init__(
        self,
        q_IB: ArrayLike,
        bias_B: ArrayLike,
        *,
        sigma_attitude: float,
        sigma_bias: float,
        gyro_arw: float,
        gyro_rrw: float,
        star_tracker_sigma: float | ArrayLike,
        t0: float = 0.0,
    ) -> None:
        q = np.asarray(q_IB, dtype=float)
        self._q_IB = q / np.linalg.norm(q)
        self._bias_B = np.array(bias_B, dtype=float)
        self._P = np.diag([sigma_attitude**2] * 3 + [sigma_bias**2] * 3)
        self._gyro_arw = float(gyro_arw)
        self._gyro_rrw = float(gyro_rrw)
        self._R = _as_covariance3(star_tracker_sigma, "star_tracker_sigma")
        self._t = float(t0)

    @property
    def q_IB(self) -> FloatArray:
        """Attitude estimate of B relative to I (scalar first, unit)."""
        return self._q_IB.copy()

    @property
    def bias_B(self) -> FloatArray:
        """Gyro bias estimate (rad/s, in B)."""
        return self._bias_B.copy()

    @property
    def covariance(self) -> FloatArray:
        """Covariance (6x6) of the error state [dtheta_B (rad), db_B (rad/s)]."""
        return self._P.copy()

    @property
    def t(self) -> float:
        """Time of the current estimate (s)."""
        return self._t

    def omega_B(self, omega_meas_B: ArrayLike) -> FloatArray:
        """Bias-corrected body rate omega_meas_B - b_B (rad/s, in B)."""
        return np.asarray(omega_meas_B, dtype=float) - self._bias_B

    def propagate(self, t: float, omega_meas_B: ArrayLike) -> None:
        """Advance the estimate from ``self.t`` to ``t`` (s) with the gyro reading held over the interval.

        ``omega_meas_B`` (rad/s, in B) is taken as the mean measured rate over the interval (an
        integrating gyro's angle increment divided by the interval). The attitude is advanced with the
        exact quaternion exponential for the constant bias-corrected rate; the covariance with
        :func:`mekf_transition` and :func:`mekf_process_noise`.
        """
        dt = float(t) - self._t
        if dt < 0.0:
            raise ValueError(f"cannot propagate backwards from t={self._t} to t={t}")
        if dt == 0.0:
            return
        omega_hat_B = self.omega_B(omega_meas_B)
        q = _qmul(self._q_IB, _quat_exp(omega_hat_B * dt))
        self._q_IB = q / math.sqrt(float(q @ q))
        Phi = mekf_transition(omega_hat_B, dt)
        P = Phi @ self._P @ Phi.T + mekf_process_noise(dt, self._gyro_arw, self._gyro_rrw)
        self._P = 0.5 * (P + P.T)
        self._t = float(t)

    def update_attitude(self, q_meas_IB: ArrayLike, R: ArrayLike | None = None) -> None:
        """Fuse a measured attitude ``q_meas_IB`` (scalar first; either sign) taken at ``self.t``.

        The measurement is the rotation vector (in B) of conj(q_est) * q_meas, made sign-independent;
        it is the error ``dtheta_B`` plus noise, so H = [I, 0]. ``R`` is the 3x3 noise covariance in B
        (rad^2); None uses the one given at construction. Joseph-form update, then the reset
        q <- q * dq(dtheta), b <- b + db. The covariance reset Jacobian (I - [dtheta/2 x]) is taken as
        identity, as usual: after the first update dtheta is at the star-tracker noise level.
        """
        R_B = self._R if R is None else _as_covariance3(R, "R")
        q_meas = np.asarray(q_meas_IB, dtype=float)
        q_meas = q_meas / math.sqrt(float(q_meas @ q_meas))
        dq = _qmul(self._q_IB * np.array([1.0, -1.0, -1.0, -1.0]), q_meas)
        z = _quat_log(dq)
        P = self._P
        S = P[:3, :3] + R_B
        K = np.linalg.solve(S, P[:3, :]).T  # P H^T S^-1 with S symmetric
        dx = K @ z
        H = np.zeros((3, 6))
        H[:, :3] = _I3
        self._P = _joseph(P, K, H, R_B)
        q = _qmul(self._q_IB, _quat_exp(dx[:3]))
        self._q_IB = q / math.sqrt(float(q @ q))
        self._bias_B = self._bias_B + dx[3:]


# ---------------------------------------------------------------------------------------------------
# orbit: EKF with J2 gravity
# ---------------------------------------------------------------------------------------------------


def gravity_acceleration(
    r_I: ArrayLike, mu: float, j2: float = 0.0, radius: float = 0.0, pole_I: ArrayLike = (0.0, 0.0, 1.0)
) -> FloatArray:
    """Point-mass plus J2 gravitational acceleration (m/s^2, in I) at position ``r_I`` (m, in I).

    ``mu`` (m^3/s^2), ``j2`` (dimensionless), ``radius`` the reference (equatorial) radius (m),
    ``pole_I`` the unit vector of the body's rotation axis in I.
    """
    r = np.asarray(r_I, dtype=float)
    p = np.asarray(pole_I, dtype=float)
    return np.array(_accel(*r, mu, 1.5 * j2 * mu * radius**2, *p, 0.0, 0.0, 0.0))


def gravity_gradient(
    r_I: ArrayLike, mu: float, j2: float = 0.0, radius: float = 0.0, pole_I: ArrayLike = (0.0, 0.0, 1.0)
) -> FloatArray:
    """Gravity gradient d(a_I)/d(r_I) (3x3, 1/s^2) of :func:`gravity_acceleration`, J2 included."""
    r = np.asarray(r_I, dtype=float)
    p = np.asarray(pole_I, dtype=float)
    return _gradient(*r, mu, 1.5 * j2 * mu * radius**2, *p)


def _gradient(x: float, y: float, z: float, mu: float, k: float, px: float, py: float, pz: float) -> FloatArray:
    """Gravity gradient in plain floats (k = 1.5 J2 mu R^2).

    Differentiating a = -mu r/|r|^3 - k [r/|r|^5 - 5 s^2 r/|r|^7 + 2 s p/|r|^5], s = r.p, gives
    alpha I + beta r r^T + gamma (r p^T + p r^T) + delta p p^T (symmetric, as the gradient of a potential).
    """
    r2 = x * x + y * y + z * z
    rn = math.sqrt(r2)
    s = x * px + y * py + z * pz
    ir3 = 1.0 / (r2 * rn)
    ir5 = ir3 / r2
    ir7 = ir5 / r2
    alpha = -mu * ir3 - k * (ir5 - 5.0 * s * s * ir7)
    beta = 3.0 * mu * ir5 + k * (5.0 * ir7 - 35.0 * s * s * ir7 / r2)
    gamma = 10.0 * k * s * ir7
    delta = -2.0 * k * ir5
    r_ = (x, y, z)
    p_ = (px, py, pz)
    return np.array(
        [
            [
                (alpha if i == j else 0.0)
                + beta * r_[i] * r_[j]
                + gamma * (r_[i] * p_[j] + p_[i] * r_[j])
                + delta * p_[i] * p_[j]
                for j in range(3)
            ]
            for i in range(3)
        ]
    )


def _accel(
    x: float, y: float, z: float, mu: float, k: float, px: float, py: float, pz: float, fx: float, fy: float, fz: float
) -> tuple[float, float, float]:
    """Gravity (point mass + J2 with k = 1.5 J2 mu R^2) plus specific force f, in plain floats for speed."""
    r2 = x * x + y * y + z * z
    rn = math.sqrt(r2)
    c = -mu / (r2 * rn)
    s = x * px + y * py + z * pz
    ir5 = 1.0 / (r2 * r2 * rn)
    a = -k * ir5 * (1.0 - 5.0 * s * s / r2)
    b = -2.0 * k * ir5 * s
    return ((c + a) * x + b * px + fx, (c + a) * y + b * py + fy, (c + a) * z + b * pz + fz)


class OrbitFilter:
    """EKF for position ``r_I`` (m) and velocity ``v_I`` (m/s) in the inertial frame I.

    Dynamics: point-mass plus J2 gravity and the measured specific force ``a_I`` (accelerometer reading
    rotated into I by the caller) held constant over each propagation interval. Measurements: GPS
    position and velocity in I.

    Process noise: the accelerometer's velocity random walk ``accel_vrw`` (m/s/sqrt(s)) and an
    unmodelled-acceleration density ``unmodelled_psd`` ((m/s^2)^2/Hz) are both white accelerations;
    their densities add to q = accel_vrw^2 + unmodelled_psd (m^2/s^3), discretised as continuous
    white-noise acceleration, Q = q [[dt^3/3 I, dt^2/2 I], [dt^2/2 I, dt I]] per sub-step.

    Args:
        r_I, v_I: initial estimate (m, m/s, in I).
        sigma_r, sigma_v: initial standard deviation per axis (m, m/s).
        mu: gravitational parameter (m^3/s^2).
        j2: J2 coefficient (0 for point mass), radius: its reference radius (m),
        pole_I: unit rotation axis of the central body in I.
        accel_vrw: accelerometer velocity random walk (m/s/sqrt(s)).
        unmodelled_psd: density of the unmodelled acceleration ((m/s^2)^2/Hz).
        gps_sigma_r, gps_sigma_v: GPS noise per axis (m, m/s).
        max_step: longest RK4 sub-step (s).
        t0: time of the initial estimate (s).
    """

    def __init__(
        self,
        r_I: ArrayLike,
        v_I: ArrayLike,
        *,
        sigma_r: float,
        sigma_v: float,
        mu: float,
        j2: float = 0.0,
        radius: float = 0.0,
        pole_I: ArrayLike = (0.0, 0.0, 1.0),
        accel_vrw: float = 0.0,
        unmodelled_psd: float = 0.0,
        gps_sigma_r: float,
        gps_sigma_v: float,
        max_step: float = 10.0,
        t0: float = 0.0,
    ) -> None:
        self._x = np.concatenate([np.asarray(r_I, dtype=float), np.asarray(v_I, dtype=float)])
        self._P = np.diag([sigma_r**2] * 3 + [sigma_v**2] * 3)
        self._mu = float(mu)
        self._j2 = float(j2)
        self._radius = float(radius)
        pole = np.asarray(pole_I, dtype=float)
        self._pole_I = pole / np.linalg.norm(pole)
        self._k_j2 = 1.5 * self._j2 * self._mu * self._radius**2
        self._q_acc = float(accel_vrw) ** 2 + float(unmodelled_psd)
        self._R = np.diag([gps_sigma_r**2] * 3 + [gps_sigma_v**2] * 3)
        self._max_step = float(max_step)
        self._t = float(t0)
        self._innovation: FloatArray | None = None
        self._innovation_cov: FloatArray | None = None

    @property
    def r_I(self) -> FloatArray:
        """Position estimate (m, in I)."""
        return self._x[:3].copy()

    @property
    def v_I(self) -> FloatArray:
        """Velocity estimate (m/s, in I)."""
        return self._x[3:].copy()

    @property
    def covariance(self) -> FloatArray:
        """Covariance (6x6) of the error in [r_I (m), v_I (m/s)]."""
        return self._P.copy()

    @property
    def t(self) -> float:
        """Time of the current estimate (s)."""
        return self._t

    @property
    def last_innovation(self) -> FloatArray | None:
        """Innovation [r (m), v (m/s)] in I of the last GPS update (measurement minus prediction)."""
        return None if self._innovation is None else self._innovation.copy()

    @property
    def last_innovation_covariance(self) -> FloatArray | None:
        """Predicted covariance (6x6) of :attr:`last_innovation`, H P H^T + R."""
        return None if self._innovation_cov is None else self._innovation_cov.copy()

    def propagate(self, t: float, specific_force_I: ArrayLike | None = None) -> None:
        """Advance the estimate from ``self.t`` to ``t`` (s) with ``specific_force_I`` (m/s^2, in I) held.

        State: RK4 in equal sub-steps of at most ``max_step``. Covariance per sub-step with
        Phi = I + F h + F^2 h^2/2 + F^3 h^3/6, F = [[0, I], [G, 0]], G the full (J2) gravity gradient at
        the mean of the sub-step's end positions. That is a second-order scheme in h (G changes along
        the sub-step): in LEO the propagated covariance is off by ~1e-4 of its correlation-normalised
        entries after 20 min at h = 10 s, ~1e-8 at 0.1-s calls. Specific force being an input, it
        adds no Jacobian term.
        """
        dt = float(t) - self._t
        if dt < 0.0:
            raise ValueError(f"cannot propagate backwards from t={self._t} to t={t}")
        if dt == 0.0:
            return
        n = max(1, math.ceil(dt / self._max_step - 1e-9))
        h = dt / n
        f = (0.0, 0.0, 0.0) if specific_force_I is None else tuple(float(c) for c in specific_force_I)
        mu, k = self._mu, self._k_j2
        px, py, pz = (float(c) for c in self._pole_I)
        q = self._q_acc
        Q = np.zeros((6, 6))
        Q[:3, :3] = (q * h**3 / 3.0) * _I3
        Q[:3, 3:] = Q[3:, :3] = (q * h**2 / 2.0) * _I3
        Q[3:, 3:] = (q * h) * _I3
        x = [float(c) for c in self._x]
        P = self._P
        for _ in range(n):
            x0, y0, z0 = x[0], x[1], x[2]
            x = self._rk4(x, h, mu, k, px, py, pz, f)
            G = _gradient(0.5 * (x0 + x[0]), 0.5 * (y0 + x[1]), 0.5 * (z0 + x[2]), mu, k, px, py, pz)
            Gh2 = G * (h * h)
            Phi = np.empty((6, 6))
            Phi[:3, :3] = Phi[3:, 3:] = _I3 + 0.5 * Gh2
            Phi[:3, 3:] = h * (_I3 + Gh2 / 6.0)
            Phi[3:, :3] = h * (G + Gh2 @ G / 6.0)
            P = Phi @ P @ Phi.T + Q
        self._x = np.array(x)
        self._P = 0.5 * (P + P.T)
        self._t = float(t)

    @staticmethod
    def _rk4(
        x: list[float], h: float, mu: float, k: float, px: float, py: float, pz: float, f: tuple[float, ...]
    ) -> list[float]:
        """One classical Runge-Kutta step of [r, v] in plain floats."""
        r0x, r0y, r0z, v0x, v0y, v0z = x
        fx, fy, fz = f
        a1 = _accel(r0x, r0y, r0z, mu, k, px, py, pz, fx, fy, fz)
        hh = 0.5 * h
        a2 = _accel(r0x + hh * v0x, r0y + hh * v0y, r0z + hh * v0z, mu, k, px, py, pz, fx, fy, fz)
        v2 = (v0x + hh * a1[0], v0y + hh * a1[1], v0z + hh * a1[2])
        a3 = _accel(r0x + hh * v2[0], r0y + hh * v2[1], r0z + hh * v2[2], mu, k, px, py, pz, fx, fy, fz)
        v3 = (v0x + hh * a2[0], v0y + hh * a2[1], v0z + hh * a2[2])
        a4 = _accel(r0x + h * v3[0], r0y + h * v3[1], r0z + h * v3[2], mu, k, px, py, pz, fx, fy, fz)
        v4 = (v0x + h * a3[0], v0y + h * a3[1], v0z + h * a3[2])
        h6 = h / 6.0
        return [
            r0x + h6 * (v0x + 2.0 * v2[0] + 2.0 * v3[0] + v4[0]),
            r0y + h6 * (v0y + 2.0 * v2[1] + 2.0 * v3[1] + v4[1]),
            r0z + h6 * (v0z + 2.0 * v2[2] + 2.0 * v3[2] + v4[2]),
            v0x + h6 * (a1[0] + 2.0 * a2[0] + 2.0 * a3[0] + a4[0]),
            v0y + h6 * (a1[1] + 2.0 * a2[1] + 2.0 * a3[1] + a4[1]),
            v0z + h6 * (a1[2] + 2.0 * a2[2] + 2.0 * a3[2] + a4[2]),
        ]

    def update_gps(self, r_meas_I: ArrayLike, v_meas_I: ArrayLike) -> None:
        """Fuse a GPS fix (position m, velocity m/s, in I) taken at ``self.t``; Joseph-form update.

        H = I (6x6), R = diag of the configured per-axis sigmas squared. Stores the innovation and its
        predicted covariance for consistency checks.
        """
        z = np.concatenate([np.asarray(r_meas_I, dtype=float), np.asarray(v_meas_I, dtype=float)])
        nu = z - self._x
        P = self._P
        S = P + self._R
        K = np.linalg.solve(S, P).T  # P S^-1, both symmetric
        self._x = self._x + K @ nu
        self._P = _joseph(P, K, _I6, self._R)
        self._innovation = nu
        self._innovation_cov = S
