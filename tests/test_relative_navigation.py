"""Tests of the relative-navigation EKF (ggncs_mb.avionics.relative_navigation), standalone and in
the closed loop of a two-spacecraft scenario.

References:
- The LVLH frame L and its rate: built here from the definition (z = -r/|r|, y = -h/|h|, x = y x z)
  and differentiated numerically along orbits integrated by scipy's solve_ivp with the textbook J2
  acceleration (Vallado, Fundamentals of Astrodynamics, 4th ed., eq. 8-30), written here.
- Consistency: with e = x_est - x_true and the filter's covariance P, NEES = e^T P^-1 e of a
  consistent filter is chi-square with 6 degrees of freedom; M independent runs (seeds) give
  M * mean(NEES) ~ chi-square(6 M) (Bar-Shalom, Li, Kirubarajan 2001, sec. 5.4.2). One instant per
  run (the samples of one run are correlated), two-sided 99 % interval of scipy.stats.chi2: a
  consistent filter fails a test with probability 1 %; the runs are seeded, so the outcome is
  repeatable.
- Truth: the standalone tests propagate the target's orbit and the chaser's (point-mass gravity, the
  chaser with a known thrust) with solve_ivp (DOP853, rtol 1e-12); the chaser's orbit is integrated
  as r_t + dr so that the relative state keeps its digits. The closed-loop tests take the truth the
  run records (position_I, velocity_I of both spacecraft) and turn it into L here.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation
from scipy.stats import chi2

from ggncs_mb.avionics.ports import TargetTruth, Truth
from ggncs_mb.avionics.relative_navigation import (
    GravityModel,
    RangeBearingGeometry,
    RelativeNavigationFilter,
    relative_state_L,
)
from ggncs_mb.avionics.sensors import RelativeGps, RelativeRangeBearing
from ggncs_mb.avionics.streams import block_stream

CONFIDENCE = 0.99
MU = 3.986004418e14
J2 = 1.08262668e-3
R_E = 6378137.0


def _accel(r: np.ndarray, j2: float = 0.0) -> np.ndarray:
    """Point mass plus J2 about z (Vallado eq. 8-30)."""
    x, y, z = r
    rn = math.sqrt(x * x + y * y + z * z)
    a = -MU * r / rn**3
    if j2:
        k = -1.5 * j2 * MU * R_E**2 / rn**5
        f = 5.0 * z * z / (rn * rn)
        a = a + k * np.array([x * (1.0 - f), y * (1.0 - f), z * (3.0 - f)])
    return a


def _lvlh(r: np.ndarray, v: np.ndarray) -> np.ndarray:
    z = -r / np.linalg.norm(r)
    h = np.cross(r, v)
    y = -h / np.linalg.norm(h)
    return np.array([np.cross(y, z), y, z])


def _omega_L(r: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """L's rate from its definition: y = -h/|h| turns with dh/dt = r x a, the radius with v."""
    C = _lvlh(r, v)
    h = np.cross(r, v)
    return np.array([0.0, -np.linalg.norm(h) / (r @ r), np.linalg.norm(r) * (a @ C[1]) / np.linalg.norm(h)])


def _true_relative(r_c, v_c, r_t, v_t, j2: float = 0.0) -> np.ndarray:
    C = _lvlh(r_t, v_t)
    w = _omega_L(r_t, v_t, _accel(r_t, j2))
    rho = C @ (r_c - r_t)
    return np.concatenate([rho, C @ (v_c - v_t) - np.cross(w, rho)])


def _target_orbit() -> tuple[np.ndarray, np.ndarray]:
    """7000 km, inclination 51.6 deg, argument of latitude 50 deg (J2 pulls out of the plane there),
    0.05 % faster than circular."""
    i, u = math.radians(51.6), math.radians(50.0)
    speed = 1.0005 * math.sqrt(MU / 7000e3)
    r = 7000e3 * np.array([math.cos(u), math.sin(u) * math.cos(i), math.sin(u) * math.sin(i)])
    v = speed * np.array([-math.sin(u), math.cos(u) * math.cos(i), math.cos(u) * math.sin(i)])
    return r, v


