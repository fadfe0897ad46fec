"""Engines and user force/moment blocks (``environment/engine.py``, ``environment/user_load.py``,
``[[vehicles.X.engines]]``, ``[[vehicles.X.user_loads]]``).

References: Tsiolkovsky's rocket equation dv = Isp g0 ln(m0/m1) with g0 = 9.80665 m/s^2 and the burn
time m_p / mdot, mdot = F / (g0 Isp) (Sutton & Biblarz, "Rocket Propulsion Elements", eqs. 2-5 and
4-6); Euler's equation about a principal axis (omega' = M / I when the rate is along that axis);
uniform acceleration x = F t^2 / (2 m); the events' times from the scenario's own timers; the field
names from the schema. No gravity in the free-space cases (``gravity.model = "none"``): the burn is
all there is.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import tomli_w

from ggncs_mb.cli import main
from ggncs_mb.frames.quaternion import quat_to_matrix
from ggncs_mb.runner import run_events
from tests.helpers import make_scenario, run_in_memory, scenario_dict

G0 = 9.80665
DRY_KG = 500.0
INERTIA = [100.0, 120.0, 80.0]


def _engine(**changes):
    engine = {"name": "main", "thrust_N": 10000.0, "isp_s": 300.0, "direction_B": [1.0, 0.0, 0.0],
              "propellant_kg": 100.0, "ignition": {"at_s": 1.0}}
    return {**engine, **changes}


def _data(engines=(), user_loads=(), duration=33.0, output=1.0, attitude=None, body=None, environment=None,
          parachutes=(), stop=(), position_km=(7000.0, 0.0, 0.0)):
    vehicle = {"body": {"mass_kg": DRY_KG, "inertia_kg_m2": INERTIA, **(body or {})}}
    if engines:
        vehicle["engines"] = list(engines)
    if user_loads:
        vehicle["user_loads"] = list(user_loads)
    if parachutes:
        vehicle["parachutes"] = list(parachutes)
    sc = {"name": "s", "vehicle": "stage",
          "orbit": {"type": "cartesian", "position_km": list(position_km), "velocity_km_s": [0.0, 7.5, 0.0]}}
    if attitude is not None:
        sc["attitude"] = attitude
    simulation = {"duration_s": duration, "output_step_s": output, "solver": "rk44", "step_s": 0.05}
    if stop:
        simulation["stop"] = list(stop)
    return scenario_dict(environment=environment or {"gravity": {"model": "none"}}, vehicles={"stage": vehicle},
                         spacecraft=[sc], simulation=simulation)


def _run(data):
    from ggncs_mb.scenario import scenario_from_dict

    return run_in_memory(scenario_from_dict(data))


TURNED = {"q_IB": [0.8, 0.2, -0.4, 0.4]}  # normalised by the schema


def test_tsiolkovsky_in_free_space_and_its_first_order_mass_update():
    """100 kg of propellant on a 500 kg stage, 10 kN at Isp 300 s, thrust along x_B with the stage turned
    (no moment: it stays so). The delta-v is the rocket equation's 536.39 m/s, along C_IB x_B. The mass
    is held over each update interval at its value at the interval's start (the thrusters' path), so the
    delta-v falls short by about (mdot dt / 2) / m relative: 3.1e-4 at 0.1 s; the test asks for the
    error to stay below mdot dt / (2 m_dry) and to halve with the interval (ratio 1.9-2.1: first order).
    The direction holds to round-off (1e-12 of the delta-v)."""
    expected = 300.0 * G0 * math.log((DRY_KG + 100.0) / DRY_KG)
    mdot = 10000.0 / (G0 * 300.0)
    errors = []
    for dt in (0.1, 0.05):
        built, rec = _run(_data([_engine(update_interval_s=dt)], attitude=TURNED))
        dv_I = rec["s/velocity_I"][-1] - rec["s/velocity_I"][0]
        error = 1.0 - np.linalg.norm(dv_I) / expected
        assert 0.0 < error < mdot * dt / (2.0 * DRY_KG)
        errors.append(error)
        x_B_I = quat_to_matrix(rec["s/q_IB"][-1]) @ np.array([1.0, 0.0, 0.0])
        assert np.linalg.norm(dv_I / np.linalg.norm(dv_I) - x_B_I) < 1e-12
        assert rec["s/force_engines_I"][5] == pytest.approx(10000.0 * x_B_I, rel=1e-12, abs=1e-9)
        assert rec["s/engine_main_propellant_kg"][-1][0] == 0.0
        assert built.spacecraft[0].build.mass == DRY_KG  # the central body is dry again
    assert 1.9 < errors[0] / errors[1] < 2.1


def test_burn_time_events_and_channels():
    """The burnout comes m_p / mdot = 29.41995 s after the ignition at 1 s (the scheduled update at that
    instant: exact to the schedule's 1e-9 s rounding); the thrust channel is F while burning and the
    propellant channel falls at mdot (sampled at update instants: exact to round-off)."""
    mdot = 10000.0 / (G0 * 300.0)
    built, rec = _run(_data([_engine()]))
    events = [(e["kind"], e["time_s"]) for e in run_events(built)]
    assert events[0] == ("engine_ignition", 1.0)
    assert events[1][0] == "engine_burnout" and events[1][1] == pytest.approx(1.0 + 100.0 / mdot, abs=1e-9)
    t = rec.t
    burning = (t >= 1.0) & (t < 1.0 + 100.0 / mdot)
    assert np.all(rec["s/engine_main_thrust_N"][burning, 0] == 10000.0)
    assert np.all(rec["s/engine_main_thrust_N"][~burning, 0] == 0.0)
    propellant = rec["s/engine_main_propellant_kg"][:, 0]
    assert propellant[burning] == pytest.approx(100.0 - mdot * (t[burning] - 1.0), abs=1e-9)
    assert rec["s/engine_main_state"][0, 0] == 0.0 and rec["s/engine_main_state"][-1, 0] == 2.0
    force = rec["s/force_engines_I"]
    assert np.linalg.norm(force[burning], axis=1) == pytest.approx(10000.0, rel=1e-12)


def test_an_off_centre_engine_turns_the_stage_by_r_cross_F():
    """An engine 0.5 m off the centre of mass along y_B (the body's centre of mass at G = (0.2, 0, 0),
    the engine at G = (0.2, 0.5, 0)), thrust along x_B: the moment r x F = (0, 0, -0.5 F) about z, a
    principal axis, so the rate is along z alone and omega_z' = M_z / I_zz (Euler's equation, no
    gyroscopic term); the propellant has no inertia (tank radius 0), so I_zz is constant and
    omega_z(t_b) = M_z t_b / I_zz: RK4 integrates a linear rate exactly (round-off, 1e-10 relative)."""
    F, propellant = 200.0, 2.0
    mdot = F / (G0 * 300.0)
    burn = propellant / mdot
    engine = _engine(thrust_N=F, propellant_kg=propellant, position_G_m=[0.2, 0.5, 0.0], ignition={"at_s": 0.0})
    _, rec = _run(_data([engine], duration=40.0, output=1.0, body={"center_of_mass_G_m": [0.2, 0.0, 0.0]}))
    assert burn < 40.0
    expected = -0.5 * F * burn / INERTIA[2]
    omega = rec["s/omega_B"][-1]
    assert omega[2] == pytest.approx(expected, rel=1e-10)
    assert abs(omega[0]) + abs(omega[1]) < 1e-12 * abs(omega[2])
    assert rec["s/torque_engines_B"][1] == pytest.approx([0.0, 0.0, -0.5 * F], abs=1e-12)


def test_ignitions_after_another_engine_and_after_a_parachute():
    """Three engines: 'first' at 1 s, 'second' 2 s after the burnout of 'first' (a time known before the
    run: an update instant, exact), 'third' 0.5 s after a parachute's trigger at 2.03 s (known only when
    it happens: it ignites at the first engine update at or after 2.53 s, 2.6 s on the 0.1 s grid, and
    burns out exactly m_p / mdot later, the last interval's thrust averaged so that the propellant and
    the impulse are exact). The parachute flies 600 km up, its drag (below 1e-5 N) is nothing here. The
    stop 1 s after 'second''s burnout (8.88 s) ends the run at the next output instant, 10 s. The three
    burns along x_B give Isp g0 ln(503/500) to the first-order mass error (4e-5 relative at 0.1 s)."""
    small = {"thrust_N": 1000.0, "propellant_kg": 1.0}
    burn = 1.0 / (1000.0 / (G0 * 300.0))  # 2.942 s
    engines = [_engine(name="first", **small),
               _engine(name="second", ignition={"after": {"event": "engine_burnout", "engine": "first",
                                                          "delay_s": 2.0}}, **small),
               _engine(name="third", ignition={"after": {"event": "parachute_trigger", "parachute": "chute",
                                                         "delay_s": 0.5}}, **small)]
    environment = {"gravity": {"model": "none"}, "atmosphere": {"model": "exponential"}}
    data = _data(engines, duration=20.0, output=0.5, environment=environment,
                 parachutes=[{"name": "chute", "drag_area_m2": 1.0, "trigger": {"at_s": 2.03}}],
                 stop=[{"when": "after_event", "event": "engine_burnout", "engine": "second", "delay_s": 1.0}])
    from ggncs_mb.assembly import build
    from ggncs_mb.results import MemoryRecorder
    from ggncs_mb.scenario import scenario_from_dict
    from ggncs_mb.simulation import Simulation

    built = build(scenario_from_dict(data))
    rec = MemoryRecorder()
    summary = Simulation(built).run(rec)
    events = {(e["kind"], e.get("engine")): e for e in run_events(built)}
    assert events[("engine_ignition", "first")]["time_s"] == 1.0
    assert events[("engine_ignition", "second")]["time_s"] == pytest.approx(1.0 + burn + 2.0, abs=1e-9)
    assert "requested_s" not in events[("engine_ignition", "second")]
    third = events[("engine_ignition", "third")]
    assert third["time_s"] == pytest.approx(2.6, abs=1e-9) and third["requested_s"] == pytest.approx(2.53, abs=1e-9)
    assert events[("engine_burnout", "third")]["time_s"] == pytest.approx(2.6 + burn, abs=1e-9)
    assert summary.status == "stopped" and summary.end_time_s == pytest.approx(10.0)  # 8.884 + 1 -> 10.0
    assert rec["s/engine_third_propellant_kg"][-1][0] == 0.0
    masses = DRY_KG + np.array([3.0, 2.0, 1.0, 0.0])
    dv = np.linalg.norm(rec["s/velocity_I"][-1] - rec["s/velocity_I"][0])
    assert dv == pytest.approx(300.0 * G0 * np.log(masses[0] / masses[-1]), rel=1e-4)


USER_LOAD = """
import numpy as np

