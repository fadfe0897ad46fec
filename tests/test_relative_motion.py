"""frames/relative.py: the chief's LVLH frame, curvilinear coordinates, range and the relative
orbital elements, each against a reference built another way:

- positions: frames written down by hand for a chief on the x axis of an equatorial orbit (L's
  axes are then y_I, -z_I, -x_I by the definition z_L = -r/|r|, y_L = -h/|h|), and a deputy placed
  at known spherical angles about it;
- rates: central finite differences of the positions along two Kepler orbits (the rates in the
  code are analytic: a different computation of the same quantity);
- relative orbital elements: D'Amico's definitions evaluated on the classical elements the
  states were made from (the code works from the state vectors: eccentricity vector, node, mean
  anomaly, never from those elements).
"""

import numpy as np
import pytest

from ggncs_mb.frames.kepler import kepler_to_cartesian, mean_to_true_anomaly, true_to_mean_anomaly
from ggncs_mb.frames.relative import (
    curvilinear_state_L,
    range_and_rate,
    relative_orbital_elements,
    relative_state_L,
)

MU = 3.986004415e14
A = 7.0e6
N = np.sqrt(MU / A**3)
R_C = np.array([A, 0.0, 0.0])
V_C = np.array([0.0, A * N, 0.0])  # circular, equatorial, angular momentum along +z_I


@pytest.mark.parametrize(("offset_I", "expected_L"), [
    ([0.0, 10.0, 0.0], [10.0, 0.0, 0.0]),    # ahead along the velocity: +x_L
    ([5.0, 0.0, 0.0], [0.0, 0.0, -5.0]),     # above (radially out): -z_L
    ([0.0, 0.0, 3.0], [0.0, -3.0, 0.0]),     # along the orbit normal: -y_L
    ([1.0, 2.0, 3.0], [2.0, -3.0, -1.0]),
])
def test_lvlh_position_of_a_hand_built_geometry(offset_I, expected_L):
    rho_L, _ = relative_state_L(R_C, V_C, R_C + np.array(offset_I), V_C)
    np.testing.assert_allclose(rho_L, expected_L, atol=1e-9)


def test_a_deputy_turning_with_the_frame_has_no_relative_velocity():
    """A point fixed in the chief's rotating frame (v = omega x r, omega = n z_I) is at rest in L:
    the rate in L is taken in the rotating frame, not the inertial one."""
    r_d = R_C + np.array([120.0, -300.0, 45.0])
    v_d = np.cross([0.0, 0.0, N], r_d)
    _, rho_dot_L = relative_state_L(R_C, V_C, r_d, v_d)
    np.testing.assert_allclose(rho_dot_L, 0.0, atol=1e-12)


def test_curvilinear_coordinates_of_a_deputy_at_known_angles():
    """A deputy at radius R, in-plane angle theta ahead and out-of-plane angle phi toward the orbit
    normal: along-track arc A theta, cross-track arc A phi, radial difference R - A, in L's axes and
    senses [s, -c, -dr]."""
    R, theta, phi = A + 250.0, 3e-4, -2e-4
    r_d = R * np.array([np.cos(phi) * np.cos(theta), np.cos(phi) * np.sin(theta), np.sin(phi)])
    q_L, _ = curvilinear_state_L(R_C, V_C, r_d, V_C)
    np.testing.assert_allclose(q_L, [A * theta, -A * phi, -(R - A)], rtol=1e-12, atol=1e-9)
    # the rectilinear coordinates differ from these at second order in |rho| / A
    rho_L, _ = relative_state_L(R_C, V_C, r_d, V_C)
    assert np.max(np.abs(q_L - rho_L)) < 2 * np.sum(rho_L**2) / A
    assert np.max(np.abs(q_L - rho_L)) > 0.1 * np.sum(rho_L**2) / A  # and do differ (not the same formula)


