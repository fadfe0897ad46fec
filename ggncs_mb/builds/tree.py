"""The tree build: moving rigid appendages and wheels as one ``ObjectKinematicTree`` (minimal
coordinates), the hub a free base, moving in a frame F that falls with the spacecraft's centre of
mass C; C's orbit is a point mass under the central gravity, which carries every field force too
(:func:`ggncs_mb.bodies.held_loads.add_held_load_on_tree`; DESIGN, Multi-body).

Its output channels (joints, wheels, momentum, energy):

All from the tree's link states in the falling frame F (parallel to I, origin at the spacecraft's
centre of mass C) and C's own state:

- angular momentum about C, in I: sum of m_i x_i x x_i' + C_FL J_i C_FL^T omega_i over the bodies;
- kinetic energy in I: 1/2 M |v_C|^2 + sum of 1/2 m_i |x_i'|^2 + 1/2 omega_i . J_i omega_i (the
  bodies' momenta in F add up to zero);
- joint spring energy: 1/2 k (angle - reference)^2 of spring joints and drive servos;
- joint power: sum of each joint's torque times its rate (springs, dampers, servos, motors: internal
  to the spacecraft, so d(kinetic)/dt = external power + joint power);
- mass properties of the whole spacecraft in G as its appendages move.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import exudyn as exu
import numpy as np
from numpy.typing import NDArray

from ..bodies.central_gravity import CentralGravityItems, add_central_gravity
from ..bodies.held_loads import HeldLoad, acts_on_mass, add_actuator_load, add_held_load_on_tree, held_loads_power
from ..bodies.joint_control import JointControl
from ..bodies.kinematic_tree import _BASE_ROTATION_LINK, HUB_LINK, TreeSpacecraft, add_tree_spacecraft
from ..bodies.tree_kinematics import link_frames, point_states
from ..environment.perturbations import BodyState
from ..frames.rotation import cross
from ..outputs.appendages import SYSTEM_CHANNELS
from ..outputs.channels import BatchedGroup, ChannelSpec
from .base import BuildContext, Ports

FloatArray = NDArray[np.float64]


@dataclass
class TreeBuild:
    """A spacecraft as one kinematic tree (see the module's docstring)."""

    kind: ClassVar[str] = "tree"
    reads_parts_in_I: ClassVar[bool] = True  # the tree's links are read in I directly

    tree: TreeSpacecraft
    com_G: FloatArray
    ports: Ports
    joint_control: JointControl
    gravity: CentralGravityItems | None = None
    origin_I: FloatArray = field(default_factory=lambda: np.zeros(3))
    C_IE: FloatArray = field(default_factory=lambda: np.eye(3))

    @classmethod
    def add(cls, ctx: BuildContext, instance, vehicle, hub_mass: float, hub_inertia: FloatArray,
            hub_com_G: FloatArray, r_I: FloatArray, v_I: FloatArray, C_IB: FloatArray, omega_B: FloatArray
            ) -> TreeBuild:
        """Add the spacecraft ``instance`` of ``vehicle`` to ``ctx.mbs`` as a tree and its centre-of-mass
        point under the central gravity."""
        assert np.array_equal(ctx.C_IE, np.eye(3))  # reads_parts_in_I: E is not turned with a tree
        mbs = ctx.mbs
        tree = add_tree_spacecraft(mbs, vehicle, hub_mass, hub_inertia, hub_com_G, r_I - ctx.origin_I, v_I, C_IB,
                                   omega_B, instance.name)
        gravity = None
        if ctx.gravity_E is not None:
            gravity = add_central_gravity(mbs, ctx.planet_marker, tree.com_marker, tree.total_mass, ctx.gravity_E)
            ctx.keep_alive += gravity.keep_alive
        control = JointControl.from_scenario(tree, instance, ctx.scenario.simulation)
        tree.origin_I = ctx.origin_I
        return cls(tree, hub_com_G, Ports(tree.tree, tree.hub_marker, tree.com_marker, None), control, gravity,
                   ctx.origin_I, ctx.C_IE)

    def __post_init__(self) -> None:
        self._outputs = TreeOutputs(None, self)

    @property
    def mass(self) -> float:
        return self.tree.hub_mass

    @property
    def inertia_B(self) -> FloatArray:
        return self.tree.hub_inertia_B

    @property
    def total_mass(self) -> float:
        return self.tree.total_mass

    def body_state(self, mbs: exu.MainSystem) -> BodyState:
        return BodyState(*self.tree.hub_state(mbs), self.total_mass, self.inertia_B)

    def add_held_load(self, mbs: exu.MainSystem, perturbation: Any) -> HeldLoad:
        return add_held_load_on_tree(mbs, self.tree.com_body, perturbation)

    def add_actuator_load(self, mbs: exu.MainSystem) -> HeldLoad:
        return add_actuator_load(mbs, self.tree.com_body, None)

    def loads_changed(self, mbs: exu.MainSystem, held: list[HeldLoad]) -> None:
        """The sums of the held loads (environment and actuators) into the tree."""
        surface = [load for load in held if not acts_on_mass(load.perturbation)]
        self.tree.set_held_loads(mbs, sum((load.force_I for load in surface), np.zeros(3)),
                                 sum((load.torque_B for load in held), np.zeros(3)))

    def controls(self) -> list[Any]:
        return [self.joint_control]

    def wheel_speeds(self, mbs: exu.MainSystem, t: float) -> dict[str, float]:
        _, q_t = self.tree.coordinates(mbs)
        return {j.name: float(q_t[j.coordinate]) for j in self.tree.joints if j.kind == "wheel"}

    def set_wheel_torques(self, mbs: exu.MainSystem, t: float, torques: dict[str, float]) -> None:
        if torques:
            self.joint_control.set_avionics_torques(mbs, t, torques)

    @property
    def mass_changes(self) -> bool:
        return False  # the scenario refuses propellant on a tree

    def set_propellant(self, mbs: exu.MainSystem, propellant: float, engines: tuple[float, ...] | list[float] = ()
                       ) -> None:
        return None

    def flexible_appendages(self) -> list[Any]:
        return []

    def moving_joints(self) -> list[str]:
        return [j.name for j in self.tree.joints if j.kind != "wheel"]

    @property
    def needs_accelerations(self) -> bool:
        return False

    def channels(self) -> list[ChannelSpec]:
        return []

    def sample(self, mbs: exu.MainSystem, state: BodyState) -> dict[str, FloatArray]:
        return {}

    def batched(self, sc: Any) -> list[BatchedGroup]:
        return [TreeOutputs(sc, self)]

    def system_inertia_B(self, mbs: exu.MainSystem, state: BodyState) -> FloatArray:
        """The whole system's inertia about its centre of mass (kg m^2, B) now, from the channels' own sums."""
        outputs = self._outputs
        xx, yy, zz, xy, xz, yz = outputs.derive([outputs.capture(mbs, state)])["system_inertia_G"][0]
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])

    def nominal_mass_properties(self, mbs: exu.MainSystem) -> tuple[float, FloatArray]:
        return self.total_mass, self.system_inertia_B(mbs, self.body_state(mbs))

    def gradient_inertia_B(self, mbs: exu.MainSystem, state: BodyState) -> FloatArray:
        """The pull is on the centre of mass alone, so the torque takes the whole system's inertia
        about it at the current joint angles."""
        return self.system_inertia_B(mbs, state)


