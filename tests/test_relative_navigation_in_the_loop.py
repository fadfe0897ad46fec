"""The relative-navigation EKF built from a scenario and run in the closed loop of a chaser 1 km
behind a target on V-bar (``relative_navigation = "filter"``), as the orbit filter is tested in
tests/test_orbit_filter_in_the_loop.py: the wiring (sensor delays and ordering, the first fix, the
target's orbit taken from the chaser's own orbit navigation each step, the attitude estimate that
turns the bearing into L) is what a standalone test cannot see.

Reference: consistency. With e = [rho_est - rho_true, rhodot_est - rhodot_true] (m, m/s, in the
target's true LVLH frame) and the filter's covariance P, NEES = e^T P^-1 e is chi-square with 6
degrees of freedom for a consistent filter; over M independent runs (seeds: independent sensor
noise, and so an independent start from the first measurement) M times the averaged NEES is
chi-square with 6 M (Bar-Shalom, Li, Kirubarajan 2001, sec. 5.4.2). One instant per run, the
two-sided 99 % interval of scipy.stats.chi2: a consistent filter fails with probability 1 %; the
seeds are fixed. The true relative state is made here from the recorded position_I and velocity_I
of both spacecraft and the definition of L (z = -r/|r|, y = -h/|h|), its rate from the orbit's
(with J2's out-of-plane term when the truth has J2, about the environment's pole).
"""

from __future__ import annotations

import copy
import math

import numpy as np
from scipy.stats import chi2

from ggncs_mb.scenario import scenario_from_dict
from tests.helpers import run_in_memory, scenario_dict

CONFIDENCE = 0.99
ORBIT = {"type": "kepler", "semi_major_axis_km": 7000.0, "eccentricity": 0.001, "inclination_deg": 51.6,
         "raan_deg": 10.0, "arg_periapsis_deg": 20.0, "true_anomaly_deg": 30.0}


def _scenario(seed: int, gravity: dict, duration_s: float, relative_sensor: dict, tracker_arcsec: float,
              psd: float | None = 0.0, gnc_rate_hz: float = 1.0) -> dict:
    """Target and chaser 1 km behind it, 100 m lower (so drifting toward it at ~3/2 n 100 m = 0.16
    m/s); the chaser's relative filter with the acceleration density ``psd`` (None: the default)."""
    sensors = [{"type": "star_tracker", "name": "st", "rate_hz": 1.0, "noise_cross_boresight_arcsec": tracker_arcsec,
                "noise_about_boresight_arcsec": tracker_arcsec},
               {"type": "gyro", "name": "gyro", "rate_hz": 1.0},
               {"type": "gps", "name": "gps", "rate_hz": 1.0, "position_noise_m": 0.1, "velocity_noise_m_s": 1e-3},
               relative_sensor]
    chaser = {"body": {"mass_kg": 500.0, "inertia_kg_m2": [100.0, 120.0, 80.0]}, "sensors": sensors,
              "actuators": [{"type": "torquer", "name": "tq", "rate_hz": 1.0}]}
    target = {"body": {"mass_kg": 800.0, "inertia_kg_m2": [300.0, 300.0, 300.0]}}
    behind = dict(ORBIT, true_anomaly_deg=ORBIT["true_anomaly_deg"] - math.degrees(1000.0 / 7000e3),
                  semi_major_axis_km=ORBIT["semi_major_axis_km"] - 0.1)
    data = scenario_dict(environment={"gravity": gravity}, vehicles={"chaser": chaser, "target": target},
                         simulation={"duration_s": duration_s, "solver": "rk44", "step_s": 1.0,
                                     "output_step_s": duration_s, "seed": seed})
    key = "relative_gps" if relative_sensor["type"] == "relative_gps" else "range_bearing"
    navigation = {"star_tracker": "st", "gyro": "gyro", "gps": "gps", "orbit": "ideal", key: relative_sensor["name"],
                  "relative_filter": {} if psd is None else {"acceleration_psd": psd}}
    data["spacecraft"] = [
        {"name": "target", "vehicle": "target", "orbit": ORBIT},
        {"name": "chaser", "vehicle": "chaser", "orbit": behind,
         "gnc": {"rate_hz": gnc_rate_hz, "navigation": navigation, "relative_navigation": "filter", "target": "target",
                 "modes": [{"name": "hold", "guidance": "inertial"}],
                 "control": {"natural_frequency_hz": 0.01, "damping_ratio": 0.8}}}]
    return data


