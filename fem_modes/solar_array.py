"""Finite-element model of a deployable solar-array wing and its cantilevered normal modes (SI).

The seed paper's example appendage (section 4.3) is a solar array whose flexibility is "modelled with
9 normal modes ... frequencies varied between 0.25 Hz and 7.37 Hz", taken from an FE model. This
module builds such an FE model from a handful of parameters with its own assembly (numpy/scipy),
solves the generalized eigenproblem, turns the result into a :class:`ggncs_mb.flexible.modeset.ModeSet`
and writes the same model as a NASTRAN SOL 103 bulk-data deck (pyNastran's BDF API).

Array frame A (the frame of the ModeSet, origin at the interface grid)
    origin: the root grid (grid 1), the interface to the spacecraft (the drive-mechanism flange);
    +y_A: along the span, from the root towards the tip of the wing;
    +x_A: the panel normal (out of plane; the cell side of the deployed wing);
    +z_A = x_A cross y_A: in the plane of the panels, across the wing (chordwise).
    The undeformed wing lies in the plane x_A = 0 and is symmetric about z_A = 0.

Structure (all members are 2-node 3D Euler-Bernoulli beams with 6 DOF per node, T1-T3 R1-R3 in A)
    - yoke: two arms from the root grid to the two yoke-tip grids at (0, yoke_length, +-z_hinge)
      and a cross bar between the tips (a triangular frame);
    - ``n_panels`` rectangular panels (``panel_length`` along y, ``panel_width`` along z), each a
      frame of ``n_longerons`` longerons (members along y, uniformly spaced across the width, the
      outer two on the panel edges) and ``n_battens`` battens (members along z, the outer two on the
      panel ends); every member segment between two intersections is divided into
      ``elements_per_segment`` elements;
    - hinges: the yoke tips and each pair of adjacent panels are joined by two short hinge bars of
      length ``hinge_gap`` along y at z = +-z_hinge (on the longerons ``hinge_longerons``); the
      hinges are deployed and latched, i.e. rigid connections with the bar's finite stiffness.
    - the root grid is clamped (all 6 DOF): the modes are the cantilevered modes of the wing.

Element formulas (Przemieniecki, *Theory of Matrix Structural Analysis*, 1968, ch. 5 and 11;
Cook et al., *Concepts and Applications of FEA*, 4th ed., ch. 2 and 11)
    - stiffness: the 12 x 12 Euler-Bernoulli beam matrix (axial EA/L, torsion GJ/L, bending in the
      two principal planes), no shear flexibility: the same element as a NASTRAN CBAR whose PBAR has
      K1 = K2 blank;
    - element axes as for a CBAR with orientation vector v: x_e from end a to end b,
      z_e = x_e cross v / |x_e cross v|, y_e = z_e cross x_e. Every member here uses v = +x_A, so
      ``I1`` (the second moment about z_e, bending in plane 1 with deflections along y_e = +x_A) is
      the out-of-plane bending stiffness and ``I2`` the in-plane one;
    - mass: **lumped** (the default, and the model of the ModeSet and of the NASTRAN deck): each
      element half, a rigid body of mass rho A L / 2, is lumped at its end grid as a mass and as its
      rigid-body inertia tensor about that grid (the half-length rod, rho A (L/2)^3 / 3 about the
      transverse axes, plus the section's rotary and polar inertia rho I1 L/2, rho I2 L/2,
      rho (I1 + I2) L/2); the cells' areal mass of every bay between two longerons and two battens
      is split in four quarters at the bay's corner grids, each as the mass and the inertia tensor of
      the quarter rectangle about that corner; hinge fittings are point masses at the hinge-bar ends.
      The total mass is thus exact, and so is the second moment of every tributary region centred on
      its grid; the half regions at member ends are lumped at the end grid, an O(h) offset (a lone
      rod of n elements over-estimates its own inertia m l^2 / 12 by m l^2 / (4 n^2));
    - consistent mass (``mass="consistent"``, for comparison and for element tests): Przemieniecki's
      consistent matrix (translations, torsion with the polar inertia; no rotary inertia), the
      non-structural masses still lumped as above.

Mass normalisation: the mode shapes are normalised so that shapes^T M shapes = 1 (generalized mass
1 kg per mode) with M the lumped 6N x 6N mass matrix, which is exactly ``ModeSet.mass_matrix_6n()``:
the ModeSet's ``grid_masses``, ``grid_inertias`` and ``grid_first_moments`` *are* the FE model's mass matrix.

Default wing (:class:`SolarArrayParameters`): 4 CFRP-framed panels 2.5 m x 1.8 m on a 1.0 m yoke,
11.2 m span, 37.95 kg, 273 grids; first 9 cantilevered modes 0.251 ... 7.360 Hz (out-of-plane
bending 1-4, in-plane bending 1-2, torsion 1-3), the 10th at 10.5 Hz. The consistent-mass solution
of the same mesh differs by 0.2 % at most on these modes (a discretisation check).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg
from numpy.typing import NDArray

if TYPE_CHECKING:
    from ggncs_mb.flexible.modeset import ModeSet

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

ROOT_GRID = 1


# ----------------------------------------------------------------------------------------------
# materials and sections
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Material:
    """Isotropic material, or for laminates an equivalent one (axial E, shear G of the member).

    ``E`` Young's modulus (Pa), ``G`` shear modulus (Pa), ``rho`` density (kg/m^3), ``nu`` Poisson's
    ratio. The beams use E (axial, bending) and G (torsion) only; ``nu`` is written to the MAT1 entry
    with E and G (for a laminate, E and G are not related by the isotropic E = 2 (1 + nu) G).
    """

    name: str
    E: float
    G: float
    rho: float
    nu: float = 0.3


#: Aluminium alloy 7075-T6 (MIL-HDBK-5J): E = 71.0 GPa, G = 26.9 GPa, nu = 0.33, rho = 2800 kg/m^3.
ALUMINIUM_7075 = Material("aluminium 7075-T6", E=71.0e9, G=26.9e9, rho=2800.0, nu=0.33)
#: Quasi-isotropic CFRP laminate (T300/epoxy class): E = 60 GPa, G = 23 GPa, nu = 0.30, 1600 kg/m^3.
CFRP_QI = Material("CFRP quasi-isotropic laminate", E=60.0e9, G=23.0e9, rho=1600.0, nu=0.30)
#: High-modulus CFRP tube laminate (M55J-class fibres, mostly axial plies with +-45 deg plies):
#: axial E = 150 GPa, shear G = 30 GPa, rho = 1650 kg/m^3 (nu = 0.30 in-plane, for MAT1 only).
CFRP_HM = Material("CFRP high-modulus tube laminate", E=150.0e9, G=30.0e9, rho=1650.0, nu=0.30)
#: Titanium alloy Ti-6Al-4V annealed (MIL-HDBK-5J): E = 110.3 GPa, G = 42.7 GPa, 4430 kg/m^3 (nu = E/2G - 1).
TITANIUM_6AL4V = Material("titanium Ti-6Al-4V", E=110.3e9, G=42.7e9, rho=4430.0, nu=0.29)


@dataclass(frozen=True)
class Section:
    """Beam cross-section (m^2, m^4) in the element axes.

    ``A`` area; ``I1`` second moment about the element z axis (bending in plane 1, deflections along
    element y; out of plane for the members here); ``I2`` about the element y axis (in plane);
    ``J`` torsion constant (Saint-Venant; thin-walled Bredt formula for closed tubes).
    """

    name: str
    A: float
    I1: float
    I2: float
    J: float

    @classmethod
    def circular_tube(cls, d: float, t: float, name: str = "") -> Section:
        """Tube of outer diameter ``d`` and wall ``t`` (m); exact A, I and J = 2 I."""
        di = d - 2.0 * t
        A = np.pi / 4.0 * (d**2 - di**2)
        inertia = np.pi / 64.0 * (d**4 - di**4)
        return cls(name or f"tube {d * 1e3:g}x{t * 1e3:g} mm", A, inertia, inertia, 2.0 * inertia)

    @classmethod
    def rectangular_tube(cls, h: float, w: float, t: float, name: str = "") -> Section:
        """Closed rectangular tube: ``h`` along element y (panel normal), ``w`` along element z (m).

        A and I exact for the hollow rectangle; J from Bredt's formula 4 A_m^2 t / s_m on the wall's
        mid-line (A_m = (h - t)(w - t), s_m = 2 (h + w - 2 t)).
        """
        hi, wi = h - 2.0 * t, w - 2.0 * t
        A = h * w - hi * wi
        I1 = (w * h**3 - wi * hi**3) / 12.0
        I2 = (h * w**3 - hi * wi**3) / 12.0
        J = 4.0 * ((h - t) * (w - t)) ** 2 * t / (2.0 * (h + w - 2.0 * t))
        return cls(name or f"box {h * 1e3:g}x{w * 1e3:g}x{t * 1e3:g} mm", A, I1, I2, J)

    @classmethod
    def solid_rectangle(cls, h: float, w: float, name: str = "") -> Section:
        """Solid rectangle ``h`` (element y) by ``w`` (element z), m; J from Roark's series formula."""
        a, b = max(h, w) / 2.0, min(h, w) / 2.0
        J = a * b**3 * (16.0 / 3.0 - 3.36 * b / a * (1.0 - b**4 / (12.0 * a**4)))
        return cls(name or f"bar {h * 1e3:g}x{w * 1e3:g} mm", h * w, w * h**3 / 12.0, h * w**3 / 12.0, J)


