"""A mode set as point masses with translational mode shapes only: what a translational FFRF body
(exudyn's ``ObjectFFRFreducedOrder``) can hold, with the grids' rotary inertia kept (no exudyn).

A ModeSet's grid n has a mass m_n and a 3x3 rotational inertia J_n (beam and shell rotations,
CONM2 inertia with its offset brought to the grid by the parallel-axis theorem), and each mode i
moves it by T_in (translation) and R_in (small rotation). An FFRF body built from translations
alone drops the term R_i^T J R_j of the generalized mass Phi^T M Phi while keeping the stiffness
omega^2 mu of the full one, so its modes run stiff (the seed's wing: mode 9 at 7.69 instead of
7.36 Hz).

Here every grid with rotary inertia becomes up to seven points:

- the grid itself, at x_n with shapes T_n, carrying m_n - sum a (its mass less the offset points');
- two offset points at x_n +- d v_k along each principal axis v_k of J_n, each of mass a_k, with
  the translational shapes T_n + R_n x (+-d v_k) of a point rigidly attached to the grid.

With J_n = V diag(j) V^T and S_n = (tr J_n / 2) I - J_n = V diag(s) V^T (the second moment whose
inertia tensor tr(S) I - S is J_n), a_k = s_k / (2 d^2). Then, exactly and for any d:

- sum a (+-d v_k) = 0: the total mass and first moment of the grid are unchanged, and so are the
  modal participations sum m Psi_i (because sum a R x (+-d v_k) = 0 too);
- sum a (d v_k)(d v_k)^T = S_n: the points' inertia about the grid is J_n;
- sum over the points of m Psi_i . Psi_j = m_n T_i . T_j + R_i^T J_n R_j: the FFRF body's modal mass
  Phi^T M Phi is the mode set's generalized mass, rotations included, so its cantilevered modes
  are the mode set's (frequencies and effective masses);
- every FFRF inertia invariant (the rigid inertia, the coupling of frame rotation and modal rates
  sum m p x Psi_i, and the second-order terms) is a sum of such moments of the points, so none
  depends on d: d only sets how the mass is shared between the grid and its offset points. It is
  chosen so that the offset points carry half of the grid's mass (d^2 = tr J / (2 * 0.5 m_n)); a grid
  with inertia but no mass gets d from the mode set's mean grid mass, and then a negative point mass
  of its own (the kinetic energy, a sum over all points, is that of the 6-DOF grid and stays
  positive).

A principal second moment s_k is negative when J_n breaks the triangle inequality (a torsion-only
inertia rho J L / 2 about a beam axis, as NASTRAN lumps a CBEAM): its two points then get negative
masses; the sums above hold all the same. Axes with s_k = 0 get no points.

A grid whose mass is off the grid (a first moment s_n = m_n c_n, e.g. a CONM2 mounted with an
offset: the 6x6 grid mass [[m I, -[s x]], [[s x], J]]) gets its points about its centre of mass
instead: the grid point itself keeps no mass, a point at x_n + c_n with shapes T_n + R_n x c_n carries
m_n - sum a, and the pairs at x_n + c_n +- d v_k come from the inertia about the centre of mass,
J_c = J_n - m_n (|c|^2 I - c c^T). The points' mass, first moment (s_n) and second moment about the
grid are then the grid's, so sum m Psi_i . Psi_j = Phi_i^T M_n Phi_j with the coupling blocks: the
translation-rotation coupling m [c x] reaches the FFRF body, and its modal mass is still the mode set's
generalized mass exactly.

What this still leaves out: the points follow a grid's rotation to first order (R x d, linear in the
modal coordinates), so the inertia tensor of a grid turns with its elastic rotation to first order
only, as in any linear-elastic FFRF model.

The real grids are the first N points, in the mode set's order, so grid outputs and markers on
grids keep their indices.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from .modeset import ModeSet

FloatArray = NDArray[np.float64]
RotaryInertia = Literal["offset_points", "left_out"]

#: share of a grid's mass its offset points carry (it sets d; nothing in the model depends on it)
OFFSET_MASS_SHARE = 0.5


@dataclass(frozen=True)
class PointMasses:
    """The points of a mode set as a translational FFRF body holds them (frame A of the mode set).

    masses (P,) kg (an offset point or a grid may be negative, see the module docstring);
    positions_A (P, 3) m; shapes_A (n_modes, P, 3) m per unit modal coordinate; grid_index (P,) the
    mode-set grid each point belongs to; the first ``n_grids`` points are the grids themselves.
    """

    masses: FloatArray
    positions_A: FloatArray
    shapes_A: FloatArray
    grid_index: NDArray[np.int64]
    n_grids: int
    rotary_inertia: RotaryInertia

    @property
    def n_points(self) -> int:
        return len(self.masses)

    def modal_mass(self) -> FloatArray:
        """Psi^T M Psi (n_modes x n_modes) of the points."""
        return np.einsum("ipa,p,jpa->ij", self.shapes_A, self.masses, self.shapes_A)

    def in_frame(self, r_BA: FloatArray, C_BA: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Positions (P, 3) and shapes (n_modes, P, 3) in a frame B with A's origin at ``r_BA`` and
        ``C_BA`` taking A components to B."""
        C = np.asarray(C_BA, dtype=float)
        return np.asarray(r_BA, dtype=float) + self.positions_A @ C.T, self.shapes_A @ C.T


