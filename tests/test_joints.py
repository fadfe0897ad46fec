"""Moving joints and wheels (the kinematic-tree build), checked against what this code did not compute.

References: conservation of angular momentum and of energy in torque-free runs (the issue's target
is 1e-9 relative for hinged joints); the independent G-frame formulation (validation/gframe.py,
scipy DOP853 at 1e-12) for hub rates, joint angles, wheel speeds and mass properties; closed-form
solutions for a wheel spun up by a constant motor torque and for the torque-free axisymmetric
body (Euler's equations), the latter tumbling through the base angles' singularity many times.
"""

from __future__ import annotations

import numpy as np
import pytest

from ggncs_mb.scenario import ScenarioError, scenario_from_dict
from tests.helpers import make_scenario, run_in_memory, scenario_dict
from validation import gframe
from validation.compare import reference_spacecraft

HUB = {"mass_kg": 1000.0, "inertia_kg_m2": [800.0, 900.0, 1000.0]}
# a 4 m x 1 m plate of 50 kg: length along A's x, width along the hinge axis z
PANEL = {"type": "rigid", "mass_kg": 50.0, "inertia_kg_m2": [4.1667, 70.833, 66.667], "center_of_mass_A_m": [2.0, 0, 0]}
MINUS_X = {"euler_sequence": "321", "euler_angles_deg": [180.0, 0.0, 0.0]}


def free_floating(vehicle, *, omega_deg_s=(0.0, 0.0, 0.0), loads=(), duration=20.0, step=0.01, output=0.1):
    """A spacecraft at rest in space (no gravity), the kinematic tree built from ``vehicle``."""
    return scenario_dict(
        environment={"gravity": {"model": "none"}, "solar_radiation": {"shadow": "none"}},
        vehicles={"v": vehicle},
        spacecraft=[{"name": "sc", "vehicle": "v",
                     "orbit": {"type": "cartesian", "position_km": [7000.0, 0, 0], "velocity_km_s": [0, 0, 0]},
                     "attitude": {"omega_B_deg_s": list(omega_deg_s)}, "loads": list(loads)}],
        simulation={"duration_s": duration, "solver": "rk44", "step_s": step, "output_step_s": output})


def hinged_panels(state="spring", angle1=5.0, angle2=-3.0, wheels=()):
    joint = {"type": "revolute", "state": state}
    if state == "spring":
        joint |= {"stiffness_N_m_rad": 100.0, "damping_N_m_s_rad": 0.0}
    return {"body": HUB, "wheels": list(wheels), "appendages": [
        {**PANEL, "name": "panel_1", "joint": {**joint, "position_G_m": [1.5, 0, 0], "angle_deg": angle1}},
        {**PANEL, "name": "panel_2", "joint": {**joint, "position_G_m": [-1.5, 0, 0], "angle_deg": angle2,
                                               "orientation": MINUS_X}}]}


WHEEL = {"name": "wheel_1", "axis_G": [0.0, 1.0, 1.0], "position_G_m": [0.2, 0.3, -0.1], "mass_kg": 5.0,
         "spin_inertia_kg_m2": 0.05, "transverse_inertia_kg_m2": 0.03, "speed_rpm": 3000.0}


def relative_drift(history):
    return float(np.max(np.linalg.norm(history - history[0], axis=1)) / np.linalg.norm(history[0]))


@pytest.mark.parametrize("state", ["spring", "free"])
def test_torque_free_hinged_panels_and_wheel_hold_momentum_and_energy(state):
    data = free_floating(hinged_panels(state, wheels=[WHEEL]), omega_deg_s=(0.5, -0.5, 0.3), duration=120.0,
                         output=1.0)
    _built, rec = run_in_memory(scenario_from_dict(data))
    # RK44 at 10 ms: the measured drift is 1e-13; the target is 1e-9.
    assert relative_drift(rec["sc/angular_momentum_I"]) < 1e-9
    energy = rec["sc/kinetic_energy"][:, 0] + rec["sc/joint_spring_energy"][:, 0]
    assert np.max(np.abs(energy - energy[0])) / energy[0] < 1e-9
    assert np.ptp(rec["sc/joint_angle_panel_1"]) > 1e-3  # the panels did swing


