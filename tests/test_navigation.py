"""Tests of the navigation filters (MEKF attitude filter, orbit EKF).

References used here are independent of the module under test: scipy's matrix exponential, scipy's
DOP853 integrator on a gravity model written out below, the quaternion helpers of
``ggncs_mb.frames.quaternion``, closed-form rotations, chi-square quantiles and the steady state of
the discrete algebraic Riccati equation from scipy. Random numbers come from seeded generators, so
each test is deterministic; the statistical tolerances are chosen so that a consistent filter fails
them with a probability of about 1 % or less (stated at each test).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm, solve_discrete_are
from scipy.stats import chi2

from ggncs_mb.avionics import navigation
from ggncs_mb.frames.quaternion import (
    quat_error_angle,
    quat_from_axis_angle,
    quat_multiply,
)

MU_EARTH = 3.986004418e14  # m^3/s^2 (EGM2008 / WGS 84)
J2_EARTH = 1.08262668e-3
R_EARTH = 6378137.0  # m
ARCSEC = math.pi / (180.0 * 3600.0)
DEG = math.pi / 180.0
_E3 = np.eye(3)


# ---------------------------------------------------------------------------------------------------
# independent reference helpers (deliberately not shared with the module under test)
# ---------------------------------------------------------------------------------------------------


def reference_gravity(r_I: np.ndarray, pole_I: np.ndarray | None = None) -> np.ndarray:
    """Point-mass + J2 acceleration from the textbook component form (e.g. Vallado, *Fundamentals of
    Astrodynamics*, ch. 8), evaluated in a frame whose z axis is the pole (default z of I) and rotated
    back to I."""
    pole = np.array([0.0, 0.0, 1.0]) if pole_I is None else pole_I / np.linalg.norm(pole_I)
    # any orthonormal frame with third axis = pole (the J2 field is axisymmetric)
    e1 = np.cross(pole, [1.0, 0.0, 0.0] if abs(pole[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    C_PI = np.vstack([e1, np.cross(pole, e1), pole])
    x, y, z = C_PI @ r_I
    r = math.sqrt(x * x + y * y + z * z)
    f = 1.5 * J2_EARTH * (R_EARTH / r) ** 2
    a_P = (
        -MU_EARTH
        / r**3
        * np.array(
            [
                x * (1.0 - f * (5.0 * z * z / r**2 - 1.0)),
                y * (1.0 - f * (5.0 * z * z / r**2 - 1.0)),
                z * (1.0 - f * (5.0 * z * z / r**2 - 3.0)),
            ]
        )
    )
    return C_PI.T @ a_P


def reference_orbit(x0: np.ndarray, t_eval: np.ndarray) -> np.ndarray:
    """Truth [r_I, v_I] at ``t_eval`` by DOP853 (rtol 1e-12) under :func:`reference_gravity`."""

    def rhs(_t: float, x: np.ndarray) -> np.ndarray:
        return np.concatenate([x[3:], reference_gravity(x[:3])])

    sol = solve_ivp(rhs, (t_eval[0], t_eval[-1]), x0, method="DOP853", rtol=1e-12, atol=1e-6, t_eval=t_eval)
    assert sol.success
    return sol.y.T


def qmul(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product in plain floats (the package helper is vectorised but slow per call)."""
    return np.array(
        [
            p[0] * q[0] - p[1] * q[1] - p[2] * q[2] - p[3] * q[3],
            p[0] * q[1] + p[1] * q[0] + p[2] * q[3] - p[3] * q[2],
            p[0] * q[2] - p[1] * q[3] + p[2] * q[0] + p[3] * q[1],
            p[0] * q[3] + p[1] * q[2] - p[2] * q[1] + p[3] * q[0],
        ]
    )


def rotvec_quat(theta: np.ndarray) -> np.ndarray:
    """Quaternions of rotation vectors, shape (..., 3) -> (..., 4), through the package helper."""
    angle = np.linalg.norm(theta, axis=-1)
    axis = np.where(angle[..., None] > 0.0, theta, np.array([1.0, 0.0, 0.0]))
    return quat_from_axis_angle(axis, angle)


def error_rotvec(q_est: np.ndarray, q_true: np.ndarray) -> np.ndarray:
    """Rotation vector dtheta_B with q_true = q_est * dq(dtheta_B), in B (the filter's error convention)."""
    dq = qmul(q_est * np.array([1.0, -1.0, -1.0, -1.0]), q_true)
    if dq[0] < 0.0:
        dq = -dq
    s = np.linalg.norm(dq[1:])
    return dq[1:] * (2.0 * math.atan2(s, dq[0]) / s if s > 0.0 else 2.0)


