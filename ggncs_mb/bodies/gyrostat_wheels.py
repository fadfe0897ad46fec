"""Wheels on a rigid-body central body as a gyrostat: the builds that hold flexible appendages.

A kinematic tree cannot carry a flexible (FFRF) appendage, and a fast rotor on a revolute joint
under generalized-alpha is far off (measured at 1000 rpm: wheel speed 50 % off at 5 ms). So beside
flexible appendages each wheel is split in two:

- its mass at its position and its inertia without the spin part, J_t (1 - a a^T), ride on the
  central body's node as a rigid part;
- its spin is the axial absolute angular momentum H = J_s (Omega + a . omega), which obeys
  dH/dt = tau (motor torque plus friction on the rotor) whatever the body does.

With the inertia I' that leaves the central body (the spin inertia taken out), Euler's equations
of the gyrostat are I' omega' + omega x (I' omega + h) = T_ext - h' with h = sum H_i a_i, in B.
The torque -omega x h(t) - h' acts on the central body at every solver stage through a
``RigidBodySpringDamper`` whose force is a symbolic (C++) user function of the body rate. The
motor torques are held between updates (the drive electronics' rate), so h(t) = h_k + h' (t - t_k)
exactly; viscous friction -c Omega is evaluated at the updates and held too (a zero-order hold of
a torque that changes with the speed: the update interval bounds its error).

Checked against Euler's gyrostat equations (scipy, 1e-12) to 1e-14 rad/s; momentum held to 1e-12.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import exudyn as exu
import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.utilities import MarkerBodyRigid, RigidBodySpringDamper

from ..scenario.schema import SpacecraftInstance, VehicleDefinition

_ovt = exu.OutputVariableType
FloatArray = np.ndarray


@dataclass(frozen=True)
class WheelLoad:
    index: int
    torque: float  # N m on the rotor
    start: float
    end: float | None


@dataclass
class GyrostatWheels:
    """The wheels of one spacecraft as gyrostat momenta, and what sets their motor torques."""

    names: list[str]
    axes_B: FloatArray  # (N, 3) unit spin axes
    spin_inertia: FloatArray  # (N,)
    friction: FloatArray  # (N,) viscous, N m s / rad
    max_torque: list[float | None]
    max_speed: list[float | None]  # rad/s relative to the body
    hub_node: int
    connector: int
    momentum: FloatArray  # (N,) axial absolute momentum at t_k, N m s
    loads: list[WheelLoad] = field(default_factory=list)
    avionics_torques: dict[int, float] = field(default_factory=dict)
    motor: FloatArray = field(default_factory=lambda: np.zeros(0))  # held motor torque, N m
    friction_torque: FloatArray = field(default_factory=lambda: np.zeros(0))  # held friction torque
    t_k: float = 0.0
    check_interval_s: float = 0.1
    keep_alive: list[Any] = field(default_factory=list)
    name: str = "gyrostat_wheels"

    def __post_init__(self) -> None:
        n = len(self.names)
        self.motor = np.zeros(n)
        self.friction_torque = np.zeros(n)

    # --- state ----------------------------------------------------------------------------------
    def momenta(self, t: float) -> FloatArray:
        """Axial absolute momentum of each wheel at t (N m s)."""
        return self.momentum + (self.motor + self.friction_torque) * (t - self.t_k)

    def speeds(self, mbs: exu.MainSystem, t: float) -> FloatArray:
        """Each rotor's speed relative to the body (rad/s)."""
        omega_B = np.asarray(mbs.GetNodeOutput(self.hub_node, _ovt.AngularVelocityLocal))
        return self.momenta(t) / self.spin_inertia - self.axes_B @ omega_B

    def momentum_B(self, t: float) -> FloatArray:
        """h = sum H_i a_i, in B (N m s)."""
        return self.momenta(t) @ self.axes_B

    def torques(self) -> FloatArray:
        """Motor plus friction torque on each rotor, held now (N m)."""
        return self.motor + self.friction_torque

    # --- steering ---------------------------------------------------------------------------------
    def update_times(self, duration: float) -> FloatArray:
        from .joint_control import _every

        times = [_every(self.check_interval_s, duration)] if np.any(self.friction) or any(
            s is not None for s in self.max_speed) else [np.array([0.0])]
        for load in self.loads:
            times.append(np.array([t for t in (load.start, load.end) if t is not None and t <= duration]))
        return np.unique(np.concatenate(times))

    def _motor_torques(self, t: float, speeds: FloatArray) -> FloatArray:
        tau = np.zeros(len(self.names))
        for index, value in self.avionics_torques.items():
            tau[index] += value
        for load in self.loads:
            if load.start <= t < (load.end if load.end is not None else math.inf):
                tau[load.index] += load.torque
        for k in range(len(tau)):
            if self.max_torque[k] is not None:
                tau[k] = float(np.clip(tau[k], -self.max_torque[k], self.max_torque[k]))
            if self.max_speed[k] is not None and abs(speeds[k]) >= self.max_speed[k] and tau[k] * speeds[k] > 0.0:
                tau[k] = 0.0
        return tau

    def apply(self, mbs: exu.MainSystem, t: float) -> None:
        """Advance the momenta to t, then hold new motor and friction torques from t on."""
        speeds = self.speeds(mbs, t)
        self.momentum = self.momenta(t)
        self.t_k = t
        self.motor = self._motor_torques(t, speeds)
        self.friction_torque = -self.friction * speeds
        parameters = np.zeros((6, 6))
        parameters[0, :3] = self.momentum @ self.axes_B
        parameters[1, :3] = self.torques() @ self.axes_B
        parameters[2, 0] = t
        mbs.SetObjectParameter(self.connector, "stiffness", parameters.tolist())

    def set_avionics_torques(self, mbs: exu.MainSystem, t: float, torques: dict[str, float]) -> None:
        """Motor torques (N m, by wheel name) that the actuators apply from t on."""
        self.avionics_torques = {self.names.index(name): value for name, value in torques.items()}
        self.apply(mbs, t)