def _propagate_pair(x0: np.ndarray, t_span: tuple[float, float], t_eval: np.ndarray, force_I: np.ndarray,
                    j2: float = 0.0) -> np.ndarray:
    """[r_t, v_t, dr, dv] (the chaser is r_t + dr) under gravity, the chaser with ``force_I``."""
    def rhs(_t, x):
        r_t, v_t, dr, dv = x[:3], x[3:6], x[6:9], x[9:]
        a_t = _accel(r_t, j2)
        return np.concatenate([v_t, a_t, dv, _accel(r_t + dr, j2) - a_t + force_I])

    sol = solve_ivp(rhs, t_span, x0, method="DOP853", rtol=1e-12, atol=1e-10, t_eval=t_eval)
    return sol.y.T


def test_lvlh_rate_of_the_relative_state_against_a_finite_difference():
    """rhodot_L of relative_state_L is d(rho_L)/dt: against a central difference (h = 0.5 s,
    truncation h^2/6 |d3 rho/dt3| ~ n^3 rho h^2 / 6 < 1e-7 m/s at 1 km) of C_LI(t) (r_c - r_t) along
    J2 orbits. Without its J2 out-of-plane term the rate would be off by ~r a_J2,h / |h| rho ~ 1e-3
    m/s; the tolerance 1e-6 m/s is the integration's (rtol 1e-12 on a 1 km relative state)."""
    r_t, v_t = _target_orbit()
    dr0 = _lvlh(r_t, v_t).T @ np.array([-1000.0, 40.0, 60.0])
    dv0 = np.array([0.05, -0.1, 0.02])
    h = 0.5
    states = _propagate_pair(np.concatenate([r_t, v_t, dr0, dv0]), (0.0, 2 * h), np.array([0.0, h, 2 * h]),
                             np.zeros(3), J2)
    rho = [_lvlh(s[:3], s[3:6]) @ s[6:9] for s in states]
    rate = (rho[2] - rho[0]) / (2 * h)
    s = states[1]
    gravity = GravityModel(MU, J2, R_E)
    rho_L, rhodot_L, C_LI, _ = relative_state_L(s[:3] + s[6:9], s[3:6] + s[9:], s[:3], s[3:6], gravity)
    np.testing.assert_allclose(rho_L, rho[1], atol=1e-6)
    np.testing.assert_allclose(rhodot_L, rate, atol=1e-6)
    np.testing.assert_allclose(C_LI, _lvlh(s[:3], s[3:6]), atol=1e-15)


def test_range_bearing_jacobian_against_central_differences():
    """The analytic H of the range/bearing/range-rate prediction against central differences of the
    prediction (steps 1e-3 m, 1e-6 m/s: truncation ~ step^2 |h''| far below 1e-6 of each entry)."""
    r_t, v_t = _target_orbit()
    geometry = RangeBearingGeometry(Rotation.from_rotvec([0.1, -0.3, 0.2]).as_matrix(), np.array([0.5, -0.2, 1.0]),
                                    True)
    C_IB = Rotation.from_rotvec([0.4, 1.0, -0.5]).as_matrix()
    omega_B = np.array([0.01, -0.02, 0.005])
    x0 = np.array([-900.0, 30.0, 80.0, 0.2, -0.05, 0.1])

    def prediction(x):
        f = RelativeNavigationFilter(x[:3], x[3:], r_t, v_t, gravity=GravityModel(MU))
        return f.range_bearing_prediction(geometry, C_IB, omega_B)

    _, H = prediction(x0)
    steps = np.array([1e-3] * 3 + [1e-6] * 3)
    numeric = np.empty_like(H)
    for j in range(6):
        dx = np.zeros(6)
        dx[j] = steps[j]
        numeric[:, j] = (prediction(x0 + dx)[0] - prediction(x0 - dx)[0]) / (2 * steps[j])
    np.testing.assert_allclose(H, numeric, rtol=1e-6, atol=1e-12)