def chi2_interval(dof: int, probability: float = 0.99) -> tuple[float, float]:
    """Two-sided interval holding a chi-square(dof) variable with the given probability."""
    tail = 0.5 * (1.0 - probability)
    return float(chi2.ppf(tail, dof)), float(chi2.ppf(1.0 - tail, dof))


def mekf_F(omega_B: np.ndarray) -> np.ndarray:
    """Continuous error dynamics of the MEKF, d/dt [dtheta, db] = F [dtheta, db] (Markley & Crassidis ch. 6)."""
    W = np.array([[0.0, -omega_B[2], omega_B[1]], [omega_B[2], 0.0, -omega_B[0]], [-omega_B[1], omega_B[0], 0.0]])
    F = np.zeros((6, 6))
    F[:3, :3] = -W
    F[:3, 3:] = -np.eye(3)
    return F


# ---------------------------------------------------------------------------------------------------
# attitude filter: algebra
# ---------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("omega_B", "dt"),
    [([0.01, -0.02, 0.03], 0.1), ([0.5, 0.2, -1.0], 2.0), ([1e-6, 2e-6, -1e-6], 0.1), ([0.0, 0.0, 0.0], 1.0)],
)
def test_mekf_transition_is_the_matrix_exponential(omega_B: list[float], dt: float) -> None:
    """Phi = expm(F dt) for constant rate; covers the closed form and the small-angle series branch.

    Tolerance 1e-13: both sides are exact, so only rounding (~1e-15 per entry of order 1..dt) remains.
    """
    w = np.array(omega_B)
    np.testing.assert_allclose(navigation.mekf_transition(w, dt), expm(mekf_F(w) * dt), rtol=0.0, atol=1e-13)


def test_mekf_process_noise_matches_van_loan_at_zero_rate() -> None:
    """Q equals the exact integral int Phi G Qc G^T Phi^T (Van Loan's method) when the rate is zero,
    where the closed form is exact; tolerance is rounding level relative to each entry."""
    dt, arw, rrw = 0.7, 3e-5, 3e-7
    F = mekf_F(np.zeros(3))
    Gn = np.diag([-1.0, -1.0, -1.0, 1.0, 1.0, 1.0])
    Qc = np.diag([arw**2] * 3 + [rrw**2] * 3)
    M = np.zeros((12, 12))
    M[:6, :6] = -F
    M[:6, 6:] = Gn @ Qc @ Gn.T
    M[6:, 6:] = F.T
    E = expm(M * dt)
    Phi = E[6:, 6:].T
    Q_ref = Phi @ E[:6, 6:]
    Q = navigation.mekf_process_noise(dt, arw, rrw)
    np.testing.assert_allclose(Q, Q_ref, rtol=1e-9, atol=1e-30)


def test_attitude_propagation_constant_rate_is_exact() -> None:
    """Zero noise, constant true rate, uneven steps: the estimate equals the analytic rotation
    q(t) = q0 * q(axis, |omega| t) (package helpers) to 1e-12 rad, and the covariance equals
    Phi(T) P0 Phi(T)^T with Phi(T) = expm(F T) (semigroup property of the exact Phi).

    1e-12 rad over ~60 steps is ~100x the accumulated rounding of unit-quaternion products.
    """
    bias_B = np.array([1e-3, -2e-3, 5e-4])
    omega_true_B = np.array([0.03, -0.05, 0.08])
    q0_IB = quat_from_axis_angle([0.3, -0.4, 0.5], 1.2)
    filt = navigation.AttitudeFilter(
        q0_IB,
        bias_B,
        sigma_attitude=0.01,
        sigma_bias=1e-4,
        gyro_arw=0.0,
        gyro_rrw=0.0,
        star_tracker_sigma=1e-4,
    )
    P0 = filt.covariance
    rng = np.random.default_rng(1)
    times = np.cumsum(rng.uniform(0.05, 1.5, size=60))
    for t in times:
        filt.propagate(float(t), omega_true_B + bias_B)
    T = float(times[-1])
    q_ref = quat_multiply(q0_IB, quat_from_axis_angle(omega_true_B, np.linalg.norm(omega_true_B) * T))
    assert filt.t == T
    assert float(quat_error_angle(filt.q_IB, q_ref)) < 1e-12
    Phi = expm(mekf_F(omega_true_B) * T)
    np.testing.assert_allclose(filt.covariance, Phi @ P0 @ Phi.T, rtol=1e-10, atol=1e-22)
    np.testing.assert_allclose(filt.omega_B(omega_true_B + bias_B), omega_true_B, rtol=0.0, atol=1e-18)