# ----------------------------------------------------------------------------------------------
# element routines (local axes, then transformation)
# ----------------------------------------------------------------------------------------------


def beam_axes(xa: FloatArray, xb: FloatArray, v: FloatArray) -> tuple[FloatArray, float]:
    """Element axes of a CBAR-like beam from end a to end b with orientation vector ``v``.

    Returns (lam, L): ``lam`` (3, 3) whose rows are the element x, y, z unit vectors in the global
    frame (so that u_local = lam @ u_global) and the length L (m).
    """
    d = np.asarray(xb, float) - np.asarray(xa, float)
    L = float(np.linalg.norm(d))
    if L <= 0.0:
        raise ValueError("beam element of zero length")
    ex = d / L
    ez = np.cross(ex, v)
    nz = np.linalg.norm(ez)
    if nz < 1e-9:
        raise ValueError("orientation vector parallel to the beam axis")
    ez /= nz
    ey = np.cross(ez, ex)
    return np.vstack([ex, ey, ez]), L


def beam_stiffness_local(E: float, G: float, sec: Section, L: float) -> FloatArray:
    """12 x 12 Euler-Bernoulli beam stiffness in element axes (N/m, N, N m).

    DOF order [u1 v1 w1 rx1 ry1 rz1 u2 v2 w2 rx2 ry2 rz2] (Przemieniecki eq. 5.116). Bending in
    plane 1 (v, rz) uses E I1, in plane 2 (w, ry) E I2; torsion G J; no transverse shear.
    """
    k = np.zeros((12, 12))
    ea, gj = E * sec.A / L, G * sec.J / L
    k[np.ix_([0, 6], [0, 6])] = ea * np.array([[1.0, -1.0], [-1.0, 1.0]])
    k[np.ix_([3, 9], [3, 9])] = gj * np.array([[1.0, -1.0], [-1.0, 1.0]])
    for ei, iv, ir, s in ((E * sec.I1, (1, 7), (5, 11), 1.0), (E * sec.I2, (2, 8), (4, 10), -1.0)):
        a, b = iv
        c, d = ir
        idx = [a, c, b, d]
        kb = ei / L**3 * np.array([[12.0, 6.0 * L * s, -12.0, 6.0 * L * s],
                                   [6.0 * L * s, 4.0 * L**2, -6.0 * L * s, 2.0 * L**2],
                                   [-12.0, -6.0 * L * s, 12.0, -6.0 * L * s],
                                   [6.0 * L * s, 2.0 * L**2, -6.0 * L * s, 4.0 * L**2]])
        k[np.ix_(idx, idx)] = kb
    return k


