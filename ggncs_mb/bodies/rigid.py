"""A rigid body in exudyn, from mass properties and an initial state in the inertial frame I.

exudyn's global frame is the inertial frame I; a rigid-body node's rotation matrix is C_IB.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.utilities import MarkerBodyPosition, RigidBodyInertia
from numpy.typing import ArrayLike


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


def add_rigid_body(mbs: exu.MainSystem, mass: float, inertia_B: ArrayLike, r_I: ArrayLike, v_I: ArrayLike,
                   C_IB: ArrayLike, omega_B: ArrayLike, node_type: exu.NodeType, name: str = "") -> RigidBodyItems:
    """Add a rigid body with its centre of mass at r_I (m), velocity v_I (m/s), attitude C_IB and
    body rate omega_B (rad/s, in B). Gravity is not applied here: it is a load of its own."""
    C_IB = np.asarray(C_IB, dtype=float)
    omega_I = C_IB @ np.asarray(omega_B, dtype=float)  # exudyn takes the initial rate in global axes
    inertia = RigidBodyInertia(mass=mass, inertiaTensor=np.asarray(inertia_B, dtype=float))
    body = mbs.CreateRigidBody(
        name=name,
        inertia=inertia,
        nodeType=node_type,
        referencePosition=list(map(float, r_I)),
        referenceRotationMatrix=C_IB,
        initialVelocity=list(map(float, v_I)),
        initialAngularVelocity=omega_I,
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
