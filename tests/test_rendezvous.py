"""Rendezvous flown in exudyn by the chaser's own GNC (issue 11, items 10-11).

References, none computed by the code under test:
- the Clohessy-Wiltshire equations in the target's LVLH frame as Fehse writes them (Automated
  Rendezvous and Docking of Spacecraft, 2003, section 3.2: x V-bar, y -H-bar, z R-bar), written
  again below; their transition matrix is scipy's matrix exponential of them, and the two-impulse
  transfer's impulses follow from it by a linear solve done here;
- the relative state of the chaser in the target's LVLH frame from the two spacecraft's true
  inertial states (the run's position_I/velocity_I channels), with L built here from its definition
  (z_L = -r/|r|, y_L = -h/|h|, x_L = y_L x z_L) and the rate seen in L, C_LI (v_c - v_t) - omega x rho;
- the issue's requirement: the hold point reached within 0.5 m and 0.01 m/s with realistic sensors.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

from ggncs_mb.scenario import scenario_from_dict
from ggncs_mb.scenario.loader import ScenarioError
from tests.helpers import hand_built_relative_state, run_in_memory, scenario_dict

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "rendezvous.toml"
MU = 3.986004418e14
A_KM = 6378.137 + 450.0


def fehse_a(n):
    """Fehse's CW equations (section 3.2) as x' = A x, x = [x, y, z, xd, yd, zd]:
    xdd = 2 n zd, ydd = -n^2 y, zdd = -2 n xd + 3 n^2 z."""
    a = np.zeros((6, 6))
    a[:3, 3:] = np.eye(3)
    a[3, 5], a[4, 1], a[5, 3], a[5, 2] = 2 * n, -n * n, -2 * n, 3 * n * n
    return a


def true_relative_state(rec, k, chaser="chaser", target="target"):
    """rho_L, rhodot_L of the chaser about the target at output sample k, from the truth."""
    r_t, v_t = rec[f"{target}/position_I"][k], rec[f"{target}/velocity_I"][k]
    return hand_built_relative_state(r_t, v_t, rec[f"{chaser}/position_I"][k], rec[f"{chaser}/velocity_I"][k])


def six_dof_thrusters():
    """Twelve thrusters: two along each B axis and sign, 0.5 m either side of the centre of mass."""
    out = []
    for i in range(3):
        j = (i + 1) % 3
        for sign in (1.0, -1.0):
            for offset in (0.5, -0.5):
                p, d = [0.0] * 3, [0.0] * 3
                p[j], d[i], p[i] = offset, sign, -sign * 0.6
                out.append({"position_G_m": p, "direction_G": d})
    return out


def ideal_cw_scenario(transfer_s=1500.0, point=(-100.0, 0.0, 0.0)):
    """A chaser 1 km behind a target on a circular orbit (point-mass gravity), ideal sensors (noise
    free, every second), ideal relative navigation, ideal throttled thrusters for the force and an
    ideal torquer for the attitude; one CW transfer, then a mode with no translational guidance."""
    sensors = [{"type": "star_tracker", "name": "st", "rate_hz": 1.0},
               {"type": "gyro", "name": "gyro", "rate_hz": 1.0},
               {"type": "gps", "name": "gps", "rate_hz": 1.0},
               {"type": "relative_gps", "name": "rgps", "rate_hz": 1.0, "target": "target"}]
    chaser = {"body": {"mass_kg": 500.0, "inertia_kg_m2": [100.0, 120.0, 80.0]}, "sensors": sensors,
              "actuators": [{"type": "torquer", "name": "tq", "rate_hz": 1.0},
                            {"type": "thrusters", "name": "rcs", "rate_hz": 1.0, "thrust_N": 10.0,
                             "specific_impulse_s": 220.0, "command": "force", "modulation": "proportional",
                             "thrusters": six_dof_thrusters()}]}
    target = {"body": {"mass_kg": 800.0, "inertia_kg_m2": [300.0, 300.0, 300.0]}}
    orbit_t = {"type": "kepler", "semi_major_axis_km": A_KM, "eccentricity": 0.0, "inclination_deg": 51.6,
               "raan_deg": 10.0, "arg_periapsis_deg": 0.0, "true_anomaly_deg": 30.0}
    orbit_c = dict(orbit_t, true_anomaly_deg=30.0 - math.degrees(1.0 / A_KM))
    data = scenario_dict(vehicles={"chaser": chaser, "target": target},
                         simulation={"duration_s": transfer_s + 100.0, "solver": "rk44", "step_s": 1.0,
                                     "output_step_s": 10.0, "seed": 0})
    data["spacecraft"] = [{"name": "target", "vehicle": "target", "orbit": orbit_t},
                          {"name": "chaser", "vehicle": "chaser", "orbit": orbit_c}]
    nav = {"star_tracker": "st", "gyro": "gyro", "gps": "gps", "orbit": "ideal", "relative_gps": "rgps"}
    data["spacecraft"][1]["gnc"] = {
        "rate_hz": 1.0, "navigation": nav, "relative_navigation": "ideal", "target": "target",
        "modes": [{"name": "transfer", "guidance": "inertial",
                   "translation": {"type": "cw_transfer", "point_L_m": list(point), "duration_s": transfer_s}},
                  {"name": "coast", "guidance": "inertial"}],
        "events": [{"to_mode": "coast", "from_mode": "transfer", "quantity": "phase_complete", "above": 0.5}],
        "control": {"natural_frequency_hz": 0.01, "damping_ratio": 0.8},
        "translation_control": {"max_force_N": 10.0}}
    return data


def test_cw_two_impulse_transfer_flown_in_exudyn_spends_the_analytic_delta_v():
    transfer_s, point = 1500.0, np.array([-100.0, 0.0, 0.0])
    _, rec = run_in_memory(scenario_from_dict(ideal_cw_scenario(transfer_s, tuple(point))))
    rho0, rhodot0 = true_relative_state(rec, 0)
    # the analytic impulses from the CW equations written above, at the target's mean motion
    n = math.sqrt(MU / (A_KM * 1e3) ** 3)
    phi = expm(fehse_a(n) * transfer_s)
    v_start = np.linalg.solve(phi[:3, 3:], point - phi[:3, :3] @ rho0)
    v_arrive = phi[3:, :3] @ rho0 + phi[3:, 3:] @ v_start
    analytic = np.linalg.norm(v_start - rhodot0) + np.linalg.norm(v_arrive)
    spent = rec["chaser/delta_v_thrusters"][-1, 0]
    # ideal sensors and actuators: what the thrusters gave is the two impulses exactly; 1e-6 (the
    # issue's bound) is far above the round-off of ~100 s of held forces
    assert spent == pytest.approx(analytic, rel=1e-6)
    assert rec["chaser/gnc_mode"][-1, 0] == 1.0  # the transfer completed and the chaser coasts
    # it arrives where CW said, within the linearisation's miss (second order in the 1 km
    # separation, ~1 m: tests/test_cw.py) against the 900 m travelled
    k_end = int(np.searchsorted(rec.t, transfer_s + 50.0))
    rho_end, _ = true_relative_state(rec, k_end)
    assert np.linalg.norm(rho_end - point) < 0.005 * 900.0


def rendezvous_data():
    with SCENARIO.open("rb") as f:
        return tomllib.load(f)


def final_approach_data(start_m=20.0, duration_s=260.0):
    """The rendezvous scenario's vehicles, sensors, filters and gains, from its final approach on:
    the chaser ``start_m`` behind the target on V-bar, approaching the 10 m hold point."""
    data = rendezvous_data()
    chaser = next(s for s in data["spacecraft"] if s["name"] == "chaser")
    radius_km = chaser["orbit"]["semi_major_axis_km"]
    chaser["orbit"]["true_anomaly_deg"] = -math.degrees(start_m / (radius_km * 1e3))
    gnc = chaser["gnc"]
    gnc["modes"] = [m for m in gnc["modes"] if m["name"] in ("approach", "final_hold")]
    gnc["events"] = [e for e in gnc["events"] if e["to_mode"] == "final_hold"]
    data["simulation"]["duration_s"] = duration_s
    data["outputs"] = {"plots": []}
    return data


def assert_held(rec, hold_L, window_s):
    """Over the last ``window_s`` of the run the true relative state is within the issue's bounds."""
    for k in np.nonzero(rec.t >= rec.t[-1] - window_s)[0]:
        rho, rhodot = true_relative_state(rec, k)
        assert np.linalg.norm(rho - hold_L) < 0.5, (rec.t[k], rho)
        assert np.linalg.norm(rhodot) < 0.01, (rec.t[k], rhodot)


