"""A parachute's canopy as a body of its own on a riser (``ggncs_mb/bodies/canopy.py``,
``[vehicles.X.parachutes.canopy]``).

References: the energy balance of the two bodies (kinetic energy of both, translation and rotation,
the point-mass gravity's potential -mu m / r of each, the riser's elastic energy) against the work
of the forces the solver does not conserve: the held drag forces, summed exactly as they are applied
(F_k . (r(t_k+1) - r(t_k)) per hold interval), and the riser damping's dissipated power, integrated
here from its channel by the trapezoidal rule; the single-body parachute load
(``environment/parachute.py``, tested against the terminal velocity in tests/test_parachute.py)
for a rigid riser; the placement at deployment from its definition (riser length behind the
attachment point along -v_rel); the shell inertia from its textbook formula (bad canopy tables:
tests/test_parachute.py).
"""

from __future__ import annotations

import numpy as np
import pytest
import tomli_w

from ggncs_mb.builds import choose_build
from ggncs_mb.cli import main
from ggncs_mb.runner import run_events
from ggncs_mb.scenario import load_scenario
from tests.helpers import make_scenario, run_in_memory, scenario_dict

MU = 3.986004415e14
R_POLE = 6356752.314245
M_P, I_P = 200.0, np.diag([60.0, 60.0, 50.0])  # payload
M_C = 5.0  # canopy
P = "lander/parachute_main_"


def _canopy(**changes):
    return {"mass_kg": M_C, "diameter_m": 8.0, "lines_length_m": 6.0, "riser_attachment_G_m": [0.5, 0.0, 1.0],
            "riser_length_m": 10.0, "riser_stiffness_N_m": 1e5, "riser_damping_N_s_m": 300.0, **changes}


def _scenario(parachutes, duration_s, velocity_m_s=(20.0, 0.0, -80.0), omega_deg_s=(0.0, 0.0, 0.0),
              mass_kg=M_P, rho0=0.02, scale_height_km=7.0, step_s=1e-3, output_step_s=0.01):
    """A payload 3 km above the pole (no co-rotation) of an Earth with a thin exponential atmosphere
    (rho0 0.02 kg/m^3: Mars-like densities, so that the canopy's drag time constant
    m_c / (rho CDS v) is 0.08 s, 80 of the 1 ms steps its drag is held over), RK44."""
    return make_scenario(
        environment={"gravity": {"model": "point_mass"},
                     "atmosphere": {"model": "exponential", "rho0_kg_m3": rho0, "scale_height_km": scale_height_km,
                                    "corotating": False}},
        vehicles={"capsule": {"body": {"mass_kg": mass_kg, "inertia_kg_m2": np.diag(I_P).tolist()},
                              "parachutes": parachutes}},
        spacecraft=[{"name": "lander", "vehicle": "capsule",
                     "orbit": {"type": "cartesian", "position_km": [0.0, 0.0, (R_POLE + 3000.0) / 1e3],
                               "velocity_km_s": [v / 1e3 for v in velocity_m_s]},
                     "attitude": {"omega_B_deg_s": list(omega_deg_s)}}],
        simulation={"duration_s": duration_s, "output_step_s": output_step_s, "solver": "rk44", "step_s": step_s})


def _main(canopy=None, **changes):
    chute = {"name": "main", "drag_area_m2": 50.0, "inflation_time_s": 0.1, "inflation_law": "n_power",
             "trigger": {"at_s": 0.2}, **changes}
    return {**chute, "canopy": canopy} if canopy is not None else chute


def _energy(rec, held_work):
    """Kinetic + potential + riser energy + riser dissipation - work of the held drag forces (J)."""
    r, v, w = rec["lander/position_I"], rec["lander/velocity_I"], rec["lander/omega_B"]
    kinetic = 0.5 * M_P * np.sum(v * v, axis=1) + 0.5 * np.einsum("ni,ij,nj->n", w, I_P, w)
    kinetic = kinetic + rec[P + "canopy_kinetic_energy"][:, 0]
    potential = -MU * M_P / np.linalg.norm(r, axis=1) - MU * M_C / np.linalg.norm(rec[P + "canopy_position_I"], axis=1)
    power = rec[P + "riser_damping_power"][:, 0]
    dissipated = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(rec.t))])
    return kinetic, kinetic + potential + rec[P + "riser_energy"][:, 0] + dissipated - held_work


