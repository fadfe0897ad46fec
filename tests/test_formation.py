"""scenarios/formation.toml (seed 4.2, Fig. 10): the slaves' relative ellipses about the master
against the Clohessy-Wiltshire solution (point-mass gravity), and the drift that J2 adds.

The references are derived here, not taken from the project:

- Clohessy-Wiltshire (Hill's linearised equations about a circular orbit of mean motion n, x
  radial, y along-track, z along the orbit normal):
      x'' - 2 n y' - 3 n^2 x = 0,   y'' + 2 n x' = 0,   z'' + n^2 z = 0,
  whose solution from (x0, y0, z0, x0', y0', z0') is
      x = 4 x0 - 3 x0 cos nt + x0'/n sin nt + 2 y0'/n (1 - cos nt)
      y = y0 + 6 x0 (sin nt - nt) - 2 x0'/n (1 - cos nt) + y0'/n (4 sin nt - 3 nt)
      z = z0 cos nt + z0'/n sin nt
  (Vallado, Fundamentals of Astrodynamics, eq. 6-66). The initial relative state is taken from the
  spacecraft's inertial states at t = 0 in a Hill frame written down by hand (the master starts on
  the x axis of I on an equatorial orbit: radial x_I, along-track y_I, normal z_I), not from the
  project's relative channels, which are what is checked.
- The J2 drift, from first-order theory (Kozai 1959 / Brouwer 1959) for equatorial orbits: see
  :func:`kozai_mean_longitude_rate`.
"""

from pathlib import Path

import numpy as np
import pytest

from ggncs_mb.environment.planets import get_planet
from ggncs_mb.scenario import load_scenario
from ggncs_mb.scenario.schema import Scenario
from tests.helpers import run_in_memory

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "formation.toml"
SLAVES = ("slave1", "slave2", "slave3")
EARTH = get_planet("earth")


def cw_solution(state0: np.ndarray, n: float, t: np.ndarray) -> np.ndarray:
    """(len(t), 3) Clohessy-Wiltshire positions [radial, along-track, normal] from state0 (m, m/s)."""
    x0, y0, z0, vx, vy, vz = state0
    c, s = np.cos(n * t), np.sin(n * t)
    x = 4 * x0 - 3 * x0 * c + vx / n * s + 2 * vy / n * (1 - c)
    y = y0 + 6 * x0 * (s - n * t) - 2 * vx / n * (1 - c) + vy / n * (4 * s - 3 * n * t)
    z = z0 * c + vz / n * s
    return np.stack([x, y, z], axis=-1)


def hill_state0(recorder, slave: str, n: float) -> np.ndarray:
    """The slave's initial state relative to the master in the hand-built Hill frame of t = 0: the
    master starts on +x_I with its velocity along +y_I (checked), so the Hill axes are those of I
    and the rate seen in the frame turning at n about z_I is dv - (n z_I) x dr."""
    r_m, v_m = recorder["master/position_I"][0], recorder["master/velocity_I"][0]
    assert abs(r_m[1]) + abs(r_m[2]) < 1e-6 * r_m[0] and abs(v_m[0]) + abs(v_m[2]) < 1e-9 * v_m[1]
    dr = recorder[f"{slave}/position_I"][0] - r_m
    dv = recorder[f"{slave}/velocity_I"][0] - v_m
    return np.concatenate([dr, dv - np.cross([0.0, 0.0, n], dr)])


def hill_history(recorder, slave: str) -> np.ndarray:
    """The relative_position_L channel in Hill axes: radial (-z_L), along-track (x_L), normal (-y_L)."""
    rho_L = recorder[f"{slave}/relative_position_L"]
    return np.stack([-rho_L[:, 2], rho_L[:, 0], -rho_L[:, 1]], axis=-1)


@pytest.fixture(scope="module")
def point_mass_run():
    scenario = load_scenario(SCENARIO)
    assert scenario.environment.gravity.model == "point_mass"
    return scenario, run_in_memory(scenario)[1]


