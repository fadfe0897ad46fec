"""Wheels beside flexible appendages: the central body as a gyrostat (ggncs_mb/bodies/gyrostat_wheels.py).

References: the independent G-frame formulation (validation/gframe.py: the wheel a body spinning
on its axis, scipy DOP853 at 1e-12) for hub rate, wheel speed and modal coordinates, with the
issue's 1e-6 of their range; conservation of angular momentum (motor and friction torques are
internal) with the issue's 1e-9; the wheel's configured limits.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from ggncs_mb.scenario import scenario_from_dict
from tests.helpers import run_in_memory, scenario_dict
from validation import gframe
from validation.compare import reference_spacecraft

ROOT = Path(__file__).resolve().parents[1]
HUB = {"mass_kg": 1000.0, "inertia_kg_m2": [800.0, 900.0, 1000.0]}
WHEEL = {"name": "wheel_1", "axis_G": [0.0, 1.0, 1.0], "position_G_m": [0.2, 0.3, -0.1], "mass_kg": 5.0,
         "spin_inertia_kg_m2": 0.05, "transverse_inertia_kg_m2": 0.03, "speed_rpm": 3000.0}
WING = {"name": "wing", "type": "flexible", "modes_file": str(ROOT / "fem_modes" / "solar_array.modeset.h5"),
        "mode_count": 9, "damping_ratio": 0.0, "joint": {"type": "revolute", "state": "locked",
                                                         "position_G_m": [0.0, 1.0, 0.0]}}


def flexible_with_wheels(wheels, loads=(), duration=20.0, gnc=None, sensors=(), actuators=()):
    instance = {"name": "sc", "vehicle": "v", "attitude": {"omega_B_deg_s": [0.5, -0.5, 0.3]}, "loads": list(loads),
                "orbit": {"type": "cartesian", "position_km": [7000.0, 0, 0], "velocity_km_s": [0, 0, 0]}}
    if gnc is not None:
        instance["gnc"] = gnc
    return scenario_dict(
        environment={"gravity": {"model": "none"}, "solar_radiation": {"shadow": "none"}},
        vehicles={"v": {"body": HUB, "appendages": [copy.deepcopy(WING)], "wheels": list(wheels),
                        "sensors": list(sensors), "actuators": list(actuators)}},
        spacecraft=[instance],
        simulation={"duration_s": duration, "solver": "dopri5", "relative_tolerance": 1e-12,
                    "absolute_tolerance": 1e-12, "output_step_s": 0.05})


def relative_drift(history):
    return float(np.max(np.linalg.norm(history - history[0], axis=1)) / np.linalg.norm(history[0]))


def test_flexible_wing_and_a_motor_driven_wheel_agree_with_the_reference():
    """Measured: hub rate 1.6e-9, wheel speed 1e-11, modal coordinates 7.7e-9 of their ranges;
    angular momentum held to 7e-12 through the motor's switching on and off."""
    loads = [{"type": "wheel_torque", "wheel": "wheel_1", "torque_N_m": 0.2, "start_s": 2.0, "end_s": 8.0}]
    scenario = scenario_from_dict(flexible_with_wheels([WHEEL], loads))
    built, rec = run_in_memory(scenario)
    assert built.spacecraft[0].build.gyrostat is not None and built.spacecraft[0].build.kind != "tree"
    assert relative_drift(rec["sc/angular_momentum_I"]) < 1e-9
    model = gframe.GFrameModel(reference_spacecraft(scenario))
    x0 = model.initial_state(omega_G=scenario.spacecraft[0].attitude.omega_B_si,
                             wheel_speed={"wheel_1": 3000.0 * np.pi / 30.0})
    states = [model.unpack(x) for x in model.simulate(x0, 20.0, t_eval=rec.t).x]

    def relative(values, reference):
        return float(np.max(np.abs(values - reference)) / np.max(np.ptp(reference, axis=0)))

    speed = rec["sc/wheel_speed_wheel_1"][:, 0]
    assert speed[-1] - speed[0] > 20.0  # rad/s: 0.2 N m for 6 s on 0.05 kg m^2, less the body's share
    assert relative(rec["sc/omega_B"], np.array([s.omega_G for s in states])) < 1e-6
    assert relative(speed, np.array([s.wheel_speed["wheel_1"] for s in states])) < 1e-6
    assert relative(rec["sc/modal_wing"], np.array([s.eta["wing"] for s in states])) < 1e-6


