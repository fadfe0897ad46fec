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

from .environment.perturbations import BodyState
from .frames.rotation import cross3
from .results import ChannelSpec

FloatArray = NDArray[np.float64]


def tree_channels(tree) -> list[ChannelSpec]:
    specs = [
        ChannelSpec("angular_momentum_I", 3, "N m s", "I", "angular momentum of the whole spacecraft about its "
                                                          "centre of mass"),
        ChannelSpec("kinetic_energy", 1, "J", "", "kinetic energy of all bodies"),
        ChannelSpec("kinetic_energy_about_com", 1, "J", "", "its part in the motion about the centre of mass "
                                                            "(rotational kinetic energy, Basilisk's sense)"),
        ChannelSpec("joint_spring_energy", 1, "J", "", "energy in the joint springs and drive servos"),
        ChannelSpec("power_external", 1, "W", "", "power of the applied and environment loads on the central body"),
        ChannelSpec("power_joints", 1, "W", "", "power of the joint torques (springs, dampers, drives, wheel motors)"),
        ChannelSpec("system_com_G", 3, "m", "G", "centre of mass of the spacecraft"),
        ChannelSpec("system_inertia_G", 6, "kg m^2", "G", "inertia about the system centre of mass: "
                                                           "xx, yy, zz, xy, xz, yz"),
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


def tree_sample(mbs, sc, hub: BodyState) -> dict[str, FloatArray]:
    """The tree channels of one spacecraft now (``sc``: the built spacecraft, ``hub``: its central body)."""
    tree = sc.tree
    r_C, v_C = tree.com_state(mbs)
    states = tree.link_states(mbs)
    q, q_t = tree.coordinates(mbs)
    masses = np.array([body.mass for body in tree.links])
    positions = np.array([s[2] for s in states])
    velocities = np.array([s[3] for s in states])
    com = masses @ positions / tree.total_mass
    com_velocity = masses @ velocities / tree.total_mass
    momentum = np.zeros(3)
    kinetic = 0.0  # about C first: added to the orbital part it would lose its digits
    inertia_B = np.zeros((3, 3))
    C_IB = hub.C_IB
    for body, (C_FL, omega, x, x_t) in zip(tree.links, states, strict=True):
        J_F = C_FL @ body.inertia_cm_L @ C_FL.T
        d = x - com
        momentum += body.mass * cross3(d, x_t - com_velocity) + J_F @ omega
        relative = x_t - com_velocity
        kinetic += 0.5 * body.mass * float(relative @ relative) + 0.5 * float(omega @ J_F @ omega)
        d_B = C_IB.T @ d
        inertia_B += C_IB.T @ J_F @ C_IB + body.mass * (d_B @ d_B * np.eye(3) - np.outer(d_B, d_B))
    torques = tree.joint_torques(mbs)
    position_reference = np.asarray(mbs.GetObjectParameter(tree.tree, "jointPositionOffsetVector"))
    spring = sum(0.5 * tree.p_control[j.coordinate] * (q[j.coordinate] - position_reference[j.coordinate]) ** 2
                 for j in tree.joints)
    power_joints = sum(torques[j.name] * q_t[j.coordinate] for j in tree.joints)
    power_external = sum(float(load.torque_B @ hub.omega_B) + float(load.force_I @ hub.v_I) for load in sc.held_loads)
    origin_F = hub.r_I - r_C
    out = {"angular_momentum_I": momentum,
           "kinetic_energy": np.array([kinetic + 0.5 * tree.total_mass * float(v_C @ v_C)]),
           "kinetic_energy_about_com": np.array([kinetic]),
           "joint_spring_energy": np.array([spring]), "power_external": np.array([power_external]),
           "power_joints": np.array([power_joints]),
           "system_com_G": sc.com_G + C_IB.T @ (com - origin_F),
           "system_inertia_G": inertia_B[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]}
    hub_omega_F = C_IB @ hub.omega_B
    for joint in tree.joints:
        k = joint.coordinate
        if joint.kind == "wheel":
            body = next(b for b in tree.links if b.link == k)
            C_FL = states[tree.links.index(body)][0]
            axis_F = C_FL[:, 2]
            out[f"wheel_speed_{joint.name}"] = np.array([q_t[k]])
            out[f"wheel_torque_{joint.name}"] = np.array([torques[joint.name]])
            out[f"wheel_momentum_{joint.name}"] = np.array(
                [body.inertia_cm_L[2, 2] * (float(axis_F @ hub_omega_F) + q_t[k])])
        else:
            out[f"joint_angle_{joint.name}"] = np.array([q[k]])
            out[f"joint_rate_{joint.name}"] = np.array([q_t[k]])
            out[f"joint_torque_{joint.name}"] = np.array([torques[joint.name]])
    return out
