"""Appendages attached to the central body, built in exudyn.

A fixed appendage, or one on a locked revolute joint, shares the central body's node (DESIGN.md:
no constraint, so the explicit solvers stay usable): a rigid one as a second rigid-body object on
that node with its centre of mass offset, a flexible one as an ``ObjectFFRFreducedOrder`` whose
reference frame is that node and whose modal coordinates are a generic node of their own.

The flexible body is built from the mode set's point masses (:mod:`ggncs_mb.flexible.point_masses`):
the grids with their translational mode shapes and, for each grid with rotary inertia, up to six
offset points that follow the grid's rotation (shapes T + R x d) and carry its 3x3 inertia, the
grid's own mass reduced by theirs; a grid whose mass is off the grid (a first moment, an offset
CONM2) has its mass at its centre of mass c (shapes T + R x c) and those points about c, so the
translation-rotation coupling of its 6x6 mass is kept. They are brought into the central body's node frame through the
joint, and exudyn's ``ObjectFFRFreducedOrderInterface`` computes the modal invariants from their
masses; the modal mass Psi^T M Psi is then the mode set's generalized mass (rotations included) and,
with the modal stiffness omega^2 mu, the cantilevered modes are the mode set's. The offset points
add no degrees of freedom (only the invariants change). ``rotary_inertia="left_out"`` builds the
former translational-only body (grids' rotational inertia and rotational mode components dropped,
modes too stiff) for comparison. Modal damping is 2 zeta omega mu per mode (mu the mode set's
generalized mass), the same definitions as the G-frame reference.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
import scipy.linalg
import scipy.sparse as sp
from exudyn.FEM import ObjectFFRFreducedOrderInterface
from exudyn.utilities import (
    MarkerSuperElementPosition,
    NodeGenericODE2,
    ObjectFFRFreducedOrder,
    ObjectRigidBody,
    VObjectFFRFreducedOrder,
)

from ..flexible.modeset import ModeSet
from ..flexible.point_masses import PointMasses, RotaryInertia, point_masses


@dataclass(frozen=True)
class RigidAppendageItems:
    name: str
    body: int
    mass: float
    com_B: np.ndarray  # centre of mass from the central body's node, in its frame
    inertia_cm_B: np.ndarray  # about its own centre of mass, in the node frame


@dataclass(frozen=True)
class FlexibleAppendageItems:
    name: str
    body: int
    modal_node: int
    modeset: ModeSet
    points: PointMasses  # the FFRF body's points (the grids first, then the offset points), in A
    positions_B: np.ndarray  # (P, 3) the points' positions in the central body's node frame
    shapes_B: np.ndarray  # (n_modes, P, 3) their translational mode shapes in that frame
    stiffness: np.ndarray  # (n_modes,) modal stiffness
    damping: np.ndarray  # (n_modes,) modal damping
    mass_matrix: np.ndarray  # (n_modes, n_modes) what the FFRF body uses
    output_grids: tuple[int, ...] = ()

    def grid_shapes_A(self, grid: int) -> np.ndarray:
        """(n_modes, 3) translational mode shapes of one grid, in A."""
        index = int(np.nonzero(self.modeset.grid_ids == grid)[0][0])
        return self.modeset.shapes[:, index, :3]

    @property
    def point_masses(self) -> np.ndarray:
        """(P,) masses of the FFRF body's points (kg; sum: the mode set's total mass)."""
        return self.points.masses


def joint_rotation(C_BJ: np.ndarray, angle: float) -> np.ndarray:
    """C_BA of an appendage frame turned by ``angle`` about the joint's z axis."""
    c, s = np.cos(angle), np.sin(angle)
    return C_BJ @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def inertia_about_point(mass: float, inertia_cm: np.ndarray, offset: np.ndarray) -> np.ndarray:
    """Parallel-axis theorem: the inertia tensor about a point ``offset`` away from the centre of mass."""
    return inertia_cm + mass * (offset @ offset * np.eye(3) - np.outer(offset, offset))


