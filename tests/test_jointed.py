"""Flexible appendages on moving joints: bodies on revolute joints (maximal coordinates,
generalized-alpha), checked against the independent G-frame reference (validation/gframe.py, scipy
DOP853 at 1e-12, minimal coordinates: it holds energy and momentum to 1e-12).

Generalized-alpha is second-order accurate: the tests check the order of convergence towards the
reference (halving the step divides the error by about 4), the size of the error at the finer
step, and the conservation of momentum and energy, each with the margin it states.

Measured (errors over their ranges, hub rate / modal coordinates, 20 s of the seed's wing on a free
hinge): 2 ms 6.1e-5 / 4.4e-3, 1 ms 1.5e-5 / 1.1e-3, 0.5 ms 4.0e-6 / 2.7e-4, 0.25 ms 1.2e-6 / 6.8e-5,
0.125 ms 5.2e-7 / 1.7e-5, 62.5 us 1.8e-7 / 4.7e-6, 25 us 2.2e-8 / 6.5e-7: the hub rate meets the
issue's 1e-6 from about 0.2 ms on, the modal coordinates from about 30 us (tested at 25 us). These
runs hold their positions near exudyn's origin
(assembly.exudyn_origin_I); with positions of 7e6 m the errors stopped shrinking at 1 ms (3e-5 and
1e-3), the round-off of the index-3 joint constraints.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ggncs_mb.scenario import ScenarioError, scenario_from_dict
from tests.helpers import run_in_memory, scenario_dict
from validation import gframe
from validation.compare import reference_spacecraft

ROOT = Path(__file__).resolve().parents[1]
HUB = {"mass_kg": 1500.0, "inertia_kg_m2": [1200.0, 900.0, 1400.0]}
TILTED = {"euler_sequence": "321", "euler_angles_deg": [0.0, 0.0, 90.0]}  # hinge axis along -y of B


def wing(state="free", **joint):
    section = {"type": "revolute", "state": state, "position_G_m": [0.0, 1.0, 0.0], "orientation": TILTED, **joint}
    return {"name": "wing", "type": "flexible", "modes_file": str(ROOT / "fem_modes" / "solar_array.modeset.h5"),
            "mode_count": 9, "damping_ratio": 0.0, "joint": section}


def free_floating(appendages, step, duration=20.0, omega_deg_s=(0.5, -0.3, 1.0)):
    return scenario_dict(
        environment={"gravity": {"model": "none"}, "solar_radiation": {"shadow": "none"}},
        vehicles={"v": {"body": HUB, "appendages": appendages}},
        spacecraft=[{"name": "sc", "vehicle": "v", "attitude": {"omega_B_deg_s": list(omega_deg_s)},
                     "orbit": {"type": "cartesian", "position_km": [7000.0, 0, 0], "velocity_km_s": [0, 0, 0]}}],
        simulation={"duration_s": duration, "solver": "generalized_alpha", "step_s": step, "output_step_s": 0.1})


def errors_against_reference(data, joint):
    """Largest errors of hub rate, joint angle and modal coordinates, each over its range."""
    scenario = scenario_from_dict(data)
    _, rec = run_in_memory(scenario)
    model = gframe.GFrameModel(reference_spacecraft(scenario))
    x0 = model.initial_state(omega_G=scenario.spacecraft[0].attitude.omega_B_si)
    states = [model.unpack(x) for x in model.simulate(x0, scenario.simulation.duration_s, t_eval=rec.t).x]

    def relative(values, reference):
        return float(np.max(np.abs(values - reference)) / np.max(np.ptp(reference, axis=0)))

    errors = {"hub rate": relative(rec["sc/omega_B"], np.array([s.omega_G for s in states])),
              "joint angle": relative(rec[f"sc/joint_angle_{joint}"][:, 0], np.array([s.theta[joint] for s in states]))}
    if "wing" in [a["name"] for a in data["vehicles"]["v"]["appendages"]]:
        errors["modes"] = relative(rec["sc/modal_wing"], np.array([s.eta["wing"] for s in states]))
    return errors, rec


def test_flexible_wing_on_a_free_hinge_converges_to_the_reference():
    """From 1 ms to 0.5 ms the error falls at second order (measured ratios 3.8 and 4.0; the test
    asks for more than 3, order 1.6), to 4.0e-6 of the hub rate's range and 2.7e-4 of the modal
    coordinates' (bounds 6e-6 and 4e-4); the joint angle is within the issue's 1e-6."""
    coarse, _ = errors_against_reference(free_floating([wing()], 0.001), "wing")
    fine, rec = errors_against_reference(free_floating([wing()], 0.0005), "wing")
    assert np.ptp(rec["sc/joint_angle_wing"]) > 0.01  # the hinge did turn
    for key in ("hub rate", "modes"):
        assert coarse[key] / fine[key] > 3.0, (key, coarse[key], fine[key])
    assert fine["joint angle"] < 1e-6
    assert fine["hub rate"] < 6e-6
    assert fine["modes"] < 4e-4


def test_spring_hinge_with_a_flexible_wing_holds_momentum_and_energy():
    """Torque-free, the hinge swinging from 3 deg on a 200 N m/rad spring: momentum and energy are
    constant up to generalized-alpha's error (measured at 1 ms: 2.6e-6 and 1.1e-5; the kinematic
    tree, with rigid links only, holds 1e-13)."""
    data = free_floating([wing("spring", stiffness_N_m_rad=200.0, angle_deg=3.0)], 0.001)
    _, rec = run_in_memory(scenario_from_dict(data))
    momentum = rec["sc/angular_momentum_I"]
    energy = rec["sc/kinetic_energy"][:, 0] + rec["sc/elastic_energy"][:, 0] + rec["sc/joint_spring_energy"][:, 0]
    assert np.max(np.linalg.norm(momentum - momentum[0], axis=1)) / np.linalg.norm(momentum[0]) < 1e-5
    assert np.max(np.abs(energy - energy[0])) / energy[0] < 5e-5
    assert np.ptp(rec["sc/joint_spring_energy"][:, 0]) > 1e-3 * energy[0]  # the spring worked


def test_rigid_panel_on_a_spring_hinge_beside_a_locked_flexible_wing():
    """A rigid appendage on a moving joint of a spacecraft built with joints: its hinge angle
    agrees with the reference to 1e-6 of its range at 1 ms (measured 5e-7)."""
    panel = {"name": "panel", "type": "rigid", "mass_kg": 50.0, "inertia_kg_m2": [4.1667, 70.833, 66.667],
             "center_of_mass_A_m": [2.0, 0, 0], "joint": {"type": "revolute", "state": "spring",
                                                          "stiffness_N_m_rad": 100.0, "angle_deg": 5.0,
                                                          "position_G_m": [1.5, 0, 0]}}
    locked = {**wing(), "joint": {"type": "revolute", "state": "locked", "position_G_m": [0.0, 1.0, 0.0]}}
    errors, _ = errors_against_reference(free_floating([panel, locked], 0.001), "panel")
    assert errors["joint angle"] < 1e-6


def test_a_driven_flexible_array_follows_its_drive():
    """A solar-array drive turning the flexible wing at 15 deg/s (servo 5000 N m/rad, 3000 N m s/rad):
    after the start-up the angle follows the reference to within 1 deg, and turns on past 180 deg
    (the connector counts whole turns)."""
    drive = {"mode": "rate", "rate_deg_s": 15.0, "stiffness_N_m_rad": 5000.0, "damping_N_m_s_rad": 3000.0,
             "update_interval_s": 0.01}
    data = free_floating([wing("driven", drive=drive)], 0.005, duration=16.0, omega_deg_s=(0.0, 0.0, 0.0))
    _, rec = run_in_memory(scenario_from_dict(data))
    angle = np.degrees(rec["sc/joint_angle_wing"][:, 0])
    later = rec.t > 5.0
    assert np.max(np.abs(angle[later] - 15.0 * rec.t[later])) < 1.0
    assert angle[-1] > 200.0
    assert np.max(np.abs(rec["sc/joint_torque_wing"][:, 0])) > 0.0


def test_the_joints_build_needs_generalized_alpha():
    data = free_floating([wing()], 0.01)
    data["simulation"] = {"duration_s": 1.0, "solver": "rk44", "step_s": 0.01, "output_step_s": 0.1}
    with pytest.raises(ScenarioError, match=r"simulation\.solver must be generalized_alpha"):
        scenario_from_dict(data)


def test_the_array_drive_scenario_turns_both_flexible_arrays_and_keeps_zero_momentum():
    """scenarios/flexible_array_drive.toml: the drives turn both arrays 20 deg about G y (their long
    axes, put on the joints' z by orientation_in_joint) between 1 and 11 s. From rest, the system's
    angular momentum stays zero (internal torques only) to generalized-alpha's error: measured 5e-11
    of the angular impulse a drive gives its array (bound 1e-6). The arrays end at their commanded
    angles to 2e-5 deg (bound 0.01 deg); the hub has turned the other way about y, by the arrays'
    share of the inertia about y (measured 0.53 deg)."""
    from ggncs_mb.scenario import load_scenario

    _, rec = run_in_memory(load_scenario(ROOT / "scenarios" / "flexible_array_drive.toml"))
    for name, commanded in (("array_plus_y", 20.0), ("array_minus_y", -20.0)):
        assert np.degrees(rec[f"flexsat/joint_angle_{name}"][-1, 0]) == pytest.approx(commanded, abs=0.01)
    torque = np.abs(rec["flexsat/joint_torque_array_plus_y"][:, 0])
    # the momentum an array gets from its drive: the integral of the drive torque until it peaks
    scale = float(np.max(np.cumsum(torque) * (rec.t[1] - rec.t[0])))
    assert np.max(np.linalg.norm(rec["flexsat/angular_momentum_I"], axis=1)) < 1e-6 * scale
    q_end = rec["flexsat/q_IB"][-1]
    assert 2 * np.degrees(np.arcsin(-q_end[2])) > 0.3  # about y, against the arrays' +y
    assert np.max(np.abs(q_end[[1, 3]])) < 1e-9


def test_a_jointed_spacecraft_in_orbit_reports_inertial_positions():
    """The joints build holds positions relative to the first spacecraft's initial position
    (exudyn's origin, assembly.exudyn_origin_I); the outputs are in I all the same. Reference: the
    circular orbit r(t) = R (cos nt, sin nt, 0) of the system's centre of mass, n = sqrt(mu / R^3),
    which the central body follows at the wing's offset (1500 kg hub, 24 kg wing about 3 m out: some
    5 cm); 1 m would also admit generalized-alpha's orbit error at 10 ms (measured 2e-6 m).
    Started at rest, the wing on its hinge feels only the tidal torque, of order mu/R^3 m d^2
    (1e-4 N m): it must stay within 1e-3 rad. Pulled by its weight at the joint point instead of its
    centre of mass it swung by a radian within 10 s (an error fixed with this test)."""
    data = free_floating([wing("spring", stiffness_N_m_rad=500.0)], 0.01, duration=120.0,
                         omega_deg_s=(0.0, 0.0, 0.0))
    data["environment"] = {"gravity": {"model": "point_mass"}, "solar_radiation": {"shadow": "none"}}
    data["spacecraft"][0]["orbit"] = {"type": "kepler", "semi_major_axis_km": 7000.0, "eccentricity": 0.0,
                                      "inclination_deg": 0.0}
    data["simulation"]["output_step_s"] = 1.0
    scenario = scenario_from_dict(data)
    built, rec = run_in_memory(scenario)
    assert np.linalg.norm(built.spacecraft[0].build.origin_I) > 6.9e6  # the origin did move
    mu, radius = built.planet.gm, 7.0e6
    n = np.sqrt(mu / radius**3)
    expected = radius * np.column_stack([np.cos(n * rec.t), np.sin(n * rec.t), np.zeros_like(rec.t)])
    assert np.max(np.linalg.norm(rec["sc/position_I"] - expected, axis=1)) < 1.0
    assert np.linalg.norm(rec["sc/position_I"][0] - expected[0]) < 1e-6  # the start is the orbit's own point
    assert np.max(np.abs(rec["sc/joint_angle_wing"])) < 1e-3


def test_validate_covers_the_joints_build_and_reports_its_second_order_error():
    """`ggncs validate` on a flexible wing released from a spring preload of 5 deg (joints build,
    generalized-alpha at 1 ms, 5 s). At the start exudyn's build and the reference agree to round-off
    (system inertia to 1e-9, the coupled frequencies with exudyn's constraints projected out to
    1e-6); the histories carry generalized-alpha's second-order error: measured 3.5e-4 (hub rate),
    4.8e-4 (joint angle) and 1.1e-2 (modes, the release excites the 12.8 Hz mode) at 1 ms, a quarter
    of that at 0.5 ms. Validate marks those rows failed against the issue's 1e-6, as it must."""
    from validation.compare import compare

    data = free_floating([wing("spring", stiffness_N_m_rad=100.0, angle_deg=5.0)], 0.001, duration=5.0,
                         omega_deg_s=(0.0, 0.0, 0.0))
    results = {r.name: r for r in compare(scenario_from_dict(data))[0]}
    assert results["system inertia at the start"].passed
    assert results["coupled eigenfrequencies"].passed
    assert results["coupled frequencies vs the mode set's cantilever frequencies / NASTRAN"].passed
    assert results["central body angular rate history"].error < 7e-4
    assert results["joint wing angle history"].error < 1e-3
    assert results["modal coordinates of wing"].error < 2e-2
    assert not results["modal coordinates of wing"].passed


@pytest.mark.slow  # 800,000 generalized-alpha steps: about 2 minutes alone, 4 beside other tests
def test_at_25_microseconds_the_joints_build_meets_the_issues_bound():
    """The issue's 1e-6 of the range for hub rate and modal coordinates over 20 s, reached by the
    joints build at a 25 us step (800,000 generalized-alpha steps, some 40 s here). Measured: hub rate
    2.2e-8, modal coordinates 6.5e-7, on the second-order line of the errors at coarser steps (the
    module's docstring)."""
    errors, _ = errors_against_reference(free_floating([wing()], 2.5e-5), "wing")
    assert errors["hub rate"] < 1e-6
    assert errors["modes"] < 1e-6
    assert errors["joint angle"] < 1e-6
