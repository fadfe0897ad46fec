"""Actuator blocks on their own: what each applies for a command, against hand-derived values.

References: the error chain's definition (scale, bias, quantisation, saturation applied in that
order), the minimum-norm property of the pseudo-inverse, the duty-cycle arithmetic of
pulse-width modulation, the rocket engineer's mass flow F / (Isp g0), and m x B.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ggncs_mb.avionics.actuators import (
    STANDARD_GRAVITY,
    ActuatorErrors,
    Magnetorquers,
    ReactionWheelAssembly,
    Thrusters,
    ThrusterSpec,
    Torquer,
    WheelSpec,
    pyramid_axes,
)
from ggncs_mb.avionics.ports import Commands, Truth
from ggncs_mb.avionics.streams import block_stream


def truth(t=0.0, field_I=None, speeds=None):
    return Truth(t, np.array([7e6, 0, 0]), np.array([0, 7.5e3, 0]), np.array([1.0, 0, 0, 0]), np.eye(3),
                 np.zeros(3), magnetic_field_I=field_I, wheel_speeds=speeds or {})


def test_ideal_torquer_applies_the_command_exactly():
    torquer = Torquer("t", 0.1)
    command = np.array([0.013, -0.2, 1e-5])
    np.testing.assert_array_equal(torquer.apply(0.0, Commands(torque_B=command), truth()).torque_B, command)


def test_error_chain_scale_bias_quantisation_saturation():
    errors = ActuatorErrors(bias=np.array([0.01, 0.0, -0.01]), scale_factor=np.array([0.1, 0.0, 0.0]),
                            quantisation=0.005, saturation=0.05)
    # by hand: x: 0.02 * 1.1 + 0.01 = 0.032 -> 0.030 (nearest 0.005); y: 0.2 -> saturated 0.05; z: -0.01 - 0.01
    np.testing.assert_allclose(errors.apply(0.0, [0.02, 0.2, -0.01]), [0.030, 0.05, -0.02], atol=1e-15)


def test_command_delay_holds_the_previous_command():
    errors = ActuatorErrors(delay_s=0.2)
    outputs = [errors.apply(0.1 * k, [float(k), 0.0, 0.0])[0] for k in range(6)]
    # the command issued at t reaches the output at t + 0.2: two updates later; zero before the first
    assert outputs == [0.0, 0.0, 0.0, 1.0, 2.0, 3.0]


def test_noise_needs_a_stream_and_draws_from_it_reproducibly():
    with pytest.raises(ValueError, match="random stream"):
        ActuatorErrors(noise_std=1e-3)
    a = ActuatorErrors(noise_std=1e-3, rng=block_stream(7, "sc/actuators/t"))
    b = ActuatorErrors(noise_std=1e-3, rng=block_stream(7, "sc/actuators/t"))
    c = ActuatorErrors(noise_std=1e-3, rng=block_stream(7, "sc/actuators/other"))
    first, second, other = a.apply(0.0, np.zeros(3)), b.apply(0.0, np.zeros(3)), c.apply(0.0, np.zeros(3))
    np.testing.assert_array_equal(first, second)
    assert not np.array_equal(first, other)


@pytest.mark.parametrize("axes", [np.eye(3), pyramid_axes(4, 35.26438968)], ids=["orthogonal", "pyramid"])
def test_wheel_assembly_gives_the_commanded_torque_with_the_least_motor_torque(axes):
    wheels = [WheelSpec(f"w{k}", axis, 0.05) for k, axis in enumerate(axes)]
    assembly = ReactionWheelAssembly("rwa", 0.1, wheels)
    torque_B = np.array([0.01, -0.02, 0.005])
    out = assembly.apply(0.0, Commands(torque_B=torque_B), truth())
    tau = np.array([out.wheel_torques[w.name] for w in wheels])
    np.testing.assert_allclose(-(axes.T @ tau), torque_B, atol=1e-15)  # the body feels -sum(axis tau)
    np.testing.assert_allclose(out.torque_B, torque_B, atol=1e-15)
    if len(wheels) == 4:  # minimum norm: no component along the null space of the axes
        null = np.linalg.svd(axes.T)[2][-1]
        assert abs(null @ tau) < 1e-15


def test_wheel_torque_and_speed_limits():
    wheels = [WheelSpec(f"w{k}", axis, 0.05, max_torque=0.1, max_speed=100.0) for k, axis in enumerate(np.eye(3))]
    assembly = ReactionWheelAssembly("rwa", 0.1, wheels)
    out = assembly.apply(0.0, Commands(torque_B=np.array([-1.0, 1.0, -0.05])),
                         truth(speeds={"w0": 100.0, "w1": 50.0, "w2": -100.0}))
    # w0 at +100 rad/s is asked to speed up (+1 N m on the rotor): nothing; w1 limited to -0.1;
    # w2 at -100 rad/s asked +0.05 (slowing it down): allowed
    assert out.wheel_torques == {"w0": 0.0, "w1": -0.1, "w2": 0.05}


def test_wheel_axes_that_do_not_span_three_axes_are_refused():
    with pytest.raises(ValueError, match="do not span"):
        ReactionWheelAssembly("rwa", 0.1, [WheelSpec("a", np.array([1.0, 0, 0]), 0.05),
                                           WheelSpec("b", np.array([0, 1.0, 0]), 0.05),
                                           WheelSpec("c", np.array([1.0, 1.0, 0]) / math.sqrt(2), 0.05)])


def test_magnetorquer_torque_is_dipole_cross_field_within_its_limit():
    rods = Magnetorquers("mtq", 0.1, ActuatorErrors(saturation=10.0))
    field_I = np.array([2e-5, -1e-5, 3e-5])
    out = rods.apply(0.0, Commands(dipole_B=np.array([5.0, 20.0, -3.0])), truth(field_I=field_I))
    np.testing.assert_allclose(out.torque_B, np.cross([5.0, 10.0, -3.0], field_I), rtol=1e-15)


def pair_of_thrusters(**kwargs):
    """Two thrusters pushing along +x, 0.5 m either side of the centre of mass along y."""
    specs = [ThrusterSpec(np.array([-1.0, 0.5, 0.0]), np.array([1.0, 0.0, 0.0])),
             ThrusterSpec(np.array([-1.0, -0.5, 0.0]), np.array([1.0, 0.0, 0.0]))]
    settings = dict(period_s=1.0, pwm_resolution_s=0.01, thrust=10.0, specific_impulse_s=220.0,
                    minimum_impulse_bit=0.05, thrusters=specs) | kwargs
    return Thrusters("rcs", **settings)


def test_pwm_on_times_give_the_commanded_mean_force_and_torque():
    thrusters = pair_of_thrusters()
    # 6 N along x and 1 N m about z: f1 + f2 = 6, 0.5 (f2 - f1) = 1 -> f1 = 2, f2 = 4 N mean,
    # duty 0.2 and 0.4 of a 1 s period: on for 0.2 s and 0.4 s
    command = Commands(force_B=np.array([6.0, 0, 0]), torque_B=np.array([0, 0, 1.0]))
    forces, torques = [], []
    for k in range(100):
        out = thrusters.apply(0.01 * k, command, truth())
        forces.append(out.force_B[0])
        torques.append(out.torque_B[2])
    np.testing.assert_allclose(0.01 * np.sum(forces), 6.0, rtol=1e-12)
    np.testing.assert_allclose(0.01 * np.sum(torques), 1.0, rtol=1e-12)


def test_pulses_shorter_than_the_minimum_impulse_bit_are_dropped():
    thrusters = pair_of_thrusters(minimum_impulse_bit=0.5)  # 0.05 s at 10 N
    out = [thrusters.apply(0.01 * k, Commands(force_B=np.array([0.8, 0, 0])), truth()) for k in range(100)]
    # 0.4 N mean per thruster: 0.04 s on, under the 0.05 s minimum: nothing fires
    assert all(o.force_B[0] == 0.0 for o in out)


def test_propellant_flows_at_thrust_over_isp_g0():
    thrusters = pair_of_thrusters(propellant_mass=1.0)
    for k in range(101):  # full duty for 1 s: both on all the time
        thrusters.apply(0.01 * k, Commands(force_B=np.array([50.0, 0, 0])), truth())
    expected = 1.0 - 2 * 10.0 / (220.0 * STANDARD_GRAVITY) * 1.0
    assert thrusters.propellant_mass == pytest.approx(expected, rel=1e-12)


def six_dof_thrusters(**kwargs):
    """Twelve thrusters: for each B axis and sign, two pushing along it, 0.5 m either side of the
    centre of mass along the next axis (both: pure force; one: force and torque)."""
    specs = []
    for i in range(3):
        j = (i + 1) % 3
        for sign in (1.0, -1.0):
            for offset in (0.5, -0.5):
                position, direction = np.zeros(3), np.zeros(3)
                position[j], direction[i] = offset, sign
                position[i] = -sign * 0.6
                specs.append(ThrusterSpec(position, direction))
    settings = dict(period_s=1.0, pwm_resolution_s=0.01, thrust=1.0, specific_impulse_s=220.0,
                    minimum_impulse_bit=0.0, thrusters=specs) | kwargs
    return Thrusters("rcs", **settings)


def test_proportional_thrusters_give_force_and_torque_together_and_count_their_delta_v():
    thrusters = six_dof_thrusters(modulation="proportional")
    command = Commands(force_B=np.array([0.3, -0.2, 0.1]), torque_B=np.array([0.01, -0.02, 0.03]))
    mass = 250.0
    for k in range(11):  # ten whole periods, each update at a period's start
        out = thrusters.apply(float(k), command, dataclasses.replace(truth(), mass=mass))
        # within the thrust bounds the allocation is exact (bounded least squares, residual ~1e-12)
        np.testing.assert_allclose(out.force_B, command.force_B, atol=1e-9)
        np.testing.assert_allclose(out.torque_B, command.torque_B, atol=1e-9)
    # |F| / m over the ten periods the force was held
    assert thrusters.delta_v == pytest.approx(np.linalg.norm(command.force_B) / mass * 10.0, rel=1e-9)


def test_pwm_thrusters_count_the_delta_v_of_their_pulses():
    thrusters = pair_of_thrusters()
    mass = 100.0
    for k in range(101):  # 6 N mean over the 1 s period: pulses of 0.3 s of both thrusters (20 N)
        thrusters.apply(0.01 * k, Commands(force_B=np.array([6.0, 0, 0])), dataclasses.replace(truth(), mass=mass))
    assert thrusters.delta_v == pytest.approx(6.0 / mass * 1.0, rel=1e-12)