def _true_relative(r_c, v_c, r_t, v_t, mu: float, j2: float, radius: float, pole: np.ndarray) -> np.ndarray:
    z = -r_t / np.linalg.norm(r_t)
    h = np.cross(r_t, v_t)
    y = -h / np.linalg.norm(h)
    C = np.array([np.cross(y, z), y, z])
    rn = np.linalg.norm(r_t)
    s = float(r_t @ pole) / rn
    # J2 acceleration about the pole p: -(3/2) J2 mu R^2 / r^4 [(1 - 5 s^2) r_hat + 2 s p]
    a_j2 = -1.5 * j2 * mu * radius**2 / rn**4 * ((1.0 - 5.0 * s * s) * r_t / rn + 2.0 * s * pole)
    omega = np.array([0.0, -np.linalg.norm(h) / rn**2, rn * float(a_j2 @ y) / np.linalg.norm(h)])
    rho = C @ (r_c - r_t)
    return np.concatenate([rho, C @ (v_c - v_t) - np.cross(omega, rho)])


def _nees(seed: int, gravity: dict, duration_s: float, relative_sensor: dict, tracker_arcsec: float = 0.0,
          psd: float | None = 0.0, gnc_rate_hz: float = 1.0) -> float:
    built, rec = run_in_memory(scenario_from_dict(_scenario(seed, gravity, duration_s, relative_sensor,
                                                            tracker_arcsec, psd, gnc_rate_hz)))
    field = built.gravity
    j2 = float(getattr(field, "zonal_j", {}).get(2, 0.0))
    radius = float(getattr(field, "radius", 0.0))
    pole = np.asarray(getattr(field, "pole_I", (0.0, 0.0, 1.0)), dtype=float)
    truth = _true_relative(rec["chaser/position_I"][-1], rec["chaser/velocity_I"][-1], rec["target/position_I"][-1],
                           rec["target/velocity_I"][-1], built.planet.gm, j2, radius, pole)
    estimate = np.concatenate([rec["chaser/gnc_relative_position_L"][-1], rec["chaser/gnc_relative_velocity_L"][-1]])
    P = rec["chaser/gnc_relative_covariance"][-1].reshape(6, 6)
    error = estimate - truth
    nees = float(error @ np.linalg.solve(P, error))
    # the run's own truth-comparison channel says the same (it is built from the same instant)
    assert math.isclose(rec["chaser/relative_navigation_nees"][-1, 0], nees, rel_tol=1e-3), (nees, rec[
        "chaser/relative_navigation_nees"][-1])
    assert rec["chaser/gnc_relative_valid"][-1, 0] == 1.0
    return nees


def _bounds(runs: int) -> tuple[float, float]:
    tail = (1.0 - CONFIDENCE) / 2.0
    low, high = chi2.ppf([tail, 1.0 - tail], 6 * runs) / runs
    return float(low), float(high)


def test_relative_filter_in_the_loop_with_delayed_relative_gps():
    """Point-mass truth and filter (no process noise); relative GPS 2 cm / 0.2 mm/s at 1 Hz with a
    0.3 s delay, longer than the 4 Hz GNC's period, the chaser's orbit from an ideal navigation on a
    0.1 m GPS. 10 runs of 240 s. A filter that took each fix as of its own time (a GNC period late at
    ~1 m/s of relative velocity in I) gave an averaged NEES of 3e4 here (5 Hz)."""
    sensor = {"type": "relative_gps", "name": "rgps", "rate_hz": 1.0, "delay_s": 0.3, "target": "target",
              "position_noise_m": 0.02, "velocity_noise_m_s": 2e-4}
    runs = 10
    nees = [_nees(seed, {"model": "point_mass"}, 240.0, sensor, gnc_rate_hz=4.0) for seed in range(runs)]
    low, high = _bounds(runs)
    assert low < np.mean(nees) < high, (np.mean(nees), low, high)


def test_relative_filter_in_the_loop_with_range_bearing_and_j2():
    """J2 truth (the zonal field to degree 2) and filter; a lidar 0.5 m off the centre of mass,
    tilted, with 5 cm + 1e-4 of the range, 0.01 deg and 1 mm/s range rate at 1 Hz; a 5-arcsec star
    tracker (the bearing is turned into L with the measured attitude). 20 runs of 300 s."""
    sensor = {"type": "relative_range_bearing", "name": "lidar", "rate_hz": 1.0, "target": "target",
              "orientation": {"euler_sequence": "123", "euler_angles_deg": [5.0, -10.0, 3.0]},
              "position_G_m": [0.5, 0.0, 0.2], "range_noise_m": 0.05, "range_noise_fraction": 1e-4,
              "angle_noise_deg": 0.01, "range_rate": True, "range_rate_noise_m_s": 1e-3}
    runs = 20
    nees = [_nees(seed, {"model": "zonal", "degree": 2}, 300.0, sensor, tracker_arcsec=5.0) for seed in range(runs)]
    low, high = _bounds(runs)
    assert low < np.mean(nees) < high, (np.mean(nees), low, high)