@pytest.mark.parametrize("offset_deg", [0.01, 5.0, 170.0])
def test_attitude_update_is_independent_of_quaternion_sign(offset_deg: float) -> None:
    """q and -q are the same attitude, so the update must give the same state and covariance (up to
    rounding, 1e-15), including for a large offset where the relative quaternion's scalar is small."""
    q_est = quat_from_axis_angle([0.1, 0.7, -0.2], 0.4)
    q_meas = quat_multiply(q_est, quat_from_axis_angle([1.0, -1.0, 0.5], offset_deg * DEG))
    kwargs = {
        "sigma_attitude": 0.5,
        "sigma_bias": 1e-3,
        "gyro_arw": 1e-5,
        "gyro_rrw": 1e-7,
        "star_tracker_sigma": 10 * ARCSEC,
    }
    a = navigation.AttitudeFilter(q_est, np.zeros(3), **kwargs)
    b = navigation.AttitudeFilter(q_est, np.zeros(3), **kwargs)
    for f in (a, b):
        f.propagate(1.0, [0.01, 0.0, -0.02])
    a.update_attitude(q_meas)
    b.update_attitude(-q_meas)
    assert float(quat_error_angle(a.q_IB, b.q_IB)) < 1e-15
    np.testing.assert_allclose(a.bias_B, b.bias_B, rtol=0.0, atol=1e-18)
    np.testing.assert_allclose(a.covariance, b.covariance, rtol=0.0, atol=1e-18)
    # and the update really moved the estimate towards the measurement (not a no-op)
    assert float(quat_error_angle(a.q_IB, q_meas)) < 0.01 * offset_deg * DEG


# ---------------------------------------------------------------------------------------------------
# attitude filter: closed-loop convergence and consistency
# ---------------------------------------------------------------------------------------------------


