"""Output channels of a spacecraft built as a kinematic tree (joints, wheels, momentum, energy).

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

import numpy as np
from numpy.typing import NDArray

from .bodies.held_loads import held_loads_power
from .bodies.kinematic_tree import _BASE_ROTATION_LINK, HUB_LINK
from .bodies.tree_kinematics import link_frames, point_states
from .environment.perturbations import BodyState
from .frames.rotation import cross
from .outputs.appendages import SYSTEM_CHANNELS
from .outputs.channels import ChannelSpec

FloatArray = NDArray[np.float64]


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

    def __init__(self, sc):
        self.sc = sc
        tree = sc.tree
        self.masses = np.array([body.mass for body in tree.links])
        self.inertias = np.array([body.inertia_cm_L for body in tree.links])

    def channels(self) -> list[ChannelSpec]:
        return tree_channels(self.sc.tree)

    def capture(self, mbs, state: BodyState) -> tuple:
        """(q, q_t, r_C, v_C, C_FR, angle and rate references, joint forces, hub C_IB, P_external)."""
        sc = self.sc
        tree = sc.tree
        q, q_t = tree.coordinates(mbs)
        r_C, v_C = tree.com_state(mbs)
        position_reference, velocity_reference = tree.references()
        force = tree.joint_force if tree.joint_force.size else np.zeros(tree.n_coordinates)
        p_external = held_loads_power(sc, state.v_I, state.omega_B, state.C_IB, v_C)
        return (q, q_t, r_C, v_C, tree.base_rotation, position_reference, velocity_reference, force, state.r_I,
                state.C_IB, p_external)

    def derive(self, captures: list[tuple]) -> dict[str, FloatArray]:
        """The tree channels at the captured instants, each (K, width)."""
        sc = self.sc
        tree = sc.tree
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
               "system_com_G": sc.com_G + np.einsum("kij,kj->ki", C_BI, com - origin_F),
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
