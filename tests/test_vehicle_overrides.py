"""One vehicle, several instances (seed 4.2: 'the data segments in each satellite block are properly
shielded from each other'): per-instance overrides of the definition, no shared state, own random
streams. References: the values written in the scenario (an override's mass is the mass built),
exact equality for bit-for-bit reproduction, and the noise's own statistics for 'different'."""

import copy

import numpy as np
import pytest
import tomli_w

from ggncs_mb.assembly import build
from ggncs_mb.cli import main
from ggncs_mb.scenario import scenario_from_dict
from ggncs_mb.scenario.loader import ScenarioError
from tests.helpers import run_in_memory, scenario_dict

PANEL = {"name": "panel", "type": "rigid", "mass_kg": 20.0, "inertia_kg_m2": [5.0, 1.0, 5.0],
         "center_of_mass_A_m": [0.0, 1.5, 0.0], "joint": {"type": "fixed", "position_G_m": [0.0, 0.5, 0.0]}}
GYRO = {"type": "gyro", "name": "gyro", "rate_hz": 10.0, "angle_random_walk_deg_rt_h": 0.5}
STAR_TRACKER = {"type": "star_tracker", "name": "st", "rate_hz": 1.0, "noise_cross_boresight_arcsec": 5.0}


def two_instances(overrides=None, **vehicle):
    """The helpers' scenario with a second instance 'sat2' of vehicle 'bus' (same orbit and attitude)."""
    data = scenario_dict()
    data["vehicles"]["bus"].update(copy.deepcopy(vehicle))
    second = {**copy.deepcopy(data["spacecraft"][0]), "name": "sat2"}
    if overrides is not None:
        second["vehicle_overrides"] = overrides
    data["spacecraft"].append(second)
    return data


def test_overrides_apply_to_their_instance_only():
    scenario = scenario_from_dict(two_instances({"body": {"mass_kg": 650.0}, "appendages": {"panel": {
        "mass_kg": 35.0}}, "sensors": {"st": {"noise_cross_boresight_arcsec": 1.0}}},
        appendages=[PANEL], sensors=[GYRO, STAR_TRACKER]))
    first, second = (scenario.vehicle_of(sc) for sc in scenario.spacecraft)
    assert first is scenario.vehicles["bus"]  # no overrides: the definition itself
    assert (first.body.mass_kg, first.appendages[0].mass_kg) == (500.0, 20.0)
    assert (second.body.mass_kg, second.appendages[0].mass_kg) == (650.0, 35.0)
    assert second.body.inertia_kg_m2 == first.body.inertia_kg_m2  # tables merge: the rest stays
    assert second.appendages[0].center_of_mass_A_m == PANEL["center_of_mass_A_m"]
    assert [s.name for s in second.sensors] == ["gyro", "st"]  # entries merge by name
    assert second.sensors[1].noise_cross_boresight_arcsec == 1.0
    assert first.sensors[1].noise_cross_boresight_arcsec == 5.0
    assert second.sensors[0] == first.sensors[0]
    # the built spacecraft: each with its own mass (two instances of a vehicle with appendages also
    # need their own exudyn item names, which failed before)
    built = build(scenario)
    totals = [sc.total_mass for sc in built.spacecraft]
    assert totals == pytest.approx([520.0, 685.0], rel=1e-12)


def test_a_list_value_replaces_the_list():
    scenario = scenario_from_dict(two_instances({"sensors": [GYRO]}, sensors=[GYRO, STAR_TRACKER]))
    assert [s.name for s in scenario.vehicle_of(scenario.spacecraft[1]).sensors] == ["gyro"]
    assert [s.name for s in scenario.vehicle_of(scenario.spacecraft[0]).sensors] == ["gyro", "st"]


@pytest.mark.parametrize(("overrides", "message"), [
    ({"body": {"mass_kg": -1.0}}, "spacecraft[1].vehicle_overrides.body.mass_kg: expected greater than 0"),
    ({"body": {"mas_kg": 1.0}}, "spacecraft[1].vehicle_overrides.body.mas_kg: unknown key; did you mean 'mass_kg'?"),
    ({"sensors": {"gyro": {"angle_random_walk_deg_rt_h": -1.0}}},
     "spacecraft[1].vehicle_overrides.sensors.gyro.angle_random_walk_deg_rt_h: expected greater than or equal to 0"),
    ({"sensors": {"gyr0": {"rate_hz": 1.0}}}, "spacecraft[1].vehicle_overrides.sensors.gyr0: no entry named 'gyr0'"),
    ({"body": {"inertia_kg_m2": [1.0, 1.0, 5.0]}}, "spacecraft[1].vehicle_overrides.body.inertia_kg_m2: principal"),
])
def test_bad_overrides_name_the_field(overrides, message):
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(two_instances(overrides, sensors=[GYRO]))
    assert any(m.startswith(message) for m in info.value.messages), info.value.messages


