"""Appendages on moving revolute joints in maximal coordinates: the build for flexible ones.

A flexible (FFRF) appendage needs a rigid-body node as its floating frame, so it cannot be a link
of the kinematic tree (:mod:`.kinematic_tree`). On a free, spring or driven joint it gets a node of
its own at the joint, with its frame A; an ``ObjectJointRevoluteZ`` ties A's z axis to the joint
axis on the central body, and an ``ObjectConnectorTorsionalSpringDamper`` about that axis carries
the spring, the damper or the drive's servo (its reference angle and rate are set between solver
calls), counting whole turns through a data node. A rigid appendage on a moving joint of the same
spacecraft is built the same way, as a rigid body. The joints need an implicit solver
(generalized-alpha; Euler-parameter nodes).

Measured (this machine, exudyn 1.13.6, the seed 4.3 array on a hinge with a 100 N m/rad spring,
torque-free, 20 s): rigid rotation holds the angular momentum to 2e-11 relative at a 10 ms step;
with the hinge swinging, generalized-alpha (spectral radius 0.9) keeps it to 9e-7 at 10 ms and
2e-7 at 5 ms (second order). The kinematic tree holds 1e-13 but takes rigid links only. Against
the G-frame reference the error falls at second order (hub rate and modal coordinates 1.5e-5 and
1.1e-3 of their ranges at 1 ms, 1.2e-6 and 6.8e-5 at 0.25 ms, 2e-8 and 6.5e-7 at 25 us; joint
angle 1e-7), with exudyn's origin at the spacecraft (:func:`ggncs_mb.assembly.exudyn_origin_I`;
tests/test_jointed.py).

Central gravity acts on each appendage with its whole mass at its centre of mass (a flexible one's
deformed centre of mass, spread over its grids by their masses): the tidal difference across it is
left out, as it is for appendages sharing the central body's node.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.utilities import (
    AngularVelocity2EulerParameters_t,
    MarkerBodyRigid,
    MarkerNodePosition,
    MarkerNodeRigid,
    NodeGenericData,
    NodeRigidBodyEP,
    ObjectConnectorTorsionalSpringDamper,
    ObjectJointRevoluteZ,
    RigidBodyInertia,
    RotationMatrix2EulerParameters,
)

from ..flexible.modeset import ModeSet
from ..flexible.point_masses import PointMasses, point_masses
from ..frames.rotation import cross3
from ..scenario.schema import JointSection
from .appendages import add_ffrf_body, joint_rotation, mass_centre_marker
from .drive_profile import drive_reference

_ovt = exu.OutputVariableType


@dataclass(frozen=True)
class JointedAppendage:
    """exudyn items of an appendage on a moving joint and what its outputs need."""

    name: str
    node: int  # its rigid-body node: a rigid appendage's centre of mass, a flexible one's joint point
    body: int
    marker: int  # rigid marker of its frame at the node (for gravity and outputs)
    joint: int
    spring: int  # the torsional spring-damper about the joint axis
    section: JointSection
    mass: float
    com_A: np.ndarray  # centre of mass from the node, in A (zero for a rigid one: its node is there)
    inertia_A: np.ndarray  # rigid: about its centre of mass; flexible: unused
    modeset: ModeSet | None = None
    modal_node: int | None = None
    stiffness: np.ndarray | None = None  # modal stiffness, damping
    damping: np.ndarray | None = None
    output_grids: tuple[int, ...] = ()
    points: PointMasses | None = None  # a flexible one's FFRF points in A (grids first, then offset points)

    @property
    def flexible(self) -> bool:
        return self.modeset is not None

    def angle(self, mbs: exu.MainSystem) -> float:
        """Joint angle (rad) of A relative to the joint frame on the central body, whole turns kept."""
        return float(mbs.GetObjectOutput(self.spring, _ovt.Rotation))

    def rate(self, mbs: exu.MainSystem) -> float:
        return float(mbs.GetObjectOutput(self.spring, _ovt.AngularVelocityLocal))

    def torque(self, mbs: exu.MainSystem) -> float:
        """Torque of the spring, damper or servo on the appendage about the joint axis (N m)."""
        return -float(mbs.GetObjectOutput(self.spring, _ovt.TorqueLocal))

    def spring_energy(self, mbs: exu.MainSystem) -> float:
        k = mbs.GetObjectParameter(self.spring, "stiffness")
        offset = mbs.GetObjectParameter(self.spring, "offset")
        return 0.5 * k * (self.angle(mbs) - offset) ** 2


def _frame_state(r_I, v_I, C_IB, omega_B, r_BJ, C_BA, rate_axis_B):
    """Position, velocity, attitude and angular velocity (I) of frame A at the joint point."""
    C_IA = C_IB @ C_BA
    omega_A_I = C_IB @ (omega_B + rate_axis_B)
    return (r_I + C_IB @ r_BJ, v_I + C_IB @ cross3(omega_B, r_BJ), C_IA, omega_A_I)


def add_jointed_appendage(mbs: exu.MainSystem, hub_body: int, name: str, section: JointSection, r_BJ: np.ndarray,
                          hub_state: tuple, *, mass: float | None = None, inertia_A: np.ndarray | None = None,
                          com_A: np.ndarray | None = None, modeset: ModeSet | None = None,
                          output_grids: tuple[int, ...] = ()) -> JointedAppendage:
    """An appendage (rigid: ``mass``, ``inertia_A`` about its centre of mass ``com_A``; flexible:
    ``modeset``) on a free, spring or driven revolute joint at ``r_BJ`` (from the central body's
    centre of mass, B). ``hub_state``: the central body's (r_I, v_I, C_IB, omega_B) at the start."""
    r_I, v_I, C_IB, omega_B = hub_state
    C_BJ = section.orientation.matrix()
    angle0, rate0 = np.radians(section.angle_deg), np.radians(section.rate_deg_s)
    C_BA = joint_rotation(C_BJ, angle0)
    p_J, v_J, C_IA, omega_I = _frame_state(r_I, v_I, C_IB, omega_B, r_BJ, C_BA, rate0 * C_BJ[:, 2])
    node_type = exu.NodeType.RotationEulerParameters
    modal_node = stiffness = damping = points = None
    if modeset is None:
        com_A = np.asarray(com_A, dtype=float)
        arm_I = C_IA @ com_A
        items = mbs.CreateRigidBody(
            name=name, inertia=RigidBodyInertia(mass=mass, inertiaTensor=np.asarray(inertia_A, dtype=float)),
            nodeType=node_type, referencePosition=list(p_J + arm_I), referenceRotationMatrix=C_IA,
            initialVelocity=list(v_J + cross3(omega_I, arm_I)), initialAngularVelocity=list(omega_I),
            gravity=[0.0, 0.0, 0.0], create2D=False, returnDict=True)
        body, node = int(items["bodyNumber"]), int(items["nodeNumber"])
        at_joint = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body, localPosition=list(-com_A)))
        marker = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
        total_mass, node_com_A = float(mass), np.zeros(3)
    else:
        ep = RotationMatrix2EulerParameters(C_IA)
        ep_t = AngularVelocity2EulerParameters_t(omega_I, ep)  # omega_I in global axes
        node = int(mbs.AddNode(NodeRigidBodyEP(name=f"{name}_frame", referenceCoordinates=[*p_J, *ep],
                                               initialVelocities=[*v_J, *ep_t])))
        points = point_masses(modeset)
        body, modal_node, cms, stiffness, damping = add_ffrf_body(mbs, name, node, modeset, points.masses,
                                                                  points.positions_A, points.shapes_A, node_type)
        at_joint = marker = mbs.AddMarker(MarkerNodeRigid(nodeNumber=node))
        total_mass, node_com_A = float(modeset.total_mass), np.asarray(cms.chiU, dtype=float)
        inertia_A = np.zeros((3, 3))
    on_hub = mbs.AddMarker(MarkerBodyRigid(bodyNumber=hub_body, localHT=exu.HT(rotation=C_BJ, translation=list(r_BJ))))
    joint = mbs.AddObject(ObjectJointRevoluteZ(markerNumbers=[on_hub, at_joint]))
    turns = mbs.AddNode(NodeGenericData(initialCoordinates=[0.0], numberOfDataCoordinates=1))
    k, c, offset = _spring_parameters(section)
    spring = mbs.AddObject(ObjectConnectorTorsionalSpringDamper(markerNumbers=[on_hub, at_joint], nodeNumber=turns,
                                                                stiffness=k, damping=c, offset=offset))
    return JointedAppendage(name, node, body, int(marker), int(joint), int(spring), section, total_mass,
                            node_com_A, np.asarray(inertia_A, dtype=float), modeset, modal_node, stiffness, damping,
                            tuple(output_grids), points)