def beam_consistent_mass_local(rho: float, sec: Section, L: float) -> FloatArray:
    """12 x 12 consistent mass of the Euler-Bernoulli beam in element axes (kg, kg m, kg m^2).

    Przemieniecki eq. 11.42: cubic Hermite bending (no rotary inertia), linear axial and torsion
    (polar mass inertia rho (I1 + I2) per length). Same DOF order as :func:`beam_stiffness_local`.
    """
    m = np.zeros((12, 12))
    mass = rho * sec.A * L
    ip = rho * (sec.I1 + sec.I2) * L
    m[np.ix_([0, 6], [0, 6])] = mass / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    m[np.ix_([3, 9], [3, 9])] = ip / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    for iv, ir, s in (((1, 7), (5, 11), 1.0), ((2, 8), (4, 10), -1.0)):
        idx = [iv[0], ir[0], iv[1], ir[1]]
        mb = mass / 420.0 * np.array([[156.0, 22.0 * L * s, 54.0, -13.0 * L * s],
                                      [22.0 * L * s, 4.0 * L**2, 13.0 * L * s, -3.0 * L**2],
                                      [54.0, 13.0 * L * s, 156.0, -22.0 * L * s],
                                      [-13.0 * L * s, -3.0 * L**2, -22.0 * L * s, 4.0 * L**2]])
        m[np.ix_(idx, idx)] = mb
    return m


def transform_12(lam: FloatArray, k_local: FloatArray) -> FloatArray:
    """Element matrix from element axes to the global frame: T^T k T, T = blockdiag(lam x 4)."""
    T = np.kron(np.eye(4), lam)
    return T.T @ k_local @ T


def inertia_from_second_moments(S: FloatArray) -> FloatArray:
    """Inertia tensor (kg m^2) from the second-moment tensor S_ij = integral r_i r_j dm."""
    return np.trace(S) * np.eye(3) - S


def beam_half_lumped(rho: float, sec: Section, L: float, lam: FloatArray) -> tuple[float, FloatArray]:
    """Lumped mass (kg) and inertia tensor (kg m^2, global axes) of one element half about its end grid.

    The half is a rigid rod of length L/2 and mass rho A L/2 starting at the grid along the element
    axis, plus the section's second moments (rho I1 per length about z_e, rho I2 about y_e).
    """
    m_half = rho * sec.A * L / 2.0
    ex, ey, ez = lam
    S = m_half * (L / 2.0) ** 2 / 3.0 * np.outer(ex, ex)
    S += rho * L / 2.0 * (sec.I1 * np.outer(ey, ey) + sec.I2 * np.outer(ez, ez))
    return m_half, inertia_from_second_moments(S)


def box_lumped(mass: float, lo: FloatArray, hi: FloatArray, ref: FloatArray) -> FloatArray:
    """Inertia tensor (kg m^2) about ``ref`` of a uniform box [lo, hi] (any extent may be zero)."""
    a = np.asarray(lo, float) - ref
    b = np.asarray(hi, float) - ref
    mean = (a + b) / 2.0
    S = mass * np.outer(mean, mean)
    var = (b - a) ** 2 / 12.0  # variance of a uniform distribution on [a, b]
    S += mass * np.diag(var)
    return inertia_from_second_moments(S)


# ----------------------------------------------------------------------------------------------
# FE model container and assembly
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BeamProperty:
    """A beam property (PBAR) with its material (MAT1)."""

    pid: int
    name: str
    section: Section
    material: Material


