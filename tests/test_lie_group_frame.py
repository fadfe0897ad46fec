"""A central body on exudyn's rotation-vector node (the explicit solvers' Lie-group integration)
started at the identity attitude, where exudyn 1.13.6 loses rotation increments
(ggncs_mb/bodies/rigid.py: its composition takes the angle from the quaternion's scalar part
alone, so steps below 2.1e-8 rad are dropped). The build turns exudyn's global frame so that the
node starts 2 rad from the identity; these tests run the project's build from the identity.

References: closed-form rigid-body motion about a principal axis, and Euler's equations with
dC/dt = C skew(omega) integrated by scipy (DOP853, rtol 1e-13) for a torque off the principal axes.
RK4 integrates the closed-form cases (omega linear or constant in t) exactly, so what is left is
round-off: measured 3e-14 rad after 300 steps and 4e-13 after 3000; the bound 1e-11 rad is a
hundred times the latter and 1e-5 of what the loss was (1.1e-6 rad at 1 ms, 9e-6 at 0.1 ms).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ggncs_mb.bodies.rigid import lie_group_frame_C_IE
from ggncs_mb.frames.quaternion import quat_from_axis_angle, quat_to_matrix
from tests.helpers import make_scenario, run_in_memory

INERTIA = np.array([800.0, 900.0, 1000.0])  # kg m^2, principal


def rotation_angle(C: np.ndarray) -> float:
    """The angle (rad, 0..pi) of the rotation matrix C, from its trace and skew part."""
    axis_sin = 0.5 * np.linalg.norm([C[2, 1] - C[1, 2], C[0, 2] - C[2, 0], C[1, 0] - C[0, 1]])
    return float(np.arctan2(axis_sin, 0.5 * (np.trace(C) - 1.0)))


def rigid_body(duration: float, step: float, torque=None, omega_B_deg_s=(0.0, 0.0, 0.0), output_step=0.1):
    """A lone rigid body at the identity attitude, no gravity, RK44 at ``step``; a step torque (N m,
    body axes) from t = 0 if given."""
    instance = {"name": "sat", "vehicle": "bus", "attitude": {"omega_B_deg_s": list(omega_B_deg_s)},
                "orbit": {"type": "kepler", "semi_major_axis_km": 7000.0, "eccentricity": 0.0,
                          "inclination_deg": 0.0}}
    if torque is not None:
        instance["loads"] = [{"type": "step_torque", "torque_G_N_m": list(torque), "start_s": 0.0}]
    return make_scenario(environment={"gravity": {"model": "none"}, "solar_radiation": {"shadow": "none"}},
                         vehicles={"bus": {"body": {"mass_kg": 1000.0, "inertia_kg_m2": list(INERTIA)}}},
                         spacecraft=[instance],
                         simulation={"duration_s": duration, "output_step_s": output_step, "solver": "rk44",
                                     "step_s": step})


def about_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def attitude_errors(rec, C_IB_of_t) -> np.ndarray:
    return np.array([rotation_angle(C_IB_of_t(t).T @ quat_to_matrix(q)) for t, q in zip(rec.t, rec["sat/q_IB"],
                                                                                       strict=True)])


@pytest.mark.parametrize("step", [1e-3, 1e-4])
def test_a_body_torqued_from_the_identity_turns_as_the_analytic_solution(step):
    """0.2 N m about the principal z axis from rest: omega = tau t / J, angle tau t^2 / (2 J)
    (9e-6 rad after 0.3 s). Before the fix: 1.1e-6 rad off at 1 ms; at 0.1 ms no turn at all."""
    tau = 0.2
    _, rec = run_in_memory(rigid_body(0.3, step, torque=(0.0, 0.0, tau)))
    errors = attitude_errors(rec, lambda t: about_z(tau / INERTIA[2] * t**2 / 2.0))
    assert errors.max() < 1e-11, errors
    omega = rec["sat/omega_B"]
    assert np.allclose(omega[:, 2], tau / INERTIA[2] * rec.t, rtol=1e-12, atol=1e-18)
    assert np.abs(omega[:, :2]).max() < 1e-18


def test_a_slow_torque_free_spin_from_the_identity_turns_at_its_rate():
    """1e-5 rad/s about the principal z axis, 10 s at 1 ms: 1e-8 rad per step, below the 2.1e-8
    exudyn drops near the identity, so before the fix the body did not turn (1e-4 rad off)."""
    rate = 1e-5
    _, rec = run_in_memory(rigid_body(10.0, 1e-3, omega_B_deg_s=(0.0, 0.0, np.degrees(rate)), output_step=1.0))
    errors = attitude_errors(rec, lambda t: about_z(rate * t))
    assert errors.max() < 1e-11, errors


def test_a_torque_off_the_principal_axes_from_the_identity_agrees_with_scipy():
    """0.2 N m about (0, -1, -1)/sqrt(2) from rest for 0.3 s at 1 ms (tools/exudyn_small_rotation_vector.py's
    case, 1.0e-6 rad off before the fix): against Euler's equations and dC/dt = C skew(omega),
    scipy DOP853 at rtol 1e-13. The rate reaches 7e-5 rad/s: RK4's truncation error
    (h^4 omega^2 terms) is far below round-off."""
    torque = -0.2 * np.array([0.0, 1.0, 1.0]) / np.sqrt(2.0)
    J = np.diag(INERTIA)

    def rhs(t, y):
        C, w = y[:9].reshape(3, 3), y[9:]
        skew = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
        return np.concatenate([(C @ skew).ravel(), np.linalg.solve(J, torque - np.cross(w, J @ w))])

    _, rec = run_in_memory(rigid_body(0.3, 1e-3, torque=torque))
    reference = solve_ivp(rhs, (0.0, 0.3), np.concatenate([np.eye(3).ravel(), np.zeros(3)]), method="DOP853",
                          rtol=1e-13, atol=1e-15, t_eval=rec.t)
    errors = np.array([rotation_angle(C.reshape(3, 3).T @ quat_to_matrix(q))
                       for C, q in zip(reference.y[:9].T, rec["sat/q_IB"], strict=True)])
    assert errors.max() < 1e-11, errors
    assert np.abs(rec["sat/omega_B"] - reference.y[9:].T).max() < 1e-12 * np.abs(reference.y[9:]).max()


def test_exudyn_frame_starts_every_body_far_from_the_identity():
    """With several spacecraft, the frame chosen keeps each one's start at least 1 rad from the
    identity for attitudes that are themselves apart (here the identity, a quarter turn and the
    first choice's own turn, which would put the third body at the identity)."""
    from ggncs_mb.bodies.rigid import _LIE_GROUP_START_ANGLE, _LIE_GROUP_START_AXIS

    start = quat_to_matrix(quat_from_axis_angle(_LIE_GROUP_START_AXIS, _LIE_GROUP_START_ANGLE))
    attitudes = [np.eye(3), about_z(np.pi / 2), start.T]
    C_IE = lie_group_frame_C_IE(attitudes)
    assert min(rotation_angle(C_IE.T @ C_IB) for C_IB in attitudes) > 1.0
    assert np.allclose(lie_group_frame_C_IE([np.eye(3)]).T, start)


@pytest.mark.parametrize("step", [0.02, 0.01])
def test_a_slow_gravity_gradient_pitch_at_fixed_steps_agrees_with_the_pitch_equation(step):
    """tools/exudyn_lie_group_drift.py's case: a 50 kg panel 3.5 m out on a 1000 kg hub (node build),
    inertially at rest in a circular 7000 km orbit, pitched by the parts' point-mass pulls to about
    6e-5 rad/s in 300 s; RK4 at fixed steps against I_zz theta'' = 3 n^2 dI sin(nt - theta)
    cos(nt - theta), scipy at rtol 1e-11 (as in tests/test_multibody.py, whose quadrupole formula errs
    by rho / R ~ 1e-6, the bound's scale: 1e-5 of the rate reached). Measured 9.6e-7 at both steps
    (that formula's error); before the fix 7.4e-5 (20 ms) and 2.0e-4 (10 ms), growing with the
    number of steps."""
    from scipy.integrate import solve_ivp

    panel = {"name": "panel", "type": "rigid", "mass_kg": 50.0, "inertia_kg_m2": [4.1667, 70.833, 66.667],
             "center_of_mass_A_m": [2.0, 0, 0], "joint": {"type": "fixed", "position_G_m": [1.5, 0, 0]}}
    scenario = make_scenario(
        environment={"gravity": {"model": "point_mass"}, "solar_radiation": {"shadow": "none"}},
        vehicles={"v": {"body": {"mass_kg": 1000.0, "inertia_kg_m2": [800.0, 900.0, 1000.0]},
                        "appendages": [panel]}},
        spacecraft=[{"name": "sc", "vehicle": "v", "orbit": {"type": "kepler", "semi_major_axis_km": 7000.0,
                                                              "eccentricity": 0.0, "inclination_deg": 0.0}}],
        simulation={"duration_s": 300.0, "solver": "rk44", "step_s": step, "output_step_s": 30.0})
    built, rec = run_in_memory(scenario)
    n = np.sqrt(built.planet.gm / 7.0e6**3)
    x_com = 50.0 * 3.5 / 1050.0
    offsets = 1000.0 * x_com**2 + 50.0 * (3.5 - x_com) ** 2
    i_zz = 1000.0 + 66.667 + offsets
    reference = solve_ivp(lambda t, y: [y[1], 1.5 * n**2 * offsets / i_zz * np.sin(2.0 * (n * t - y[0]))],
                          (0.0, 300.0), [0.0, 0.0], t_eval=rec.t, rtol=1e-11, atol=1e-14)
    np.testing.assert_allclose(rec["sc/omega_B"][:, 2], reference.y[1], atol=1e-5 * np.max(np.abs(reference.y[1])))