def test_mekf_converges_and_is_consistent() -> None:
    """Truth: omega_B(t) = w0 + a sin(2 pi t / 300 s) (axis changing in time), quaternion integrated
    with 5 midpoint-exponential sub-steps per 0.1 s (error ~1e-13 rad per step). Gyro at 10 Hz (MEMS
    class): ARW 3e-5 rad/sqrt(s), RRW 3e-7 rad/s^1.5, bias ~0.1 deg/s; each reading is the exact
    discretisation of the continuous model for an integrating gyro (angle increment / dt: mean true
    rate + mean bias + ARW), with the correlated pair (int (b - b_k) dt, b_{k+1} - b_k) drawn from its
    exact covariance. Star tracker at 1 Hz, 10 arcsec per axis in B. Initial estimate 20 deg off,
    bias estimate zero.

    Expected steady state: the single-axis discrete Riccati equation (scipy) at zero rate with the
    exact 1-s discretisation; per axis this gives sigma_theta (before an update) and sigma_b. Body
    rotation mixes axes but the noises are isotropic, so the 3-D level is sqrt(3) times that.

    Checks, all after T_CONV = 60 s. Reason for 60 s: the fix at t = 0 removes the 20-deg error at
    once (it is a full-weight measurement of the error); the bias is then estimated from the attitude
    drift between fixes, with sigma ~ sigma_st sqrt(12/N^3) after N fixes, which reaches its
    steady-state level (~3e-6 rad/s per axis) after ~15 fixes; 60 s is four times that.
    - every 10-Hz sample has |dtheta| < 3 x the steady-state level (per-sample false alarm for a
      3-D Gaussian P(chi2_3 > 27) = 6e-6);
    - the bias error norm at every sample < 3 x its steady-state level, and at the end < 1 % of the
      initial bias error (3 x steady state is ~0.7 % of it);
    - >= 99 % of samples of each error component inside the filter's own 3-sigma (expected 99.73 %);
    - NEES on samples every 100 s from 300 s: the error is correlated over a few s (attitude) and
      ~ sqrt(sigma_st sqrt(12) / RRW) ~ 25 s (bias), so 100-s samples are practically independent
      (NEES correlation ~ rho^2 < 1e-3); M*mean(NEES) ~ chi2(6M), two-sided 99 %.
    """
    rng = np.random.default_rng(20241215)
    dt, n_sub, t_end = 0.1, 5, 3600.0
    arw, rrw, sigma_st = 3e-5, 3e-7, 10 * ARCSEC
    w0 = np.array([0.5, -0.3, 0.2]) * DEG
    amp = np.array([0.3, 0.4, -0.2]) * DEG
    Om = 2.0 * math.pi / 300.0
    n = round(t_end / dt)
    t = dt * np.arange(n + 1)

    # truth attitude
    h = dt / n_sub
    t_mid = (np.arange(n * n_sub) + 0.5) * h
    dq_sub = rotvec_quat((w0 + amp * np.sin(Om * t_mid)[:, None]) * h)
    q_true = np.empty((n + 1, 4))
    q = quat_from_axis_angle([0.2, 0.5, -0.3], 2.0)
    q_true[0] = q
    for k in range(n):
        for j in range(n_sub):
            q = qmul(q, dq_sub[k * n_sub + j])
        q = q / np.linalg.norm(q)
        q_true[k + 1] = q

    # gyro readings over [t_k, t_k+1]
    mean_rate = w0 + amp * ((np.cos(Om * t[:-1]) - np.cos(Om * t[1:])) / (Om * dt))[:, None]
    cov_bias_pair = rrw**2 * np.array([[dt**3 / 3.0, dt**2 / 2.0], [dt**2 / 2.0, dt]])
    pair = rng.multivariate_normal(np.zeros(2), cov_bias_pair, size=(n, 3))  # (n, axis, [int, step])
    bias_true = np.empty((n + 1, 3))
    bias_true[0] = np.array([0.1, -0.07, 0.05]) * DEG
    bias_true[1:] = bias_true[0] + np.cumsum(pair[:, :, 1], axis=0)
    omega_meas = mean_rate + bias_true[:-1] + pair[:, :, 0] / dt + arw / math.sqrt(dt) * rng.standard_normal((n, 3))
    st_noise = rotvec_quat(sigma_st * rng.standard_normal((n + 1, 3)))

    filt = navigation.AttitudeFilter(
        quat_multiply(q_true[0], quat_from_axis_angle([1.0, 1.0, -1.0], 20.0 * DEG)),
        np.zeros(3),
        sigma_attitude=20.0 * DEG,
        sigma_bias=0.2 * DEG,
        gyro_arw=arw,
        gyro_rrw=rrw,
        star_tracker_sigma=sigma_st,
    )
    steps_per_fix = round(1.0 / dt)
    err = np.empty((n + 1, 6))
    sig = np.empty((n + 1, 6))
    nees_at: dict[int, float] = {}
    for k in range(n + 1):
        if k > 0:
            filt.propagate(float(t[k]), omega_meas[k - 1])
        if k % steps_per_fix == 0:
            filt.update_attitude(qmul(q_true[k], st_noise[k]))
        e = np.concatenate([error_rotvec(filt.q_IB, q_true[k]), bias_true[k] - filt.bias_B])
        P = filt.covariance
        err[k] = e
        sig[k] = np.sqrt(np.diag(P))
        if t[k] >= 300.0 and k % round(100.0 / dt) == 0:
            nees_at[k] = float(e @ np.linalg.solve(P, e))

    # steady state, single axis, zero rate, exact discretisation over T = 1 s
    T = 1.0
    Phi1 = np.array([[1.0, -T], [0.0, 1.0]])
    Q1 = np.array([[arw**2 * T + rrw**2 * T**3 / 3.0, -(rrw**2) * T**2 / 2.0], [-(rrw**2) * T**2 / 2.0, rrw**2 * T]])
    H1 = np.array([[1.0, 0.0]])
    P_prior = solve_discrete_are(Phi1.T, H1.T, Q1, np.array([[sigma_st**2]]))
    level_theta = math.sqrt(3.0 * P_prior[0, 0])
    level_bias = math.sqrt(3.0 * P_prior[1, 1])

    after = t >= 60.0
    att_norm = np.linalg.norm(err[:, :3], axis=1)
    bias_norm = np.linalg.norm(err[:, 3:], axis=1)
    assert att_norm[0] < 1e-3  # the fix at t = 0 already removed the 20-deg initial error
    assert np.max(att_norm[after]) < 3.0 * level_theta, (np.max(att_norm[after]), level_theta)
    assert np.max(bias_norm[after]) < 3.0 * level_bias, (np.max(bias_norm[after]), level_bias)
    # converged to the true bias: 3 x steady state (~1.6e-5 rad/s) is < 1 % of the initial error
    assert bias_norm[-1] < 0.01 * np.linalg.norm(bias_true[0])
    inside = np.mean(np.abs(err[after]) <= 3.0 * sig[after], axis=0)
    assert np.all(inside >= 0.99), inside

    nees = np.array(list(nees_at.values()))
    lo, hi = chi2_interval(6 * nees.size)
    assert lo < nees.sum() < hi, (nees.mean(), lo / nees.size, hi / nees.size)