def test_relative_ellipses_follow_clohessy_wiltshire(point_mass_run):
    """Radial and along-track amplitudes and the ellipse centre within 1 % of CW over two orbits
    (the issue's bound). What separates the two is the linearisation: terms of order |rho| / a and
    the slaves' own eccentricity, both 3e-4 at most here, so 1 % has margin and would catch a wrong
    frame, sign or scale (a factor 2 in the along-track amplitude is the usual slip)."""
    scenario, rec = point_mass_run
    a = scenario.spacecraft[0].orbit.semi_major_axis_km * 1e3
    n = np.sqrt(EARTH.gm / a**3)
    t = rec.t
    assert t[-1] >= 2 * 2 * np.pi / n  # two orbits
    for k, slave in enumerate(SLAVES, start=1):
        sim = hill_history(rec, slave)
        cw = cw_solution(hill_state0(rec, slave, n), n, t)
        for axis in (0, 1):  # radial, along-track
            amp_sim, amp_cw = np.ptp(sim[:, axis]) / 2, np.ptp(cw[:, axis]) / 2
            centre_sim = (sim[:, axis].max() + sim[:, axis].min()) / 2
            centre_cw = (cw[:, axis].max() + cw[:, axis].min()) / 2
            assert abs(amp_sim - amp_cw) < 0.01 * amp_cw, (slave, axis, amp_sim, amp_cw)
            assert abs(centre_sim - centre_cw) < 0.01 * amp_cw, (slave, axis, centre_sim, centre_cw)
        # seed 4.2's ellipse of an eccentricity difference: a delta e radially, twice that along-track
        # (to first order in delta e: CW from the exact initial state differs by a few delta e, 0.1 %)
        delta_e = 1e-4 * k
        assert np.ptp(cw[:, 0]) / 2 == pytest.approx(a * delta_e, rel=5e-3)
        assert np.ptp(cw[:, 1]) / 2 == pytest.approx(2 * a * delta_e, rel=5e-3)
        # and sample by sample, not only the extremes
        assert np.max(np.linalg.norm(sim - cw, axis=1)) < 0.01 * a * delta_e
        assert np.max(np.abs(sim[:, 2])) < 1e-6  # equatorial: no cross-track motion


def kozai_mean_longitude_rate(r: float, v_radial: float, v_transverse: float, mu: float, radius: float,
                              j2: float) -> float:
    """Secular rate of the mean longitude (rad/s) of an equatorial orbit from its osculating state
    (first order in J2).

    The osculating semi-major axis a (from v^2/2 - mu/r) differs from the mean one by the short-
    period term (Kozai 1959, eq. 19, at i = 0)
        a - a_mean = J2 R^2 / a [(a/r)^3 - (1 - e^2)^(-3/2)],
    which also follows from the energy: in the equatorial plane the J2 potential is
    mu J2 R^2 / (2 r^3), so 1/a = const - J2 R^2 / r^3, and (1 - e^2)^(-3/2) / a^3 is the orbit
    mean of 1/r^3. The mean longitude then advances at (Brouwer 1959; i = 0: the node regresses at
    -3/2 n J2 (R/p)^2, the periapsis advances at 3 n J2 (R/p)^2)
        n_mean [1 + 3/2 J2 (R/p)^2 sqrt(1 - e^2)] + 3/2 n_mean J2 (R/p)^2,  n_mean = sqrt(mu / a_mean^3).
    (A circular orbit of radius r0 checks it: the rate is then sqrt(mu/r0^3 (1 + 3/2 J2 (R/r0)^2)).)"""
    v2 = v_radial**2 + v_transverse**2
    a = 1.0 / (2.0 / r - v2 / mu)
    h = r * v_transverse
    p = h * h / mu
    e2 = max(0.0, 1.0 - p / a)
    a_mean = a - j2 * radius**2 / a * ((a / r) ** 3 - (1.0 - e2) ** -1.5)
    n_mean = np.sqrt(mu / a_mean**3)
    eps = j2 * (radius / p) ** 2
    return n_mean * (1.0 + 1.5 * eps * np.sqrt(1.0 - e2) + 1.5 * eps)


def along_track_drift(t: np.ndarray, y: np.ndarray, n: float) -> float:
    """The secular rate of the along-track coordinate: least squares on 1, t, the orbit-frequency
    terms and t times them (which take up the small difference of the periodic terms' frequency
    from n that J2 brings)."""
    c, s = np.cos(n * t), np.sin(n * t)
    basis = np.stack([np.ones_like(t), t, c, s, t * c, t * s], axis=-1)
    return float(np.linalg.lstsq(basis, y, rcond=None)[0][1])