def _nees_bounds(runs: int) -> tuple[float, float]:
    tail = (1.0 - CONFIDENCE) / 2.0
    low, high = chi2.ppf([tail, 1.0 - tail], 6 * runs) / runs
    return float(low), float(high)


THRUST_I = np.array([2e-5, -3e-5, 1e-5])  # m/s^2, on from 60 s to 120 s, known to the filter
DURATION = 240


def _standalone_truth() -> tuple[np.ndarray, np.ndarray]:
    """Times 0..DURATION s and the [r_t, v_t, dr, dv] there: the chaser 1 km behind the target on
    V-bar, 50 m below and 20 m across, drifting; thrusting over [60, 120) s."""
    r_t, v_t = _target_orbit()
    C = _lvlh(r_t, v_t)
    dr = C.T @ np.array([-1000.0, 20.0, 50.0])
    dv = C.T @ np.array([0.3, 0.01, -0.02]) + np.cross(np.cross(r_t, v_t) / (r_t @ r_t), dr)
    x = np.concatenate([r_t, v_t, dr, dv])
    times = np.arange(DURATION + 1, dtype=float)
    out = [x]
    for start, end, force in ((0, 60, np.zeros(3)), (60, 120, THRUST_I), (120, DURATION, np.zeros(3))):
        seg = _propagate_pair(out[-1], (start, end), times[start:end + 1], force)
        out += list(seg[1:])
    return times, np.array(out)


@pytest.fixture(scope="module")
def standalone_truth():
    return _standalone_truth()