# ---------------------------------------------------------------------------------------------------
# orbit filter
# ---------------------------------------------------------------------------------------------------


def test_gravity_gradient_matches_finite_differences_of_reference() -> None:
    """Gradient (J2, tilted pole) against central differences of the test's own gravity model.

    Step 30 m: truncation ~ 10 (30 m / 7000 km)^2 ~ 2e-10 relative; rounding ~ 2e-16 |a| / 30 m ~
    6e-17 1/s^2 ~ 4e-11 of |G|. Tolerance 3e-9 of |G|, far below the J2 part (~1e-3 |G|), so a wrong
    J2 term fails it.
    """
    pole = np.array([0.1, -0.2, 0.97])
    pole /= np.linalg.norm(pole)
    r = np.array([4.1e6, -3.2e6, 4.5e6])
    step = 30.0
    G_fd = np.column_stack(
        [(reference_gravity(r + step * e, pole) - reference_gravity(r - step * e, pole)) / (2 * step) for e in _E3]
    )
    G = navigation.gravity_gradient(r, MU_EARTH, J2_EARTH, R_EARTH, pole)
    np.testing.assert_allclose(G, G_fd, rtol=0.0, atol=3e-9 * np.abs(G).max())
    np.testing.assert_allclose(
        navigation.gravity_acceleration(r, MU_EARTH, J2_EARTH, R_EARTH, pole), reference_gravity(r, pole), rtol=1e-13
    )


def test_orbit_propagation_matches_reference_orbit() -> None:
    """Noise-free propagation over 2 h in 60-s calls against DOP853 (rtol 1e-12, ~1e-5 m over 2 h).

    A-priori, RK4's local error in LEO is ~ r (n h)^5 / 120 (n the mean motion), ~1e-5 m at h = 10 s,
    and the along-track error grows over the 720 steps to O(1 cm). So instead of a fixed tolerance at
    h = 10 s the test checks (a) fourth order: the maximum position error at 10-s sub-steps is
    16 +- 25 % times that at 5-s sub-steps (a wrong Runge-Kutta stage drops the order); (b) at 2.5-s
    sub-steps, whose expected error is 1 cm / 256 ~ 4e-5 m, position within 1 mm and velocity within
    1e-6 m/s (leaving room for the reference's own ~1e-5 m).
    """
    r0 = np.array([7.0e6, 0.0, 0.0])
    v_circ = math.sqrt(MU_EARTH / 7.0e6)
    v0 = v_circ * np.array([0.0, math.cos(51.6 * DEG), math.sin(51.6 * DEG)])
    t = np.arange(0.0, 7200.0 + 1.0, 60.0)
    truth = reference_orbit(np.concatenate([r0, v0]), t)

    def max_errors(max_step: float, j2: float = J2_EARTH) -> tuple[float, float]:
        filt = navigation.OrbitFilter(
            r0,
            v0,
            sigma_r=1.0,
            sigma_v=0.01,
            mu=MU_EARTH,
            j2=j2,
            radius=R_EARTH,
            gps_sigma_r=5.0,
            gps_sigma_v=0.05,
            max_step=max_step,
        )
        err_r, err_v = 0.0, 0.0
        for k in range(1, t.size):
            filt.propagate(float(t[k]))
            err_r = max(err_r, float(np.linalg.norm(filt.r_I - truth[k, :3])))
            err_v = max(err_v, float(np.linalg.norm(filt.v_I - truth[k, 3:])))
        return err_r, err_v

    e10, e5, (e25, ev25) = max_errors(10.0)[0], max_errors(5.0)[0], max_errors(2.5)
    assert 12.0 < e10 / e5 < 20.0, (e10, e5)
    assert e25 < 1e-3
    assert ev25 < 1e-6
    # J2 matters here: without it the same propagation is km off, so the checks above see J2.
    assert max_errors(2.5, j2=0.0)[0] > 1e3


