"""A rigid body in exudyn, from mass properties and an initial state in exudyn's global frame E.

exudyn's global frame E is the inertial frame I moved to ``origin_I`` and, in a system with
rotation-vector nodes, turned by a constant rotation C_IE (:func:`lie_group_frame_C_IE`):
r_I = origin_I + C_IE r_E. A rigid-body node's rotation matrix is C_EB; its local angular
velocity is omega_B (relative to I, in B), whatever C_IE is. :func:`node_state_I` reads a node
back in I.

Why E is turned (exudyn 1.13.6, ``EXUlie::CompositionRotationVector`` in
``main/src/Linalg/RigidBodyMath.h``, which the explicit solvers' Lie-group update of a
rotation-vector node calls for every stage and step, ``CSolverExplicit.cpp``): it composes the
node's rotation vector v0 with the step's increment Omega through the quaternion product
(x, rho/2) of the two (x = cos(w/2) the scalar part, rho/2 = sin(w/2) n the vector part) but takes
the angle w of the result from x alone, as w = pi - 2 atan2(x, sqrt(|1 - x^2|)) = 2 acos(x),
instead of 2 atan2(|rho|/2, x). Near the identity x = 1 - w^2/8 is rounded to the 1.1e-16
spacing of doubles below 1, so w = 2 acos(x) carries an absolute error up to 2.2e-16 / w per
composition (1e-10 rad at w = 2e-6), and a composed angle below sqrt(8 * 2^-54) = 2.1e-8 rad,
where x rounds to 1, comes out as zero: from the identity, a body turning less than 2.1e-8 rad per
step does not turn at all (measured: 2.0e-8 rad steps turn nothing, 2.2e-8 rad steps 2.24e-8; 0.1
ms steps in tools/exudyn_small_rotation_vector.py), and a slow start from rest is 10 % wrong (1 ms
steps there), as is the slow gravity-gradient pitch of tools/exudyn_lie_group_drift.py. The
direction n = rho/|rho| is exact; only nodes whose attitude in E is near the identity (w near 0 or
2 pi) are hit. With E turned so that C_EB starts 2 rad from the identity, x is far from +-1 and
the composition is exact to round-off until the body has turned about 2 rad (then the loss is
eps / (distance from the identity) per step while it passes there).
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.utilities import MarkerBodyPosition, RigidBodyInertia
from numpy.typing import ArrayLike

from ..frames.quaternion import matrix_to_quat, quat_error_angle, quat_from_axis_angle, quat_to_matrix


@dataclass(frozen=True)
class RigidBodyItems:
    """exudyn indices of one rigid body: its node, object and a position marker at its centre of mass."""

    node: int
    body: int
    marker: int
    mass: float


def rigid_body_node_type(solver: str) -> exu.NodeType:
    """Rotation vectors with Lie-group integration for explicit solvers (Euler parameters would
    need a constraint they ignore); Euler parameters for generalized-alpha, where they measured
    faster and more accurate (DESIGN.md)."""
    if solver == "generalized_alpha":
        return exu.NodeType.RotationEulerParameters
    return exu.NodeType.RotationRotationVector


# The attitude in E a rotation-vector node starts from: 2 rad about an axis no principal axis or
# LVLH axis is likely to be, so that C_EB is far from the identity (see the module docstring).
_LIE_GROUP_START_ANGLE = 2.0
_LIE_GROUP_START_AXIS = np.array([0.36, 0.48, 0.8])


def lie_group_frame_C_IE(C_IB_start: list[np.ndarray]) -> np.ndarray:
    """C_IE, the rotation of exudyn's global frame E from I, for rotation-vector nodes whose bodies
    start at the attitudes ``C_IB_start``: the first starts at C_EB = 2 rad about (0.36, 0.48, 0.8);
    with several bodies, of the choices that put one of them there, the one whose closest body is
    farthest from the identity in E (see the module docstring for why)."""
    if not C_IB_start:
        return np.eye(3)
    start = quat_to_matrix(quat_from_axis_angle(_LIE_GROUP_START_AXIS, _LIE_GROUP_START_ANGLE))
    candidates = [np.asarray(C_IB, dtype=float) @ start.T for C_IB in C_IB_start]  # C_IE with C_EB = start
    identity = np.array([1.0, 0.0, 0.0, 0.0])

    def closest_to_identity(C_IE: np.ndarray) -> float:
        return min(float(quat_error_angle(identity, matrix_to_quat(C_IE.T @ C_IB))) for C_IB in C_IB_start)

    return max(candidates, key=closest_to_identity)


def node_state_I(mbs: exu.MainSystem, node: int, origin_I: ArrayLike,
                 C_IE: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(r_I (m), v_I (m/s), C_IB, omega_B (rad/s, relative to I, in B)) of a rigid-body node now,
    from exudyn's frame E (r_I = origin_I + C_IE r_E)."""
    ovt = exu.OutputVariableType
    C_IE = np.asarray(C_IE, dtype=float)
    return (np.asarray(origin_I, dtype=float) + C_IE @ np.asarray(mbs.GetNodeOutput(node, ovt.Position)),
            C_IE @ np.asarray(mbs.GetNodeOutput(node, ovt.Velocity)),
            C_IE @ np.asarray(mbs.GetNodeOutput(node, ovt.RotationMatrix)).reshape(3, 3),
            np.asarray(mbs.GetNodeOutput(node, ovt.AngularVelocityLocal)))


def add_rigid_body(mbs: exu.MainSystem, mass: float, inertia_B: ArrayLike, r_E: ArrayLike, v_E: ArrayLike,
                   C_EB: ArrayLike, omega_B: ArrayLike, node_type: exu.NodeType, name: str = "") -> RigidBodyItems:
    """Add a rigid body with its centre of mass at r_E (m, exudyn's frame E), velocity v_E (m/s, E),
    attitude C_EB and body rate omega_B (rad/s, relative to I, in B). Gravity is not applied here:
    it is a load of its own."""
    C_EB = np.asarray(C_EB, dtype=float)
    omega_E = C_EB @ np.asarray(omega_B, dtype=float)  # exudyn takes the initial rate in global axes
    inertia = RigidBodyInertia(mass=mass, inertiaTensor=np.asarray(inertia_B, dtype=float))
    body = mbs.CreateRigidBody(
        name=name,
        inertia=inertia,
        nodeType=node_type,
        referencePosition=list(map(float, r_E)),
        referenceRotationMatrix=C_EB,
        initialVelocity=list(map(float, v_E)),
        initialAngularVelocity=omega_E,
        gravity=[0.0, 0.0, 0.0],
        create2D=False,
    )
    node = mbs.GetObject(body)["nodeNumber"]
    marker = mbs.AddMarker(MarkerBodyPosition(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
    return RigidBodyItems(node=int(node), body=int(body), marker=int(marker), mass=float(mass))


def set_rigid_body_mass(mbs: exu.MainSystem, body: int, mass: float, inertia_B: ArrayLike) -> None:
    """New mass (kg) and inertia about the centre of mass (kg m^2, B) of a rigid body during a run.

    The explicit solvers must then not reuse their first mass matrix
    (``timeIntegration.reuseConstantMassMatrix = False``; measured: with it True a change is ignored).
    """
    inertia = RigidBodyInertia(mass=float(mass), inertiaTensor=np.asarray(inertia_B, dtype=float))
    mbs.SetObjectParameter(body, "mass", float(mass))
    mbs.SetObjectParameter(body, "inertia", list(inertia.GetInertia6D()))