def add_rigid_appendage(mbs: exu.MainSystem, node: int, name: str, mass: float, inertia_A: np.ndarray,
                        com_A: np.ndarray, r_BJ: np.ndarray, C_BA: np.ndarray) -> RigidAppendageItems:
    """A rigid appendage sharing the central body's node (fixed or locked joint)."""
    com_B = r_BJ + C_BA @ np.asarray(com_A, dtype=float)
    inertia_B = inertia_about_point(mass, C_BA @ np.asarray(inertia_A, dtype=float) @ C_BA.T, com_B)
    six = [inertia_B[0, 0], inertia_B[1, 1], inertia_B[2, 2], inertia_B[1, 2], inertia_B[0, 2], inertia_B[0, 1]]
    body = mbs.AddObject(ObjectRigidBody(name=name, nodeNumber=node, mass=mass, inertia=six,
                                         centerOfMass=com_B.tolist()))
    return RigidAppendageItems(name, int(body), mass, com_B, C_BA @ np.asarray(inertia_A, dtype=float) @ C_BA.T)


class _ModeSetAsFEM:
    """What exudyn's ObjectFFRFreducedOrderInterface reads of a finite-element model."""

    def __init__(self, positions_B: np.ndarray, basis: np.ndarray, grid_masses: np.ndarray):
        self.modeBasis = {"matrix": basis}
        self.postProcessingModes: dict = {}
        self._positions = positions_B
        self._mass = sp.diags(np.repeat(grid_masses, 3)).tocsr()

    def GetNodePositionsAsArray(self) -> np.ndarray:
        return self._positions

    def GetSurfaceTriangles6(self) -> list:
        return []

    def GetSurfaceTriangles(self) -> list:
        return []

    def GetMassMatrix(self, sparse: bool = True) -> sp.csr_matrix:
        return self._mass

    def GetStiffnessMatrix(self, sparse: bool = True) -> sp.csr_matrix:
        # not used: the modal stiffness comes from the mode set's frequencies
        return sp.csr_matrix(self._mass.shape)


def _matrix_container(matrix: np.ndarray) -> exu.MatrixContainer:
    container = exu.MatrixContainer()
    container.SetWithDenseMatrix(matrix, useDenseMatrix=False)
    return container


def add_ffrf_body(mbs: exu.MainSystem, name: str, frame_node: int, modeset: ModeSet, masses: np.ndarray,
                  positions: np.ndarray, shapes: np.ndarray, node_type: exu.NodeType):
    """An ``ObjectFFRFreducedOrder`` on the rigid-body node ``frame_node`` with a modal node of its own,
    from the mode set's point ``masses`` (P,), ``positions`` (P, 3) and translational ``shapes``
    (m, P, 3) in that node's frame (:func:`ggncs_mb.flexible.point_masses.point_masses`). Returns
    (body, modal node, exudyn's modal-invariant interface, modal stiffness, modal damping)."""
    basis = shapes.reshape(modeset.n_modes, -1).T  # (3P, m)
    cms = ObjectFFRFreducedOrderInterface(_ModeSetAsFEM(positions, basis, masses),
                                          rigidBodyNodeType=node_type, roundMassMatrix=0.0, roundStiffnessMatrix=0.0)
    stiffness = modeset.omega**2 * modeset.generalized_masses
    damping = 2.0 * modeset.damping_ratios * modeset.omega * modeset.generalized_masses
    n = modeset.n_modes
    modal_node = mbs.AddNode(NodeGenericODE2(name=f"{name}_modes", numberOfODE2Coordinates=n,
                                             referenceCoordinates=[0.0] * n, initialCoordinates=[0.0] * n,
                                             initialCoordinates_t=[0.0] * n))
    body = mbs.AddObject(ObjectFFRFreducedOrder(
        name=name, nodeNumbers=[frame_node, modal_node],
        massMatrixReduced=_matrix_container(np.asarray(cms.massMatrixReduced, dtype=float)),
        stiffnessMatrixReduced=_matrix_container(np.diag(stiffness)),
        dampingMatrixReduced=_matrix_container(np.diag(damping)) if np.any(damping) else [],
        modeBasis=cms.modeBasis, referencePositions=cms.xRef,
        mass=cms.totalMass, inertia=cms.inertiaLocal, centerOfMass=cms.chiU,
        mPsiTildePsi=cms.mPsiTildePsi, mPsiTildePsiTilde=cms.mPsiTildePsiTilde,
        mPhitTPsi=cms.mPhitTPsi, mPhitTPsiTilde=cms.mPhitTPsiTilde,
        mXRefTildePsi=cms.mXRefTildePsi, mXRefTildePsiTilde=cms.mXRefTildePsiTilde,
        computeFFRFterms=True, visualization=VObjectFFRFreducedOrder(show=False)))
    return int(body), int(modal_node), cms, stiffness, damping


