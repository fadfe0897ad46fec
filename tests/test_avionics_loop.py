"""The avionics loop's timing on its own (no dynamics): rates, delays, what the GNC gets.

Reference: the definitions in ggncs_mb/avionics/loop.py — a sample taken at t reaches the GNC at
t + delay; a command issued at t reaches the actuators at t + the GNC's delay; each block runs only
at its own instants. Checked with blocks that record what they see.
"""

from __future__ import annotations

import numpy as np

from ggncs_mb.avionics.guidance import NavigationState, SunPointing
from ggncs_mb.avionics.loop import AvionicsLoop, ScheduledSensor
from ggncs_mb.avionics.ports import ActuatorOutput, Commands, Measurement, Truth
from ggncs_mb.frames.quaternion import quat_to_matrix


class Clock:
    """A sensor whose measurement is the time it was taken."""

    name = "clock"

    def measure(self, truth: Truth) -> Measurement:
        return Measurement(truth.t, np.array([truth.t]))


class Recorder:
    """A GNC that records what it got and asks for a torque equal to its cycle time."""

    def __init__(self):
        self.telemetry_channels: list = []
        self.seen: list[tuple[float, list[float]]] = []

    def step(self, t, measurements):
        self.seen.append((t, [m.t for m in measurements.get("clock", [])]))
        return Commands(torque_B=np.array([t, 0.0, 0.0]))

    def telemetry(self):
        return {}


class Echo:
    """An actuator that applies the torque command as it gets it."""

    name = "echo"
    period_s = 0.1

    def __init__(self):
        self.applied: list[tuple[float, float]] = []

    def apply(self, t, commands, truth):
        value = 0.0 if commands.torque_B is None else float(commands.torque_B[0])
        self.applied.append((t, value))
        return ActuatorOutput(torque_B=np.array([value, 0.0, 0.0]))


def truth(t):
    return Truth(t, np.array([7e6, 0, 0]), np.zeros(3), np.array([1.0, 0, 0, 0]), np.eye(3), np.zeros(3))


def run(loop, duration):
    for t in loop.update_times(duration):
        loop.step(float(t), truth(float(t)))


def test_sensor_and_gnc_delays_and_rates():
    gnc, actuator = Recorder(), Echo()
    loop = AvionicsLoop([ScheduledSensor(Clock(), 0.25, delay_s=0.05)], gnc, 0.5, 0.2, [actuator])
    run(loop, 2.0)
    # the GNC runs every 0.5 s and gets the samples taken every 0.25 s that arrived 0.05 s later
    assert [t for t, _ in gnc.seen] == [0.0, 0.5, 1.0, 1.5, 2.0]
    assert [np.round(s, 9).tolist() for _, s in gnc.seen] == [[], [0.0, 0.25], [0.5, 0.75], [1.0, 1.25],
                                                              [1.5, 1.75]]
    # the command of the cycle at t acts from t + 0.2 on, at the actuator's 0.1 s instants
    applied = {round(t, 9): v for t, v in actuator.applied}
    assert applied[0.1] == 0.0 and applied[0.2] == 0.0 and applied[0.6] == 0.0 and applied[0.7] == 0.5
    assert applied[1.2] == 1.0 and applied[1.1] == 0.5
    # and only there, although the loop also stops at the sensors' and the delays' instants
    np.testing.assert_allclose([t for t, _ in actuator.applied], 0.1 * np.arange(21), atol=1e-12)


def test_sun_pointing_puts_the_axis_on_the_sun():
    sun_I = np.array([1.496e11, 2.0e10, -5.0e9])
    guidance = SunPointing(lambda t: sun_I, axis_B=np.array([1.0, 0.0, 0.0]))
    r_I, v_I = np.array([7e6, 0.0, 0.0]), np.array([0.0, 7.5e3, 0.0])
    ref = guidance.reference(0.0, NavigationState(0.0, np.array([1.0, 0, 0, 0]), np.zeros(3), r_I, v_I))
    direction = sun_I - r_I
    np.testing.assert_allclose(quat_to_matrix(ref.q_IR) @ [1.0, 0, 0], direction / np.linalg.norm(direction),
                               atol=1e-15)