def test_orbit_covariance_propagation_matches_reference_transition() -> None:
    """Zero-noise covariance propagation over 20 min equals Phi P0 Phi^T, Phi from central differences
    of the DOP853 reference orbit (steps 100 m and 0.1 m/s: nonlinearity ~ (100 m / 7000 km)^2 ~ 2e-10,
    integration error ~1e-5 m / 200 m ~ 5e-8, both negligible).

    The filter's Phi uses the gravity gradient at each sub-step's mid-position, a second-order scheme
    in the sub-step h. Checks, on the correlation-normalised difference D (P - P_ref) D,
    D = diag(P_ref)^-1/2: second order (error at h = 10 s over error at h = 5 s in 4 +- 25 %), and at
    h = 2.5 s below 1e-4, the level below which a covariance error cannot affect consistency tests.
    Leaving out the J2 part of the gradient gives ~4e-3 and a Phi without the gradient ~1, so
    both would fail.
    """
    r0 = np.array([7.0e6, 0.0, 0.0])
    v0 = math.sqrt(MU_EARTH / 7.0e6) * np.array([0.0, math.cos(51.6 * DEG), math.sin(51.6 * DEG)])
    x0 = np.concatenate([r0, v0])
    t_end = 1200.0
    steps = np.array([100.0, 100.0, 100.0, 0.1, 0.1, 0.1])
    columns = []
    for i in range(6):
        dx = np.zeros(6)
        dx[i] = steps[i]
        plus = reference_orbit(x0 + dx, np.array([0.0, t_end]))[-1]
        minus = reference_orbit(x0 - dx, np.array([0.0, t_end]))[-1]
        columns.append((plus - minus) / (2.0 * steps[i]))
    Phi_ref = np.column_stack(columns)
    sigma_r0, sigma_v0 = 10.0, 0.1
    P0 = np.diag([sigma_r0**2] * 3 + [sigma_v0**2] * 3)
    P_ref = Phi_ref @ P0 @ Phi_ref.T
    D = 1.0 / np.sqrt(np.diag(P_ref))

    def normalised_error(max_step: float) -> float:
        filt = navigation.OrbitFilter(
            r0, v0, sigma_r=sigma_r0, sigma_v=sigma_v0, mu=MU_EARTH, j2=J2_EARTH, radius=R_EARTH,
            gps_sigma_r=5.0, gps_sigma_v=0.05, max_step=max_step,
        )  # fmt: skip
        for t in np.arange(60.0, t_end + 1.0, 60.0):
            filt.propagate(float(t))
        return float(np.abs(D[:, None] * (filt.covariance - P_ref) * D[None, :]).max())

    e10, e5, e25 = normalised_error(10.0), normalised_error(5.0), normalised_error(2.5)
    assert 3.0 < e10 / e5 < 5.0, (e10, e5)
    assert e25 < 1e-4, e25