def test_wheel_friction_is_internal_and_the_speed_limit_holds():
    """Friction slows the wheel and spins the body up, the total momentum stays (1e-9); a motor
    asked for more never drives the wheel past its limit (checked every 0.05 s: overshoot at most
    max_torque / J_s x 0.05 s = 0.5 rad/s)."""
    slowing = {**WHEEL, "viscous_friction_N_m_s_rad": 1e-3}
    limited = {**WHEEL, "name": "wheel_2", "axis_G": [1.0, 0.0, 0.0], "speed_rpm": 980.0, "max_speed_rpm": 1000.0,
               "max_torque_N_m": 0.5}
    loads = [{"type": "wheel_torque", "wheel": "wheel_2", "torque_N_m": 0.5}]
    _, rec = run_in_memory(scenario_from_dict(flexible_with_wheels([slowing, limited], loads, duration=10.0)))
    assert relative_drift(rec["sc/angular_momentum_I"]) < 1e-9
    speed_1 = rec["sc/wheel_speed_wheel_1"][:, 0]
    assert speed_1[-1] < speed_1[0] - 1.0
    limit = 1000.0 * np.pi / 30.0
    speed_2 = rec["sc/wheel_speed_wheel_2"][:, 0]
    assert speed_2.max() > limit - 0.6 and speed_2.max() < limit + 0.5 / 0.05 * 0.05 + 1e-9


def test_reaction_wheels_slew_a_flexible_spacecraft_and_keep_its_momentum():
    """The closed loop on the gyrostat: ideal sensors, a 3-wheel assembly, a 10 deg inertial slew
    of the hub with its flexible wing. No external torque: momentum held to 1e-9 (RK44 at 10 ms,
    measured 8e-11; dopri5 at 1e-12 gives 2.5e-9 from its first, 0.5 s trial step into the motor
    torques' start, its tolerance relative to the 7e6 m position coordinates)."""
    axes = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0])
    wheels = [{**WHEEL, "name": f"rw{k}", "axis_G": axis, "speed_rpm": 500.0 * (k + 1)} for k, axis in enumerate(axes)]
    sensors = [{"type": "star_tracker", "name": "st", "rate_hz": 10.0},
               {"type": "gyro", "name": "gyro", "rate_hz": 10.0}]
    actuators = [{"type": "reaction_wheels", "name": "rwa", "rate_hz": 10.0, "wheels": ["rw0", "rw1", "rw2"]}]
    gnc = {"rate_hz": 10.0, "navigation": {"star_tracker": "st", "gyro": "gyro"},
           "modes": [{"name": "point", "guidance": "inertial",
                      "target": {"euler_sequence": "321", "euler_angles_deg": [10.0, -5.0, 3.0]}}],
           "control": {"natural_frequency_hz": 0.03, "damping_ratio": 0.9}}
    data = flexible_with_wheels(wheels, duration=120.0, gnc=gnc, sensors=sensors, actuators=actuators)
    data["spacecraft"][0]["attitude"] = {"omega_B_deg_s": [0.0, 0.0, 0.0]}
    data["simulation"] = {"duration_s": 120.0, "solver": "rk44", "step_s": 0.01, "output_step_s": 0.5}
    _, rec = run_in_memory(scenario_from_dict(data))
    assert relative_drift(rec["sc/angular_momentum_I"]) < 1e-9
    assert np.degrees(rec["sc/pointing_error"][0, 0]) > 9.0
    assert np.degrees(rec["sc/pointing_error"][-1, 0]) < 0.05
    speeds = np.hstack([rec[f"sc/wheel_speed_rw{k}"] for k in range(3)])
    assert np.max(np.abs(speeds - speeds[0])) > 1.0