def add_flexible_appendage(mbs: exu.MainSystem, node: int, name: str, modeset: ModeSet, r_BJ: np.ndarray,
                           C_BA: np.ndarray, node_type: exu.NodeType, output_grids: tuple[int, ...] = (),
                           rotary_inertia: RotaryInertia = "offset_points") -> FlexibleAppendageItems:
    """A flexible appendage whose floating frame is the central body's node (fixed or locked joint)."""
    points = point_masses(modeset, rotary_inertia)
    positions_B, shapes_B = points.in_frame(r_BJ, C_BA)
    body, modal_node, cms, stiffness, damping = add_ffrf_body(mbs, name, node, modeset, points.masses, positions_B,
                                                              shapes_B, node_type)
    mass_matrix = np.asarray(cms.massMatrixReduced, dtype=float)
    return FlexibleAppendageItems(name, int(body), int(modal_node), modeset, points, positions_B, shapes_B,
                                  stiffness, damping, mass_matrix, tuple(output_grids))


def field_force_weights(masses: np.ndarray, positions: np.ndarray, shapes: np.ndarray, candidates: int | None = None
                        ) -> tuple[np.ndarray, np.ndarray]:
    """(point indices, weights) of a few points whose weighted position is the FFRF body's deformed
    centre of mass, for every deformation: the weights w satisfy sum w = 1, sum w x = c and
    sum w Psi_i = sum m Psi_i / M for every mode i (1 + 3 + 3 m equations; ``masses`` (P,),
    ``positions`` (P, 3) and ``shapes`` (m, P, 3) of all the body's points, in its frame: the sums are
    over all of them). A force F on such a marker then has exactly the generalized forces of F spread
    over all the points by mass: a uniform field's pull, frame, moment and modal parts alike. The mass
    weights themselves satisfy the equations, but exudyn's MarkerSuperElementPosition costs per point:
    on the seed's 273-grid wings it made a run 12 times slower; a column-pivoted QR picks 1 + 3 + 3 m
    independent points instead, among the first ``candidates`` (the real grids; default all points),
    and among all points if those cannot reproduce the sums."""
    masses = np.asarray(masses, dtype=float)
    total = float(masses.sum())
    rows = np.vstack([np.ones(len(masses)), positions.T, shapes.transpose(0, 2, 1).reshape(-1, len(masses))])
    target = rows @ (masses / total)
    pools = [len(masses)] if candidates is None or candidates >= len(masses) else [int(candidates), len(masses)]
    for pool in pools:
        sub = rows[:, :pool]
        _, r, pivots = scipy.linalg.qr(sub, pivoting=True, mode="economic")
        rank = int(np.sum(np.abs(np.diag(r)) > 1e-10 * abs(r[0, 0])))
        chosen = np.sort(pivots[:rank])
        weights, *_ = np.linalg.lstsq(sub[:, chosen], target, rcond=None)
        if np.max(np.abs(sub[:, chosen] @ weights - target)) <= 1e-9 * np.max(np.abs(target)):
            return chosen, weights
    carrying = np.nonzero(masses != 0.0)[0]  # not reached for a mode set with rank-deficient shapes
    return carrying, masses[carrying] / total


def mass_centre_marker(mbs: exu.MainSystem, ffrf_body: int, masses: np.ndarray, positions: np.ndarray,
                       shapes: np.ndarray, n_grids: int | None = None) -> int:
    """A position marker at an FFRF body's deformed centre of mass on which a force acts as a
    uniform field's pull on all its points (:func:`field_force_weights`). ``masses`` (P,),
    ``positions`` (P, 3) and ``shapes`` (m, P, 3) are all the FFRF body's points (the real grids first,
    then the offset points of :mod:`ggncs_mb.flexible.point_masses`), in its frame; the marker's
    points are picked among the first ``n_grids`` when they can reproduce the whole body's centre of
    mass and modal participation (a mode set with first moments moves mass off the grids)."""
    grids, weights = field_force_weights(masses, positions, shapes, n_grids)
    return int(mbs.AddMarker(MarkerSuperElementPosition(bodyNumber=ffrf_body, meshNodeNumbers=grids.tolist(),
                                                        weightingFactors=weights.tolist())))