@dataclass
class FEModel:
    """A beam-element FE model in frame A (SI).

    ``grid_ids`` (N,), ``xyz_A`` (N, 3) m; ``elements`` (E, 4) rows [eid, pid, grid a, grid b];
    ``orientation_A`` (3,) the CBAR orientation vector of every element; ``point_masses`` (N,) kg and
    ``point_inertias`` (N, 3, 3) kg m^2: the non-structural lumped masses (cells, fittings) at the
    grids, inertias about the grids; ``point_first_moments`` (N, 3) kg m (default zeros): their first
    moments s = m c about the grids, for a mass mounted off its grid (centre of mass c from the grid):
    the 6x6 grid mass [[m I, -[s x]], [[s x], J]] of a rigid body attached to the grid, as NASTRAN's
    offset CONM2; ``clamped_grid`` the grid whose 6 DOF are fixed; ``groups`` element-id lists by
    member kind.
    """

    grid_ids: IntArray
    xyz_A: FloatArray
    elements: IntArray
    properties: dict[int, BeamProperty]
    point_masses: FloatArray
    point_inertias: FloatArray
    clamped_grid: int = ROOT_GRID
    orientation_A: FloatArray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    groups: dict[str, list[int]] = field(default_factory=dict)
    nonstructural_groups: dict[str, float] = field(default_factory=dict)
    point_first_moments: FloatArray | None = None

    @property
    def n_grids(self) -> int:
        return len(self.grid_ids)

    @property
    def n_dof(self) -> int:
        return 6 * self.n_grids

    def index_of(self) -> dict[int, int]:
        """Map grid id -> row index."""
        return {int(g): k for k, g in enumerate(self.grid_ids)}

    def _element_geometry(self) -> list[tuple[int, int, BeamProperty, FloatArray, float]]:
        idx = self.index_of()
        out = []
        for _eid, pid, ga, gb in self.elements:
            a, b = idx[int(ga)], idx[int(gb)]
            lam, L = beam_axes(self.xyz_A[a], self.xyz_A[b], self.orientation_A)
            out.append((a, b, self.properties[int(pid)], lam, L))
        return out

    def element_lengths(self) -> FloatArray:
        """Element lengths (m), in the order of ``elements``."""
        return np.array([g[4] for g in self._element_geometry()])

    def stiffness(self) -> FloatArray:
        """Assembled 6N x 6N stiffness in A (unconstrained)."""
        K = np.zeros((self.n_dof, self.n_dof))
        for a, b, prop, lam, L in self._element_geometry():
            ke = transform_12(lam, beam_stiffness_local(prop.material.E, prop.material.G, prop.section, L))
            dofs = np.r_[6 * a:6 * a + 6, 6 * b:6 * b + 6]
            K[np.ix_(dofs, dofs)] += ke
        return K

    def structural_lumps(self) -> tuple[FloatArray, FloatArray]:
        """Lumped grid masses (N,) kg and inertias (N, 3, 3) kg m^2 of the beam elements only."""
        m = np.zeros(self.n_grids)
        J = np.zeros((self.n_grids, 3, 3))
        for a, b, prop, lam, L in self._element_geometry():
            mh, Jh = beam_half_lumped(prop.material.rho, prop.section, L, lam)
            for node in (a, b):  # both halves: the same mass, the same inertia about their end grid
                m[node] += mh
                J[node] += Jh
        return m, J

    def lumped_grid_masses(self) -> tuple[FloatArray, FloatArray]:
        """All lumped grid masses (N,) kg and inertias (N, 3, 3) kg m^2: elements + point masses."""
        m, J = self.structural_lumps()
        return m + self.point_masses, J + self.point_inertias

    def lumped_first_moments(self) -> FloatArray:
        """(N, 3) kg m: the first moments of the point masses about their grids (zeros when none)."""
        if self.point_first_moments is None:
            return np.zeros((self.n_grids, 3))
        return np.asarray(self.point_first_moments, dtype=float)

    def _add_first_moments(self, M: FloatArray) -> None:
        """Add the translation-rotation coupling blocks -[s x] (T rows, R columns) and [s x] of each grid."""
        for k, sk in enumerate(self.lumped_first_moments()):
            if np.any(sk):
                S = np.array([[0.0, -sk[2], sk[1]], [sk[2], 0.0, -sk[0]], [-sk[1], sk[0], 0.0]])
                M[6 * k:6 * k + 3, 6 * k + 3:6 * k + 6] -= S
                M[6 * k + 3:6 * k + 6, 6 * k:6 * k + 3] += S

    def mass_lumped(self) -> FloatArray:
        """Lumped 6N x 6N mass matrix (block diagonal per grid: m I3, the inertia tensor about the grid and
        the coupling blocks of the point masses' first moments, :attr:`point_first_moments`)."""
        m, J = self.lumped_grid_masses()
        M = np.zeros((self.n_dof, self.n_dof))
        for k in range(self.n_grids):
            M[6 * k:6 * k + 3, 6 * k:6 * k + 3] = m[k] * np.eye(3)
            M[6 * k + 3:6 * k + 6, 6 * k + 3:6 * k + 6] = J[k]
        self._add_first_moments(M)
        return M

    def mass_consistent(self) -> FloatArray:
        """Consistent 6N x 6N mass matrix of the elements plus the lumped point masses."""
        M = np.zeros((self.n_dof, self.n_dof))
        for a, b, prop, lam, L in self._element_geometry():
            me = transform_12(lam, beam_consistent_mass_local(prop.material.rho, prop.section, L))
            dofs = np.r_[6 * a:6 * a + 6, 6 * b:6 * b + 6]
            M[np.ix_(dofs, dofs)] += me
        for k in range(self.n_grids):
            M[6 * k:6 * k + 3, 6 * k:6 * k + 3] += self.point_masses[k] * np.eye(3)
            M[6 * k + 3:6 * k + 6, 6 * k + 3:6 * k + 6] += self.point_inertias[k]
        self._add_first_moments(M)
        return M

    def free_dofs(self) -> IntArray:
        """Indices of the unconstrained DOF (all but the clamped grid's six)."""
        c = self.index_of()[self.clamped_grid]
        return np.setdiff1d(np.arange(self.n_dof), np.arange(6 * c, 6 * c + 6))

    def total_mass(self) -> float:
        """Total mass (kg), including the clamped grid's lumped share."""
        return float(np.sum(self.lumped_grid_masses()[0]))

    def mass_breakdown(self) -> dict[str, float]:
        """Mass (kg) by member group (rho A L summed) and by non-structural group."""
        lengths = dict(zip(self.elements[:, 0].tolist(), self.element_lengths(), strict=True))
        pid_of = dict(zip(self.elements[:, 0].tolist(), self.elements[:, 1].tolist(), strict=True))
        out: dict[str, float] = {}
        for name, eids in self.groups.items():
            out[name] = float(sum(self.properties[pid_of[e]].material.rho * self.properties[pid_of[e]].section.A
                                  * lengths[e] for e in eids))
        out.update(self.nonstructural_groups)
        return out


def cantilever_beam(n_elements: int, length: float, section: Section, material: Material,
                    axis: FloatArray | None = None, v: FloatArray | None = None) -> FEModel:
    """A straight uniform beam of ``n_elements`` equal elements clamped at grid 1 (the verification model).

    The beam starts at the origin and runs along the unit vector ``axis`` (default +y_A) with the CBAR
    orientation vector ``v`` (default +x_A); grids 1 ... n_elements + 1, property 1.
    """
    axis = np.array([0.0, 1.0, 0.0]) if axis is None else np.asarray(axis, float) / np.linalg.norm(axis)
    v = np.array([1.0, 0.0, 0.0]) if v is None else np.asarray(v, float)
    n = n_elements
    ids = np.arange(1, n + 2, dtype=np.int64)
    xyz = np.outer(np.linspace(0.0, length, n + 1), axis)
    elems = np.array([(k + 1, 1, k + 1, k + 2) for k in range(n)], dtype=np.int64)
    return FEModel(ids, xyz, elems, {1: BeamProperty(1, "beam", section, material)}, np.zeros(n + 1),
                   np.zeros((n + 1, 3, 3)), 1, v, {"beam": list(range(1, n + 1))})


def rigid_body_modes(xyz: FloatArray, ref: FloatArray | None = None) -> FloatArray:
    """6N x 6 rigid-body vectors: unit translations along A and unit rotations about A's axes at ``ref``.

    For grid k at r_k (relative to ``ref``), a rotation theta gives u_k = theta x r_k and the grid
    rotates by theta.
    """
    ref = np.zeros(3) if ref is None else np.asarray(ref, float)
    n = len(xyz)
    R = np.zeros((6 * n, 6))
    for k in range(n):
        r = xyz[k] - ref
        R[6 * k:6 * k + 3, 0:3] = np.eye(3)
        R[6 * k:6 * k + 3, 3:6] = -np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
        R[6 * k + 3:6 * k + 6, 3:6] = np.eye(3)
    return R


