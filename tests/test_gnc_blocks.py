"""Guidance, control and mission-manager blocks on their own.

References: the trapezoidal rate profile's closed form; the second-order step response
x(t) = 1 - e^(-zeta wn t) (cos wd t + zeta wn / wd sin wd t) that the bandwidth gains are designed
to give (here integrated by scipy on Euler's equations with the control law in the loop); the
circular orbit's rate sqrt(mu / a^3); the cross-product law's defining property m x B = -k h
across B.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ggncs_mb.avionics.control import MomentumDumping, PidController, attitude_error, gains_from_bandwidth
from ggncs_mb.avionics.guidance import (
    AttitudeReference,
    NadirPointing,
    NavigationState,
    Slew,
    two_vector_attitude,
)
from ggncs_mb.avionics.mission import Event, MissionManager
from ggncs_mb.frames.quaternion import quat_error_angle, quat_from_axis_angle, quat_to_matrix

MU = 3.986004418e14


def nav(t=0.0, q=(1.0, 0, 0, 0), omega=(0.0, 0, 0), r=None, v=None):
    return NavigationState(t, np.asarray(q, float), np.asarray(omega, float),
                           None if r is None else np.asarray(r, float), None if v is None else np.asarray(v, float))


def test_slew_follows_its_trapezoidal_profile_to_the_target():
    target = quat_from_axis_angle([1.0, 2.0, -0.5], math.radians(60.0))
    slew = Slew(target, max_rate=math.radians(1.0), max_acceleration=math.radians(0.1))
    slew.start(100.0, np.array([1.0, 0, 0, 0]))
    # 60 deg at 1 deg/s with 10 s ramps: 2 ramps of 5 deg and 50 deg of coast: 10 + 50 + 10 s
    assert slew.duration == pytest.approx(70.0, rel=1e-12)
    times = np.linspace(100.0, 180.0, 801)
    refs = [slew.reference(t, nav(t)) for t in times]
    rates = np.array([np.linalg.norm(r.omega_R) for r in refs])
    assert rates.max() == pytest.approx(math.radians(1.0), rel=1e-12)
    assert quat_error_angle(refs[-1].q_IR, target) < 1e-12
    # the angle turned is the integral of the rate (trapezoid rule, exact for a piecewise-linear rate)
    turned = float(quat_error_angle(refs[0].q_IR, refs[400].q_IR))
    assert turned == pytest.approx(float(np.trapz(rates[:401], times[:401])), rel=1e-9)


def test_bandwidth_gains_give_the_designed_second_order_step_response():
    inertia = np.diag([1200.0, 1100.0, 900.0])
    wn, zeta = 2 * math.pi * 0.05, 0.7
    kp, kd = gains_from_bandwidth(inertia, 0.05, zeta)
    controller = PidController(kp, kd, inertia_B=inertia)
    target = AttitudeReference(quat_from_axis_angle([0, 1.0, 0], math.radians(0.01)), np.zeros(3))

    def rhs(t, x):
        q, w = x[:4] / np.linalg.norm(x[:4]), x[4:]
        torque = controller.torque(t, nav(t, q, w), target)
        q_dot = 0.5 * np.array([-q[1:] @ w, *(q[0] * w + np.cross(q[1:], w))])
        return np.concatenate([q_dot, np.linalg.solve(inertia, torque - np.cross(w, inertia @ w))])

    t = np.linspace(0.0, 40.0, 81)
    sol = solve_ivp(rhs, (0, 40.0), [1.0, 0, 0, 0, 0, 0, 0], t_eval=t, rtol=1e-11, atol=1e-13)
    angle = np.array([2 * math.asin(sol.y[2, k]) for k in range(len(t))]) / math.radians(0.01)
    wd = wn * math.sqrt(1 - zeta**2)
    expected = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
    # small-angle linearisation of the quaternion error (2 sin(theta/2) for theta): 1e-9 at 0.01 deg
    np.testing.assert_allclose(angle, expected, atol=1e-6)


def test_attitude_error_is_the_rotation_of_body_from_reference():
    reference = AttitudeReference(quat_from_axis_angle([0, 0, 1.0], 0.3), np.array([0.0, 0.0, 0.01]))
    q_IB = quat_from_axis_angle([0, 0, 1.0], 0.3 + 1e-4)
    dtheta, domega = attitude_error(q_IB, np.array([0.0, 0.0, 0.012]), reference)
    np.testing.assert_allclose(dtheta, [0, 0, 2 * math.sin(0.5e-4)], atol=1e-16)
    np.testing.assert_allclose(domega, [0, 0, 0.002], atol=1e-12)


def test_nadir_reference_points_z_down_and_turns_at_the_orbit_rate():
    a = 7.0e6
    r, v = np.array([a, 0.0, 0.0]), np.array([0.0, math.sqrt(MU / a), 0.0])
    ref = NadirPointing().reference(0.0, nav(r=r, v=v))
    C_IR = quat_to_matrix(ref.q_IR)
    np.testing.assert_allclose(C_IR[:, 2], -r / a, atol=1e-15)  # z_R to nadir
    np.testing.assert_allclose(C_IR[:, 0], v / np.linalg.norm(v), atol=1e-15)  # x_R along the velocity
    np.testing.assert_allclose(np.linalg.norm(ref.omega_R), math.sqrt(MU / a**3), rtol=1e-14)


def test_two_vector_attitude_aligns_the_primary_exactly():
    q = two_vector_attitude([0, 0, 1.0], [0, 1.0, 0], [1.0, 2.0, 3.0], [0, 0, 1.0])
    C = quat_to_matrix(q)
    np.testing.assert_allclose(C @ [0, 0, 1.0], np.array([1.0, 2.0, 3.0]) / math.sqrt(14), atol=1e-15)


def test_momentum_dumping_torque_opposes_the_wheel_momentum_across_the_field():
    dumping = MomentumDumping(gain=0.01)
    h, field = np.array([1.0, -2.0, 0.5]), np.array([2e-5, 1e-5, -3e-5])
    torque = np.cross(dumping.dipole(h, field), field)
    across = h - (h @ field) / (field @ field) * field
    np.testing.assert_allclose(torque, -0.01 * across, rtol=1e-12, atol=1e-18)


def test_mission_manager_switches_on_time_and_on_a_held_condition():
    events = [Event("fine", quantity="attitude_error_deg", below=0.1, hold_s=5.0, from_mode="acquire"),
              Event("slew", at_s=100.0)]
    manager = MissionManager(["acquire", "fine", "slew"], "acquire", events)
    for t, error in [(0.0, 1.0), (1.0, 0.05), (2.0, 0.5), (3.0, 0.05), (7.0, 0.05)]:
        manager.update(t, {"attitude_error_deg": error})
        assert manager.mode == "acquire"  # the dip at 1 s did not hold for 5 s; at 7 s only 4 s so far
    manager.update(8.0, {"attitude_error_deg": 0.05})
    assert manager.mode == "fine"
    manager.update(99.0, {})
    assert manager.mode == "fine"
    manager.update(100.0, {})
    assert manager.mode == "slew"
    assert manager.log == [(8.0, "acquire", "fine"), (100.0, "fine", "slew")]


def test_mission_manager_refuses_unknown_modes():
    with pytest.raises(ValueError, match="names mode 'nope'"):
        MissionManager(["a"], "a", [Event("nope", at_s=1.0)])