def test_overrides_need_a_vehicle():
    data = scenario_dict()
    body = data["vehicles"]["bus"]["body"]
    data["spacecraft"][0] = {**data["spacecraft"][0], "vehicle": None, "body": body,
                             "vehicle_overrides": {"body": {"mass_kg": 1.0}}}
    del data["spacecraft"][0]["vehicle"]
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert any(m.startswith("spacecraft[0]: vehicle_overrides change a [vehicles] definition") for m in
               info.value.messages), info.value.messages


def test_cli_refuses_a_bad_override_with_status_2(tmp_path, capsys):
    path = tmp_path / "case.toml"
    path.write_text(tomli_w.dumps(two_instances({"body": {"mass_kg": -5.0}})))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: spacecraft[1].vehicle_overrides.body.mass_kg: expected greater than 0" in err
    assert "Traceback" not in err
    assert main(["run", str(path), "-o", str(tmp_path / "out")]) == 2
    assert not (tmp_path / "out").exists()


def _gyro_histories(seed: int):
    data = two_instances(sensors=[GYRO])
    data["simulation"] = {"duration_s": 60.0, "solver": "rk44", "step_s": 0.1, "output_step_s": 0.1, "seed": seed}
    _, rec = run_in_memory(scenario_from_dict(data))
    return rec["sat/sensor_gyro"][1:], rec["sat2/sensor_gyro"][1:], rec["sat/omega_B"][1:]


def test_two_instances_draw_their_own_noise_and_a_seed_reproduces_it():
    """Same vehicle, orbit and attitude: the true rates are equal, the gyro noise is not (each
    instance's gyro has its own stream, keyed by the instance's name). The same seed gives the
    same noise bit for bit, another seed other noise. 'Not equal' is made statistical: the two
    instances' noise samples are uncorrelated (|r| < 4 / sqrt(N) for N = 1800 values: a 4-sigma
    bound for independent streams), where a shared stream would give r = 1."""
    sat, sat2, truth = _gyro_histories(seed=7)
    np.testing.assert_array_equal(truth, _gyro_histories(seed=7)[2])
    noise1, noise2 = (sat - truth).ravel(), (sat2 - truth).ravel()
    assert np.std(noise1) > 0 and np.std(noise2) > 0
    r = np.corrcoef(noise1, noise2)[0, 1]
    assert abs(r) < 4 / np.sqrt(noise1.size), r
    again = _gyro_histories(seed=7)
    np.testing.assert_array_equal(sat, again[0])
    np.testing.assert_array_equal(sat2, again[1])
    other = _gyro_histories(seed=8)
    assert not np.array_equal(sat, other[0])


def test_check_names_the_overridden_fields(tmp_path, capsys):
    data = two_instances({"body": {"mass_kg": 650.0}, "sensors": {"gyro": {"rate_hz": 5.0}}}, sensors=[GYRO])
    data["outputs"]["relative_to"] = "sat"
    path = tmp_path / "case.toml"
    path.write_text(tomli_w.dumps(data))
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert ("spacecraft 'sat2': central body 650 kg (vehicle 'bus', overriding body.mass_kg, "
            "sensors.gyro.rate_hz)") in out
    assert "spacecraft 'sat': central body 500 kg (vehicle 'bus')" in out
    assert "relative      sat2 about 'sat'" in out


@pytest.mark.parametrize(("relative_to", "message"), [
    ("nobody", "outputs.relative_to: no spacecraft 'nobody' (spacecraft: sat, sat2)"),
    ([["sat", "sat"]], "outputs.relative_to[0]: 'sat' cannot be its own chief"),
    ([["sat", "sat2"], ["sat", "sat2"]], "outputs.relative_to: a deputy has one chief; named as a deputy more than "
                                         "once: sat2"),
    ([["sat", "ghost"]], "outputs.relative_to[0]: no spacecraft 'ghost'"),
])
def test_relative_to_names_the_scenarios_spacecraft(relative_to, message):
    data = two_instances()
    data["outputs"]["relative_to"] = relative_to
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert any(m.startswith(message) for m in info.value.messages), info.value.messages


def test_relative_pairs():
    data = two_instances()
    data["spacecraft"].append({**data["spacecraft"][1], "name": "sat3"})
    data["outputs"]["relative_to"] = "sat2"
    assert scenario_from_dict(data).relative_pairs() == [("sat2", "sat"), ("sat2", "sat3")]
    data["outputs"]["relative_to"] = [["sat", "sat3"]]
    assert scenario_from_dict(data).relative_pairs() == [("sat", "sat3")]