def _kepler_track(elements, t):
    """States along a two-body orbit: the mean anomaly advanced at the mean motion."""
    a, e, i, raan, argp, nu0 = elements
    M = true_to_mean_anomaly(nu0, e) + np.sqrt(MU / a**3) * t
    nu = mean_to_true_anomaly(M, e)
    return kepler_to_cartesian([np.full_like(t, x) for x in (a, e, i, raan, argp)] + [nu], MU)


CHIEF = (7.1e6, 0.02, np.radians(51.6), np.radians(30.0), np.radians(40.0), np.radians(10.0))
DEPUTY = (7.1e6 + 150.0, 0.0203, np.radians(51.62), np.radians(30.03), np.radians(39.0), np.radians(11.05))


@pytest.mark.parametrize("function", [relative_state_L, curvilinear_state_L])
def test_rates_are_the_time_derivatives_of_the_positions(function):
    """Central differences (h = 0.5 s; truncation h^2/6 x third derivative ~ 1e-7 m/s for a relative
    motion of 1e5 m at n ~ 1e-3 rad/s; round-off 1e-9 m / 1 s) on an eccentric, inclined pair."""
    t = np.linspace(0.0, 6000.0, 41)
    h = 0.5
    states = [(*_kepler_track(CHIEF, t + dt), *_kepler_track(DEPUTY, t + dt)) for dt in (-h, 0.0, h)]
    before, now, after = (function(r_c, v_c, r_d, v_d) for r_c, v_c, r_d, v_d in states)
    numeric = (after[0] - before[0]) / (2 * h)
    assert np.max(np.abs(now[0])) > 5e3  # a formation kilometres wide: the rates are not trivially small
    np.testing.assert_allclose(now[1], numeric, rtol=0.0, atol=2e-6)


def test_the_frame_turns_about_z_under_an_out_of_plane_force():
    """A chief pushed out of its orbit plane (1e-2 m/s^2 along z_I, a J2-sized force, on an
    equatorial orbit; integrated here with scipy) turns its L about the radial axis at r a_n / |h|
    (1.3e-6 rad/s): given its acceleration, the rate in L matches central differences of rho_L;
    without it, it is off by that turn times rho (13 mm/s at 10 km)."""
    from scipy.integrate import solve_ivp

    a_push = np.array([0.0, 0.0, 1e-2])

    def rhs(_, y):
        r = y[:3]
        return np.concatenate([y[3:], -MU * r / np.linalg.norm(r) ** 3 + a_push])

    chief = solve_ivp(rhs, (0.0, 700.0), np.concatenate([R_C, V_C]), rtol=1e-13, atol=1e-9, dense_output=True,
                      method="DOP853")
    r_d0, v_d0 = kepler_to_cartesian([A, 0.0, np.radians(0.1), 0.0, 0.0, 10e3 / A], MU)
    deputy = solve_ivp(lambda _, y: rhs(_, y) - np.concatenate([np.zeros(3), a_push]), (0.0, 700.0),
                       np.concatenate([r_d0, v_d0]), rtol=1e-13, atol=1e-9, dense_output=True, method="DOP853")
    t, h = 600.0, 0.5

    def rho_at(time):
        c, d = chief.sol(time), deputy.sol(time)
        return relative_state_L(c[:3], c[3:], d[:3], d[3:])[0]

    numeric = (rho_at(t + h) - rho_at(t - h)) / (2 * h)
    c, d = chief.sol(t), deputy.sol(t)
    a_chief = rhs(t, c)[3:]
    with_turn = relative_state_L(c[:3], c[3:], d[:3], d[3:], a_chief)[1]
    without = relative_state_L(c[:3], c[3:], d[:3], d[3:])[1]
    np.testing.assert_allclose(with_turn, numeric, atol=2e-5)
    assert np.max(np.abs(without - numeric)) > 5e-3
    q_dot = curvilinear_state_L(c[:3], c[3:], d[:3], d[3:], a_chief)[1]
    assert np.max(np.abs(q_dot - with_turn)) < 0.05 * np.max(np.abs(with_turn))  # close: the two agree to 2nd order