def test_the_riser_case_conserves_its_energy_balance():
    """A tumbling payload (60 and 20 deg/s, the riser fixed 0.5 m off its axis) moving down and
    sideways at 82 m/s; the canopy deploys at 0.2 s and fills in 0.1 s (n = 2): the riser snatches
    to 2.4 kN and the two bodies swing. From the deployment on, kinetic + potential + riser elastic
    energy + riser dissipation - canopy drag work stays constant to 1e-6 of the kinetic energy at
    deployment (the issue's bound; found 6e-8: RK44's error at 1 ms on the riser's 44 ms period
    and the trapezoidal rule on the damping power at the 10 ms outputs). The drag work is the
    canopy's channel, exact per solver step (the drag is held over each); the canopy placement is checked against its
    definition (L + lines behind the attachment point along -v_rel, at the attachment point's velocity,
    its axis z_C along v_rel and not turning)."""
    scenario = _scenario([_main(_canopy())], 1.0, omega_deg_s=(60.0, 20.0, 0.0))
    built, rec = run_in_memory(scenario)
    k = int(np.argmin(np.abs(rec.t - 0.2)))
    kinetic, energy = _energy(rec, rec[P + "canopy_aero_work"][:, 0])
    drift = np.abs(energy[k:] - energy[k]).max() / kinetic[k]
    assert drift < 1e-6, drift
    # the placement at the trigger (an update and output instant)
    C_IB = _matrix(rec["lander/q_IB"][k])
    arm_I = C_IB @ (np.array([0.5, 0.0, 1.0]))
    v = rec["lander/velocity_I"][k]
    r_att = rec["lander/position_I"][k] + arm_I
    v_att = v + C_IB @ np.cross(rec["lander/omega_B"][k], [0.5, 0.0, 1.0])
    assert np.allclose(rec[P + "canopy_position_I"][k], r_att - 16.0 * v / np.linalg.norm(v), atol=1e-6)
    assert np.allclose(rec[P + "canopy_velocity_I"][k], v_att, atol=1e-9)
    assert np.allclose(_matrix(rec[P + "canopy_q_IC"][k])[:, 2], v / np.linalg.norm(v), atol=1e-12)  # z_C along v
    assert np.all(rec[P + "canopy_omega_C"][k] == 0.0)
    tension = rec[P + "riser_tension"][:, 0]
    assert np.all(tension[:k] == 0.0) and tension.max() > 2000.0
    assert tension[k] < 1e-3  # placed unstretched: the round-off of positions of 6e6 m (1e-9 m) times k
    assert np.all(rec["lander/force_parachutes_I"] == 0.0)  # the drag goes to the canopy, not the payload
    # the payload feels the riser: its load factor is the tension over its weight at g0 (no other force)
    assert np.allclose(rec["lander/load_factor"][:, 0], tension / (M_P * 9.80665), rtol=1e-12, atol=1e-12)
    kinds = [e["kind"] for e in run_events(built)]
    assert kinds == ["parachute_trigger", "parachute_inflated"]


def _matrix(q):
    from ggncs_mb.frames.quaternion import quat_to_matrix

    return quat_to_matrix(np.asarray(q, dtype=float))


@pytest.mark.parametrize("riser", ["tension_only", "rigid"])
def test_a_slack_riser_pulls_only_when_tension_only(riser):
    """A snatch and its rebound: the payload on its own 20 m^2 parachute (at its centre of mass, from the
    start) decelerates at 4 m/s^2, the canopy deployed at 0.2 s on a 2 m^2 one at 17 m/s^2: the riser
    stretches (to 3 mm, 300 N), springs back and the canopy overshoots towards the payload. A
    tension_only riser then goes slack (the stretch down to -8 mm) and carries nothing there (tension
    0 wherever the stretch is not positive), a rigid one pushes (-30 N). The energy balance holds in
    both, with the payload's held drag's work summed per hold interval (its updates are the output
    instants): 1e-6 of the kinetic energy at deployment (found 1.7e-7 and 2e-10: the slack riser's
    switch between its laws inside a step costs RK44 its order there)."""
    brake = {"name": "brake", "drag_area_m2": 20.0, "inflation_time_s": 0.0, "trigger": {"at_s": 0.0},
             "update_interval_s": 0.01}
    chutes = [brake, _main(_canopy(riser=riser), drag_area_m2=2.0)]
    _, rec = run_in_memory(_scenario(chutes, 1.0, velocity_m_s=(0.0, 0.0, -80.0), output_step_s=0.01))
    k = int(np.argmin(np.abs(rec.t - 0.2)))
    force = rec["lander/force_parachutes_I"]
    payload_work = np.concatenate([[0.0], np.cumsum(np.sum(force[:-1] * np.diff(rec["lander/position_I"], axis=0),
                                                           axis=1))])
    kinetic, energy = _energy(rec, rec[P + "canopy_aero_work"][:, 0] + payload_work)
    assert np.abs(energy[k:] - energy[k]).max() / kinetic[k] < 1e-6
    tension, stretch = rec[P + "riser_tension"][k + 1:, 0], rec[P + "riser_stretch"][k + 1:, 0]
    if riser == "tension_only":
        assert np.any(stretch < -5e-3) and np.all(tension[stretch <= 0.0] == 0.0) and np.all(tension >= 0.0)
    else:
        assert np.any(stretch < 0.0) and tension.min() < -20.0


