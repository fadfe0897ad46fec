"""The orbit EKF of the avionics, built from a scenario and run in the closed loop (``orbit = "filter"``).

Reference: the filter's consistency. With errors e = [r_est - r_true, v_est - v_true] (m, m/s, in I)
and the filter's own covariance P, the normalised estimation error squared NEES = e^T P^-1 e of a
consistent filter is chi-square distributed with 6 degrees of freedom. Over M independent runs
(different seeds: independent GPS noise and so an independent start, the filter being initialised
from the first fix) M times the averaged NEES is chi-square with 6 M degrees of freedom
(Bar-Shalom, Li, Kirubarajan, Estimation with Applications to Tracking and Navigation, 2001,
sec. 5.4.2). The tests take one instant per run (samples of one run are correlated, so they do not
add degrees of freedom) and the two-sided 99 % interval of scipy.stats.chi2: a consistent filter
fails each test with a probability of 1 %; the runs are seeded, so the outcome is deterministic.

Before issue 10 the filter had no J2 and an unmodelled-acceleration density of 1e-10: the averaged
NEES was 1e6 (first test) and 3e7 (second).
"""

from __future__ import annotations

import numpy as np
from scipy.stats import chi2

from ggncs_mb.scenario import scenario_from_dict
from tests.helpers import run_in_memory, scenario_dict

CONFIDENCE = 0.99


def _filter_run(seed: int, gravity: dict, duration_s: float, psd: float | None = None) -> float:
    """NEES at the end of one closed-loop run of a 7000 km LEO spacecraft with a 1 Hz GPS of
    5 m / 0.05 m/s (1 sigma per axis) and the orbit filter at the GNC's 1 Hz."""
    vehicle = {"body": {"mass_kg": 500.0, "inertia_kg_m2": [100.0, 120.0, 80.0]},
               "sensors": [{"type": "star_tracker", "name": "st", "rate_hz": 1.0},
                           {"type": "gyro", "name": "gyro", "rate_hz": 1.0},
                           {"type": "gps", "name": "gps", "rate_hz": 1.0, "position_noise_m": 5.0,
                            "velocity_noise_m_s": 0.05}],
               "actuators": [{"type": "torquer", "name": "tq", "rate_hz": 1.0}]}
    navigation = {"star_tracker": "st", "gyro": "gyro", "gps": "gps", "orbit": "filter"}
    if psd is not None:
        navigation["orbit_filter"] = {"unmodelled_acceleration_psd": psd}
    data = scenario_dict(environment={"gravity": gravity}, vehicles={"bus": vehicle},
                         simulation={"duration_s": duration_s, "solver": "rk44", "step_s": 1.0,
                                     "output_step_s": duration_s, "seed": seed})
    data["spacecraft"][0]["gnc"] = {"rate_hz": 1.0, "navigation": navigation,
                                    "modes": [{"name": "hold", "guidance": "inertial"}],
                                    "control": {"natural_frequency_hz": 0.01, "damping_ratio": 0.8}}
    _, rec = run_in_memory(scenario_from_dict(data))
    error = np.concatenate([rec["sat/gnc_position_I_estimated"][-1] - rec["sat/position_I"][-1],
                            rec["sat/gnc_velocity_I_estimated"][-1] - rec["sat/velocity_I"][-1]])
    covariance = rec["sat/gnc_orbit_covariance"][-1].reshape(6, 6)
    return float(error @ np.linalg.solve(covariance, error))


def _bounds(runs: int) -> tuple[float, float]:
    tail = (1.0 - CONFIDENCE) / 2.0
    low, high = chi2.ppf([tail, 1.0 - tail], 6 * runs) / runs
    return float(low), float(high)


def test_orbit_filter_is_consistent_when_it_models_the_whole_field():
    """Truth: point mass and J2 (the zonal field to degree 2), nothing else. The filter models the
    same field, so it needs no process noise (psd 0): 20 runs of 300 s, NEES at 300 s. Without J2
    in the filter (before issue 10) the averaged NEES was 1e6."""
    runs = 20
    nees = [_filter_run(seed, {"model": "zonal", "degree": 2}, 300.0, psd=0.0) for seed in range(runs)]
    low, high = _bounds(runs)
    assert low < np.mean(nees) < high, (np.mean(nees), low, high)


def test_orbit_filter_default_noise_covers_the_field_beyond_j2():
    """Truth: GGM03S to degree and order 20 (the field beyond J2, 9e-5 m/s^2 per axis rms at 7000 km,
    is what the filter leaves to its unmodelled-acceleration noise); the filter at its default
    noise density. 10 runs of 600 s, NEES at 600 s: neither over- nor under-confident at 99 %.
    With the old default 1e-10 (and no J2) the averaged NEES was 3e7; with J2 and 1e-8, ~750."""
    runs = 10
    gravity = {"model": "spherical_harmonics", "degree": 20, "update_interval_s": 1.0}
    nees = [_filter_run(seed, gravity, 600.0) for seed in range(runs)]
    low, high = _bounds(runs)
    assert low < np.mean(nees) < high, (np.mean(nees), low, high)
