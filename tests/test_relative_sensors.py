"""Tests of the relative sensors (relative GPS, range/bearing to a target spacecraft) and of the
target truth the run gives them.

References:
- statistics: each error's sample mean against the configured bias with the normal-theory bound
  z sigma / sqrt(n), its sample covariance against the configured one: each variance by the
  chi-square distribution of (n - 1) s^2 / sigma^2, each correlation coefficient by its normal
  approximation N(0, 1/n) (Fisher; n is in the thousands). All bounds are two-sided at a 99.9 %
  confidence per check (P_FAIL = 1e-3) with a fixed seed: a correct model with another seed would
  fail one check in a thousand.
- geometry: the inverse construction. The test picks range, azimuth and elevation, makes the line of
  sight from the definition u_S = range [cos el sin az, sin el, cos el cos az] with scipy rotations,
  places the target there, and expects the sensor to give back what it picked; the range rate
  against a central finite difference of the range of bodies moved along their velocities and
  turned by their rates (scipy's rotation vectors).
- limits: a target just inside and just outside the field-of-view cone and the range limits.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from scipy.stats import chi2, norm

from ggncs_mb.avionics.ports import TargetTruth, Truth
from ggncs_mb.avionics.sensors import RelativeGps, RelativeRangeBearing
from ggncs_mb.scenario import ScenarioError, scenario_from_dict
from tests.helpers import run_in_memory, scenario_dict

P_FAIL = 1e-3
N = 4000


def _truth(r_I, v_I, C_IB, omega_B, target: TargetTruth | None, t: float = 0.0) -> Truth:
    q_xyzw = Rotation.from_matrix(C_IB).as_quat()
    q_IB = np.array([q_xyzw[3], *q_xyzw[:3]])
    return Truth(t, np.asarray(r_I, float), np.asarray(v_I, float), q_IB, np.asarray(C_IB, float),
                 np.asarray(omega_B, float), targets={} if target is None else {"tgt": target})


def _target(r_I, v_I, C_IB, omega_B) -> TargetTruth:
    q_xyzw = Rotation.from_matrix(C_IB).as_quat()
    return TargetTruth(np.asarray(r_I, float), np.asarray(v_I, float), np.array([q_xyzw[3], *q_xyzw[:3]]),
                       np.asarray(C_IB, float), np.asarray(omega_B, float))


def assert_mean_and_covariance(errors: np.ndarray, mean: np.ndarray, sigma: np.ndarray, what: str) -> None:
    """Rows of ``errors`` (n x k): mean vs ``mean`` (normal bound), covariance vs diag(sigma^2)."""
    n, k = errors.shape
    z = norm.ppf(1.0 - P_FAIL / 2.0)
    for j in range(k):
        bound = z * sigma[j] / math.sqrt(n)
        assert abs(errors[:, j].mean() - mean[j]) < bound, (what, j, errors[:, j].mean(), mean[j], bound)
        ratio = errors[:, j].var(ddof=1) / sigma[j] ** 2
        low, high = chi2.ppf([P_FAIL / 2.0, 1.0 - P_FAIL / 2.0], n - 1) / (n - 1)
        assert low < ratio < high, (what, j, ratio, low, high)
    correlation = np.corrcoef(errors.T)
    off = correlation[~np.eye(k, dtype=bool)]
    assert np.all(np.abs(off) < z / math.sqrt(n)), (what, off)


def _geometry_case():
    """A chaser with a generic attitude and rate, a sensor mounted off the centre of mass with a
    generic frame, and a target at a chosen (range, az, el) of the sensor, aimed at a point off
    its centre of mass."""
    rng = np.random.default_rng(7)
    C_IB = Rotation.from_rotvec([0.4, -1.1, 0.7]).as_matrix()
    C_BS = Rotation.from_rotvec([-0.2, 0.5, 1.3]).as_matrix()
    position_B = np.array([0.8, -0.3, 1.2])
    point_T = np.array([0.5, 0.9, -0.4])
    C_IT = Rotation.from_rotvec([1.2, 0.1, -0.6]).as_matrix()
    r_c = np.array([4.1e6, -3.2e6, 4.4e6])
    v_c = np.array([-2.1e3, 5.3e3, 4.6e3])
    omega_c, omega_t = np.array([0.011, -0.023, 0.0047]), np.array([-0.02, 0.013, 0.031])
    return rng, C_IB, C_BS, position_B, point_T, C_IT, r_c, v_c, omega_c, omega_t


def _place(rng_m, az, el, C_IB, C_BS, position_B, point_T, C_IT, r_c):
    u_S = rng_m * np.array([math.cos(el) * math.sin(az), math.sin(el), math.cos(el) * math.cos(az)])
    sensor_I = r_c + C_IB @ position_B
    return sensor_I + C_IB @ C_BS @ u_S - C_IT @ point_T  # the target's centre of mass


def test_range_bearing_geometry_by_the_inverse_construction():
    """Range, azimuth and elevation of a target placed at chosen values come back to 1e-9 relative
    (double-precision round-off of positions of 7e6 m), for points on all sides of the boresight."""
    _, C_IB, C_BS, position_B, point_T, C_IT, r_c, v_c, omega_c, omega_t = _geometry_case()
    sensor = RelativeRangeBearing(np.random.default_rng(0), target="tgt", C_BS=C_BS, position_B=position_B,
                                  target_point_B=point_T)
    for rng_m, az, el in [(1000.0, 0.3, -0.2), (25.0, -2.5, 0.4), (4000.0, 3.0, -1.3), (10.0, 0.0, 0.0)]:
        r_t = _place(rng_m, az, el, C_IB, C_BS, position_B, point_T, C_IT, r_c)
        m = sensor.measure(_truth(r_c, v_c, C_IB, omega_c, _target(r_t, v_c, C_IT, omega_t)))
        assert m.valid
        assert m.value[0] == pytest.approx(rng_m, rel=1e-9, abs=1e-6)
        assert m.value[1] == pytest.approx(az, abs=1e-9)
        assert m.value[2] == pytest.approx(el, abs=1e-9)
        assert math.isnan(m.value[3])  # range rate not asked for


def test_range_rate_against_a_finite_difference_of_the_range():
    """d(range)/dt of the sensor against (range(t + h) - range(t - h)) / 2h with both bodies moved
    along their velocities and turned by their rates (scipy rotation vectors); the central difference
    is off by h^2/6 |d3 range/dt3| (< 3e-5 m/s^3 here, from the 0.03 rad/s rates on ~1 m lever arms):
    at h = 0.02 s, 2e-9 m/s; the sensor's own round-off on 7e6 m positions is 1e-9 m over 300 m."""
    _, C_IB, C_BS, position_B, point_T, C_IT, r_c, v_c, omega_c, omega_t = _geometry_case()
    sensor = RelativeRangeBearing(np.random.default_rng(0), target="tgt", C_BS=C_BS, position_B=position_B,
                                  target_point_B=point_T, range_rate=True)
    r_t = _place(300.0, 0.4, 0.3, C_IB, C_BS, position_B, point_T, C_IT, r_c)
    v_t = v_c + np.array([0.3, -0.7, 0.2])

    def distance(dt: float) -> float:
        C_c = C_IB @ Rotation.from_rotvec(omega_c * dt).as_matrix()  # omega in B: C_IB(t) = C_IB exp([w x] t)
        C_t = C_IT @ Rotation.from_rotvec(omega_t * dt).as_matrix()
        # positions from the chaser's centre of mass at t = 0, so that no 7e6 m round-off enters
        sensor_I = v_c * dt + C_c @ position_B
        point_I = (r_t - r_c) + v_t * dt + C_t @ point_T
        return float(np.linalg.norm(point_I - sensor_I))

    h = 0.02
    expected = (distance(h) - distance(-h)) / (2.0 * h)
    m = sensor.measure(_truth(r_c, v_c, C_IB, omega_c, _target(r_t, v_t, C_IT, omega_t)))
    assert m.value[3] == pytest.approx(expected, abs=2e-8)
    assert m.value[0] == pytest.approx(distance(0.0), rel=1e-12)