class Push:
    def __init__(self, parameters):
        self.force = np.array(parameters["force"], dtype=float)
        self.moment = np.array(parameters.get("moment", [0.0, 0.0, 0.0]), dtype=float)
        self.seen = []

    def load(self, t, state, flight):
        self.seen.append((t, state.mass, None if flight is None else flight["altitude"]))
        return self.force, self.moment


class WrongShape:
    def __init__(self, parameters):
        pass

    def load(self, t, state, flight):
        return [1.0, 2.0]


class NoLoad:
    def __init__(self, parameters):
        pass
"""


def _user_load(folder, class_name="Push", **changes):
    (folder / "loads.py").write_text(USER_LOAD)
    load = {"name": "push", "custom_class": f"loads.py:{class_name}", "allow_user_code": True,
            "parameters": {"force": [3.0, -4.0, 12.0], "moment": [0.0, 0.0, 0.8]}}
    return {**load, **changes}


def _write(folder, data):
    path = folder / "case.toml"
    path.write_text(tomli_w.dumps(data))
    return path


def _load_run(path):
    from ggncs_mb.assembly import build
    from ggncs_mb.results import MemoryRecorder
    from ggncs_mb.scenario import load_scenario
    from ggncs_mb.simulation import Simulation

    built = build(load_scenario(path, allow_user_code=True))
    rec = MemoryRecorder()
    assert Simulation(built).run(rec).status == "completed"
    return built, rec


@pytest.mark.parametrize("frame", ["I", "B"])
def test_a_constant_user_force_and_moment(tmp_path, frame):
    """A class returning a constant force (3, -4, 12) N and moment (0, 0, 0.8) N m on 500 kg at rest in
    free space: the displacement F t^2 / (2 m) along the force (in I, or in B turned by the start
    attitude: the moment about z, a principal axis, turns the stage, so in B the force is given with no
    moment and the stage does not turn), and with the moment the spin-up omega_z = M t / I_zz. RK4 is
    exact for these polynomials: 1e-9 relative, and 2e-8 m absolute for the round-off of coordinates of
    7000 km over 200 steps (1e-9 m each). The class sees the whole mass."""
    load = _user_load(tmp_path, force_frame=frame)
    data = _data(user_loads=[load], duration=10.0, output=1.0)
    data["spacecraft"][0]["orbit"]["velocity_km_s"] = [0.0, 0.0, 0.0]
    if frame == "B":
        load["parameters"]["moment"] = [0.0, 0.0, 0.0]
        data["spacecraft"][0]["attitude"] = TURNED
    built, rec = _load_run(_write(tmp_path, data))
    t = rec.t
    F = np.array([3.0, -4.0, 12.0])
    F_I = F if frame == "I" else quat_to_matrix(rec["s/q_IB"][0]) @ F
    displacement = rec["s/position_I"] - rec["s/position_I"][0]
    assert displacement == pytest.approx(np.outer(t**2, F_I) / (2.0 * DRY_KG), rel=1e-9, abs=2e-8)
    if frame == "I":
        assert rec["s/omega_B"][:, 2] == pytest.approx(0.8 * t / INERTIA[2], rel=1e-9)
        assert rec["s/force_user_push_I"][-1] == pytest.approx(F, rel=1e-12)
    instance = built.spacecraft[0].held_loads[0].perturbation.instance
    assert instance.seen[0] == (0.0, DRY_KG, None)  # no atmosphere: no flight parameters
    assert len(instance.seen) == 101  # every 0.1 s (the default update interval) over 10 s


def test_a_user_load_sees_the_runs_flight_parameters(tmp_path):
    """With an atmosphere the class is handed the flight parameters of the instant, the FlightOutputs
    computation: its altitude at the output instants (which are update instants) is the run's
    ``altitude`` channel there, to round-off."""
    load = _user_load(tmp_path, update_interval_s=1.0)
    data = _data(user_loads=[load], duration=5.0, output=1.0,
                 environment={"gravity": {"model": "point_mass"}, "atmosphere": {"model": "exponential"}})
    data["vehicles"]["stage"]["body"]["surface"] = {"model": "cannonball", "area_m2": 1.0}
    built, rec = _load_run(_write(tmp_path, data))
    seen = built.spacecraft[0].held_loads[-1].perturbation.instance.seen
    assert [s[0] for s in seen] == pytest.approx(list(rec.t))
    assert [s[2] for s in seen] == pytest.approx(rec["s/altitude"][:, 0], rel=1e-12)


def test_user_loads_need_both_opt_ins_and_a_class_that_fits(tmp_path, capsys):
    """The table's allow_user_code = false is refused at check naming the field; without
    --allow-user-code the class is not imported and a run is refused (exit 2, nothing written); a
    missing file, class or method is refused at check with --allow-user-code naming
    vehicles.stage.user_loads[0].custom_class; a class returning no (force, moment) pair ends the run as
    a scenario error naming the same field (exit 2, no traceback, no results)."""
    path = _write(tmp_path, _data(user_loads=[_user_load(tmp_path, allow_user_code=False)], duration=1.0))
    assert main(["check", str(path)]) == 2
    assert "user_loads[0]: custom_class runs your Python code" in capsys.readouterr().err

    path = _write(tmp_path, _data(user_loads=[_user_load(tmp_path)], duration=1.0))
    assert main(["check", str(path)]) == 0
    assert "(not imported: --allow-user-code" in capsys.readouterr().out
    assert main(["run", str(path), "-o", str(tmp_path / "out"), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "vehicles.stage.user_loads[0].custom_class: 'loads.py:Push' runs Python code" in err
    assert not (tmp_path / "out").exists()

    for custom_class, why in (("nothere.py:Push", "no file"), ("loads.py:Missing", "has no class 'Missing'"),
                              ("loads.py:NoLoad", "has no method load(t, state, flight)")):
        path = _write(tmp_path, _data(user_loads=[_user_load(tmp_path, custom_class=custom_class)], duration=1.0))
        assert main(["check", str(path), "--allow-user-code"]) == 2
        err = capsys.readouterr().err
        assert f"{path}: vehicles.stage.user_loads[0].custom_class: " in err and why in err

    path = _write(tmp_path, _data(user_loads=[_user_load(tmp_path, "WrongShape")], duration=1.0))
    assert main(["check", str(path), "--allow-user-code"]) == 0
    capsys.readouterr()
    assert main(["run", str(path), "-o", str(tmp_path / "out"), "--no-plots", "--allow-user-code"]) == 2
    err = capsys.readouterr().err
    assert f"{path}: vehicles.stage.user_loads[0].custom_class: load() returned [1.0, 2.0] at t = 0 s" in err
    assert "Traceback" not in err and not (tmp_path / "out" / "test.h5").exists()


@pytest.mark.parametrize(("change", "message"), [
    ({"propellant_kg": 0.0}, "engines[0].propellant_kg: expected greater than 0"),
    ({"thrust_N": -10.0}, "engines[0].thrust_N: expected greater than 0"),
    ({"isp_s": 0.0}, "engines[0].isp_s: expected greater than 0"),
    ({"direction_B": [0.0, 0.0, 0.0]}, "direction_B must not be zero"),
    ({"ignition": {}}, "expected exactly one of at_s, after"),
    ({"ignition": {"after": {"event": "engine_burnout", "engine": "other"}}}, "no engine named 'other'"),
    ({"ignition": {"after": {"event": "engine_burnout", "engine": "main"}}}, "waits on its own event"),
    ({"ignition": {"after": {"event": "engine_burnout"}}}, "needs engine"),
    ({"ignition": {"after": {"event": "parachute_trigger"}}}, "needs a parachute on this vehicle"),
    ({"ignition": {"after": {"event": "mode", "mode": "burn"}}}, "no library GNC whose modes switch"),
    ({"ignition": {"after": {"event": "capture"}}}, "needs a [[links]] docking link"),
])
def test_bad_engines_are_scenario_errors(tmp_path, capsys, change, message):
    """Each refusal names the engine's field (the schema's own bounds and the cross-checks)."""
    path = _write(tmp_path, _data([_engine(**change)], duration=1.0))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: " in err and message in err and "vehicles.stage" in err


def test_a_stop_on_an_engine_event_needs_the_engine(tmp_path, capsys):
    """after_event on engine_burnout without an engine (or naming another) can never fire: refused."""
    stop = {"when": "after_event", "event": "engine_burnout"}
    path = _write(tmp_path, _data(duration=1.0, stop=[stop]))
    assert main(["check", str(path)]) == 2
    assert "simulation.stop[0].event: an engine event ('engine_burnout') needs an engine" in capsys.readouterr().err
    path = _write(tmp_path, _data([_engine()], duration=1.0, stop=[{**stop, "engine": "aux"}]))
    assert main(["check", str(path)]) == 2
    assert "simulation.stop[0].engine: no engine 'aux' (engines: main)" in capsys.readouterr().err


def test_check_describes_engines(tmp_path, capsys):
    path = _write(tmp_path, _data([_engine()], duration=1.0))
    assert main(["check", str(path)]) == 0
    assert "engine        vehicles.stage: main, 10000 N, Isp 300 s, 100 kg (29.42 s burn), ignition at 1 s" \
        in capsys.readouterr().out


def test_engines_on_a_kinematic_tree_are_refused():
    """The tree's mass update is not supported (as for the thrusters): refused naming the engines."""
    from ggncs_mb.scenario.loader import ScenarioError

    data = _data([_engine()], duration=1.0)
    data["vehicles"]["stage"]["wheels"] = [{"name": "w", "axis_G": [0.0, 0.0, 1.0], "mass_kg": 1.0,
                                           "spin_inertia_kg_m2": 0.01, "transverse_inertia_kg_m2": 0.01}]
    with pytest.raises((ScenarioError, ValueError), match="engines main burn propellant on a spacecraft with "
                                                          "moving joints or wheels"):
        from ggncs_mb.scenario import scenario_from_dict

        scenario_from_dict(data)