def point_masses(modeset: ModeSet, rotary_inertia: RotaryInertia = "offset_points") -> PointMasses:
    """The points of ``modeset`` (see the module docstring). ``rotary_inertia="left_out"`` is the
    former translational-only body (grid masses at the grids and translations only: no rotary
    inertia, no first moments; modes too stiff), kept to report what the rotary inertia does."""
    masses = np.asarray(modeset.grid_masses, dtype=float)
    positions = np.asarray(modeset.positions_A, dtype=float)
    T = np.asarray(modeset.shapes[:, :, :3], dtype=float)
    R = np.asarray(modeset.shapes[:, :, 3:], dtype=float)
    n = modeset.n_grids
    grid_index = np.arange(n)
    if rotary_inertia == "left_out":
        return PointMasses(masses.copy(), positions.copy(), T.copy(), grid_index, n, rotary_inertia)
    if rotary_inertia != "offset_points":
        raise ValueError(f"rotary_inertia must be 'offset_points' or 'left_out', got {rotary_inertia!r}")
    own = masses.copy()
    carrying = masses[masses > 0]
    mean_mass = float(carrying.mean()) if carrying.size else 1.0
    extra_mass, extra_pos, extra_shapes, extra_grid = [], [], [], []
    first = np.asarray(modeset.grid_first_moments, dtype=float)
    for k in range(n):
        J = 0.5 * (modeset.grid_inertias[k] + modeset.grid_inertias[k].T)
        centre = np.zeros(3)
        if np.any(first[k]):  # the grid's mass off the grid: its points about its centre of mass c
            centre = first[k] / masses[k]  # masses[k] > 0: ModeSet refuses a first moment without mass
            J_c = J - masses[k] * (float(centre @ centre) * np.eye(3) - np.outer(centre, centre))
            # a point mass off its grid (no inertia of its own): J_c is round-off, not a tensor to split into points
            J = J_c if np.max(np.abs(J_c)) > 1e-12 * np.max(np.abs(J)) else np.zeros((3, 3))
            extra_mass.append(masses[k])
            extra_pos.append(positions[k] + centre)
            extra_shapes.append(T[:, k, :] + np.cross(R[:, k, :], centre))
            extra_grid.append(k)
            at_centre = len(extra_mass) - 1
            own[k] = 0.0
        trace = float(np.trace(J))
        if not np.any(J) or trace <= 0.0:
            continue
        j, V = np.linalg.eigh(J)
        s = 0.5 * trace - j
        share = OFFSET_MASS_SHARE * (masses[k] if masses[k] > 0 else mean_mass)
        d = np.sqrt(0.5 * trace / share)  # sum of the offset masses = sum(s) / d^2 = share
        for axis in range(3):
            if s[axis] == 0.0:
                continue
            a = s[axis] / (2.0 * d * d)
            for sign in (1.0, -1.0):
                offset = centre + sign * d * V[:, axis]
                extra_mass.append(a)
                extra_pos.append(positions[k] + offset)
                extra_shapes.append(T[:, k, :] + np.cross(R[:, k, :], offset))
                extra_grid.append(k)
                if np.any(centre):
                    extra_mass[at_centre] -= a
                else:
                    own[k] -= a
    if not extra_mass:
        return PointMasses(masses.copy(), positions.copy(), T.copy(), grid_index, n, rotary_inertia)
    return PointMasses(np.concatenate([own, extra_mass]), np.vstack([positions, extra_pos]),
                       np.concatenate([T, np.stack(extra_shapes, axis=1)], axis=1),
                       np.concatenate([grid_index, extra_grid]).astype(np.int64), n, rotary_inertia)