def test_wheels_with_a_flexible_wing_on_a_moving_joint_build_with_joints():
    """Wheels on the joints build (generalized-alpha): the wing on a spring hinge, a wheel spinning;
    momentum held to generalized-alpha's error at 2 ms (measured ~1e-6; bound 1e-5)."""
    wing = {**WING, "joint": {"type": "revolute", "state": "spring", "stiffness_N_m_rad": 200.0, "angle_deg": 3.0,
                              "position_G_m": [0.0, 1.0, 0.0]}}
    data = flexible_with_wheels([WHEEL], duration=10.0)
    data["vehicles"]["v"]["appendages"] = [wing]
    data["simulation"] = {"duration_s": 10.0, "solver": "generalized_alpha", "step_s": 0.002, "output_step_s": 0.1}
    built, rec = run_in_memory(scenario_from_dict(data))
    assert built.spacecraft[0].build.jointed and built.spacecraft[0].build.gyrostat is not None
    assert relative_drift(rec["sc/angular_momentum_I"]) < 1e-5
    assert np.ptp(rec["sc/wheel_speed_wheel_1"][:, 0]) > 0.0
    assert np.ptp(rec["sc/joint_angle_wing"][:, 0]) > 0.01


@pytest.mark.parametrize("kind", ["node", "joints"])
def test_the_check_names_the_gyrostat(kind):
    from ggncs_mb.cli import describe

    data = flexible_with_wheels([WHEEL])
    if kind == "joints":
        data["vehicles"]["v"]["appendages"][0]["joint"] = {"type": "revolute", "state": "free",
                                                           "position_G_m": [0.0, 1.0, 0.0]}
        data["simulation"] = {"duration_s": 1.0, "solver": "generalized_alpha", "step_s": 0.01, "output_step_s": 0.1}
    assert "wheels as a gyrostat" in describe(scenario_from_dict(data))


@pytest.fixture(scope="module")
def gyrostat_validation():
    """`ggncs validate`'s comparisons of wheels beside a flexible wing (the central body as a
    gyrostat), started at rest, a motor torque of 0.2 N m on the wheel from 2 to 8 s."""
    from validation.compare import compare

    loads = [{"type": "wheel_torque", "wheel": "wheel_1", "torque_N_m": 0.2, "start_s": 2.0, "end_s": 8.0}]
    scenario = scenario_from_dict(flexible_with_wheels([WHEEL], loads, duration=10.0))
    scenario.spacecraft[0].attitude.omega_B_deg_s = [0.0, 0.0, 0.0]
    return {r.name: r for r in compare(scenario)[0]}


def test_validate_covers_the_gyrostat(gyrostat_validation):
    """System inertia (wheels' spin included) to 1e-9, coupled frequencies to 1e-6, hub rate, wheel
    speed and modal histories to 1e-6 of their ranges against the G-frame reference (scipy DOP853 at
    1e-12), each at the row's own tolerance; the angular-momentum row is there and is checked at its
    own 1e-9 in the test below."""
    results = gyrostat_validation
    assert {"system inertia at the start", "coupled eigenfrequencies", "central body angular rate history",
            "wheel wheel_1 speed history", "modal coordinates of wing",
            "angular momentum (exudyn, torque-free)"} <= set(results)
    failed = [r for name, r in results.items() if not r.passed and not name.startswith("angular momentum")]
    assert not failed, failed


def test_validate_gyrostat_momentum_row_meets_its_bound(gyrostat_validation):
    """The motor torque is internal: the angular momentum must hold to the issue's 1e-9 (a
    conservation law, no reference needed). Measured 8.9e-14 (DOPRI5 at 1e-12).

    It measured 2.0e-9 while exudyn's frame was I: validate starts at the identity attitude, where
    exudyn's Lie-group update of a rotation-vector node loses rotation increments (it takes the
    composed angle from the quaternion's scalar part alone: ggncs_mb/bodies/rigid.py), so q_IB
    ended 1.07e-6 rad off and the wheel's 15.7 N m s turned with that error in I. The build now
    turns exudyn's frame so that the node starts 2 rad from the identity
    (tests/test_lie_group_frame.py)."""
    row = gyrostat_validation["angular momentum (exudyn, torque-free)"]
    assert row.tolerance == 1e-9 and row.passed, row