@pytest.mark.parametrize("controller", ["pd", "lqr"])
def test_final_approach_reaches_the_10_m_hold_point_with_realistic_sensors(controller):
    """The short default-suite case: the rendezvous scenario's last two phases alone (straight-line
    V-bar approach from 20 m, then the hold), with its realistic sensors, filters and PWM thrusters;
    with the scenario's PD, and with LQR (Bryson's rule: 0.5 m, 0.01 m/s, 2e-3 m/s^2)."""
    data = final_approach_data()
    if controller == "lqr":
        data["spacecraft"][1]["gnc"]["translation_control"].update(
            controller="lqr", max_position_error_m=0.5, max_velocity_error_m_s=0.01, max_acceleration_m_s2=2e-3)
    _, rec = run_in_memory(scenario_from_dict(data))
    assert rec["chaser/gnc_mode"][-1, 0] == 1.0  # the approach completed: holding
    assert_held(rec, np.array([-10.0, 0.0, 0.0]), window_s=60.0)


@pytest.mark.slow  # 2700 s of flight with 40 Hz PWM instants: about 100 s on this machine
def test_rendezvous_scenario_brings_the_chaser_from_1_km_to_its_hold_point():
    _, rec = run_in_memory(scenario_from_dict(rendezvous_data()))
    modes = rec["chaser/gnc_mode"][:, 0]
    visited = [int(m) for k, m in enumerate(modes) if k == 0 or m != modes[k - 1]]
    assert visited == [0, 1, 2, 3, 4]  # far hold, transfer, hold at 100 m, approach, final hold
    rho0, _ = true_relative_state(rec, 0)
    assert np.linalg.norm(rho0 - [-1000.0, 0, 0]) < 0.1  # it did start 1 km behind on V-bar
    assert_held(rec, np.array([-10.0, 0.0, 0.0]), window_s=100.0)