def tree_channels(tree) -> list[ChannelSpec]:
    specs = [
        *SYSTEM_CHANNELS,
        ChannelSpec("kinetic_energy", 1, "J", "", "kinetic energy of all bodies"),
        ChannelSpec("kinetic_energy_about_com", 1, "J", "", "its part in the motion about the centre of mass "
                                                            "(rotational kinetic energy, Basilisk's sense)"),
        ChannelSpec("joint_spring_energy", 1, "J", "", "energy in the joint springs and drive servos"),
        ChannelSpec("power_external", 1, "W", "",
                    "power of the applied, environment and actuator loads on the central body"),
        ChannelSpec("power_joints", 1, "W", "", "power of the joint torques (springs, dampers, drives, wheel motors)"),
    ]
    for joint in tree.joints:
        if joint.kind == "wheel":
            specs += [ChannelSpec(f"wheel_speed_{joint.name}", 1, "rad/s", "", "rotor speed relative to the body"),
                      ChannelSpec(f"wheel_torque_{joint.name}", 1, "N m", "", "motor and friction torque on the rotor"),
                      ChannelSpec(f"wheel_momentum_{joint.name}", 1, "N m s", "",
                                  "rotor's absolute angular momentum along its axis")]
        else:
            specs += [ChannelSpec(f"joint_angle_{joint.name}", 1, "rad", "", f"{joint.kind} joint angle"),
                      ChannelSpec(f"joint_rate_{joint.name}", 1, "rad/s", "", "joint rate"),
                      ChannelSpec(f"joint_torque_{joint.name}", 1, "N m", "",
                                  "spring, damper or drive torque on the appendage about the joint axis")]
    return specs