def _standalone_run(seed: int, truth: tuple[np.ndarray, np.ndarray], use_gps: bool, use_rb: bool,
                    range_rate: bool) -> float:
    times, states = truth
    rng0 = block_stream(seed, "test/initial")
    x_true0 = _true_relative(states[0, :3] + states[0, 6:9], states[0, 3:6] + states[0, 9:], states[0, :3],
                             states[0, 3:6])
    sigma0 = np.array([2.0] * 3 + [0.02] * 3)
    x0 = x_true0 + sigma0 * rng0.standard_normal(6)
    f = RelativeNavigationFilter(x0[:3], x0[3:], states[0, :3], states[0, 3:6], gravity=GravityModel(MU),
                                 covariance=np.diag(sigma0**2), acceleration_psd=0.0, max_step=10.0)
    # sensors with their own streams, as in a scenario
    gps = RelativeGps(block_stream(seed, "chaser/sensors/rgps"), target="tgt", position_noise=0.02,
                      velocity_noise=2e-4)
    gps_R = np.diag([0.02**2] * 3 + [2e-4**2] * 3)
    position_B = np.array([0.5, 0.0, 1.0])
    los0 = -(states[DURATION // 2, 6:9])  # boresight at the target at mid-run; attitude held in I
    z = los0 / np.linalg.norm(los0)
    x_axis = np.cross([0.0, 0.0, 1.0], z)
    x_axis /= np.linalg.norm(x_axis)
    C_IB = np.column_stack([x_axis, np.cross(z, x_axis), z])
    rb = RelativeRangeBearing(block_stream(seed, "chaser/sensors/rb"), target="tgt", position_B=position_B,
                              range_noise=0.05, range_noise_fraction=1e-4, angle_noise=math.radians(0.01),
                              fov_half_angle=math.radians(40.0), range_rate=range_rate, range_rate_noise=1e-3)
    geometry = RangeBearingGeometry(np.eye(3), position_B, range_rate, 0.05, 1e-4, math.radians(0.01), 1e-3)
    q_xyzw = Rotation.from_matrix(C_IB).as_quat()
    q_IB = np.array([q_xyzw[3], *q_xyzw[:3]])
    for k in range(1, len(times)):
        t = times[k]
        force = THRUST_I if 60 <= times[k - 1] < 120 else None
        f.propagate(t, force)
        s = states[k]
        target = TargetTruth(s[:3], s[3:6], np.array([1.0, 0, 0, 0]), np.eye(3), np.zeros(3))
        truth = Truth(t, s[:3] + s[6:9], s[3:6] + s[9:], q_IB, C_IB, np.zeros(3), targets={"tgt": target})
        if use_gps:
            f.update_relative_gps(gps.measure(truth).value, gps_R)
        if use_rb:
            m = rb.measure(truth)
            assert m.valid
            f.update_range_bearing(m.value, geometry, C_IB, np.zeros(3))
    s = states[-1]
    e = np.concatenate([f.rho_L, f.rhodot_L]) - _true_relative(s[:3] + s[6:9], s[3:6] + s[9:], s[:3], s[3:6])
    return float(e @ np.linalg.solve(f.covariance, e))


@pytest.mark.parametrize("use_gps, use_rb, range_rate", [(True, False, False), (False, True, True),
                                                         (False, True, False), (True, True, True)],
                         ids=["relative_gps", "range_bearing_rate", "range_bearing", "both"])
def test_standalone_filter_nees_against_two_integrated_orbits(standalone_truth, use_gps, use_rb, range_rate):
    """40 seeded runs of 240 s at 1 Hz, 1 km behind the target, a known thrust over [60, 120) s; the
    filter starts from the truth plus a draw of its initial covariance (2 m, 2 cm/s) and models
    exactly what the truth has (point mass, the thrust: no process noise). The NEES at 240 s,
    averaged, lies in the two-sided 99 % chi-square interval. Sensors: relative GPS (2 cm, 0.2 mm/s),
    range/bearing (5 cm + 1e-4 of the range, 0.01 deg, with/without range rate of 1 mm/s)."""
    runs = 40
    nees = [_standalone_run(seed, standalone_truth, use_gps, use_rb, range_rate) for seed in range(runs)]
    low, high = _nees_bounds(runs)
    assert low < np.mean(nees) < high, (np.mean(nees), low, high)


def test_the_estimate_turns_invalid_when_the_sensor_is_silent():
    """FilteredRelativeNavigation: valid while a fix was fused within stale_after_s, invalid after
    (the filter coasts on its dynamics), valid again at the next fix."""
    from ggncs_mb.avionics.ports import Measurement
    from ggncs_mb.avionics.relative_navigation import FilteredRelativeNavigation

    r_t, v_t = _target_orbit()
    r_c, v_c = r_t + _lvlh(r_t, v_t).T @ np.array([-1000.0, 0.0, 0.0]), v_t.copy()
    gravity = GravityModel(MU)

    def make(rho, rhodot, rt, vt, t):
        return RelativeNavigationFilter(rho, rhodot, rt, vt, gravity=gravity, t0=t)

    nav = FilteredRelativeNavigation("tgt", gravity, make, relative_gps="rgps", gps_R=np.eye(6) * 1e-4,
                                     stale_after_s=30.0)
    fix = Measurement(0.0, np.concatenate([r_t - r_c, v_t - v_c]))
    assert nav.update(0.0, {"rgps": [fix]}, r_c, v_c).valid
    assert nav.update(30.0, {}, *_two_body(r_c, v_c, 30.0)).valid
    assert not nav.update(31.0, {}, *_two_body(r_c, v_c, 31.0)).valid
    r1, v1 = _two_body(r_c, v_c, 32.0)
    rt1, vt1 = _two_body(r_t, v_t, 32.0)
    state = nav.update(32.0, {"rgps": [Measurement(32.0, np.concatenate([rt1 - r1, vt1 - v1]))]}, r1, v1)
    assert state.valid and state.t == 32.0


def _two_body(r, v, t):
    sol = solve_ivp(lambda _t, x: np.concatenate([x[3:], _accel(x[:3])]), (0.0, t), np.concatenate([r, v]),
                    method="DOP853", rtol=1e-12, atol=1e-6)
    return sol.y[:3, -1], sol.y[3:, -1]