def test_an_accelerometer_feels_the_engine():
    """The engine is a non-gravitational force: the flight parameters' load factor is |F| / (m g0) while it
    burns (the held thrust over the mass of the instant: 10 kN on 600 kg at ignition, 1.70)."""
    environment = {"gravity": {"model": "none"}, "atmosphere": {"model": "exponential"}}
    data = _data([_engine(ignition={"at_s": 0.0})], duration=2.0, output=1.0, environment=environment)
    data["vehicles"]["stage"]["body"]["surface"] = {"model": "cannonball", "area_m2": 1.0}
    _, rec = run_in_memory(make_scenario(**{k: v for k, v in data.items() if k != "scenario"}))
    mdot = 10000.0 / (G0 * 300.0)
    masses = DRY_KG + 100.0 - mdot * rec.t
    assert rec["s/load_factor"][:, 0] == pytest.approx(10000.0 / (masses * G0), rel=1e-6)


EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_the_deorbit_example_against_an_independent_integration(tmp_path, capsys):
    """``examples/deorbit_burn.toml`` through ``ggncs run``: a 400 N retro burn (Isp 290 s, 60 kg) from a
    400 km circular orbit with the capsule held inertial, against scipy's DOP853 (rtol 1e-12) of the
    same burn written here from its definition: point-mass gravity (the scenario's Earth GM), thrust
    along -y_I from 30 s for m_p / mdot with the mass m(t) = m0 - mdot (t - 30) decreasing continuously.
    The run holds the mass over each 0.5 s update, which the test's bound takes from the rocket
    equation: a velocity error below dv mdot dt / (2 m_dry) = 5.7e-3 m/s and a position error below it
    times the 490 s from the ignition (2.8 m); RK4's own error at 0.5 s is below 1e-6 m here. The burn
    time, the stop 60 s after the burnout, the propellant channel and the tank's inertia
    (0.4 m_p r^2 on each axis) are checked too."""
    from scipy.integrate import solve_ivp

    from ggncs_mb.results import Results

    assert main(["run", str(EXAMPLES / "deorbit_burn.toml"), "-o", str(tmp_path), "--no-plots", "-q"]) == 0
    assert "stopped: 63.4107 s after the engine_burnout event (at 456.589 s), t = 520 s" in capsys.readouterr().out
    results = Results.load(tmp_path / "deorbit_burn.h5")
    mu, F, isp, m0, m_p, t_ign = 3.986004415e14, 400.0, 290.0, 1060.0, 60.0, 30.0
    mdot = F / (G0 * isp)
    burn = m_p / mdot
    kinds = {e["kind"]: e["time_s"] for e in results.events}
    assert kinds["engine_ignition"] == t_ign and kinds["engine_burnout"] == pytest.approx(t_ign + burn, abs=1e-9)
    t = results.time
    assert t[-1] == 520.0 and results.stop["event_time_s"] == pytest.approx(t_ign + burn, abs=1e-9)

    def rhs(time, y, thrusting):
        r, v = y[:3], y[3:]
        a = -mu * r / np.linalg.norm(r) ** 3
        if thrusting:
            a = a + np.array([0.0, -F, 0.0]) / (m0 - mdot * (time - t_ign))
        return np.concatenate([v, a])

    y = np.concatenate([results["capsule/position_I"][0], results["capsule/velocity_I"][0]])
    for start, end, thrusting in ((0.0, t_ign, False), (t_ign, t_ign + burn, True), (t_ign + burn, t[-1], False)):
        y = solve_ivp(rhs, (start, end), y, args=(thrusting,), method="DOP853", rtol=1e-12, atol=1e-6).y[:, -1]
    dv = G0 * isp * np.log(m0 / (m0 - m_p))
    bound_v = dv * mdot * 0.5 / (2.0 * (m0 - m_p))
    assert np.linalg.norm(results["capsule/velocity_I"][-1] - y[3:]) < bound_v
    assert np.linalg.norm(results["capsule/position_I"][-1] - y[:3]) < bound_v * (t[-1] - t_ign)
    assert np.abs(results["capsule/omega_B"]).max() < 1e-12  # through the centre of mass: no moment
    assert results["capsule/engine_retro_propellant_kg"][-1, 0] == 0.0
    assert results["capsule/engine_retro_propellant_kg"][4, 0] == pytest.approx(m_p - mdot * (t[4] - t_ign))
    attrs = results.spacecraft_attrs["capsule"]  # as built: the central body with the full tank
    assert attrs["mass_kg"] == m0
    assert np.diag(attrs["inertia_B_kg_m2"]) == pytest.approx(np.array([600.0, 650.0, 500.0]) + 0.4 * m_p * 0.3**2)