class TreeOutputs:
    """Capture and batch derivation of the tree channels of one spacecraft: at an output instant
    only the tree's coordinates, C's state and the joint references are read; the link states come
    from :mod:`ggncs_mb.bodies.tree_kinematics` for a batch of instants at once."""

    def __init__(self, sc, build: TreeBuild):
        self.sc = sc  # the built spacecraft: its held loads
        self.build = build
        tree = build.tree
        self.masses = np.array([body.mass for body in tree.links])
        self.inertias = np.array([body.inertia_cm_L for body in tree.links])

    def channels(self) -> list[ChannelSpec]:
        return tree_channels(self.build.tree)

    def capture(self, mbs, state: BodyState) -> tuple:
        """(q, q_t, r_C, v_C, C_FR, angle and rate references, joint forces, hub C_IB, P_external)."""
        tree = self.build.tree
        q, q_t = tree.coordinates(mbs)
        r_C, v_C = tree.com_state(mbs)
        position_reference, velocity_reference = tree.references()
        force = tree.joint_force if tree.joint_force.size else np.zeros(tree.n_coordinates)
        p_external = (held_loads_power(self.sc, state.v_I, state.omega_B, state.C_IB, v_C) if self.sc is not None
                      else 0.0)  # None: the build's own mass properties, no loads
        return (q, q_t, r_C, v_C, tree.base_rotation, position_reference, velocity_reference, force, state.r_I,
                state.C_IB, p_external)

    def derive(self, captures: list[tuple]) -> dict[str, FloatArray]:
        """The tree channels at the captured instants, each (K, width)."""
        tree = self.build.tree
        count = len(captures)
        q, q_t, r_C, v_C, base, reference, rate_reference, force, r_hub, C_IB, p_external = (
            np.array(column) for column in zip(*captures, strict=True))
        frames = link_frames(tree.layout, base, q, q_t, _BASE_ROTATION_LINK)
        states = [(frames[body.link][0], frames[body.link][2], *point_states(frames[body.link], body.com_L))
                  for body in tree.links]
        positions = np.stack([s[2] for s in states], axis=1)  # (K, bodies, 3)
        velocities = np.stack([s[3] for s in states], axis=1)
        com = np.einsum("b,kbi->ki", self.masses, positions) / tree.total_mass
        com_velocity = np.einsum("b,kbi->ki", self.masses, velocities) / tree.total_mass
        momentum = np.zeros((count, 3))
        kinetic = np.zeros(count)  # about C first: added to the orbital part it would lose its digits
        inertia_F = np.zeros((count, 3, 3))
        for body, (C_FL, omega, x, x_t), J in zip(tree.links, states, self.inertias, strict=True):
            J_F = C_FL @ J @ np.swapaxes(C_FL, 1, 2)
            d = x - com
            relative = x_t - com_velocity
            J_omega = np.einsum("kij,kj->ki", J_F, omega)
            momentum += body.mass * cross(d, relative) + J_omega
            kinetic += 0.5 * body.mass * np.einsum("ki,ki->k", relative, relative) + 0.5 * np.einsum(
                "ki,ki->k", omega, J_omega)
            inertia_F += J_F + body.mass * (np.einsum("ki,ki->k", d, d)[:, None, None] * np.eye(3)
                                            - np.einsum("ki,kj->kij", d, d))
        C_BI = np.swapaxes(C_IB, 1, 2)
        inertia_B = C_BI @ inertia_F @ C_IB
        origin_F = r_hub - r_C
        torque = tree.p_control * (reference - q) + tree.d_control * (rate_reference - q_t) + force
        coordinates = [j.coordinate for j in tree.joints]
        spring = 0.5 * np.sum(tree.p_control[coordinates] * (q - reference)[:, coordinates] ** 2, axis=1)
        power_joints = np.sum(torque[:, coordinates] * q_t[:, coordinates], axis=1)
        out = {"angular_momentum_I": momentum,
               "kinetic_energy": kinetic + 0.5 * tree.total_mass * np.einsum("ki,ki->k", v_C, v_C),
               "kinetic_energy_about_com": kinetic, "joint_spring_energy": spring,
               "power_external": p_external, "power_joints": power_joints,
               "system_com_G": self.build.com_G + np.einsum("kij,kj->ki", C_BI, com - origin_F),
               "system_inertia_G": inertia_B[:, [0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]}
        hub_omega_F = frames[HUB_LINK][2]
        for joint in tree.joints:
            k = joint.coordinate
            if joint.kind == "wheel":
                body = next(b for b in tree.links if b.link == k)
                axis_F = frames[k][0][:, :, 2]
                out[f"wheel_speed_{joint.name}"] = q_t[:, k]
                out[f"wheel_torque_{joint.name}"] = torque[:, k]
                out[f"wheel_momentum_{joint.name}"] = body.inertia_cm_L[2, 2] * (
                    np.einsum("ki,ki->k", axis_F, hub_omega_F) + q_t[:, k])
            else:
                out[f"joint_angle_{joint.name}"] = q[:, k]
                out[f"joint_rate_{joint.name}"] = q_t[:, k]
                out[f"joint_torque_{joint.name}"] = torque[:, k]
        return {key: np.asarray(value, dtype=float).reshape(count, -1) for key, value in out.items()}