def _gyrostat_torque(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness, damping,
                     rotJ0, rotJ1, offset):
    """-omega x h(t) - h' on the central body (marker 0, its own axes; marker 1 the ground): the
    connector's relative angular velocity is then -omega. h(t) = h_k + h' (t - t_k), from the
    parameters set at the last update (stiffness rows 0 and 1, t_k in [2, 0])."""
    tau = t - stiffness[2, 0]
    h = [stiffness[0, k] + stiffness[1, k] * tau for k in range(3)]
    w = [-angularVelocity[0], -angularVelocity[1], -angularVelocity[2]]
    return [0.0 * tau, 0.0 * tau, 0.0 * tau,
            -(w[1] * h[2] - w[2] * h[1]) - stiffness[1, 0],
            -(w[2] * h[0] - w[0] * h[2]) - stiffness[1, 1],
            -(w[0] * h[1] - w[1] * h[0]) - stiffness[1, 2]]


def add_gyrostat_wheels(mbs: exu.MainSystem, hub_body: int, hub_node: int, ground_body: int,
                        vehicle: VehicleDefinition, instance: SpacecraftInstance, omega_B: FloatArray,
                        check_interval_s: float) -> GyrostatWheels:
    """The vehicle's wheels as a gyrostat on the central body (their rigid parts are added by the
    caller as rigid appendages: :func:`wheel_rigid_parts`)."""
    wheels = vehicle.wheels
    axes = np.array([w.axis_unit_G for w in wheels])
    spin = np.array([w.spin_inertia_kg_m2 for w in wheels])
    speeds = np.array([w.speed_rpm * math.pi / 30.0 for w in wheels])
    momentum = spin * (speeds + axes @ np.asarray(omega_B, dtype=float))
    on_hub = mbs.AddMarker(MarkerBodyRigid(bodyNumber=hub_body, localPosition=[0.0, 0.0, 0.0]))
    on_ground = mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground_body, localPosition=[0.0, 0.0, 0.0]))
    symbolic = CreateSymbolicUserFunction(mbs, _gyrostat_torque, "springForceTorqueUserFunction",
                                          itemTypeName="ObjectConnectorRigidBodySpringDamper")
    parameters = np.zeros((6, 6))
    parameters[0, :3] = momentum @ axes
    connector = mbs.AddObject(RigidBodySpringDamper(markerNumbers=[on_hub, on_ground], stiffness=parameters,
                                                    damping=np.zeros((6, 6)), springForceTorqueUserFunction=symbolic))
    names = [w.name for w in wheels]
    loads = [WheelLoad(names.index(load.wheel), load.torque_N_m, load.start_s, load.end_s)
             for load in instance.loads if load.type == "wheel_torque"]
    return GyrostatWheels(names, axes, spin, np.array([w.viscous_friction_N_m_s_rad for w in wheels]),
                          [w.max_torque_N_m for w in wheels],
                          [None if w.max_speed_rpm is None else w.max_speed_rpm * math.pi / 30.0 for w in wheels],
                          hub_node, int(connector), momentum, loads, check_interval_s=check_interval_s,
                          keep_alive=[symbolic])


def wheel_rigid_parts(vehicle: VehicleDefinition, com_G: FloatArray) -> list[tuple[str, float, FloatArray, FloatArray]]:
    """(name, mass, centre of mass from the central body's, inertia without the spin part) per wheel, in B."""
    parts = []
    for wheel in vehicle.wheels:
        a = wheel.axis_unit_G
        inertia = wheel.transverse_inertia_kg_m2 * (np.eye(3) - np.outer(a, a))
        parts.append((wheel.name, wheel.mass_kg, np.asarray(wheel.position_G_m, dtype=float) - com_G, inertia))
    return parts