def test_range_and_range_rate():
    t = np.linspace(0.0, 6000.0, 41)
    h = 0.5
    distance = {}
    for dt in (-h, 0.0, h):
        r_c, v_c = _kepler_track(CHIEF, t + dt)
        r_d, v_d = _kepler_track(DEPUTY, t + dt)
        distance[dt], rate = range_and_rate(r_c, v_c, r_d, v_d)
        if dt == 0.0:
            rate_now = rate
            np.testing.assert_allclose(distance[dt], np.sqrt(np.sum((r_d - r_c) ** 2, axis=-1)), rtol=1e-14)
    np.testing.assert_allclose(rate_now, (distance[h] - distance[-h]) / (2 * h), atol=2e-6)


def _roe_from_elements(chief, deputy):
    """D'Amico (2010) eq. 2.2 on classical elements, with u = argp + M."""
    a_c, e_c, i_c, raan_c, w_c, nu_c = chief
    a_d, e_d, i_d, raan_d, w_d, nu_d = deputy
    u_c = w_c + true_to_mean_anomaly(nu_c, e_c)
    u_d = w_d + true_to_mean_anomaly(nu_d, e_d)
    d_lambda = np.angle(np.exp(1j * (u_d - u_c + (raan_d - raan_c) * np.cos(i_c))))
    return np.array([(a_d - a_c) / a_c, d_lambda, e_d * np.cos(w_d) - e_c * np.cos(w_c),
                     e_d * np.sin(w_d) - e_c * np.sin(w_c), i_d - i_c, (raan_d - raan_c) * np.sin(i_c)])


@pytest.mark.parametrize(("chief", "deputy"), [
    (CHIEF, DEPUTY),
    # a circular chief: argp is undefined, e cos(argp) and e sin(argp) are not
    ((7.0e6, 0.0, np.radians(97.0), np.radians(200.0), 0.0, np.radians(123.0)),
     (7.0e6 - 80.0, 4e-4, np.radians(97.01), np.radians(199.99), np.radians(-60.0), np.radians(183.0))),
    # the formation of seed 4.2: equatorial (node along x_I), delta e only, the slave at periapsis
    ((7.0e6, 0.0, 0.0, 0.0, 0.0, 0.0), (7.0e6, 3e-4, 0.0, 0.0, 0.0, 0.0)),
])
def test_relative_orbital_elements_against_the_classical_elements(chief, deputy):
    """Tolerance 1e-9: the element round trip through the Cartesian state (1e-16 relative on
    7e6 m positions, amplified by 1/e in the anomaly of a nearly circular orbit)."""
    r_c, v_c = kepler_to_cartesian(chief, MU)
    r_d, v_d = kepler_to_cartesian(deputy, MU)
    roe = relative_orbital_elements(r_c, v_c, r_d, v_d, MU)
    np.testing.assert_allclose(roe, _roe_from_elements(chief, deputy), rtol=0.0, atol=1e-9)


def test_relative_orbital_elements_over_samples():
    """Vectorised: the rows are those of one sample at a time."""
    t = np.linspace(0.0, 3000.0, 7)
    r_c, v_c = _kepler_track(CHIEF, t)
    r_d, v_d = _kepler_track(DEPUTY, t)
    together = relative_orbital_elements(r_c, v_c, r_d, v_d, MU)
    for k in range(len(t)):
        np.testing.assert_allclose(together[k], relative_orbital_elements(r_c[k], v_c[k], r_d[k], v_d[k], MU),
                                   rtol=0.0, atol=1e-15)
    # two-body motion: all of them constant, delta_lambda too (the mean arguments of latitude advance at
    # the two mean motions, delta_a = 150 / 7.1e6 apart: -3/2 n delta_a t drift of delta_lambda)
    n = np.sqrt(MU / CHIEF[0] ** 3)
    drift = -1.5 * n * together[0, 0] * t
    np.testing.assert_allclose(together[:, 1] - together[0, 1], drift, rtol=1e-3, atol=1e-12)
    np.testing.assert_allclose(together[:, [0, 2, 3, 4, 5]], np.broadcast_to(together[0, [0, 2, 3, 4, 5]],
                                                                            (len(t), 5)), atol=1e-12)