def _spring_parameters(section: JointSection) -> tuple[float, float, float]:
    """(stiffness, damping, rest angle) of the joint's torsional element at the start."""
    if section.state == "spring":
        return section.stiffness_N_m_rad, section.damping_N_m_s_rad, float(np.radians(section.rest_angle_deg))
    if section.state == "driven":
        drive = section.drive
        return drive.stiffness_N_m_rad, drive.damping_N_m_s_rad, float(np.radians(section.angle_deg))
    return 0.0, 0.0, 0.0


def gravity_marker(mbs: exu.MainSystem, appendage: JointedAppendage) -> int:
    """Where the central gravity pulls an appendage: a rigid one at its node, its centre of mass; a
    flexible one at its deformed centre of mass, on a few grids weighted so that the pull acts as
    if spread over all its grids by mass (:func:`.appendages.field_force_weights`). Pulled at its joint
    point instead, the weight m g would turn it about its centre of mass (measured: a 24 kg wing
    3 m out swung by a radian within 10 s in a 7000 km orbit)."""
    if not appendage.flexible:
        return int(mbs.AddMarker(MarkerNodePosition(nodeNumber=appendage.node)))
    points = appendage.points
    return mass_centre_marker(mbs, appendage.body, points.masses, points.positions_A, points.shapes_A,
                              appendage.modeset.n_grids)


@dataclass
class JointedDrives:
    """Sets the driven joints' references (angle and rate of their servo) every drive update
    interval, held in between, as :class:`.joint_control.JointControl` does for the tree."""

    appendages: list[JointedAppendage]
    name: str = "jointed_drives"

    def update_times(self, duration: float) -> np.ndarray:
        from .joint_control import _every

        times = [np.array([0.0])]
        times += [_every(a.section.drive.update_interval_s, duration) for a in self.appendages
                  if a.section.state == "driven"]
        return np.unique(np.concatenate(times))

    def apply(self, mbs: exu.MainSystem, t: float) -> None:
        for appendage in self.appendages:
            if appendage.section.state == "driven":
                angle, rate = drive_reference(appendage.section.drive, np.radians(appendage.section.angle_deg), t)
                mbs.SetObjectParameter(appendage.spring, "offset", angle)
                mbs.SetObjectParameter(appendage.spring, "velocityOffset", rate)
