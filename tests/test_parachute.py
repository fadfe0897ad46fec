"""Parachutes as drag loads (``environment/parachute.py``, ``[[vehicles.X.parachutes]]``).

References: the terminal velocity sqrt(2 m g / (rho CD S)) of a body whose weight the drag balances
(Knacke, "Parachute Recovery Systems Design Manual", 1992, eq. 5-1's steady form); the inflation laws'
closed forms written here from the definitions (linear, and Knacke's n-power filling law CDS_0 (t/t_f)^n);
the Mach and altitude crossings found from the recorded state; the event order from the scenario's
own timers; the field names from the schema.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import tomli_w

from ggncs_mb.cli import main
from ggncs_mb.runner import run_events
from ggncs_mb.scenario import load_scenario
from ggncs_mb.scenario.loader import ScenarioError
from tests.helpers import make_scenario, run_in_memory, scenario_dict

MU = 3.986004415e14
R_POLE = 6356752.314245  # WGS84 polar radius: the geodetic altitude on the pole is |r| - R_POLE
RHO0, H = 1.225, 7249.0  # the exponential atmosphere given to every run (rho0 at 0 km, scale height)


def _scenario(parachutes, altitude_m, velocity_up_m_s, duration_s, output_step_s, mass_kg=50.0):
    """A capsule on the pole (no co-rotation wind, no sideways gravity), moving vertically."""
    return make_scenario(
        environment={"gravity": {"model": "point_mass"},
                     "atmosphere": {"model": "exponential", "rho0_kg_m3": RHO0, "scale_height_km": H / 1e3,
                                    "corotating": False}},
        vehicles={"capsule": {"body": {"mass_kg": mass_kg, "inertia_kg_m2": [10.0, 10.0, 10.0]},
                              "parachutes": parachutes}},
        spacecraft=[{"name": "lander", "vehicle": "capsule",
                     "orbit": {"type": "cartesian", "position_km": [0.0, 0.0, (R_POLE + altitude_m) / 1e3],
                               "velocity_km_s": [0.0, 0.0, velocity_up_m_s / 1e3]}}],
        simulation={"duration_s": duration_s, "output_step_s": output_step_s})


def _density(altitude_m):
    return RHO0 * np.exp(-np.asarray(altitude_m) / H)


@pytest.mark.parametrize("altitude_m", [500.0, 5000.0, 15000.0])
def test_terminal_velocity_under_a_full_parachute(altitude_m):
    """50 kg under CD S = 60 m^2 (open from t = 0), started at the terminal velocity of its start
    altitude and compared after 8 s (16 velocity time constants V_t / 2g) with sqrt(2 m g / (rho CD S))
    of the density and point-mass gravity at its recorded position. The density is not held: the
    capsule descends ~80 m, and the steady state lags the local value by about V_t^2 / (2 g H) (the
    rate of change of V_t along the descent times the time constant): below 8e-4 here, and the
    0.05 s hold of the force adds less; 0.5 % is the issue's tolerance (found: below 4e-4)."""
    m, cds = 50.0, 60.0
    g0 = MU / (R_POLE + altitude_m) ** 2
    v0 = math.sqrt(2 * m * g0 / (_density(altitude_m) * cds))
    scenario = _scenario([{"name": "main", "drag_area_m2": cds, "inflation_time_s": 0.0, "trigger": {"at_s": 0.0}}],
                         altitude_m, -v0, 8.0, 2.0, m)
    _, rec = run_in_memory(scenario)
    r = np.linalg.norm(rec["lander/position_I"][-1])
    expected = math.sqrt(2 * m * (MU / r**2) / (_density(r - R_POLE) * cds))
    assert -rec["lander/velocity_I"][-1][2] == pytest.approx(expected, rel=5e-3)
    force = rec["lander/force_parachutes_I"][-1]
    assert force[2] > 0.0 and abs(force[0]) + abs(force[1]) < 1e-9 * force[2]  # against the descent


