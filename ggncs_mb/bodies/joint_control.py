"""What a run sets into a kinematic tree's joints between solver calls, at its own instants.

- Spring rest angles (once) and drive references (every drive's ``update_interval_s``, held in
  between as a drive electronics' command is).
- Wheel motor torques from the spacecraft's ``wheel_torque`` loads (exact: they only switch at their
  start and end), limited to the wheel's ``max_torque_N_m``; a wheel at its ``max_speed_rpm``
  gets no torque that would speed it up further (checked every ``speed_check_interval_s``).
- Re-basing checks of the tree's base angles (:meth:`TreeSpacecraft.rebase`), at least every
  ``rebase_check_interval_s``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from numpy.typing import NDArray

from ..scenario.schema import SimulationSection, SpacecraftInstance
from .kinematic_tree import TreeSpacecraft

FloatArray = NDArray[np.float64]


def _every(interval: float, duration: float) -> FloatArray:
    """0, interval, 2 interval, ... up to the duration."""
    return np.arange(math.floor(duration / interval + 1e-9) + 1) * interval


@dataclass(frozen=True)
class WheelCommand:
    coordinate: int
    torque: float  # N m, on the rotor about its axis
    start: float
    end: float | None


@dataclass
class JointControl:
    tree: TreeSpacecraft
    wheel_commands: list[WheelCommand] = field(default_factory=list)
    rebase_check_interval_s: float = 1.0
    speed_check_interval_s: float = 0.1
    name: str = "joint_control"
    avionics_torques: dict[int, float] = field(default_factory=dict)  # wheel motor torques from the GNC, N m

    @classmethod
    def from_scenario(cls, tree: TreeSpacecraft, instance: SpacecraftInstance,
                      simulation: SimulationSection) -> JointControl:
        by_name = {joint.name: joint for joint in tree.joints}
        commands = [WheelCommand(by_name[load.wheel].coordinate, load.torque_N_m, load.start_s, load.end_s)
                    for load in instance.loads if load.type == "wheel_torque"]
        check = min(1.0, simulation.output_step_s)
        return cls(tree, commands, rebase_check_interval_s=check, speed_check_interval_s=min(0.1, check))

    def update_times(self, duration: float) -> FloatArray:
        times = [_every(self.rebase_check_interval_s, duration)]
        for joint in self.tree.joints:
            if joint.drive is not None:
                times.append(_every(joint.drive.update_interval_s, duration))
            if joint.wheel is not None and joint.wheel.max_speed_rpm is not None:
                times.append(_every(self.speed_check_interval_s, duration))
        for command in self.wheel_commands:
            times.append(np.array([t for t in (command.start, command.end) if t is not None and t <= duration]))
        return np.unique(np.concatenate(times))

    def wheel_torques(self, t: float, q_t: FloatArray) -> dict[int, float]:
        """Motor torque per wheel coordinate at t, within the wheel's torque and speed limits."""
        torques: dict[int, float] = dict(self.avionics_torques)
        for command in self.wheel_commands:
            if command.start <= t < (command.end if command.end is not None else math.inf):
                torques[command.coordinate] = torques.get(command.coordinate, 0.0) + command.torque
        for joint in self.tree.joints:
            wheel = joint.wheel
            if wheel is None or joint.coordinate not in torques:
                continue
            torque = torques[joint.coordinate]
            if wheel.max_torque_N_m is not None:
                torque = float(np.clip(torque, -wheel.max_torque_N_m, wheel.max_torque_N_m))
            if wheel.max_speed_rpm is not None:
                speed = q_t[joint.coordinate]
                if abs(speed) >= wheel.max_speed_rpm * 2.0 * math.pi / 60.0 and torque * speed > 0.0:
                    torque = 0.0
            torques[joint.coordinate] = torque
        return torques

    def apply(self, mbs: exu.MainSystem, t: float) -> None:
        """Re-base if needed, then set the joint references and motor torques for t onwards."""
        if self.tree.needs_rebase(mbs):
            self.tree.rebase(mbs)
        self.tree.set_references(mbs, t)
        _, q_t = self.tree.coordinates(mbs)
        self.tree.set_joint_forces(mbs, self.wheel_torques(t, q_t))

    def set_avionics_torques(self, mbs: exu.MainSystem, t: float, torques: dict[str, float]) -> None:
        """Wheel motor torques (N m, by wheel name) that the actuators apply from t on."""
        by_name = {joint.name: joint.coordinate for joint in self.tree.joints}
        self.avionics_torques = {by_name[name]: value for name, value in torques.items()}
        _, q_t = self.tree.coordinates(mbs)
        self.tree.set_joint_forces(mbs, self.wheel_torques(t, q_t))