def test_ignition_after_a_gnc_mode_switch():
    """nadir_pointing.toml's GNC switched into a 'hold' mode at its 3.5 s cycle (tests/test_stops.py's
    case); an engine waits on that switch with no delay. At one instant the held loads update before
    the avionics, so the engine sees the switch at its next update, 3.6 s on its 0.1 s grid: its
    ignition event says so, with the switch's 3.5 s as requested_s. The run stops at the first output
    instant after the ignition (4 s)."""
    from ggncs_mb.assembly import build
    from ggncs_mb.results import MemoryRecorder
    from ggncs_mb.scenario import scenario_from_dict
    from ggncs_mb.simulation import Simulation
    from tests.test_stops import gnc_switching

    data = gnc_switching([{"when": "after_event", "event": "engine_ignition", "spacecraft": "molniya"}])
    vehicle = data["spacecraft"][0]["vehicle"]
    data["vehicles"][vehicle]["engines"] = [_engine(thrust_N=1.0, propellant_kg=1.0,
                                                    ignition={"after": {"event": "mode", "mode": "hold"}})]
    built = build(scenario_from_dict(data))
    summary = Simulation(built).run(MemoryRecorder())
    ignition = next(e for e in run_events(built) if e["kind"] == "engine_ignition")
    assert ignition["time_s"] == pytest.approx(3.6, abs=1e-9) and ignition["requested_s"] == pytest.approx(3.5)
    assert summary.status == "stopped" and summary.end_time_s == pytest.approx(4.0)