def _closed_form(t, t_trigger, areas, opens, t_f, n):
    """Drag area of stage k: CDS_{k-1} + (CDS_k - CDS_{k-1}) ((t - t_k) / t_f)^n, written from the law."""
    if t < t_trigger:
        return 0.0
    tau = t - t_trigger
    k = max(i for i, t0 in enumerate(opens) if t0 <= tau + 1e-12)
    previous = areas[k - 1] if k else 0.0
    return previous + (areas[k] - previous) * min(1.0, (tau - opens[k]) / t_f) ** n


@pytest.mark.parametrize(("law", "n"), [("linear", 1.0), ("n_power", 2.0), ("n_power", 6.0)])
def test_the_drag_area_channel_follows_the_inflation_law(law, n):
    """A reefed parachute (10 then 40 m^2, disreefed 2 s after its trigger at 0.5 s, each stage filling
    in 1 s) against the closed form at every output instant, which are update instants of the load
    (0.1 s and 0.05 s): equal to rounding (1e-12 m^2)."""
    chute = {"name": "main", "drag_area_m2": [10.0, 40.0], "disreef_after_s": [2.0], "inflation_time_s": 1.0,
             "inflation_law": law, "inflation_exponent": n, "trigger": {"at_s": 0.5}}
    _, rec = run_in_memory(_scenario([chute], 3000.0, -5.0, 4.0, 0.1))
    expected = [_closed_form(t, 0.5, [10.0, 40.0], [0.0, 2.0], 1.0, n) for t in rec.t]
    assert np.abs(rec["lander/parachute_main_drag_area_m2"][:, 0] - expected).max() < 1e-12
    assert max(expected) == 40.0 and 0.0 < expected[10] < 10.0  # both stages and a partial fill are sampled


def _crossing(t, value, threshold):
    """The time ``value`` (sampled at t) falls below ``threshold``, linearly interpolated."""
    k = int(np.argmax(value < threshold))
    return t[k - 1] + (threshold - value[k - 1]) * (t[k] - t[k - 1]) / (value[k] - value[k - 1])


def test_mach_and_altitude_triggers_fire_within_one_update_interval_of_the_crossing():
    """Thrown up at 300 m/s from 10 km (no drag before the trigger: the body has no surface), the
    drogue fires at Mach 0.9; falling back, the main fires below 9 990 m. The crossings are found from
    the recorded velocity and altitude (output step 0.02 s; the speed of sound sqrt(gamma g H) of the
    isothermal exponential atmosphere, gamma = 1.4, g = 9.80665 m/s^2); each trigger event lies in
    [crossing, crossing + update interval 0.1 s]."""
    chutes = [{"name": "drogue", "drag_area_m2": 1e-3, "trigger": {"mach_below": 0.9}, "update_interval_s": 0.1},
              {"name": "main", "drag_area_m2": 1e-3, "trigger": {"altitude_below_m": 9990.0}}]
    built, rec = run_in_memory(_scenario(chutes, 10000.0, 300.0, 62.0, 0.02))
    events = {e["parachute"]: e["time_s"] for e in run_events(built) if e["kind"] == "parachute_trigger"}
    speed_of_sound = math.sqrt(1.4 * 9.80665 * H)
    r = rec["lander/position_I"]
    t_mach = _crossing(rec.t, np.abs(rec["lander/velocity_I"][:, 2]) / speed_of_sound, 0.9)
    t_alt = _crossing(rec.t[rec.t > 30.0], (np.linalg.norm(r, axis=1) - R_POLE)[rec.t > 30.0], 9990.0)
    assert t_mach <= events["drogue"] <= t_mach + 0.1 + 1e-9
    assert t_alt <= events["main"] <= t_alt + 0.1 + 1e-9


