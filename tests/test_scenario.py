"""Scenario schema: the seed scenario loads, round-trips through TOML, and bad input is named precisely."""

from pathlib import Path

import numpy as np
import pytest

from ggncs_mb.scenario import ScenarioError, load_scenario, parse_scenario, scenario_from_dict, scenario_to_toml
from tests.helpers import run_in_memory, scenario_dict

ROOT = Path(__file__).resolve().parents[1]
MOLNIYA = ROOT / "scenarios" / "molniya.toml"


def errors_of(data):
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data, source="bad.toml")
    return info.value.messages


def test_molniya_is_the_seed_orbit():
    """scenarios/molniya.toml flies the seed's orbit: Fig. 7 of the seed (section 4.1) publishes
    a = 26555 km, e = 0.7222, i = 63.4 deg, omega = 270.0 deg, T = 12.0 h for a 24 h ground track,
    "staying over Russia for a long time". Checked on the simulated trajectory, not on the file:

    - the time between two perigee passages rounds to the published 12.0 h (12 h +- 0.05 h; the
      60 s samples, refined by a parabola, resolve it to seconds);
    - the perigee and apogee radii are a (1 -+ e) of the published a, e (7377 and 45733 km) within
      J2's short-period variation: the elements are osculating at perigee, where J2 (R/r_p)^2 ~ 8e-4
      times a few shifts them from the mean orbit (measured: apogee 0.47 % higher; bound 1 %);
    - the inclination of r x v is 63.4 deg (0.05 deg: J2's short-period terms);
    - omega = 270 deg puts the perigee at the southernmost point (geocentric latitude -i, 0.1 deg);
    - the share of the period spent north of the equator is Kepler's for the published e and
      omega: 1 - M(nu = 90 deg) / pi = 0.919 (M the mean anomaly; 0.005 covers J2 and the sampling)."""
    sc = load_scenario(MOLNIYA)
    assert sc.simulation.duration_s == 86400.0  # the published 24 h track
    assert sc.environment.gravity.model == "zonal" and sc.environment.gravity.degree == 2
    _, rec = run_in_memory(sc)
    t, r_I, v_I = rec.t, rec["molniya/position_I"], rec["molniya/velocity_I"]
    radius = np.linalg.norm(r_I, axis=1)
    a, e, i_deg = 26555e3, 0.7222, 63.4

    def passage(k):  # parabola through the three samples around a sampled minimum of |r|
        y0, y1, y2 = radius[k - 1:k + 2]
        return t[k] + 0.5 * (t[1] - t[0]) * (y0 - y2) / (y0 - 2 * y1 + y2)

    minima = [k for k in range(1, len(t) - 1) if radius[k] < radius[k - 1] and radius[k] < radius[k + 1]]
    assert len(minima) == 1  # the run starts at perigee (true anomaly 0); the next one is 12 h on
    assert abs(passage(minima[0]) / 3600.0 - 12.0) <= 0.05
    assert radius.min() == pytest.approx(a * (1 - e), rel=1e-6)  # the start, at perigee
    assert radius.max() == pytest.approx(a * (1 + e), rel=1e-2)
    h_I = np.cross(r_I, v_I)
    inclination = np.degrees(np.arccos(h_I[:, 2] / np.linalg.norm(h_I, axis=1)))
    np.testing.assert_allclose(inclination, i_deg, atol=0.05)
    k = minima[0]
    assert np.degrees(np.arcsin(r_I[k, 2] / radius[k])) == pytest.approx(-i_deg, abs=0.1)
    eccentric = 2 * np.arctan(np.sqrt((1 - e) / (1 + e)) * np.tan(np.pi / 4))
    north = 1.0 - (eccentric - e * np.sin(eccentric)) / np.pi
    one_period = t <= passage(k)
    assert np.mean(r_I[one_period, 2] > 0.0) == pytest.approx(north, abs=0.005)


def test_every_shipped_scenario_loads():
    for path in sorted((ROOT / "scenarios").glob("*.toml")):
        load_scenario(path)


def test_round_trip_through_toml():
    sc = load_scenario(MOLNIYA)
    assert parse_scenario(scenario_to_toml(sc)).model_dump() == sc.model_dump()


def test_misspelt_key_is_named_with_a_suggestion():
    data = scenario_dict()
    orbit = data["spacecraft"][0]["orbit"]
    orbit["eccentricty"] = orbit.pop("eccentricity")
    messages = errors_of(data)
    assert "spacecraft[0].orbit.eccentricty: unknown key; did you mean 'eccentricity'?" in messages
    assert "spacecraft[0].orbit.eccentricity: required field is missing" in messages


def test_unknown_top_level_table():
    assert errors_of(scenario_dict(simulaton={"duration_s": 1.0})) == [
        "simulaton: unknown key; did you mean 'simulation'?"]


