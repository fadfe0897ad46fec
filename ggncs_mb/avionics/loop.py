"""One spacecraft's avionics at their own rates: sensors, then the GNC, then the actuators.

The simulation calls :meth:`AvionicsLoop.step` at every instant of :meth:`update_times` with the
true state; at such an instant, in this order:

1. each sensor whose sampling instant it is measures the truth; the measurement reaches the GNC
   computer ``delay_s`` later;
2. the wheel assemblies' tachometers report the wheel speeds (at every GNC cycle, no delay);
3. at a GNC cycle the GNC gets the measurements that arrived since its previous cycle and returns
   commands, which reach the actuators the GNC's ``delay_s`` later;
4. each actuator whose update instant it is turns the newest command that has reached it into
   the force, torque and wheel torques it applies until its next update.

No block sees another's internals; the GNC never sees the truth.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .actuators import Magnetorquers, ReactionWheelAssembly, Thrusters
from .ports import ActuatorOutput, Commands, Measurement, Truth
from .sensors import Magnetometer, SunSensor

FloatArray = NDArray[np.float64]


def is_instant(t: float, period: float, offset: float = 0.0) -> bool:
    """Whether t is offset + k period for a whole k >= 0 (to 1e-7 s, the schedule's rounding)."""
    k = round((t - offset) / period)
    return k >= 0 and abs(t - offset - k * period) < 1e-7


def instants(period: float, duration: float, offset: float = 0.0) -> FloatArray:
    n = math.floor((duration - offset) / period + 1e-9)
    return offset + np.arange(max(n, -1) + 1) * period


@dataclass
class ScheduledSensor:
    sensor: Any  # has name and measure(truth) -> Measurement
    period_s: float
    delay_s: float = 0.0


@dataclass
class AvionicsLoop:
    sensors: list[ScheduledSensor]
    gnc: Any | None  # GncAlgorithm
    gnc_period_s: float
    gnc_delay_s: float
    actuators: list[Any]  # each has name, period_s (or update_interval) and apply(t, commands, truth)
    _in_transit: list[tuple[float, str, Measurement]] = field(default_factory=list, repr=False)
    _inbox: dict[str, list[Measurement]] = field(default_factory=dict, repr=False)
    _command_queue: deque[tuple[float, Commands]] = field(default_factory=deque, repr=False)
    commands: Commands = field(default_factory=Commands)
    latest: dict[str, Measurement] = field(default_factory=dict)
    outputs: dict[str, ActuatorOutput] = field(default_factory=dict)
    gnc_truth: Truth | None = None  # the truth at the GNC's latest cycle (for knowledge-error outputs)
    _targeted: list[tuple[float, str]] | None = field(default=None, repr=False)

    def actuator_interval(self, actuator: Any) -> float:
        return getattr(actuator, "update_interval", actuator.period_s)

    def update_times(self, duration: float) -> FloatArray:
        times = [np.array([0.0])]
        for item in self.sensors:
            times.append(instants(item.period_s, duration))
            if item.delay_s > 0.0:
                times.append(instants(item.period_s, duration, item.delay_s))
        if self.gnc is not None:
            times.append(instants(self.gnc_period_s, duration))
            if self.gnc_delay_s > 0.0:
                times.append(instants(self.gnc_period_s, duration, self.gnc_delay_s))
        for actuator in self.actuators:
            times.append(instants(self.actuator_interval(actuator), duration))
        return np.unique(np.round(np.concatenate(times), 9))

    def environment_needs(self, t: float) -> tuple[bool, bool]:
        """Whether the blocks due at t need the Sun (position, illumination) and the magnetic field:
        the run computes them only then (together they cost about 0.4 ms)."""
        sun = field = False
        for item in self.sensors:
            if is_instant(t, item.period_s):
                sun = sun or isinstance(item.sensor, SunSensor) or getattr(item.sensor, "uses_sun", False)
                field = field or isinstance(item.sensor, Magnetometer)
        for actuator in self.actuators:
            if isinstance(actuator, Magnetorquers) and is_instant(t, self.actuator_interval(actuator)):
                field = True
        return sun, field

    def flight_needed(self, t: float) -> bool:
        """Whether a sensor sampling at t reads the flight parameters (an air-data sensor): the run
        computes them only then (about 0.4 ms)."""
        return any(getattr(item.sensor, "uses_flight", False) and is_instant(t, item.period_s)
                   for item in self.sensors)

    def targets_needed(self, t: float) -> list[str]:
        """The spacecraft whose true state the blocks due at t read: the targets of the relative
        sensors sampling now and, at a GNC cycle, the GNC's relative-navigation target (kept with
        :attr:`gnc_truth` to compare the estimate with)."""
        if self._targeted is None:  # (period, target) of each block that looks at another spacecraft
            self._targeted = [(item.period_s, item.sensor.target) for item in self.sensors
                              if getattr(item.sensor, "target", None) is not None]
            target = getattr(self.gnc, "relative_target", None)
            if target is not None:
                self._targeted.append((self.gnc_period_s, target))
        if not self._targeted:
            return []
        return sorted({name for period, name in self._targeted if is_instant(t, period)})

    @property
    def wheel_assemblies(self) -> list[ReactionWheelAssembly]:
        return [a for a in self.actuators if isinstance(a, ReactionWheelAssembly)]

    @property
    def thrusters(self) -> list[Thrusters]:
        return [a for a in self.actuators if isinstance(a, Thrusters)]

    def step(self, t: float, truth: Truth) -> ActuatorOutput:
        """Run what is due at t; the sum of what the actuators apply from t on."""
        for item in self.sensors:
            if is_instant(t, item.period_s):
                self._in_transit.append((t + item.delay_s, item.sensor.name, item.sensor.measure(truth)))
        arrived = [m for m in self._in_transit if m[0] <= t + 1e-9]
        self._in_transit = [m for m in self._in_transit if m[0] > t + 1e-9]
        for _, name, measurement in arrived:
            self._inbox.setdefault(name, []).append(measurement)
            self.latest[name] = measurement
        if self.gnc is not None and is_instant(t, self.gnc_period_s):
            for assembly in self.wheel_assemblies:
                speeds = np.array([truth.wheel_speeds.get(w.name, 0.0) for w in assembly.wheels])
                self._inbox.setdefault(assembly.name, []).append(Measurement(t, speeds))
            inbox, self._inbox = self._inbox, {}
            self.gnc_truth = truth
            self._command_queue.append((t + self.gnc_delay_s, self.gnc.step(t, inbox)))
        while self._command_queue and self._command_queue[0][0] <= t + 1e-9:
            self.commands = self._command_queue.popleft()[1]
        for actuator in self.actuators:
            if is_instant(t, self.actuator_interval(actuator)) or actuator.name not in self.outputs:
                self.outputs[actuator.name] = actuator.apply(t, self.commands, truth)
        return self.total()

    def total(self) -> ActuatorOutput:
        force_B, torque_B, wheels, flow = np.zeros(3), np.zeros(3), {}, 0.0
        for output in self.outputs.values():
            force_B = force_B + output.force_B
            if not output.wheel_torques:  # a wheel assembly's reaction is in the dynamics already
                torque_B = torque_B + output.torque_B
            for name, value in output.wheel_torques.items():
                wheels[name] = wheels.get(name, 0.0) + value
            flow += output.mass_flow
        return ActuatorOutput(force_B, torque_B, wheels, flow)