# ----------------------------------------------------------------------------------------------
# eigen-solution
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Modes:
    """Cantilevered normal modes of an FE model.

    ``frequencies_hz`` (m,); ``shapes`` (m, 6N) in A with zeros at the clamped DOF, mass-normalised
    (shapes M shapes^T = I for the mass matrix used); ``generalized_masses`` (m,) kg (ones);
    ``K`` and ``M`` the unconstrained 6N x 6N matrices; ``mass`` 'lumped' or 'consistent'.
    """

    frequencies_hz: FloatArray
    shapes: FloatArray
    generalized_masses: FloatArray
    K: FloatArray
    M: FloatArray
    mass: str

    @property
    def omega(self) -> FloatArray:
        return 2.0 * np.pi * self.frequencies_hz


def solve_modes(model: FEModel, n_modes: int | None = None, mass: str = "lumped", method: str = "auto") -> Modes:
    """Solve K phi = omega^2 M phi on the free DOF; mass-normalise; keep the first ``n_modes``.

    ``method`` 'dense': the whole spectrum by ``scipy.linalg.eigh`` (LAPACK ``sygvd``; the subset
    driver ``sygvx`` loses accuracy on the low modes of these stiff, light models), then the first
    ``n_modes`` (None keeps all); 'sparse': the ``n_modes`` lowest by shift-invert Lanczos about 0
    (``scipy.sparse.linalg.eigsh``, ARPACK), accurate on the low modes whatever the conditioning;
    'auto': sparse when a few modes are asked (n_modes <= n_dof / 10), dense otherwise. A kept
    subset is refined by one Rayleigh-Ritz step in its own span (the small problem Phi^T K Phi,
    Phi^T M Phi), which makes it M- and K-orthogonal to round-off and its eigenvalues Rayleigh
    quotients. Each shape's sign makes its largest translation component positive.
    """
    K = model.stiffness()
    if mass == "lumped":
        M = model.mass_lumped()
    elif mass == "consistent":
        M = model.mass_consistent()
    else:
        raise ValueError("mass must be 'lumped' or 'consistent'")
    f = model.free_dofs()
    Kff, Mff = K[np.ix_(f, f)], M[np.ix_(f, f)]
    if method == "auto":
        method = "sparse" if n_modes is not None and n_modes <= len(f) // 10 else "dense"
    if method == "dense":
        lam, vec = scipy.linalg.eigh(Kff, Mff, driver="gvd", check_finite=False)
        if n_modes is not None:
            vec = vec[:, :n_modes]
    elif method == "sparse":
        if n_modes is None:
            raise ValueError("the sparse method needs n_modes")
        lam, vec = scipy.sparse.linalg.eigsh(scipy.sparse.csc_matrix(Kff), n_modes, scipy.sparse.csc_matrix(Mff),
                                             sigma=0.0, which="LM", v0=np.ones(len(f)), tol=0.0)
    else:
        raise ValueError("method must be 'auto', 'dense' or 'sparse'")
    if n_modes is not None:
        Kr, Mr = vec.T @ Kff @ vec, vec.T @ Mff @ vec
        lam, q = scipy.linalg.eigh((Kr + Kr.T) / 2.0, (Mr + Mr.T) / 2.0)
        vec = vec @ q
    vec = vec / np.sqrt(np.sum(vec * (Mff @ vec), axis=0))
    shapes = np.zeros((vec.shape[1], model.n_dof))
    shapes[:, f] = vec.T
    trans = shapes.reshape(len(lam), -1, 6)[:, :, :3].reshape(len(lam), -1)
    sign = np.sign(trans[np.arange(len(lam)), np.argmax(np.abs(trans), axis=1)])
    shapes *= sign[:, None]
    freq = np.sqrt(np.clip(lam, 0.0, None)) / (2.0 * np.pi)
    gen = np.sum(shapes * (shapes @ M), axis=1)
    return Modes(freq, shapes, gen, K, M, mass)