def test_negative_mass():
    data = scenario_dict(vehicles={"bus": {"body": {"mass_kg": -5.0, "inertia_kg_m2": [1.0, 1.0, 1.0]}}})
    assert errors_of(data) == ["vehicles.bus.body.mass_kg: expected greater than 0 (got -5.0)"]


def test_missing_field():
    data = scenario_dict()
    del data["simulation"]["duration_s"]
    assert errors_of(data) == ["simulation.duration_s: required field is missing"]


@pytest.mark.parametrize("inertia,what", [
    ([100.0, 100.0, 900.0], "triangle inequality"),
    ([100.0, -5.0, 50.0], "positive definite"),
    ([[10, 1, 0], [0, 10, 0], [0, 0, 10]], "symmetric"),
    ([1.0, 2.0], "3x3 matrix, 3 principal moments or 6 components"),
])
def test_non_physical_inertia(inertia, what):
    data = scenario_dict(vehicles={"bus": {"body": {"mass_kg": 5.0, "inertia_kg_m2": inertia}}})
    (message,) = errors_of(data)
    assert message.startswith("vehicles.bus.body.inertia_kg_m2: ") and what in message


def test_inertia_forms_agree():
    full = [[10.0, -1.0, 0.5], [-1.0, 12.0, 0.2], [0.5, 0.2, 9.0]]
    a = scenario_from_dict(scenario_dict(vehicles={"bus": {"body": {"mass_kg": 5.0, "inertia_kg_m2": full}}}))
    b = scenario_from_dict(scenario_dict(
        vehicles={"bus": {"body": {"mass_kg": 5.0, "inertia_kg_m2": [10.0, 12.0, 9.0, -1.0, 0.5, 0.2]}}}))
    np.testing.assert_array_equal(a.vehicles["bus"].body.inertia_si, b.vehicles["bus"].body.inertia_si)


def test_hyperbolic_kepler_orbit_is_refused():
    data = scenario_dict()
    data["spacecraft"][0]["orbit"]["eccentricity"] = 1.2
    assert errors_of(data) == ["spacecraft[0].orbit.eccentricity: expected less than 1 (got 1.2)"]


def test_perigee_below_the_surface():
    data = scenario_dict()
    data["spacecraft"][0]["orbit"].update(semi_major_axis_km=8000.0, eccentricity=0.3)
    (message,) = errors_of(data)
    assert message.startswith("spacecraft[0].orbit: periapsis radius 5600.000 km is below the surface")


def test_cartesian_state_inside_the_planet():
    data = scenario_dict()
    data["spacecraft"][0]["orbit"] = {"type": "cartesian", "position_km": [3000.0, 0, 0], "velocity_km_s": [0, 7, 0]}
    (message,) = errors_of(data)
    assert message.startswith("spacecraft[0].orbit.position_km: |r| = 3000.000 km is inside earth")


def test_unknown_orbit_type_and_vehicle():
    data = scenario_dict()
    data["spacecraft"][0]["orbit"]["type"] = "tle"
    assert errors_of(data) == ["spacecraft[0].orbit.type: expected 'kepler' or 'cartesian'"]
    data = scenario_dict()
    data["spacecraft"][0]["vehicle"] = "nope"
    assert errors_of(data) == ["spacecraft[0].vehicle: no [vehicles.nope] table (known: bus)"]


def test_attitude_checks():
    data = scenario_dict()
    data["spacecraft"][0]["attitude"] = {"q_IB": [1.0, 0.0, 0.3, 0.0]}
    (message,) = errors_of(data)
    assert message.startswith("spacecraft[0].attitude: expected q_IB to be a unit quaternion")
    data["spacecraft"][0]["attitude"] = {"euler_sequence": "322", "euler_angles_deg": [0, 0, 0]}
    assert "euler_sequence must be one of" in errors_of(data)[0]


def test_duplicate_spacecraft_names():
    data = scenario_dict()
    data["spacecraft"].append(dict(data["spacecraft"][0]))
    assert "spacecraft[1].name: 'sat' is used by more than one spacecraft" in errors_of(data)


def test_fixed_step_solver_needs_a_step():
    data = scenario_dict(simulation={"duration_s": 10.0, "solver": "rk44"})
    assert errors_of(data) == ["simulation: solver rk44 has a fixed step: give step_s"]


def test_toml_syntax_error_names_the_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[scenario\nname = 'x'\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value).startswith(f"{path}: TOML syntax error")


def test_several_spacecraft_share_one_definition():
    data = scenario_dict()
    data["spacecraft"].append({**data["spacecraft"][0], "name": "sat2"})
    sc = scenario_from_dict(data)
    assert sc.vehicle_of(sc.spacecraft[0]) is sc.vehicle_of(sc.spacecraft[1])