def test_reefing_release_and_a_chained_main_give_their_events_in_order():
    """Drogue: trigger at 0.5 s, reefed stage disreefed 1 s later, each stage filling in 0.4 s, released
    1 s after fully inflated (2.9 s); main: 0.3 s after the drogue's release, released at 5 s. The
    events come in that order at those times, and the drogue's area and force are zero once released."""
    chutes = [{"name": "drogue", "drag_area_m2": [1.0, 3.0], "disreef_after_s": [1.0], "inflation_time_s": 0.4,
               "trigger": {"at_s": 0.5}, "release": {"after": {"parachute": "drogue", "event": "inflated",
                                                                "delay_s": 1.0}}},
              {"name": "main", "drag_area_m2": 20.0, "inflation_time_s": 0.4,
               "trigger": {"after": {"parachute": "drogue", "event": "release", "delay_s": 0.3}},
               "release": {"at_s": 5.0}}]
    built, rec = run_in_memory(_scenario(chutes, 3000.0, -20.0, 6.0, 0.1))
    got = [(e["parachute"], e["kind"].removeprefix("parachute_"), round(e["time_s"], 9)) for e in run_events(built)]
    assert got == [("drogue", "trigger", 0.5), ("drogue", "disreef", 1.5), ("drogue", "inflated", 1.9),
                   ("drogue", "release", 2.9), ("main", "trigger", 3.2), ("main", "inflated", 3.6),
                   ("main", "release", 5.0)]
    after = rec.t > 2.95
    assert np.all(rec["lander/parachute_drogue_drag_area_m2"][after] == 0.0)
    assert np.all(rec["lander/parachute_drogue_force_I"][after] == 0.0)
    assert np.all(rec["lander/parachute_drogue_state"][after] == 3.0)
    assert np.all(rec["lander/parachute_main_drag_area_m2"][(rec.t > 3.6) & (rec.t < 4.95)] == 20.0)


def _check(tmp_path, parachutes, atmosphere="exponential"):
    data = scenario_dict()
    data["environment"]["atmosphere"] = {"model": atmosphere}
    data["vehicles"]["bus"]["parachutes"] = parachutes
    data["vehicles"]["bus"]["body"]["surface"] = {"model": "cannonball", "area_m2": 1.0, "drag_coefficient": 2.2}
    path = tmp_path / "s.toml"
    path.write_text(tomli_w.dumps(data))
    return path


GOOD = {"name": "main", "drag_area_m2": 10.0, "trigger": {"at_s": 1.0}}
CANOPY = {"mass_kg": 5.0, "diameter_m": 8.0, "riser_length_m": 10.0, "riser_stiffness_N_m": 1e5}  # a body on a riser
BAD = [
    ("no trigger", [{"name": "main", "drag_area_m2": 10.0}], "vehicles.bus.parachutes[0].trigger",
     "required field is missing"),
    ("empty trigger", [{**GOOD, "trigger": {}}], "vehicles.bus.parachutes[0].trigger", "exactly one of"),
    ("two triggers", [{**GOOD, "trigger": {"at_s": 1.0, "mach_below": 2.0}}], "vehicles.bus.parachutes[0].trigger",
     "got mach_below, at_s"),
    ("negative area", [{**GOOD, "drag_area_m2": [10.0, -5.0]}, ], "vehicles.bus.parachutes[0].drag_area_m2",
     "greater than 0"),
    ("stages without times", [{**GOOD, "drag_area_m2": [10.0, 50.0]}], "vehicles.bus.parachutes[0]",
     "one disreef_after_s per stage"),
    ("unknown parachute", [GOOD, {**GOOD, "name": "drogue", "trigger": {"after": {"parachute": "mian"}}}],
     "vehicles.bus", "parachutes.1.trigger.after.parachute: no parachute named 'mian'"),
    ("loop", [{**GOOD, "trigger": {"after": {"parachute": "drogue"}}},
              {**GOOD, "name": "drogue", "trigger": {"after": {"parachute": "main", "event": "release"}}}],
     "vehicles.bus", "wait on each other"),
    ("canopy without inertia or shape", [{**GOOD, "canopy": {k: v for k, v in CANOPY.items() if k != "diameter_m"}}],
     "vehicles.bus.parachutes[0].canopy", "expected inertia_kg_m2 or diameter_m"),
    ("unknown riser", [{**GOOD, "canopy": {**CANOPY, "riser": "chain"}}], "vehicles.bus.parachutes[0].canopy.riser",
     "tension_only"),
    ("no riser length", [{**GOOD, "canopy": {k: v for k, v in CANOPY.items() if k != "riser_length_m"}}],
     "vehicles.bus.parachutes[0].canopy.riser_length_m", "required field is missing"),
    ("zero riser stiffness", [{**GOOD, "canopy": {**CANOPY, "riser_stiffness_N_m": 0.0}}],
     "vehicles.bus.parachutes[0].canopy.riser_stiffness_N_m", "greater than 0"),
    ("impossible canopy inertia", [{**GOOD, "canopy": {**CANOPY, "inertia_kg_m2": [1.0, 1.0, 5.0]}}],
     "vehicles.bus.parachutes[0].canopy", "triangle inequality"),
]


