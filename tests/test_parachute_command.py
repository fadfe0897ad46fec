"""The parachute triggers' semantics at the edges: the mission manager's deploy command (``trigger =
{ mode = ... }``) refused at ``check`` when it can never fire, and a state trigger already satisfied
at the start, which fires at once (a level, not a crossing) and which ``ggncs check`` warns of.

References: the start's altitude, Mach number and dynamic pressure written here from the initial
state (on the pole of the WGS84 ellipsoid the geodetic altitude is |r| - b; Mach V / sqrt(gamma g H)
of the isothermal exponential atmosphere, q = rho0 exp(-h / H) V^2 / 2); the field names from the
schema. (The deploy on a mode switch in a run is in ``tests/test_air_data.py``.)
"""

from __future__ import annotations

import math
import re

import pytest

from ggncs_mb.cli import main
from ggncs_mb.runner import run_events
from ggncs_mb.scenario import scenario_from_dict
from ggncs_mb.scenario.parachute_schema import start_trigger_warnings
from tests.helpers import run_in_memory
from tests.test_air_data import _write, assert_refused, entry_with_deploy

B = 6356752.314245  # WGS84 polar radius
RHO0, H, GM = 1.225, 7200.0, 3.986004415e14  # the project's Earth GM


def _mode_refusals() -> list[tuple[str, dict, str, str]]:
    unknown = entry_with_deploy()
    unknown["vehicles"]["bus"]["parachutes"][0]["trigger"] = {"mode": "decent"}
    no_gnc = entry_with_deploy()
    no_gnc["spacecraft"][0].pop("gnc")
    never = entry_with_deploy(events=[])
    initial = entry_with_deploy(events=[], initial_mode="descent")
    both = entry_with_deploy()
    both["vehicles"]["bus"]["parachutes"][0]["trigger"] = {"mode": "descent", "at_s": 3.0}
    where = "vehicles.bus.parachutes[0].trigger.mode"
    return [
        ("unknown mode", unknown, where,
         "'decent' is not one of the GNC modes of 'lander' (entry, descent, slow, low)"),
        ("no GNC", no_gnc, where, "spacecraft 'lander' has no library GNC"),
        ("never switched into", never, where, "no event of 'lander' switches to 'descent', so it can never fire"),
        ("the initial mode", initial, where, "no event of 'lander' switches to 'descent'"),
        ("two triggers", both, "vehicles.bus.parachutes[0].trigger", "got at_s, mode"),
    ]


@pytest.mark.parametrize(("case", "data", "field", "what"), _mode_refusals(), ids=[r[0] for r in _mode_refusals()])
def test_a_deploy_command_that_cannot_fire_is_refused(tmp_path, capsys, case, data, field, what):
    """A mode trigger needs a library GNC with that mode and an event switching into it (the initial
    mode is never switched into); each case is refused at ``ggncs check``, exit 2, naming the field."""
    assert_refused(tmp_path, data, field, what)


def _falling(trigger: dict, h0: float = 3000.0, v_down: float = 200.0) -> dict:
    """A 500 kg cannonball on the Earth's north pole falling at v_down from h0 (air at rest, the
    exponential atmosphere rho0 1.225 kg/m^3, H = 7.2 km), with one parachute on ``trigger``."""
    data = entry_with_deploy()
    data["spacecraft"][0].pop("gnc")
    data["vehicles"]["bus"]["sensors"] = []
    data["vehicles"]["bus"]["actuators"] = []
    data["vehicles"]["bus"]["parachutes"] = [{"name": "main", "drag_area_m2": 20.0, "inflation_time_s": 0.2,
                                              "trigger": trigger}]
    data["spacecraft"][0]["orbit"] = {"type": "cartesian", "position_km": [0.0, 0.0, (B + h0) / 1e3],
                                      "velocity_km_s": [0.0, 0.0, -v_down / 1e3]}
    data["simulation"] = {"duration_s": 0.5, "output_step_s": 0.1}
    return data


def test_a_state_trigger_satisfied_at_the_start_fires_at_once_and_check_warns(tmp_path, capsys):
    """Started at 3000 m, falling at 200 m/s: the start's altitude (3000 m), Mach (200 / sqrt(1.4 g H),
    0.62 with g = GM / a^2 of the atmosphere's base) and q (rho0 exp(-3000/7200) 200^2 / 2, 16.1 kPa) are
    each already below a trigger of altitude_below_m 4000, mach_below 0.8, dynamic_pressure_below_pa
    20 000: each fires at the first update, t = 0 (a level: 'fires when the condition holds'), and
    ``ggncs check`` says so naming the field and the start's value (exit 0: it is valid). Triggers not
    yet satisfied (2000 m, Mach 0.5, 10 kPa) draw no warning. The value in the note (6 digits) is
    within 0.2 m and 3e-5 of the hand values: the start given on the inertial z axis is 0.1 deg off the
    Earth's pole of date (precession since J2000), 0.08 m of geodetic height, 1.1e-5 of the density."""
    a = math.sqrt(1.4 * GM / 6378137.0**2 * H)
    q0 = 0.5 * RHO0 * math.exp(-3000.0 / H) * 200.0**2
    assert 200.0 / a < 0.8 and q0 < 20000.0
    cases = (("altitude_below_m", 4000.0, 2000.0, "altitude", 3000.0, 0.2),
             ("mach_below", 0.8, 0.5, "mach", 200.0 / a, 3e-5 * 200.0 / a),
             ("dynamic_pressure_below_pa", 20000.0, 10000.0, "dynamic pressure", q0, 3e-5 * q0))
    for field, satisfied, not_yet, name, value, tolerance in cases:
        data = _falling({field: satisfied})
        built, _ = run_in_memory(scenario_from_dict(data))
        assert next((e["kind"], e["time_s"]) for e in run_events(built)) == ("parachute_trigger", 0.0)
        capsys.readouterr()
        assert main(["check", _write(tmp_path, data)]) == 0
        out = capsys.readouterr().out
        found = re.search(rf"warning: vehicles\.bus\.parachutes\[0\]\.trigger\.{field}: spacecraft 'lander' "
                          rf"starts at {name} ([0-9.e+-]+)[^,]*, already below {satisfied:g}.*deploys at the first "
                          r"update \(t = 0\)", out)
        assert found is not None, out
        assert float(found.group(1)) == pytest.approx(value, abs=tolerance)
        assert start_trigger_warnings(scenario_from_dict(_falling({field: not_yet}))) == []


def test_check_lists_the_deploy_command_and_the_air_data_sensor(tmp_path, capsys):
    """A valid deploy command passes ``ggncs check`` (exit 0, no warning: a mode trigger is not a state
    trigger), which lists the parachute's trigger and the ideal air-data sensor."""
    assert main(["check", _write(tmp_path, entry_with_deploy())]) == 0
    out = capsys.readouterr().out
    assert "drogue (5 m^2, on entering GNC mode descent)" in out
    assert "sensor 'fads': air_data at 10 Hz; ideal" in out and "warning" not in out