def test_field_of_view_and_range_limits():
    """No output outside the half-cone or the range limits, an output just inside."""
    _, C_IB, C_BS, position_B, point_T, C_IT, r_c, v_c, omega_c, omega_t = _geometry_case()
    fov = math.radians(20.0)
    sensor = RelativeRangeBearing(np.random.default_rng(0), target="tgt", C_BS=C_BS, position_B=position_B,
                                  target_point_B=point_T, fov_half_angle=fov, min_range=5.0, max_range=2000.0)

    def seen(rng_m, az, el):
        r_t = _place(rng_m, az, el, C_IB, C_BS, position_B, point_T, C_IT, r_c)
        return sensor.measure(_truth(r_c, v_c, C_IB, omega_c, _target(r_t, v_c, C_IT, omega_t)))

    eps = 1e-6
    # off-boresight angle of (az, 0) is |az|; of (0, el) is |el|
    assert seen(100.0, fov - eps, 0.0).valid and not seen(100.0, fov + eps, 0.0).valid
    assert seen(100.0, 0.0, -(fov - eps)).valid and not seen(100.0, 0.0, -(fov + eps)).valid
    assert seen(5.0 + 1e-6, 0.01, 0.0).valid and not seen(5.0 - 1e-6, 0.01, 0.0).valid
    assert seen(2000.0 - 1e-6, 0.01, 0.0).valid and not seen(2000.0 + 1e-6, 0.01, 0.0).valid
    out = seen(3000.0, 0.0, 0.0)
    assert not out.valid and np.all(np.isnan(out.value))
    # no target truth: no output
    assert not sensor.measure(_truth(r_c, v_c, C_IB, omega_c, None)).valid