def test_a_rigid_riser_reproduces_the_single_body_parachute():
    """A vertical descent (80 m/s down, no rotation, the riser on the payload's axis) under a rigid
    riser against the parachute as a drag load at the centre of mass of one body of the payload's and
    canopy's mass together (205 kg), same trigger and inflation, its drag held over 1 ms as the
    canopy's is over each 1 ms step, over 1 s. Nearly uniform air
    (scale height 1e5 km: the canopy 16 m above the payload would otherwise see 0.2 % more density at
    7 km) and the deployment in line with the flow make the two the same motion but for the riser's
    stretch: while the drag grows the canopy lags the payload by T / k, and its drag sees the
    canopy's speed, lower by the stretch rate (up to 0.3 m/s of 82 at k = 1e5 N/m during the 0.1 s
    inflation), so the riser case loses less momentum; before the trigger the canopy's stowed mass is
    left out of the payload (no drag then: the same free fall). So the difference in the payload's
    speed is of the order of T/k: below 5e-4 of the speed at k = 1e5 N/m (found 2.5e-4, 0.02 m/s
    during the inflation) and ten times smaller at k = 1e6 N/m (found 0.098 of it), and no swing
    (below 1e-6 rad)."""
    tau = {"scale_height_km": 1e5, "velocity_m_s": (0.0, 0.0, -80.0)}
    _, single = run_in_memory(_scenario([_main(update_interval_s=1e-3)], 1.0, mass_kg=M_P + M_C, **tau))
    v_single = np.linalg.norm(single["lander/velocity_I"], axis=1)
    assert v_single.max() - v_single.min() > 4.0  # the drag does change the motion
    differences = []
    for stiffness, damping in ((1e5, 300.0), (1e6, 950.0)):
        canopy = _canopy(riser="rigid", riser_attachment_G_m=[0.0, 0.0, 0.0], riser_stiffness_N_m=stiffness,
                         riser_damping_N_s_m=damping)
        _, rec = run_in_memory(_scenario([_main(canopy)], 1.0, **tau))
        differences.append(np.abs(np.linalg.norm(rec["lander/velocity_I"], axis=1) - v_single).max())
        assert np.nanmax(rec[P + "swing_angle"]) < 1e-6
    assert differences[0] < 5e-4 * v_single.max()
    assert differences[1] < 0.15 * differences[0]


def test_a_released_canopy_flies_free():
    """Released 0.3 s after it inflated (0.6 s): the release event, no riser tension and no drag
    from then on (its work stops growing), and the canopy falls freely: its velocity changes between
    two samples 0.1 s apart by the point-mass gravity's -mu r / |r|^3 over them (to 1e-7 m/s, the
    trapezoidal rule's error on a 2e-6 change of the field over 0.1 s)."""
    built, rec = run_in_memory(_scenario([_main(_canopy(), release={"at_s": 0.6})], 1.0,
                                         omega_deg_s=(60.0, 20.0, 0.0)))
    assert ("parachute_release", 0.6) in [(e["kind"], round(e["time_s"], 9)) for e in run_events(built)]
    after = rec.t > 0.6 + 1e-9
    assert np.all(rec[P + "riser_tension"][after] == 0.0) and np.all(rec[P + "force_I"][after] == 0.0)
    assert np.ptp(rec[P + "canopy_aero_work"][after]) == 0.0 and np.all(rec[P + "state"][after] == 3.0)
    r, v = rec[P + "canopy_position_I"], rec[P + "canopy_velocity_I"]
    i, j = np.flatnonzero(after)[[0, 10]]
    g = [-MU * x / np.linalg.norm(x) ** 3 for x in (r[i], r[j])]
    assert np.allclose(v[j] - v[i], 0.5 * (g[0] + g[1]) * (rec.t[j] - rec.t[i]), atol=1e-7)


def _check(tmp_path, canopy, **vehicle):
    data = scenario_dict()
    data["environment"]["atmosphere"] = {"model": "exponential"}
    data["vehicles"]["bus"]["parachutes"] = [{"name": "main", "drag_area_m2": 10.0, "trigger": {"at_s": 1.0},
                                              "canopy": canopy}]
    data["vehicles"]["bus"].update(vehicle)
    path = tmp_path / "s.toml"
    path.write_text(tomli_w.dumps(data))
    return path