@pytest.mark.parametrize(("case", "parachutes", "field", "what"), BAD, ids=[b[0] for b in BAD])
def test_bad_parachutes_are_scenario_errors_naming_the_field(tmp_path, case, parachutes, field, what, capsys):
    """Each is refused by ``ggncs check`` (exit status 2) with the field's path and what was expected."""
    path = _check(tmp_path, parachutes)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert any(field in m and what in m for m in info.value.messages), info.value.messages
    assert main(["check", str(path)]) == 2


def test_parachutes_without_an_atmosphere_are_refused(tmp_path, capsys):
    """Parachutes with no air name the field and why; a good parachute passes the check, which lists it."""
    with pytest.raises(ScenarioError) as info:
        load_scenario(_check(tmp_path, [GOOD], atmosphere="none"))
    assert info.value.messages == ["vehicles.bus.parachutes: need an atmosphere (environment.atmosphere.model "
                                   "is 'none')"]
    assert load_scenario(_check(tmp_path, [GOOD])).vehicles["bus"].parachutes[0].name == "main"
    capsys.readouterr()
    assert main(["check", str(_check(tmp_path, [GOOD]))]) == 0
    assert "parachutes    vehicles.bus: main (10 m^2, at_s 1), held 0.05 s" in capsys.readouterr().out


def test_a_run_stops_after_a_parachute_event(tmp_path, capsys):
    """after_event on the main's 'parachute_inflated' (triggered at 0.5 s, filling in 1 s: inflated at
    1.5 s by the scenario's own timer) with 0.3 s of delay: the run stops at the first output instant at
    or after 1.8 s (outputs every 0.1 s), its stop record naming the event's time; a stop naming a
    parachute the vehicle has not is refused at check, naming the field."""
    from ggncs_mb.results import Results
    from ggncs_mb.runner import run_to_results
    from ggncs_mb.scenario import scenario_from_dict

    chute = {"name": "main", "drag_area_m2": 40.0, "inflation_time_s": 1.0, "trigger": {"at_s": 0.5}}
    stop = {"when": "after_event", "event": "parachute_inflated", "parachute": "main", "delay_s": 0.3}
    data = _scenario([chute], 3000.0, -5.0, 10.0, 0.1).model_dump(mode="json", exclude_none=True)
    data["simulation"]["stop"] = [stop]
    res = Results.load(run_to_results(scenario_from_dict(data), tmp_path).results_path)
    assert res.metadata["status"] == "stopped" and res.stop["event_time_s"] == pytest.approx(1.5, abs=1e-9)
    assert res.time[-1] == pytest.approx(1.8, abs=1e-9)
    data["simulation"]["stop"] = [{**stop, "parachute": "drogue"}]
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(data))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "simulation.stop[0].parachute" in err and "no parachute 'drogue'" in err, err