def gframe_run(data, t):
    scenario = scenario_from_dict(data)
    model = gframe.GFrameModel(reference_spacecraft(scenario))
    instance = scenario.spacecraft[0]
    speeds = {w.name: w.speed_rpm * np.pi / 30 for w in scenario.vehicle_of(instance).wheels}
    rates = {a.name: np.radians(a.joint.rate_deg_s) for a in scenario.vehicle_of(instance).appendages
             if a.joint.moves}
    x0 = model.initial_state(omega_G=instance.attitude.omega_B_si, wheel_speed=speeds, theta_dot=rates)
    result = model.simulate(x0, scenario.simulation.duration_s, t_eval=t)
    return model, [model.unpack(x) for x in result.x], result


def test_tree_agrees_with_the_gframe_reference():
    """Spring and free hinges, a wheel driven by its motor, a torque step on the hub, from a tumble."""
    vehicle = hinged_panels("spring", wheels=[WHEEL])
    vehicle["appendages"][1]["joint"] = {"type": "revolute", "state": "free", "position_G_m": [-1.5, 0, 0],
                                         "orientation": MINUS_X, "angle_deg": -3.0, "rate_deg_s": 2.0}
    loads = [{"type": "step_torque", "torque_G_N_m": [0.0, 0.0, 1.0], "start_s": 1.0},
             {"type": "wheel_torque", "wheel": "wheel_1", "torque_N_m": 0.05, "start_s": 2.0, "end_s": 12.0}]
    data = free_floating(vehicle, omega_deg_s=(1.0, -0.5, 2.0), loads=loads, duration=20.0, step=0.005)
    _built, rec = run_in_memory(scenario_from_dict(data))
    model, ref, _ = gframe_run(data, rec.t)

    def agree(exu_values, ref_values):
        span = float(np.max(np.ptp(ref_values, axis=0)))
        return float(np.max(np.abs(exu_values - ref_values))) / span

    # the target for histories: 1e-6 of their range over 20 s
    assert agree(rec["sc/omega_B"], np.array([s.omega_G for s in ref])) < 1e-6
    for name in ("panel_1", "panel_2"):
        assert agree(rec[f"sc/joint_angle_{name}"][:, 0], np.array([s.theta[name] for s in ref])) < 1e-6
    assert agree(rec["sc/wheel_speed_wheel_1"][:, 0], np.array([s.wheel_speed["wheel_1"] for s in ref])) < 1e-6
    q_ref = np.array([s.q_IG for s in ref])
    q_exu = rec["sc/q_IB"] * np.sign(np.sum(rec["sc/q_IB"] * q_ref, axis=1))[:, None]
    assert np.max(np.abs(q_exu - q_ref)) < 1e-7
    # mass properties of the moving spacecraft, from the reference's mass matrix at the same states
    for k in (0, len(rec.t) // 2, -1):
        x = model.initial_state(theta={n: ref[k].theta[n] for n in ref[k].theta})
        props = model.mass_properties(x)
        np.testing.assert_allclose(rec["sc/system_com_G"][k], props["com_G"], atol=1e-9)
        inertia = props["inertia_G"]
        np.testing.assert_allclose(rec["sc/system_inertia_G"][k], inertia[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]],
                                   atol=1e-8 * np.max(np.abs(inertia)))