def test_j2_adds_the_along_track_drift_of_first_order_theory(point_mass_run):
    """The same formation with J2 (a variant built here, over eight orbits): the slaves start with
    the master's osculating semi-major axis but at periapsis, where (a/r)^3 > 1, so their mean
    semi-major axes are smaller by about 3 J2 R^2 / a * delta e (5.7 m for delta e = 3e-4) and
    they move ahead of the master at about 3/2 n of that, 18 m per orbit per 1e-4 of delta e, where
    CW (and the point-mass run) has closed ellipses: this is the deviation from CW.

    The drift fitted from the run agrees with the first-order prediction to 1 %. The theory's own
    error is of order J2 and of the master's J2-forced eccentricity (1.4e-3: its Kepler start is
    6.7e-4 slow for a circle under J2); a quadrature of the exact equatorial central-force motion
    put Kozai's figure 0.3 % from the exact mean rates when this test was written. The fit's error
    comes from periodic terms other than the orbit-frequency ones: over two orbits it reaches 2 %,
    over eight 0.3 % (so eight orbits, 2 s of run)."""
    _, point_mass = point_mass_run
    scenario = load_scenario(SCENARIO)
    scenario.environment.gravity.model = "zonal"
    scenario.environment.gravity.degree = 2
    a = scenario.spacecraft[0].orbit.semi_major_axis_km * 1e3
    n = np.sqrt(EARTH.gm / a**3)
    per_orbit = 2 * np.pi / n
    scenario.simulation.duration_s = 8 * per_orbit
    scenario.simulation.step_s, scenario.simulation.output_step_s = 20.0, 60.0
    rec = run_in_memory(scenario)[1]
    j2 = EARTH.zonal_j[2]

    def rate(name: str) -> float:
        r, v = rec[f"{name}/position_I"][0], rec[f"{name}/velocity_I"][0]
        rn = np.linalg.norm(r)
        return kozai_mean_longitude_rate(rn, r @ v / rn, np.linalg.norm(np.cross(r, v)) / rn, EARTH.gm,
                                         EARTH.gravity_radius, j2)

    for k, slave in enumerate(SLAVES, start=1):
        predicted = a * (rate(slave) - rate("master"))  # m/s along-track
        measured = along_track_drift(rec.t, hill_history(rec, slave)[:, 1], n)
        without_j2 = along_track_drift(point_mass.t, hill_history(point_mass, slave)[:, 1], n)
        assert predicted * per_orbit == pytest.approx(18.0 * k, rel=0.02)  # the estimate above
        assert measured == pytest.approx(predicted, rel=0.01), (slave, measured * per_orbit, predicted * per_orbit)
        assert abs(without_j2) < 0.01 * abs(predicted)  # point mass: CW's closed ellipse, no drift


def test_many_instances_move_as_each_would_alone():
    """Twelve satellites of formation.toml's vehicle in one system (72 coordinates: the run takes
    exudyn's sparse LU, simulation.linear_solver) against each one flown alone (6 coordinates,
    dense LU): the same trajectories, so the instances share nothing and the solver choice does not
    change the result. Tolerance 1 mm over 1000 s: round-off of two factorisations on 7e6 m
    coordinates (1e-9 m a step) is far below it, one wrong coupling far above."""
    from ggncs_mb import simulation

    base = load_scenario(SCENARIO)
    data = base.model_dump(mode="json", exclude_none=True)
    template = data["spacecraft"][1]
    data["spacecraft"] = [{**template, "name": f"sat{k}", "orbit": {**template["orbit"], "eccentricity": 2e-5 * k,
                                                                      "true_anomaly_deg": 0.01 * k}}
                          for k in range(12)]
    data["simulation"] = {**data["simulation"], "duration_s": 1000.0, "output_step_s": 100.0}
    data["outputs"] = {"plots": [], "relative_to": "sat0"}
    many = Scenario.model_validate(data)
    dense = simulation.exu.LinearSolverType.EigenDense
    assert simulation.linear_solver(many.simulation, 72, 12, dense) == simulation.exu.LinearSolverType.EigenSparse
    assert simulation.linear_solver(many.simulation, 6, 1, dense) == dense
    _, together = run_in_memory(many)
    for k in (0, 5, 11):
        alone = Scenario.model_validate({**data, "spacecraft": [data["spacecraft"][k]], "outputs": {"plots": []}})
        _, single = run_in_memory(alone)
        np.testing.assert_allclose(together[f"sat{k}/position_I"], single[f"sat{k}/position_I"], rtol=0, atol=1e-3)
        np.testing.assert_allclose(together[f"sat{k}/q_IB"], single[f"sat{k}/q_IB"], rtol=0, atol=1e-9)


def test_relative_plot_is_drawn_or_skipped_with_a_reason(tmp_path):
    """formation.toml a few output steps long: the relative plot is drawn; without relative_to the
    results have no relative channels and the plot is named as skipped, with the reason."""
    from ggncs_mb.pipeline import run_scenario
    from ggncs_mb.post.plots import why_not
    from ggncs_mb.results import Results

    scenario = load_scenario(SCENARIO)
    scenario.simulation.duration_s = 4 * scenario.simulation.output_step_s
    scenario.outputs.plots = ["relative"]
    outcome = run_scenario(scenario, tmp_path / "with", plots=True)
    assert "relative" in {p.stem for p in outcome.plot_paths} and "relative" not in outcome.plots_skipped
    results = Results.load(outcome.results_path)
    assert results.channel("slave2", "relative_position_L").frame == "L of master"
    assert "relative_position_L" not in results.channels["master"]
    scenario.outputs.relative_to = None
    outcome = run_scenario(scenario, tmp_path / "without", plots=True)
    assert "relative" not in {p.stem for p in outcome.plot_paths}
    assert "no relative-motion channels" in outcome.plots_skipped["relative"]
    assert why_not(Results.load(outcome.results_path), "relative") == outcome.plots_skipped["relative"]