def test_the_shell_rule_and_the_build_of_a_canopy_vehicle(tmp_path):
    """Without inertia_kg_m2 the canopy is a thin hemispherical shell of radius R = D/2 about its
    centre of mass: 2/3 m R^2 about its axis, 2/3 - 1/4 = 5/12 m R^2 across (the shell's centre of
    mass is R/2 from the sphere's centre; Meriam & Kraige's table of moments of inertia). A vehicle
    with wheels and a canopy gets the node build (a riser needs the central body's node), not a tree."""
    scenario = load_scenario(_check(tmp_path, _canopy(diameter_m=10.0)))
    assert scenario.vehicles["bus"].parachutes[0].canopy.inertia_C == pytest.approx(
        [5.0 / 12.0 * M_C * 25.0, 5.0 / 12.0 * M_C * 25.0, 2.0 / 3.0 * M_C * 25.0], rel=1e-15)
    wheels = [{"name": "w1", "axis_G": [1.0, 0.0, 0.0], "spin_inertia_kg_m2": 0.01, "transverse_inertia_kg_m2": 0.005,
               "position_G_m": [0.0, 0.0, 0.0], "mass_kg": 1.0}]
    scenario = load_scenario(_check(tmp_path, _canopy(), wheels=wheels))
    choice = choose_build(scenario.vehicles["bus"])
    assert choice.kind == "node" and "parachute canopies ('main')" in choice.reason


RISER_FILE = "scenarios/mars_lander_riser.toml"


def _riser_file(duration_s):
    from pathlib import Path

    scenario = load_scenario(Path(__file__).resolve().parents[1] / RISER_FILE)
    scenario.simulation.duration_s = duration_s
    return scenario


def test_the_mars_riser_file_checks_and_carries_its_stowed_canopy(capsys):
    """The shipped file passes ``ggncs check`` (which names the canopy) and, shortened to its first
    20 s (the entry, the canopy stowed), runs with the riser slack and the canopy kept at the riser's
    attachment point (1 m behind the centre of mass along -x_B) at the parachute load's updates (every
    0.05 s, which the 0.05 s outputs are)."""
    from pathlib import Path

    assert main(["check", str(Path(__file__).resolve().parents[1] / RISER_FILE)]) == 0
    assert "canopy      main: a body of 30 kg on a tension_only riser of 20 m" in capsys.readouterr().out
    _, rec = run_in_memory(_riser_file(20.0))
    C_IB = [_matrix(q) for q in rec["lander/q_IB"]]
    attachment = rec["lander/position_I"] + np.array([C @ [-1.0, 0.0, 0.0] for C in C_IB])
    assert np.abs(rec[P + "canopy_position_I"] - attachment).max() < 1e-6
    assert np.all(rec[P + "riser_tension"] == 0.0) and np.all(np.isnan(rec[P + "swing_angle"]))


@pytest.mark.slow
def test_the_mars_riser_file_deploys_its_main_on_the_riser(tmp_path):
    """The shipped file to 312 s (the main triggered 17 s after the drogue's Mach 2.1 trigger, at
    306.8 s, inflated over 1 s, then 4 s on the riser; 20 s of wall time here, most of it the entry),
    through the runner with the riser plot: the canopy is placed at the trigger (an update instant),
    the riser snatches to the opening's peak (far above the 1350 kg lander's weight of 5 kN: more
    than 30 kN) and stays taut, the swing about the airflow stays within a few degrees, and the
    riser plot is drawn."""
    from ggncs_mb.results import Results
    from ggncs_mb.runner import run_to_results

    results = Results.load(run_to_results(_riser_file(312.0), tmp_path).results_path)
    events = {(e["parachute"], e["kind"]): e["time_s"] for e in results.events}
    t_deploy = events[("main", "parachute_trigger")]
    assert t_deploy == pytest.approx(events[("drogue", "parachute_trigger")] + 17.0, abs=1e-9)
    k = int(np.argmin(np.abs(results.time - t_deploy)))
    r_att = results["lander/position_I"][k] + _matrix(results["lander/q_IB"][k]) @ [-1.0, 0.0, 0.0]
    assert np.linalg.norm(results[P + "canopy_position_I"][k] - r_att) == pytest.approx(41.0, abs=1e-6)  # L + lines
    after = results.time > t_deploy + 0.5
    tension = results[P + "riser_tension"][:, 0]
    assert tension.max() > 30000.0 and np.all(tension[after] > 0.0)
    assert np.nanmax(results[P + "swing_angle"][after]) < np.radians(5.0)
    from ggncs_mb.post.plots import make_plots

    assert [p.name for p in make_plots(results, tmp_path, ["riser"])] == ["riser.png"]