def test_orbit_process_noise_is_white_noise_acceleration() -> None:
    """From zero covariance, one short sub-step gives P = Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]] with
    q = VRW^2 + PSD (the brief's discretisation). Gravity is made negligible (mu tiny) so Phi = I + F dt
    with F dt ~ 1e-20; tolerance 1e-12 relative."""
    vrw, psd, dt = 2e-3, 3e-6, 4.0
    filt = navigation.OrbitFilter(
        [7e6, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        sigma_r=0.0,
        sigma_v=0.0,
        mu=1e-6,
        accel_vrw=vrw,
        unmodelled_psd=psd,
        gps_sigma_r=5.0,
        gps_sigma_v=0.05,
    )
    filt.propagate(dt, [1e-3, 0.0, 0.0])
    q = vrw**2 + psd
    Q_ref = q * np.block([[dt**3 / 3 * np.eye(3), dt**2 / 2 * np.eye(3)], [dt**2 / 2 * np.eye(3), dt * np.eye(3)]])
    np.testing.assert_allclose(filt.covariance, Q_ref, rtol=1e-12, atol=0.0)
    # the held specific force moved the state as 1/2 a t^2 (mu negligible)
    np.testing.assert_allclose(filt.r_I, [7e6 + 0.5e-3 * dt**2, dt, 0.0], rtol=0.0, atol=1e-9)


def test_orbit_ekf_is_consistent_on_a_j2_orbit() -> None:
    """NEES and NIS of the orbit EKF on a LEO truth orbit (7000 km, i = 51.6 deg, e ~ 0) integrated by
    DOP853 (rtol 1e-12) under point-mass + J2 gravity written in this file.

    1.5 orbits (8750 s). Accelerometer at 10 Hz reads the true specific force (zero: no drag in the
    truth) plus white noise sigma_a = 1e-3 m/s^2 per sample, so VRW = sigma_a sqrt(0.1 s); the filter
    is given that VRW and no unmodelled acceleration (the truth has none). GPS at 1 Hz, 5 m and
    0.05 m/s per axis. The initial error is drawn from the initial covariance, so the filter is
    consistent from t = 0.

    Statistics: one long run, time averages (the test has time for one run at 10 Hz, not a Monte
    Carlo ensemble).
    - NIS: for a consistent filter the innovation sequence is white, so the K = 8750 NIS values are
      independent and their sum is chi2(6K); two-sided 99 % (the mean must lie within ~6 +- 0.095).
    - NEES: the estimation error is correlated in time (the filter averages GPS over its memory,
      ~ 5 m / 0.05 m/s = 100 s), so consecutive NEES values are not independent and their sum over
      every step is not chi2(6M) (the interval would be far too narrow). Samples every 300 s from
      300 s on (M = 29, 174 dof) are used instead: at 3 memory lengths the error correlation rho is
      ~0.1 at most and the correlation of the NEES values is rho^2 ~ 0.01, so the sum is chi2(6M) to
      within a negligible inflation of its variance. Two-sided 99 %.
    """
    rng = np.random.default_rng(7)
    dt, t_end = 0.1, 8750.0
    sigma_a, sig_r, sig_v = 1e-3, 5.0, 0.05
    n = round(t_end / dt)
    t = dt * np.arange(n + 1)
    r0 = np.array([7.0e6, 0.0, 0.0])
    v0 = math.sqrt(MU_EARTH / 7.0e6) * np.array([0.0, math.cos(51.6 * DEG), math.sin(51.6 * DEG)])
    truth = reference_orbit(np.concatenate([r0, v0]), t)

    sigma_r0, sigma_v0 = 20.0, 0.2
    x0 = truth[0] + np.concatenate([sigma_r0 * rng.standard_normal(3), sigma_v0 * rng.standard_normal(3)])
    filt = navigation.OrbitFilter(
        x0[:3],
        x0[3:],
        sigma_r=sigma_r0,
        sigma_v=sigma_v0,
        mu=MU_EARTH,
        j2=J2_EARTH,
        radius=R_EARTH,
        accel_vrw=sigma_a * math.sqrt(dt),
        unmodelled_psd=0.0,
        gps_sigma_r=sig_r,
        gps_sigma_v=sig_v,
    )
    accel = sigma_a * rng.standard_normal((n, 3))
    gps = truth + np.concatenate(
        [sig_r * rng.standard_normal((n + 1, 3)), sig_v * rng.standard_normal((n + 1, 3))], axis=1
    )
    steps_per_fix = round(1.0 / dt)
    nees_every = round(300.0 / dt)
    nis, nees = [], []
    for k in range(1, n + 1):
        filt.propagate(float(t[k]), accel[k - 1])
        if k % steps_per_fix == 0:
            filt.update_gps(gps[k, :3], gps[k, 3:])
            nu, S = filt.last_innovation, filt.last_innovation_covariance
            nis.append(float(nu @ np.linalg.solve(S, nu)))
        if t[k] >= 300.0 and (k - round(300.0 / dt)) % nees_every == 0:
            e = truth[k] - np.concatenate([filt.r_I, filt.v_I])
            nees.append(float(e @ np.linalg.solve(filt.covariance, e)))

    nis_arr, nees_arr = np.array(nis), np.array(nees)
    lo, hi = chi2_interval(6 * nis_arr.size)
    assert lo < nis_arr.sum() < hi, (nis_arr.mean(), lo / nis_arr.size, hi / nis_arr.size)
    lo, hi = chi2_interval(6 * nees_arr.size)
    assert lo < nees_arr.sum() < hi, (nees_arr.mean(), lo / nees_arr.size, hi / nees_arr.size)