def test_range_bearing_error_statistics():
    """Errors of N samples at 800 m: range std sqrt(0.05^2 + (2e-4 * 800)^2) m, angles 0.01 deg,
    range rate 2 mm/s, with their biases; independent of each other."""
    _, C_IB, C_BS, position_B, point_T, C_IT, r_c, v_c, omega_c, omega_t = _geometry_case()
    sigma_angle = math.radians(0.01)
    bias = np.array([0.3, math.radians(0.02), math.radians(-0.03), -0.004])
    sensor = RelativeRangeBearing(np.random.default_rng(11), target="tgt", C_BS=C_BS, position_B=position_B,
                                  target_point_B=point_T, range_noise=0.05, range_noise_fraction=2e-4,
                                  angle_noise=sigma_angle, range_bias=bias[0], angle_bias=bias[1:3],
                                  range_rate=True, range_rate_noise=0.002, range_rate_bias=bias[3])
    ideal = RelativeRangeBearing(np.random.default_rng(0), target="tgt", C_BS=C_BS, position_B=position_B,
                                 target_point_B=point_T, range_rate=True)
    r_t = _place(800.0, 0.1, -0.2, C_IB, C_BS, position_B, point_T, C_IT, r_c)
    truth = _truth(r_c, v_c, C_IB, omega_c, _target(r_t, v_c + 0.1, C_IT, omega_t))
    true_value = ideal.measure(truth).value
    errors = np.array([sensor.measure(truth).value - true_value for _ in range(N)])
    sigma = np.array([math.hypot(0.05, 2e-4 * 800.0), sigma_angle, sigma_angle, 0.002])
    assert_mean_and_covariance(errors, bias, sigma, "range/bearing")


def test_relative_gps_error_statistics_and_sign():
    """The output is the target from the chaser ([r_t - r_c, v_t - v_c] in I) plus the configured
    bias and white noise per axis."""
    r_c, v_c = np.array([4.1e6, -3.2e6, 4.4e6]), np.array([-2.1e3, 5.3e3, 4.6e3])
    r_t, v_t = r_c + np.array([120.0, -800.0, 35.0]), v_c + np.array([0.2, -0.1, 0.05])
    truth = _truth(r_c, v_c, np.eye(3), np.zeros(3), _target(r_t, v_t, np.eye(3), np.zeros(3)))
    exact = RelativeGps(np.random.default_rng(0), target="tgt").measure(truth).value
    np.testing.assert_array_equal(exact, np.concatenate([r_t - r_c, v_t - v_c]))
    bias = np.array([0.01, -0.02, 0.005, 1e-4, -2e-4, 3e-4])
    sensor = RelativeGps(np.random.default_rng(5), target="tgt", position_noise=0.02, velocity_noise=5e-4,
                         position_bias=bias[:3], velocity_bias=bias[3:])
    errors = np.array([sensor.measure(truth).value - exact for _ in range(N)])
    assert_mean_and_covariance(errors, bias, np.array([0.02] * 3 + [5e-4] * 3), "relative GPS")
    assert not sensor.measure(_truth(r_c, v_c, np.eye(3), np.zeros(3), None)).valid


def _two_spacecraft(sensor: dict) -> dict:
    data = scenario_dict(vehicles={"chaser": {"body": {"mass_kg": 100.0, "inertia_kg_m2": [10.0, 10.0, 10.0]},
                                              "sensors": [sensor]},
                                   "target": {"body": {"mass_kg": 200.0, "inertia_kg_m2": [20.0, 20.0, 20.0]}}},
                         simulation={"duration_s": 20.0, "solver": "rk44", "step_s": 1.0, "output_step_s": 10.0})
    orbit = data["spacecraft"][0]["orbit"]
    data["spacecraft"] = [{"name": "target", "vehicle": "target", "orbit": orbit},
                          {"name": "chaser", "vehicle": "chaser", "orbit": dict(orbit, true_anomaly_deg=29.99)}]
    return data


def test_a_target_must_be_another_spacecraft_of_the_scenario():
    sensor = {"type": "relative_gps", "name": "rgps", "rate_hz": 1.0, "target": "nobody"}
    with pytest.raises(ScenarioError, match=r"vehicles\.chaser\.sensors\[0\]\.target: 'nobody' is not a spacecraft"):
        scenario_from_dict(_two_spacecraft(sensor))
    with pytest.raises(ScenarioError, match=r"vehicles\.chaser\.sensors\[0\]\.target: .*own target"):
        scenario_from_dict(_two_spacecraft(dict(sensor, target="chaser")))


def test_relative_gps_in_a_run_reads_the_other_spacecraft():
    """In a run, an ideal relative GPS reads exactly the difference of the two spacecraft's recorded
    positions and velocities (the truth the run hands it is the other spacecraft's own state)."""
    sensor = {"type": "relative_gps", "name": "rgps", "rate_hz": 1.0, "target": "target"}
    _, rec = run_in_memory(scenario_from_dict(_two_spacecraft(sensor)))
    expected = np.hstack([rec["target/position_I"] - rec["chaser/position_I"],
                          rec["target/velocity_I"] - rec["chaser/velocity_I"]])
    np.testing.assert_allclose(rec["chaser/sensor_rgps"], expected, rtol=0, atol=1e-6)
    assert np.linalg.norm(expected[-1, :3]) > 100.0