def test_wheel_spin_up_by_a_constant_motor_torque():
    """Hub at rest with a wheel at its centre of mass along z: h_w = tau t, omega_z = -tau t / I_z(hub),
    wheel speed relative to the hub tau t (1 / J_s + 1 / I_z); a torque above the limit is cut to it."""
    wheel = {"name": "w", "axis_G": [0, 0, 1], "mass_kg": 4.0, "spin_inertia_kg_m2": 0.08,
             "transverse_inertia_kg_m2": 0.05, "max_torque_N_m": 0.1}
    loads = [{"type": "wheel_torque", "wheel": "w", "torque_N_m": 0.25, "start_s": 0.0, "end_s": 10.0}]
    data = free_floating({"body": HUB, "wheels": [wheel]}, loads=loads, duration=10.0, output=1.0)
    _built, rec = run_in_memory(scenario_from_dict(data))
    t, tau = rec.t, 0.1
    np.testing.assert_allclose(rec["sc/wheel_momentum_w"][:, 0], tau * t, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(rec["sc/omega_B"][:, 2], -tau * t / 1000.0, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(rec["sc/wheel_speed_w"][:, 0], tau * t * (1 / 0.08 + 1 / 1000.0), rtol=1e-10)
    np.testing.assert_allclose(rec["sc/wheel_torque_w"][:-1, 0], tau)  # off from 10 s on


def test_wheel_stops_accelerating_at_its_speed_limit():
    wheel = {"name": "w", "axis_G": [0, 0, 1], "mass_kg": 4.0, "spin_inertia_kg_m2": 0.08,
             "transverse_inertia_kg_m2": 0.05, "max_speed_rpm": 100.0}
    loads = [{"type": "wheel_torque", "wheel": "w", "torque_N_m": 0.1}]
    data = free_floating({"body": HUB, "wheels": [wheel]}, loads=loads, duration=20.0, output=0.5)
    _built, rec = run_in_memory(scenario_from_dict(data))
    limit = 100.0 * np.pi / 30
    # checked every 0.1 s: the speed overshoots by at most that interval's acceleration
    overshoot = 0.1 * 0.1 * (1 / 0.08 + 1 / 1000.0)
    speed = rec["sc/wheel_speed_w"][:, 0]
    assert speed.max() >= limit and speed.max() <= limit + overshoot
    assert rec["sc/wheel_torque_w"][-1, 0] == 0.0


def test_tumbling_axisymmetric_body_through_many_rebasings():
    """Torque-free axisymmetric body (a resting frictionless wheel on the symmetry axis keeps it
    one): omega_x + i omega_y = w_t exp(i lambda t), lambda = (I_z - I_t) omega_z / I_t (Euler)."""
    wheel = {"name": "w", "axis_G": [0, 0, 1], "mass_kg": 1.0, "spin_inertia_kg_m2": 0.2,
             "transverse_inertia_kg_m2": 0.1}
    body = {"mass_kg": 500.0, "inertia_kg_m2": [500.0, 500.0, 800.0]}
    w_t, w_z = 0.5, 1.0
    data = free_floating({"body": body, "wheels": [wheel]}, omega_deg_s=np.degrees([w_t, 0.0, w_z]).tolist(),
                         duration=60.0, step=0.002, output=0.5)
    _built, rec = run_in_memory(scenario_from_dict(data))
    i_t, i_z = 500.1, 800.2
    lam = (i_z - i_t) * w_z / i_t
    t = rec.t
    expected = np.column_stack([w_t * np.cos(lam * t), w_t * np.sin(lam * t), np.full_like(t, w_z)])
    # RK44 at 2 ms on rates of 1 rad/s: local error ~(h w)^5; 1e-9 rad/s leaves a margin of 100
    np.testing.assert_allclose(rec["sc/omega_B"], expected, atol=1e-9)
    assert relative_drift(rec["sc/angular_momentum_I"]) < 1e-9
    # the attitude, through every re-basing: the inertial momentum C_IB J omega_B stays put
    q = rec["sc/q_IB"]
    from ggncs_mb.frames.quaternion import quat_to_matrix
    J = np.diag([i_t, i_t, i_z])
    h_I = np.array([quat_to_matrix(qk) @ J @ w for qk, w in zip(q, rec["sc/omega_B"], strict=True)])
    assert relative_drift(h_I) < 1e-9


def test_numpy_tree_kinematics_match_exudyn_sensors_after_rebasing():
    """The outputs read the tree's link states through ggncs_mb.bodies.tree_kinematics; exudyn's
    own SensorKinematicTree is the reference. A tumbling spacecraft with two hinged panels and a
    tilted wheel, run until the base has been re-based several times. Tolerance: both evaluate the
    same kinematics in double precision (1e-12 on metres and rad/s)."""
    from ggncs_mb.bodies.kinematic_tree import _BASE_ROTATION_LINK
    from ggncs_mb.bodies.tree_kinematics import link_frames, point_states

    data = free_floating(hinged_panels(wheels=[WHEEL]), omega_deg_s=(20.0, -15.0, 10.0), duration=30.0,
                         output=0.5)
    built, _rec = run_in_memory(scenario_from_dict(data))
    tree = built.spacecraft[0].build.tree
    assert np.linalg.norm(tree.base_rotation - np.eye(3)) > 0.1  # the base has been re-based
    q, q_t = tree.coordinates(built.mbs)
    frames = link_frames(tree.layout, tree.base_rotation[None], q[None], q_t[None], _BASE_ROTATION_LINK)
    for body, (rotation, omega, position, velocity) in zip(tree.links, tree.link_states(built.mbs), strict=True):
        x, x_t = point_states(frames[body.link], body.com_L)
        np.testing.assert_allclose(frames[body.link][0][0], rotation, atol=1e-12)
        np.testing.assert_allclose(frames[body.link][2][0], omega, atol=1e-12)
        np.testing.assert_allclose(x[0], position, atol=1e-12)
        np.testing.assert_allclose(x_t[0], velocity, atol=1e-12)


def test_driven_joint_follows_its_rate_and_angle_commands():
    drive_rate = {"mode": "rate", "rate_deg_s": 1.0, "stiffness_N_m_rad": 2.0e4, "damping_N_m_s_rad": 2.0e3}
    drive_angle = {"mode": "angle", "profile_s_deg": [[0.0, 0.0], [10.0, 20.0]], "stiffness_N_m_rad": 2.0e4,
                   "damping_N_m_s_rad": 2.0e3}
    vehicle = {"body": HUB, "appendages": [
        {**PANEL, "name": "a", "joint": {"type": "revolute", "state": "driven", "position_G_m": [1.5, 0, 0],
                                         "drive": drive_rate}},
        {**PANEL, "name": "b", "joint": {"type": "revolute", "state": "driven", "position_G_m": [-1.5, 0, 0],
                                         "orientation": MINUS_X, "drive": drive_angle}}]}
    # servo frequency ~ sqrt(k / J) = 9 rad/s: a 2 ms step keeps RK44's momentum error below 1e-9
    _built, rec = run_in_memory(scenario_from_dict(free_floating(vehicle, duration=30.0, step=0.002, output=0.5)))
    t = rec.t
    settled = t > 5.0
    # the reference is held for 10 ms between drive updates: the lag is at most rate x 10 ms (plus the
    # servo's settling, e^{-c/(2 J) t} with J = 267 kg m^2 about the hinge: gone after 5 s)
    rate = np.radians(1.0)
    assert np.max(np.abs(rec["sc/joint_angle_a"][settled, 0] - rate * t[settled])) < 1.5 * rate * 0.01
    after = t > 15.0
    assert np.max(np.abs(rec["sc/joint_angle_b"][after, 0] - np.radians(20.0))) < 1e-5
    # the drives' torques are internal: the spacecraft's angular momentum stays zero
    h = rec["sc/angular_momentum_I"]
    assert np.max(np.abs(h)) < 1e-9 * 267.0 * rate
    assert np.max(np.abs(rec["sc/joint_torque_a"])) > 0.0


def test_bad_joint_and_wheel_input_is_named():
    def error(vehicle, **simulation):
        data = free_floating(vehicle)
        data["simulation"] |= simulation
        with pytest.raises(ScenarioError) as info:
            scenario_from_dict(data)
        return str(info.value)

    flexible = {"name": "wing", "type": "flexible", "modes_file": "x.h5",
                "joint": {"type": "revolute", "state": "free"}}
    assert "must be generalized_alpha" in error({"body": HUB, "appendages": [flexible]})
    assert "explicit one" in error(hinged_panels(), solver="generalized_alpha")
    assert "spin inertia at most twice" in error({"body": HUB, "wheels": [{**WHEEL, "spin_inertia_kg_m2": 0.07}]})
    assert "[drive] table goes with" in error({"body": HUB, "appendages": [
        {**PANEL, "name": "a", "joint": {"type": "revolute", "state": "driven"}}]})
    data = free_floating({"body": HUB, "wheels": [WHEEL]},
                         loads=[{"type": "wheel_torque", "wheel": "nope", "torque_N_m": 1.0}])
    with pytest.raises(ScenarioError, match=r"spacecraft\[0\]\.loads\[0\]\.wheel: no wheel 'nope'"):
        scenario_from_dict(data)


def test_orbit_of_a_hinged_spacecraft_is_its_centre_of_mass_orbit():
    """Point-mass gravity on the whole spacecraft at its centre of mass: the orbital energy of that
    centre (v^2/2 - mu/r) is constant; the hub's own orbit is the centre's plus the small offset."""
    data = free_floating(hinged_panels(), omega_deg_s=(0.5, -0.5, 0.3), duration=600.0, output=10.0)
    data["environment"]["gravity"] = {"model": "point_mass"}
    data["spacecraft"][0]["orbit"] = {"type": "kepler", "semi_major_axis_km": 7000.0, "eccentricity": 0.0,
                                      "inclination_deg": 0.0}
    data["outputs"] = {"plots": []}
    built, rec = run_in_memory(scenario_from_dict(data))
    tree = built.spacecraft[0].build.tree
    r_C, v_C = tree.com_state(built.mbs)
    mu = built.planet.gm
    energy_end = 0.5 * v_C @ v_C - mu / np.linalg.norm(r_C)
    assert abs(energy_end - (-mu / 2 / 7000e3)) < 1e-9 * mu / 7000e3
    assert relative_drift(rec["sc/angular_momentum_I"]) < 1e-9
    radii = np.linalg.norm(rec["sc/position_I"], axis=1)
    assert np.all(np.abs(radii - 7000e3) < 1.0)


def test_check_summary_names_the_tree():
    from ggncs_mb.cli import describe

    text = describe(make_scenario(**free_floating(hinged_panels(wheels=[WHEEL]))))
    assert "kinematic tree" in text and "wheel 'wheel_1'" in text and "spring at 5 deg" in text


def test_external_forces_leave_the_motion_about_the_centre_of_mass_alone():
    """The Sun's and Moon's pull acts on the centre of mass C; in the tree's frame each body gets
    -m_i F / M. Were that share wrong, the bodies' centre would leave C (third-body accelerations of
    1e-6 m/s^2 move it 0.2 m in 600 s) and the momentum about C would change."""
    data = free_floating(hinged_panels(), omega_deg_s=(0.5, -0.5, 0.3), duration=600.0, output=10.0)
    data["environment"] = {"gravity": {"model": "point_mass"}, "third_body": {"bodies": ["sun", "moon"]},
                           "solar_radiation": {"shadow": "none"}}
    data["spacecraft"][0]["orbit"] = {"type": "kepler", "semi_major_axis_km": 42164.0, "eccentricity": 0.0,
                                      "inclination_deg": 0.0}
    built, rec = run_in_memory(scenario_from_dict(data))
    forces = rec["sc/force_third_body_I"]
    assert np.min(np.linalg.norm(forces, axis=1)) > 1e-4  # N: the loads did act
    tree = built.spacecraft[0].build.tree
    positions = np.array([state[2] for state in tree.link_states(built.mbs)])
    masses = np.array([body.mass for body in tree.links])
    assert np.linalg.norm(masses @ positions / tree.total_mass) < 1e-9
    assert relative_drift(rec["sc/angular_momentum_I"]) < 1e-9


def test_validate_covers_moving_joints_and_wheels():
    """`ggncs validate` on a tree: mass properties, coupled frequencies (the two spring hinges),
    histories against the G-frame run, energy balance."""
    from validation.compare import compare

    vehicle = hinged_panels("spring", angle1=0.0, angle2=0.0, wheels=[{**WHEEL, "speed_rpm": 1000.0}])
    data = free_floating(vehicle, loads=[{"type": "step_torque", "torque_G_N_m": [0.0, 0.0, 1.0], "start_s": 1.0}],
                         duration=10.0, step=0.005, output=0.05)
    results, _ = compare(scenario_from_dict(data))
    names = [r.name for r in results]
    assert "joint panel_2 angle history" in names and "wheel wheel_1 speed history" in names
    assert "energy balance (exudyn)" in names and "coupled eigenfrequencies" in names
    assert all(r.passed for r in results), [(r.name, r.error) for r in results if not r.passed]