def test_ideal_relative_navigation_with_exact_sensors_is_the_truth():
    """relative_navigation = "ideal" with an exact relative GPS and GPS under J2: the estimate is the
    true relative state (made here from the recorded states) to round-off, at every output instant;
    the run's own error channel agrees. Tolerances: 7e6 m positions carry 1e-9 m of round-off; the
    rate takes L's J2 out-of-plane term, 1e-3 m/s at 1 km if it were missing."""
    data = _scenario(0, {"model": "zonal", "degree": 2}, 60.0, {"type": "relative_gps", "name": "rgps",
                                                                "rate_hz": 1.0, "target": "target"}, 0.0)
    data["vehicles"]["chaser"]["sensors"][2].update(position_noise_m=0.0, velocity_noise_m_s=0.0)
    data["simulation"]["output_step_s"] = 10.0
    gnc = data["spacecraft"][1]["gnc"]
    gnc["relative_navigation"] = "ideal"
    gnc["navigation"]["relative_gps"] = "rgps"
    built, rec = run_in_memory(scenario_from_dict(data))
    field = built.gravity
    for k in range(len(rec.t)):
        truth = _true_relative(rec["chaser/position_I"][k], rec["chaser/velocity_I"][k], rec["target/position_I"][k],
                               rec["target/velocity_I"][k], built.planet.gm, float(field.zonal_j[2]), field.radius,
                               np.asarray(field.pole_I, dtype=float))
        np.testing.assert_allclose(rec["chaser/gnc_relative_position_L"][k], truth[:3], rtol=0, atol=1e-6)
        np.testing.assert_allclose(rec["chaser/gnc_relative_velocity_L"][k], truth[3:], rtol=0, atol=1e-8)
        np.testing.assert_allclose(rec["chaser/relative_navigation_error"][k], 0.0, atol=1e-6)
    assert np.linalg.norm(truth[:3]) > 990.0


def _expect_problem(data: dict, pattern: str) -> None:
    import pytest

    from ggncs_mb.scenario import ScenarioError

    with pytest.raises(ScenarioError, match=pattern):
        scenario_from_dict(data)


def test_relative_navigation_schema_names_the_field():
    """Bad relative-navigation input is refused with the field it is about."""
    lidar = {"type": "relative_range_bearing", "name": "lidar", "rate_hz": 1.0, "target": "target"}
    base = _scenario(0, {"model": "point_mass"}, 10.0, lidar, 0.0)

    data = copy.deepcopy(base)
    del data["spacecraft"][1]["gnc"]["target"]
    _expect_problem(data, "relative_navigation needs target")

    data = copy.deepcopy(base)
    data["spacecraft"][1]["gnc"]["target"] = "chaser"
    _expect_problem(data, r"spacecraft\[1\]\.gnc\.target: expected another spacecraft")

    data = copy.deepcopy(base)
    data["spacecraft"][1]["gnc"]["navigation"]["orbit"] = "none"
    _expect_problem(data, "relative_navigation needs orbit navigation")

    data = copy.deepcopy(base)
    data["spacecraft"][1]["gnc"]["navigation"]["relative_gps"] = "lidar"
    del data["spacecraft"][1]["gnc"]["navigation"]["range_bearing"]
    _expect_problem(data, r"gnc\.navigation\.relative_gps: sensor 'lidar' is a relative_range_bearing, not a "
                          "relative_gps")

    data = copy.deepcopy(base)
    data["spacecraft"].append(dict(data["spacecraft"][0], name="other"))
    data["vehicles"]["chaser"]["sensors"][3]["target"] = "other"
    _expect_problem(data, r"gnc\.navigation\.range_bearing: sensor 'lidar' looks at 'other', not at the GNC's "
                          "target 'target'")

    data = copy.deepcopy(base)
    data["spacecraft"][1]["gnc"]["relative_navigation"] = "ideal"
    _expect_problem(data, "relative_navigation = 'ideal' needs navigation.relative_gps")


def test_relative_filter_default_noise_covers_the_differential_field_beyond_j2():
    """GGM03S to degree and order 20 in the truth; the filter models J2 and leaves the rest to its
    default acceleration density (1e-9 m^2/s^3: the differential field beyond J2 at 1 km, ~2e-6 m/s^2
    correlated over minutes). 10 runs of 600 s with relative GPS (2 cm, 0.2 mm/s): neither over- nor
    under-confident at 99 %. With no process noise the averaged NEES was ~95 (6 runs)."""
    sensor = {"type": "relative_gps", "name": "rgps", "rate_hz": 1.0, "target": "target",
              "position_noise_m": 0.02, "velocity_noise_m_s": 2e-4}
    gravity = {"model": "spherical_harmonics", "degree": 20, "update_interval_s": 1.0}
    runs = 10
    nees = [_nees(seed, gravity, 600.0, sensor, psd=None) for seed in range(runs)]
    low, high = _bounds(runs)
    assert low < np.mean(nees) < high, (np.mean(nees), low, high)