def test_a_docked_stack_holds_the_engines_propellant_left():
    """tests/test_docking.py's free pair, the target burning an engine from t = 0 (0.01 N across the approach
    through its centre of mass, Isp 1 s: 1.02e-3 kg/s of its 1 kg, tank radius 0.5 m). After the capture the
    stack's mass is M_C + M_T + m_p(t) with m_p(t) = 1 - mdot t (the engine's 0.01 s updates are the output
    instants: exact), and its inertia holds the target's J_T + 0.4 m_p r^2 on each axis (a uniform sphere),
    both as the parallel-axis sum written here: to 1e-12 (round-off)."""
    from tests.test_docking import J_C, J_T, M_C, M_T
    from tests.test_docking import _data as docking_data
    from tests.test_stack_mass import _steiner

    data = docking_data(duration=2.5)
    data["vehicles"]["target"]["engines"] = [_engine(thrust_N=0.01, isp_s=1.0, propellant_kg=1.0, tank_radius_m=0.5,
                                                     direction_B=[0.0, 0.0, 1.0], ignition={"at_s": 0.0},
                                                     update_interval_s=0.01)]
    _, rec = _run(data)
    mdot = 0.01 / G0
    captured = np.flatnonzero(rec["c/link_c_t_state"][:, 0] > 0.0)
    assert len(captured) > 5
    for k in captured:
        m_p = 1.0 - mdot * rec.t[k]
        m_t = M_T + m_p
        assert rec["t/mass"][k, 0] == pytest.approx(m_t, rel=1e-12)
        assert rec["c/link_c_t_stack_mass"][k, 0] == pytest.approx(M_C + m_t, rel=1e-12)
        C_c, C_t = quat_to_matrix(rec["c/q_IB"][k]), quat_to_matrix(rec["t/q_IB"][k])
        c_c, c_t = rec["c/position_I"][k], rec["t/position_I"][k]
        com = (M_C * c_c + m_t * c_t) / (M_C + m_t)
        J = (C_c @ J_C @ C_c.T + _steiner(M_C, c_c - com)
             + C_t @ (J_T + 0.4 * m_p * 0.25 * np.eye(3)) @ C_t.T + _steiner(m_t, c_t - com))
        six = J[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]
        assert np.max(np.abs(rec["c/link_c_t_stack_inertia_I"][k] - six)) < 1e-12 * np.max(np.abs(J))