def participation(model: FEModel, modes: Modes, ref: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
    """Modal participation factors and effective masses about ``ref`` (default the interface grid).

    Returns (L, m_eff): L (m, 6) = shapes M R with R the rigid-body vectors (translations along A,
    rotations about A's axes at ``ref``), in kg (translations) and kg m (rotations); m_eff (m, 6) =
    L^2 / generalized mass, in kg and kg m^2. Summed over all modes, m_eff is the diagonal of
    R_f^T M_ff R_f: the mass and the inertia about ``ref`` of everything but the clamped grid.
    """
    if ref is None:
        ref = model.xyz_A[model.index_of()[model.clamped_grid]]
    R = rigid_body_modes(model.xyz_A, ref)
    L = modes.shapes @ modes.M @ R
    return L, L**2 / modes.generalized_masses[:, None]


def rigid_mass_matrix(model: FEModel, M: FloatArray, ref: FloatArray | None = None,
                      free_only: bool = False) -> FloatArray:
    """6 x 6 rigid-body mass matrix R^T M R about ``ref`` (kg, kg m, kg m^2), optionally free DOF only."""
    if ref is None:
        ref = model.xyz_A[model.index_of()[model.clamped_grid]]
    R = rigid_body_modes(model.xyz_A, ref)
    if free_only:
        f = model.free_dofs()
        return R[f].T @ M[np.ix_(f, f)] @ R[f]
    return R.T @ M @ R


def classify_modes(model: FEModel, modes: Modes) -> list[str]:
    """Name each mode by where its kinetic energy goes (for a model symmetric about z_A = 0).

    Translational kinetic energy is split into x_A (out of plane), y_A (axial) and z_A (in plane);
    the x_A part is split into its parts symmetric (bending) and antisymmetric (torsion) under the
    mirror z_A -> -z_A. The largest share names the mode: 'out-of-plane bending', 'torsion',
    'in-plane bending' or 'axial'; each kind is numbered in frequency order.
    """
    xyz = model.xyz_A
    key = {tuple(np.round(p, 9)): k for k, p in enumerate(xyz)}
    mirror = np.array([key.get((round(p[0], 9), round(p[1], 9), round(-p[2], 9)), -1) for p in xyz])
    if np.any(mirror < 0):
        raise ValueError("classify_modes needs a model symmetric about z_A = 0")
    m, _ = model.lumped_grid_masses()
    names, count = [], {}
    for phi in modes.shapes.reshape(len(modes.frequencies_hz), model.n_grids, 6):
        ux = phi[:, 0]
        sym, anti = (ux + ux[mirror]) / 2.0, (ux - ux[mirror]) / 2.0
        shares = {"out-of-plane bending": np.sum(m * sym**2), "torsion": np.sum(m * anti**2),
                  "in-plane bending": np.sum(m * phi[:, 2] ** 2), "axial": np.sum(m * phi[:, 1] ** 2)}
        kind = max(shares, key=lambda k: shares[k])
        count[kind] = count.get(kind, 0) + 1
        names.append(f"{kind} {count[kind]}")
    return names


# ----------------------------------------------------------------------------------------------
# the solar array
# ----------------------------------------------------------------------------------------------


#: Default member sections (h along the panel normal x_A, w in the panel plane).
LONGERON_DEFAULT = Section.rectangular_tube(0.030, 0.040, 0.0010, "longeron box 30x40x1.0 mm")
BATTEN_DEFAULT = Section.rectangular_tube(0.020, 0.030, 0.0008, "batten box 20x30x0.8 mm")
YOKE_DEFAULT = Section.circular_tube(0.070, 0.0012, "yoke tube 70x1.2 mm")
HINGE_DEFAULT = Section.solid_rectangle(0.020, 0.030, "hinge bar 20x30 mm")


@dataclass(frozen=True)
class SolarArrayParameters:
    """Parameters of the solar-array wing (SI: m, kg, Pa).

    The defaults give a 4-panel wing (panels 2.5 m x 1.8 m, yoke 1.0 m) of 37.95 kg whose first 9
    cantilevered modes span 0.251 Hz to 7.36 Hz (the seed paper's section 4.3 example: 0.25 to 7.37 Hz).
    Section dimensions: see :class:`Section` (h along the panel normal, w in the panel plane).
    """

    n_panels: int = 4
    panel_length: float = 2.5  # along y_A (m)
    panel_width: float = 1.8  # along z_A (m)
    hinge_gap: float = 0.05  # length of the hinge bars between yoke and panels and between panels (m)
    yoke_length: float = 1.0  # root grid to the yoke tips, along y_A (m)
    n_longerons: int = 4  # members along y per panel, uniformly spaced across the width (>= 2)
    n_battens: int = 3  # members along z per panel, uniformly spaced along the panel (>= 2)
    hinge_longerons: tuple[int, int] = (1, 2)  # longeron indices carrying the two hinge lines
    elements_per_segment: int = 4  # elements per member segment between two intersections
    yoke_elements: int = 8  # elements per yoke arm
    longeron: Section = LONGERON_DEFAULT
    batten: Section = BATTEN_DEFAULT
    yoke: Section = YOKE_DEFAULT
    hinge: Section = HINGE_DEFAULT
    frame_material: Material = CFRP_HM
    yoke_material: Material = CFRP_HM
    hinge_material: Material = TITANIUM_6AL4V
    cell_areal_mass: float = 1.20  # cells, cover glass, interconnects, harness, substrate (kg/m^2)
    hinge_fitting_mass: float = 0.30  # each hinge's brackets, spring and latch (kg), half at each end

    def validate(self) -> None:
        """Raise ValueError on an inconsistent set."""
        if self.n_panels < 1 or self.n_longerons < 2 or self.n_battens < 2:
            raise ValueError("need n_panels >= 1, n_longerons >= 2, n_battens >= 2")
        if self.elements_per_segment < 1 or self.yoke_elements < 1:
            raise ValueError("need at least one element per segment and per yoke arm")
        i, j = self.hinge_longerons
        if not (0 <= i < self.n_longerons and 0 <= j < self.n_longerons and i != j):
            raise ValueError("hinge_longerons must be two distinct longeron indices")
        if min(self.panel_length, self.panel_width, self.hinge_gap, self.yoke_length) <= 0.0:
            raise ValueError("lengths must be positive")

    def longeron_z(self) -> FloatArray:
        """z_A of the longeron lines (m)."""
        return np.linspace(-self.panel_width / 2.0, self.panel_width / 2.0, self.n_longerons)

    def hinge_z(self) -> tuple[float, float]:
        """z_A of the two hinge lines (m)."""
        z = self.longeron_z()
        return float(z[self.hinge_longerons[0]]), float(z[self.hinge_longerons[1]])

    def panel_y0(self, p: int) -> float:
        """y_A of the inboard end of panel p (0-based), m."""
        return self.yoke_length + self.hinge_gap + p * (self.panel_length + self.hinge_gap)

    def to_json(self) -> str:
        return json.dumps(asdict(self), default=str)


def build_solar_array(par: SolarArrayParameters | None = None) -> FEModel:
    """Build the FE model of the wing (frame A, root grid 1 at the origin, clamped)."""
    par = SolarArrayParameters() if par is None else par
    par.validate()
    ids: list[int] = []
    xyz: list[tuple[float, float, float]] = []

    def add_grid(gid: int, p: tuple[float, float, float]) -> int:
        ids.append(gid)
        xyz.append(p)
        return gid

    props = {
        1: BeamProperty(1, "yoke", par.yoke, par.yoke_material),
        2: BeamProperty(2, "longeron", par.longeron, par.frame_material),
        3: BeamProperty(3, "batten", par.batten, par.frame_material),
        4: BeamProperty(4, "hinge", par.hinge, par.hinge_material),
    }
    elements: list[tuple[int, int, int, int]] = []
    groups: dict[str, list[int]] = {"yoke": [], "longerons": [], "battens": [], "hinges": []}

    def add_bar(group: str, pid: int, ga: int, gb: int) -> None:
        eid = len(elements) + 1
        elements.append((eid, pid, ga, gb))
        groups[group].append(eid)

    # yoke: root, two arms, cross bar between the tips (grids 101...)
    root = add_grid(ROOT_GRID, (0.0, 0.0, 0.0))
    zh = par.hinge_z()
    gid = 100
    tips = []
    for z_tip in zh:
        prev = root
        for k in range(1, par.yoke_elements + 1):
            s = k / par.yoke_elements
            gid += 1
            add_grid(gid, (0.0, s * par.yoke_length, s * z_tip))
            add_bar("yoke", 1, prev, gid)
            prev = gid
        tips.append(prev)
    n_cross = max(1, round(par.yoke_elements * abs(zh[1] - zh[0]) / float(np.hypot(par.yoke_length, zh[0]))))
    prev = tips[0]
    for k in range(1, n_cross):
        gid += 1
        add_grid(gid, (0.0, par.yoke_length, zh[0] + (zh[1] - zh[0]) * k / n_cross))
        add_bar("yoke", 1, prev, gid)
        prev = gid
    add_bar("yoke", 1, prev, tips[1])

    # panels: grids 1000 p + k (p = 1..n_panels)
    nseg = par.elements_per_segment
    ny = (par.n_battens - 1) * nseg + 1
    nz = (par.n_longerons - 1) * nseg + 1
    zs = np.linspace(-par.panel_width / 2.0, par.panel_width / 2.0, nz)
    point_m: dict[int, float] = {}
    point_J: dict[int, FloatArray] = {}

    def add_point(g: int, m: float, J: FloatArray) -> None:
        point_m[g] = point_m.get(g, 0.0) + m
        point_J[g] = point_J.get(g, np.zeros((3, 3))) + J

    previous_outboard = {zh[0]: tips[0], zh[1]: tips[1]}
    cells_mass = 0.0
    for p in range(par.n_panels):
        y0 = par.panel_y0(p)
        ys = y0 + np.linspace(0.0, par.panel_length, ny)
        grid_at: dict[tuple[int, int], int] = {}
        k = 0
        for iy in range(ny):
            for iz in range(nz):
                if iy % nseg == 0 or iz % nseg == 0:
                    k += 1
                    grid_at[iy, iz] = add_grid(1000 * (p + 1) + k, (0.0, float(ys[iy]), float(zs[iz])))
        for iz in range(0, nz, nseg):  # longerons
            for iy in range(ny - 1):
                add_bar("longerons", 2, grid_at[iy, iz], grid_at[iy + 1, iz])
        for iy in range(0, ny, nseg):  # battens
            for iz in range(nz - 1):
                add_bar("battens", 3, grid_at[iy, iz], grid_at[iy, iz + 1])
        # cells: each bay's mass in four quarters at its corners, with the quarter's inertia
        for iy in range(0, ny - 1, nseg):
            for iz in range(0, nz - 1, nseg):
                ya, yb, za, zb = ys[iy], ys[iy + nseg], zs[iz], zs[iz + nseg]
                mq = par.cell_areal_mass * (yb - ya) * (zb - za) / 4.0
                ym, zm = (ya + yb) / 2.0, (za + zb) / 2.0
                for jy, yc, yo in ((iy, ya, ym), (iy + nseg, yb, ym)):
                    for jz, zc, zo in ((iz, za, zm), (iz + nseg, zb, zm)):
                        ref = np.array([0.0, yc, zc])
                        lo = np.array([0.0, min(yc, yo), min(zc, zo)])
                        hi = np.array([0.0, max(yc, yo), max(zc, zo)])
                        add_point(grid_at[jy, jz], mq, box_lumped(mq, lo, hi, ref))
                        cells_mass += mq
        # hinges to the previous panel (or the yoke tips)
        for il in par.hinge_longerons:
            z = float(par.longeron_z()[il])
            inboard = grid_at[0, il * nseg]
            add_bar("hinges", 4, previous_outboard[z], inboard)
            for g in (previous_outboard[z], inboard):
                add_point(g, par.hinge_fitting_mass / 2.0, np.zeros((3, 3)))
            previous_outboard[z] = grid_at[ny - 1, il * nseg]

    ids_arr = np.array(ids, dtype=np.int64)
    pm = np.zeros(len(ids))
    pJ = np.zeros((len(ids), 3, 3))
    row = {g: i for i, g in enumerate(ids)}
    for g, m in point_m.items():
        pm[row[g]] = m
        pJ[row[g]] = point_J[g]
    n_hinges = 2 * par.n_panels
    return FEModel(ids_arr, np.array(xyz, dtype=float), np.array(elements, dtype=np.int64), props, pm, pJ,
                   ROOT_GRID, np.array([1.0, 0.0, 0.0]), groups,
                   {"cells": cells_mass, "hinge fittings": n_hinges * par.hinge_fitting_mass})


# ----------------------------------------------------------------------------------------------
# ModeSet and NASTRAN deck
# ----------------------------------------------------------------------------------------------


def to_modeset(model: FEModel, modes: Modes, damping: float = 0.005, name: str = "solar_array",
               source: str = "", extra: dict[str, str] | None = None) -> ModeSet:
    """The ModeSet of the lumped-mass model (exact: its mass_matrix_6n() is the FE mass matrix).

    ``damping`` is the modal damping ratio given to every mode (the FE model has none).
    """
    from ggncs_mb.flexible.modeset import ModeSet

    if modes.mass != "lumped":
        raise ValueError("the ModeSet is made from the lumped-mass solution (its mass matrix is the lumped one)")
    m, J = model.lumped_grid_masses()
    n = modes.shapes.shape[0]
    return ModeSet(model.grid_ids, model.xyz_A, m, J, modes.shapes.reshape(n, model.n_grids, 6),
                   modes.frequencies_hz, modes.generalized_masses, np.full(n, damping), model.clamped_grid,
                   "cantilevered", source or "ggncs-mb fem_modes/solar_array.py (own FE, lumped mass, SI)",
                   name, dict(extra or {}), model.lumped_first_moments())


def write_bdf(model: FEModel, path: str | Path, n_modes: int = 9, mass_model: str = "lumped",
              title: str = "ggncs-mb solar array wing, cantilevered at grid 1") -> Path:
    """Write the model as a NASTRAN SOL 103 deck (units m, kg, s, N; PARAM,WTMASS,1.0).

    ``mass_model`` 'lumped' (default): every grid's lumped mass and inertia tensor as a CONM2 and the
    MAT1 densities zero, i.e. exactly the mass matrix of this module and of the ModeSet;
    'material': MAT1 densities set, CONM2 only for the non-structural masses (cells, fittings), so
    that NASTRAN computes the members' mass itself (its own lumped or coupled mass, PARAM,COUPMASS;
    MYSTRAN's lumped mass moves the first 9 frequencies by 0.1 % at most).
    CBAR orientation vector v = +x_A for every element (PBAR I1 out of plane, K1 = K2 blank: no
    shear flexibility). MAT1 carries E, G and NU; for the CFRP laminate they do not obey the
    isotropic relation (NASTRAN and MYSTRAN warn; the CBAR uses E and G only).
    """
    from pyNastran.bdf.bdf import BDF, CaseControlDeck

    if mass_model not in ("lumped", "material"):
        raise ValueError("mass_model must be 'lumped' or 'material'")
    bdf = BDF(debug=None)
    bdf.sol = 103
    bdf.executive_control_lines = ["SOL 103", "CEND"]
    bdf.case_control_deck = CaseControlDeck([
        f"TITLE = {title}",
        "SUBTITLE = frame A: x panel normal, y span, z chordwise; SI units",
        "ECHO = NONE",
        "SPC = 1",
        "METHOD = 10",
        "DISPLACEMENT(PLOT) = ALL",
        "BEGIN BULK",
    ])
    bdf.add_param("WTMASS", [1.0], comment=(
        " ggncs-mb solar-array wing (fem_modes/solar_array.py), SI units: m, kg, s, N, Pa\n"
        " frame A = basic: x panel normal, y span (root to tip), z chordwise; root grid 1 clamped\n"
        + (" mass: all lumped on CONM2 (grid masses + inertia tensors), MAT1 RHO = 0\n" if mass_model == "lumped"
           else " mass: members from MAT1 RHO, non-structural masses on CONM2\n")
        + " MAT1 of the CFRP laminate: E (axial) and G (shear) independent, NU for completeness"))
    bdf.add_param("GRDPNT", [model.clamped_grid])
    mats: dict[str, int] = {}
    for prop in model.properties.values():
        if prop.material.name not in mats:
            mid = len(mats) + 1
            mats[prop.material.name] = mid
            rho = prop.material.rho if mass_model == "material" else 0.0
            mat = prop.material
            bdf.add_mat1(mid, mat.E, mat.G, mat.nu, rho=rho, comment=f" {mat.name}")
    for prop in model.properties.values():
        s = prop.section
        bdf.add_pbar(prop.pid, mats[prop.material.name], A=s.A, i1=s.I1, i2=s.I2, j=s.J,
                     comment=f" {prop.name}: {s.name}")
    for g, x in zip(model.grid_ids, model.xyz_A, strict=True):
        bdf.add_grid(int(g), [float(c) for c in x])
    v = [float(c) for c in model.orientation_A]
    for eid, pid, ga, gb in model.elements:
        bdf.add_cbar(int(eid), int(pid), [int(ga), int(gb)], x=v, g0=None)
    if mass_model == "lumped":
        m, J = model.lumped_grid_masses()
    else:
        m, J = model.point_masses, model.point_inertias
    eid0 = 10 ** int(np.ceil(np.log10(len(model.elements) + 1)) + 1)
    k = 0
    first = model.lumped_first_moments()
    for g, mk, Jk, sk in zip(model.grid_ids, m, J, first, strict=True):
        if mk == 0.0 and not np.any(Jk):
            continue
        k += 1
        X = sk / mk if np.any(sk) else np.zeros(3)  # a first moment: the CONM2 at its centre of mass, offset X
        Jk = Jk - mk * (float(X @ X) * np.eye(3) - np.outer(X, X))  # and its inertia about that point
        # CONM2 stores the inertia matrix as [[I11, -I21, -I31], [-I21, I22, -I32], [-I31, -I32, I33]]
        inertia = [Jk[0, 0], -Jk[1, 0], Jk[1, 1], -Jk[2, 0], -Jk[2, 1], Jk[2, 2]]
        bdf.add_conm2(eid0 + k, int(g), float(mk), cid=0, X=[float(c) for c in X], I=[float(c) for c in inertia])
    bdf.add_spc1(1, "123456", [model.clamped_grid])
    bdf.add_eigrl(10, nd=n_modes, norm="MASS")
    path = Path(path)
    bdf.write_bdf(str(path), size=16, is_double=False, enddata=True)
    return path


def read_bdf_model(path: str | Path) -> FEModel:
    """Rebuild an FEModel from a deck written by :func:`write_bdf` (GRID, CBAR, PBAR, MAT1, CONM2, SPC1).

    Beam densities in MAT1 are lumped like this module's elements; CONM2 become point masses. Used to
    check that the deck holds the model (same matrices, same modes).
    """
    from pyNastran.bdf.bdf import read_bdf

    bdf = read_bdf(str(path), debug=None, xref=True)
    ids = np.array(sorted(bdf.nodes), dtype=np.int64)
    xyz = np.array([bdf.nodes[int(g)].get_position() for g in ids])
    props: dict[int, BeamProperty] = {}
    for pid, p in bdf.properties.items():
        mat = p.mid_ref
        props[pid] = BeamProperty(pid, p.comment.strip(), Section(str(pid), p.A, p.i1, p.i2, p.j),
                                  Material(str(mat.mid), mat.e, mat.g, mat.rho, mat.nu))
    elems, vs = [], []
    for eid, e in sorted(bdf.elements.items()):
        elems.append((eid, e.pid, e.nodes[0], e.nodes[1]))
        vs.append(np.asarray(e.x, float))
    v = vs[0]
    if not all(np.allclose(vv, v) for vv in vs):
        raise ValueError("read_bdf_model expects one orientation vector for all CBARs")
    row = {int(g): i for i, g in enumerate(ids)}
    pm = np.zeros(len(ids))
    pJ = np.zeros((len(ids), 3, 3))
    ps = np.zeros((len(ids), 3))
    for mass in bdf.masses.values():
        i = row[mass.nid]
        X = np.asarray(mass.X, float)  # write_bdf's CONM2: CID 0, X the offset of the centre of mass (basic)
        pm[i] += mass.mass
        ps[i] += mass.mass * X
        pJ[i] += np.array(mass.Inertia()) + mass.mass * (X @ X * np.eye(3) - np.outer(X, X))
    spc = next(iter(bdf.spcs.values()))[0]
    return FEModel(ids, xyz, np.array(elems, dtype=np.int64), props, pm, pJ, int(spc.nodes[0]), v,
                   point_first_moments=ps if np.any(ps) else None)