def test_translational_guidance_without_relative_navigation_is_refused_by_name():
    data = ideal_cw_scenario()
    data["spacecraft"][1]["gnc"]["relative_navigation"] = "none"
    with pytest.raises(ScenarioError, match="translational guidance: it needs relative_navigation"):
        scenario_from_dict(data)


def test_every_translation_type_of_the_schema_builds_its_guidance():
    from types import SimpleNamespace

    from ggncs_mb.avionics.translation_guidance import CwTransfer, HoldPoint, StraightLineApproach, WaypointTransfers
    from ggncs_mb.scenario.instantiate_translation import make_translation

    data = ideal_cw_scenario()
    gnc = data["spacecraft"][1]["gnc"]
    gnc["modes"] = [
        {"name": "a", "guidance": "inertial", "translation": {"type": "hold", "point_L_m": [-50.0, 0, 0]}},
        {"name": "b", "guidance": "inertial",
         "translation": {"type": "approach", "point_L_m": [0.0, 0, 20.0], "speed_m_s": 0.1}},
        {"name": "c", "guidance": "inertial",
         "translation": {"type": "cw_transfer", "point_L_m": [-100.0, 0, 0], "duration_s": 900.0}},
        {"name": "d", "guidance": "inertial",
         "translation": {"type": "waypoints", "waypoints_L_m": [[-300.0, 0, 0], [-50.0, 0, 0]],
                         "durations_s": [1000.0, 800.0], "hold_s": 60.0, "burn_acceleration_m_s2": 0.004}},
        {"name": "e", "guidance": "inertial"}]
    gnc["events"] = []
    gnc["translation_control"] = {"controller": "lqr", "max_force_N": 5.0}
    section = scenario_from_dict(data).spacecraft[1].gnc
    built = make_translation(section, SimpleNamespace(mass=500.0, period_s=1.0))
    kinds = {name: type(g) for name, g in built.guidance.items()}
    assert kinds == {"a": HoldPoint, "b": StraightLineApproach, "c": CwTransfer, "d": WaypointTransfers}
    assert built.controller.controller == "lqr"
    assert built.guidance["c"].max_acceleration_m_s2 == pytest.approx(5.0 / 500.0)  # max_force_N / mass
    assert built.guidance["d"].max_acceleration_m_s2 == 0.004
