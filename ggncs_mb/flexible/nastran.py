"""NASTRAN normal-modes import: BDF + OP2 (SOL 103) -> :class:`ModeSet`, OP4 Craig-Bampton matrices, mode tables.

What is read
------------
- The BDF (pyNastran ``BDF``): grids (positions resolved to the basic system through their CP coordinate
  systems, displacement systems CD), and the mass cards, lumped to the grids (see *Mass lumping* below).
- The OP2 (pyNastran ``OP2``): the real eigenvector table (OUGV1/BOUGV1/OPHIG, float32 in the file), its
  eigenvalues ``eigns`` (omega^2, rad^2/s^2) and, when present, the LAMA eigenvalue table (generalized
  masses). SPOINTs/EPOINTs in the eigenvector table (q-set, extra points) are dropped.
- The OP4 (pyNastran ``read_op4``): KAA, MAA and MUG1 of a Craig-Bampton external superelement.

Everything returned is SI (m, kg, s, N, rad). The NASTRAN unit system is named with ``units``
or, when not named, taken from the deck's PARAM,UNITSYS (MN-MM, N-MM, N-M, LBF-IN, LBF-FT; both given and
different is an error) (:data:`UNIT_SYSTEMS`): "m-kg-s", "mm-kg-s" (force unit kg mm/s^2 = 1 mN), "mm-t-s" (force N),
"in-lbf-s" (mass unit lbf s^2/in = 175.127 kg), "ft-slug-s".

Mode shapes and generalized masses
----------------------------------
The translations of a NASTRAN eigenvector are in model length units per unit modal coordinate and the
rotations in rad; the modal coordinate itself is kept, so the SI shapes are ``T * L`` (m) and ``R`` (rad)
and the SI generalized masses are ``m_gen * M * L^2`` (kg m^2 per unit modal coordinate squared, M and L
the mass and length units). A mass-normalised NASTRAN run in mm-kg-s therefore gives generalized
masses of 1e-6 kg m^2.

The OP2 shapes are float32 and NASTRAN's mass matrix need not be the lumped one built here, so the shapes are
re-orthogonalised in double precision against *this* lumped mass matrix M (symmetric Lowdin
orthogonalisation of the normalised modal mass matrix C: Phi' = Phi D^-1/2 C^-1/2, the M-orthonormal set
closest to the normalised OP2 shapes, so no mode is favoured as in Gram-Schmidt), then scaled so that
``shapes^T M shapes = diag(generalized_masses)`` holds exactly.
The generalized masses are NASTRAN's: from LAMA when the OP2 has it, otherwise from the normalisation
named on the EIGRL/EIGR card of the subcase (NORM=MASS: 1 in model units); for NORM=MAX without LAMA
they are those of the lumped mass matrix. ``ModeSet.extra`` records which, the orthogonality error
(largest off-diagonal of the normalised modal mass matrix) before and after, and the generalized
masses the lumped matrix gives for the OP2 shapes (``lumped_generalized_masses``): their ratio to
NASTRAN's is the size of the mass-lumping difference seen by each mode.

Mass lumping
------------
NASTRAN's default is PARAM,COUPMASS,-1, a *lumped* mass matrix: CBAR/CROD/CONROD/CTUBE put half of the
element mass (with NSM) on each end grid as translational mass; CBEAM does the same and adds the torsional
mass moment of inertia rho (I1 + I2) L / 2 (+ NSI L / 2) about the beam axis at each end; shells and solids
put translational masses on their grids; CONM2 enters with its full 6x6 matrix at its grid, including the
offset coupling terms m [r x]. The shared runs show one version difference: the Simcenter 2022.1 run
``satk_bar`` also carries the CBAR *bending* rotary inertia rho I L / 2 per end (its RBMASSS and its
generalized masses need it), the Simcenter 2019.2 ``beam_modes`` and MSC 2005 ``solid_shell_bar`` runs do
not (their grid-point weight and generalized masses match without it). PARAM,COUPMASS,1 replaces the
element lumped matrices by coupled (consistent) ones, with translation-rotation and grid-to-grid terms.

The ModeSet holds a mass, a first moment s (the translation-rotation coupling -[s x]) and a 3x3 rotational
inertia per grid (the 6x6 [[m I, -[s x]], [[s x], J]]), so this importer builds:

- line elements (CBAR, CROD, CONROD, CTUBE, CBEAM): half the element mass to each end (offsets ignored);
  CBEAM also its torsional inertia as above; with ``bar_rotary_inertia=True`` CBAR and CBEAM also the
  bending rotary inertia rho L / 2 (I1 z z^T + I2 y y^T) about the element axes (default False);
- shells (CQUAD4, CTRIA3, CQUAD8, CTRIA6, CSHEAR, ...) and solids (CHEXA, CPENTA, CTETRA, CPYRAM):
  equal shares of the element mass to the element's grids (this reproduced NASTRAN's lumped mass for the
  rectangular CQUAD4, the CTRIA3, PCOMP shells and the regular CHEXA/CPENTA/CTETRA of the shared models;
  for distorted elements and mid-side grids NASTRAN's shares differ and this is not verified);
- CONM2: its mass at the grid, its first moment m r (r the offset from the grid, basic) and its inertia
  (CID or basic axes, rotated to basic) brought to the grid with the parallel-axis theorem: NASTRAN's
  CONM2 6x6 matrix exactly, so the mass properties (mass, centre of mass, inertia) are the deck's;
- CONM1: the mean of its translational diagonal as mass, the antisymmetric part of its translation-rotation
  block as first moment (-[s x]), its rotational 3x3 block as inertia (rotated from CID to basic); a
  non-isotropic translational block or a symmetric part of the coupling block cannot be held and is noted;
- PARAM,WTMASS multiplies all of it (as in NASTRAN). Scalar masses (CMASSi, PMASS), NSM bulk cards and
  DMIG M2GG are not lumped: they are listed in ``extra['ignored_mass_cards']`` and warned about.

Effect on the generalized masses (``extra['lumped_generalized_masses']`` against NASTRAN's): where the two
lumpings agree the float32 OP2 shapes are M-orthogonal to ~1e-7 and the generalized masses agree to ~1e-7
(beam_modes, solid_shell_bar, plate_py, extse04c). A missing rotational term lowers the generalized
masses of the modes that rotate the grids by that share of their kinetic energy: 4.9e-5 for the bending
modes of satk_bar without ``bar_rotary_inertia``; the same term wrongly added to beam_modes raises them by
0.8 % (first bending pair) to 7.5 % (fourth pair, mode 9). The frequencies are NASTRAN's either way; the importer keeps
NASTRAN's generalized masses and rescales the shapes by sqrt(m_NASTRAN / m_lumped), so the modal
participation factors and effective masses carry the lumping difference. A COUPMASS run (recorded in
``extra['coupmass']`` and warned about) gives larger differences and an off-diagonal modal mass that the
re-orthogonalisation removes by mixing modes; no COUPMASS run was available to measure it.

Frames
------
``positions_A`` are relative to the interface grid; the axes of A are those of the basic system unless
``frame`` names a rectangular coordinate system of the BDF (or gives the 3x3 matrix C_AB with
v_A = C_AB v_basic). Eigenvectors output in displacement systems CD (any rectangular, cylindrical or
spherical CORD1x/CORD2x) are rotated to basic at each grid first; BOUGV1/BOPHIG tables are already basic.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math
import textwrap
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ggncs_mb.flexible.modeset import RIGID_BODY_FREQUENCY_RATIO, ModeSet, ModeSetError

FloatArray = NDArray[np.float64]

__all__ = [
    "UNIT_SYSTEMS",
    "CraigBamptonMatrices",
    "LumpedMasses",
    "ModeChecks",
    "ModeRow",
    "ModeTable",
    "NastranImportError",
    "UnitSystem",
    "craig_bampton_appendage_problem",
    "deck_unit_system",
    "format_mode_table",
    "lumped_grid_masses",
    "mode_table",
    "modes_from_models",
    "read_bdf_model",
    "read_nastran_modes",
    "read_op2_results",
    "read_op4_craig_bampton",
    "unit_system",
]


class NastranImportError(ValueError):
    """A NASTRAN file that cannot be imported: unreadable, truncated, incomplete or inconsistent."""


# --------------------------------------------------------------------------------------------------------------
# units
# --------------------------------------------------------------------------------------------------------------

_LBF_N = 4.4482216152605  # N per lbf (exact by definition of the pound-force)
_INCH_M = 0.0254
_FOOT_M = 0.3048


@dataclass(frozen=True)
class UnitSystem:
    """A consistent NASTRAN unit system (time always in s): SI size of its length and mass units."""

    name: str
    length_m: float  # m per model length unit
    mass_kg: float  # kg per model mass unit
    description: str

    @property
    def force_n(self) -> float:
        """N per model force unit (mass unit x length unit / s^2)."""
        return self.mass_kg * self.length_m

    @property
    def inertia_kgm2(self) -> float:
        """kg m^2 per model mass moment of inertia unit."""
        return self.mass_kg * self.length_m**2


UNIT_SYSTEMS: dict[str, UnitSystem] = {
    "m-kg-s": UnitSystem("m-kg-s", 1.0, 1.0, "SI: m, kg, s, N"),
    "mm-kg-s": UnitSystem("mm-kg-s", 1e-3, 1.0, "mm, kg, s; force kg mm/s^2 = 1 mN (PARAM,UNITSYS,MN-MM)"),
    "mm-t-s": UnitSystem("mm-t-s", 1e-3, 1e3, "mm, tonne, s; force N, stress MPa"),
    "in-lbf-s": UnitSystem("in-lbf-s", _INCH_M, _LBF_N / _INCH_M, "in, lbf s^2/in (= 175.127 kg), s, lbf"),
    "ft-slug-s": UnitSystem("ft-slug-s", _FOOT_M, _LBF_N / _FOOT_M, "ft, slug (= 14.5939 kg), s, lbf"),
}
_UNIT_ALIASES = {"si": "m-kg-s", "n-m": "m-kg-s", "mn-mm": "mm-kg-s", "n-mm": "mm-t-s", "lbf-in": "in-lbf-s",
                 "in-lbf-sec": "in-lbf-s", "lbf-ft": "ft-slug-s", "ft-lbf-s": "ft-slug-s"}
# PARAM,UNITSYS values (NX Nastran) and the unit system they imply
_UNITSYS = {"MN-MM": "mm-kg-s", "N-MM": "mm-t-s", "N-M": "m-kg-s", "LBF-IN": "in-lbf-s", "LBF-FT": "ft-slug-s"}


def unit_system(units: str | UnitSystem) -> UnitSystem:
    """The :class:`UnitSystem` named ``units`` (see :data:`UNIT_SYSTEMS`; case-insensitive)."""
    if isinstance(units, UnitSystem):
        return units
    key = str(units).strip().lower()
    key = _UNIT_ALIASES.get(key, key)
    if key not in UNIT_SYSTEMS:
        raise NastranImportError(f"unknown NASTRAN unit system {units!r}; known: {', '.join(UNIT_SYSTEMS)}")
    return UNIT_SYSTEMS[key]


# --------------------------------------------------------------------------------------------------------------
# file reading (pyNastran), with errors that name the file
# --------------------------------------------------------------------------------------------------------------

def _quiet_log() -> Any:
    from cpylog import SimpleLogger

    return SimpleLogger(level="error")


def read_bdf_model(bdf_path: str | Path) -> Any:
    """Read and cross-reference a BDF with pyNastran; errors as :class:`NastranImportError` naming the file."""
    from pyNastran.bdf.bdf import BDF

    path = Path(bdf_path)
    if not path.is_file():
        raise NastranImportError(f"{path}: BDF file not found")
    try:
        text = path.read_text(errors="replace")
    except OSError as exc:
        raise NastranImportError(f"{path}: cannot read the BDF ({exc})") from None
    punch = "BEGIN BULK" not in text.upper() and "CEND" not in text.upper()
    model = BDF(debug=None, log=_quiet_log())
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            model.read_bdf(str(path), xref=True, punch=punch, encoding="latin-1")
    except Exception as exc:
        raise NastranImportError(f"{path}: cannot read the BDF: {type(exc).__name__}: {_first_line(exc)}") from None
    if not model.nodes:
        raise NastranImportError(f"{path}: the BDF has no GRID cards")
    return model


def read_op2_results(op2_path: str | Path) -> Any:
    """Read an OP2 with pyNastran (eigenvectors, LAMA, grid geometry, matrices); errors name file and table."""
    from pyNastran.op2.op2 import OP2

    path = Path(op2_path)
    if not path.is_file():
        raise NastranImportError(f"{path}: OP2 file not found")
    op2 = OP2(debug=None, log=_quiet_log())
    try:
        op2.include_exclude_results(include_results=["eigenvectors", "bgpdt", "eqexin"])
        with contextlib.redirect_stdout(io.StringIO()):
            op2.read_op2(str(path), build_dataframe=False, skip_undefined_matrices=True)
    except Exception as exc:
        table = getattr(op2, "table_name", None)
        if isinstance(table, bytes):
            table = table.decode("latin-1", "replace").strip()
        where = f" while reading table {table}" if table else ""
        if isinstance(exc, OSError):
            kind = "not a readable OP2"
        elif type(exc).__name__ == "FatalError":
            kind = "has a NASTRAN fatal-error marker or a layout pyNastran cannot decode"
        else:
            kind = "truncated or corrupt"
        raise NastranImportError(f"{path}: {kind}{where}: {type(exc).__name__}: {_first_line(exc)}") from None
    return op2


def _first_line(exc: BaseException) -> str:
    """The first line of an exception message, plus the first line naming a card when pyNastran gives one."""
    lines = [x.strip() for x in str(exc).strip().splitlines() if x.strip()]
    if not lines:
        return ""
    detail = next((x for x in lines[1:] if "required by" in x or "card=" in x or "not found" in x), "")
    return (lines[0][:300] + (f" {detail[:300]}" if detail else "")).strip()


# --------------------------------------------------------------------------------------------------------------
# coordinate systems
# --------------------------------------------------------------------------------------------------------------

def _coord_axes_at(coord: Any, xyz_basic: FloatArray) -> FloatArray:
    """The 3x3 matrix whose columns are the local unit vectors of ``coord`` at the basic point ``xyz_basic``.

    Rectangular: the i, j, k axes. Cylindrical (r, theta, z) and spherical (r, theta, phi, theta from the
    k axis): the directions of increasing coordinates at the point, as NASTRAN uses them for displacement
    coordinate systems and CONM1/CONM2 CID. A vector with local components ``v`` is ``axes @ v`` in basic.
    """
    if int(coord.cid) == 0:
        return np.eye(3)
    beta = np.vstack([coord.i, coord.j, coord.k]).astype(float)  # rows: local axes in basic
    kind = coord.type[-1]
    if kind == "R":
        return beta.T
    p = beta @ (np.asarray(xyz_basic, float) - np.asarray(coord.origin, float))
    theta = math.atan2(p[1], p[0])
    ct, st = math.cos(theta), math.sin(theta)
    if kind == "C":
        local = np.array([[ct, -st, 0.0], [st, ct, 0.0], [0.0, 0.0, 1.0]])
    elif kind == "S":
        rho = math.hypot(p[0], p[1])
        polar = math.atan2(rho, p[2])
        cp, sp = math.cos(polar), math.sin(polar)
        local = np.array([[sp * ct, cp * ct, -st], [sp * st, cp * st, ct], [cp, -sp, 0.0]])
    else:  # pragma: no cover - pyNastran only has R, C, S
        raise NastranImportError(f"coordinate system {coord.cid}: unsupported type {coord.type}")
    return beta.T @ local


def _frame_matrix(model: Any, frame: int | Sequence[Sequence[float]] | NDArray[np.float64] | None,
                  bdf_label: str) -> FloatArray:
    """C_AB (v_A = C_AB v_basic) from ``frame``: None (basic axes), a rectangular CID, or a 3x3 matrix."""
    if frame is None:
        return np.eye(3)
    if isinstance(frame, int | np.integer):
        if int(frame) == 0:
            return np.eye(3)
        if int(frame) not in model.coords:
            raise NastranImportError(f"{bdf_label}: frame coordinate system {frame} is not in the BDF (CORDxx)")
        coord = model.coords[int(frame)]
        if coord.type[-1] != "R":
            raise NastranImportError(f"{bdf_label}: frame coordinate system {frame} is {coord.type}, "
                                     "not rectangular")
        return np.vstack([coord.i, coord.j, coord.k]).astype(float)
    C = np.asarray(frame, dtype=float)
    if C.shape != (3, 3) or not np.allclose(C @ C.T, np.eye(3), atol=1e-9) or np.linalg.det(C) < 0:
        raise NastranImportError("frame must be a coordinate system id or a proper 3x3 rotation matrix C_AB")
    return C


# --------------------------------------------------------------------------------------------------------------
# mass lumping
# --------------------------------------------------------------------------------------------------------------

_MASSLESS = {
    "CELAS1", "CELAS2", "CELAS3", "CELAS4", "CDAMP1", "CDAMP2", "CDAMP3", "CDAMP4", "CDAMP5", "CBUSH",
    "CBUSH1D", "CBUSH2D", "CVISC", "CGAP", "CFAST", "CWELD", "GENEL", "PLOTEL", "CRAC2D", "CRAC3D",
}
_LINE = {"CBAR", "CROD", "CONROD", "CTUBE", "CBEAM", "CBEND"}


@dataclass(frozen=True)
class LumpedMasses:
    """Grid masses, first moments and rotational inertias lumped from the BDF, in model units (after WTMASS),
    basic axes.

    ``masses`` (N,), ``first_moments`` (N, 3) (s = m r of the masses mounted off their grid) and ``inertias``
    (N, 3, 3) follow ``grid_ids``; ``inertias`` are about the grids. ``ignored`` lists the mass cards that
    were not lumped; ``notes`` describe approximations made.
    """

    grid_ids: NDArray[np.int64]
    masses: FloatArray
    inertias: FloatArray
    wtmass: float
    ignored: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    first_moments: FloatArray | None = None  # (N, 3); None: zeros


def _beam_torsional_inertia_per_length(prop: Any) -> float:
    """rho (I1 + I2) + NSI of a PBEAM/PBEAML (model units: mass length per length), station average."""
    rho = float(prop.Rho())
    if prop.type == "PBEAM":
        i12 = 0.5 * (float(prop.i1[0]) + float(prop.i2[0]) + float(prop.i1[-1]) + float(prop.i2[-1]))
        nsi = 0.5 * (float(prop.nsia or 0.0) + float(prop.nsib if prop.nsib is not None else prop.nsia or 0.0))
        return rho * i12 + nsi
    if prop.type == "PBEAML":
        return rho * (float(prop.I11()) + float(prop.I22()))
    return 0.0


def _line_end_inertia(model: Any, elem: Any, nids: list[int], bar_rotary_inertia: bool,
                      bdf_label: str) -> FloatArray | None:
    """Rotational inertia (model units, basic axes) that a CBEAM/CBAR puts on *each* of its end grids.

    CBEAM: torsion rho (I1 + I2) L / 2 (+ NSI L / 2) about the axis. With ``bar_rotary_inertia`` CBAR and
    CBEAM also get the bending rotary inertia rho L / 2 (I1 z z^T + I2 y y^T) about the element y, z axes.
    """
    if elem.type not in ("CBEAM", "CBAR") or not hasattr(elem, "pid_ref"):
        return None
    prop = elem.pid_ref
    p1 = model.nodes[nids[0]].get_position()
    p2 = model.nodes[nids[1]].get_position()
    length = float(np.linalg.norm(p2 - p1))
    if length <= 0:
        return None
    e = (p2 - p1) / length
    inertia = np.zeros((3, 3))
    if elem.type == "CBEAM":
        inertia += 0.5 * _beam_torsional_inertia_per_length(prop) * length * np.outer(e, e)
    if bar_rotary_inertia:
        rho = float(prop.Rho())
        i1, i2 = float(prop.I11()), float(prop.I22())
        if rho and (i1 or i2):
            failed, axes = elem.get_axes(model)
            if failed:
                raise NastranImportError(f"{bdf_label}: {elem.type} {elem.eid}: cannot build its element axes")
            _, _, yhat, zhat, _, _ = axes
            inertia += 0.5 * rho * length * (i1 * np.outer(zhat, zhat) + i2 * np.outer(yhat, yhat))
    return inertia if np.any(inertia) else None


def lumped_grid_masses(model: Any, grid_ids: Sequence[int] | NDArray[np.int64], bdf_label: str = "BDF",
                       bar_rotary_inertia: bool = False) -> LumpedMasses:
    """Lump the BDF's mass onto ``grid_ids`` (model units, basic axes); see the module docstring.

    ``bar_rotary_inertia`` adds the bending rotary inertia of CBAR/CBEAM (rho I L / 2 per end), which the
    lumped mass matrix of the Simcenter 2022 ``satk_bar`` run contains but that of ``beam_modes`` does not.
    Every mass-carrying grid must be in ``grid_ids``; otherwise a :class:`NastranImportError` names it.
    """
    ids = np.asarray(grid_ids, dtype=np.int64)
    index = {int(g): k for k, g in enumerate(ids)}
    n = len(ids)
    masses = np.zeros(n)
    inertias = np.zeros((n, 3, 3))
    first_moments = np.zeros((n, 3))
    ignored: list[str] = []
    notes: list[str] = []
    missing: dict[int, str] = {}

    def add(nid: int, m: float, inertia: FloatArray | None, card: str, first: FloatArray | None = None) -> None:
        k = index.get(int(nid))
        if k is None:
            if m != 0.0 or (inertia is not None and np.any(inertia)) or (first is not None and np.any(first)):
                missing.setdefault(int(nid), card)
            return
        masses[k] += m
        if inertia is not None:
            inertias[k] += inertia
        if first is not None:
            first_moments[k] += first

    for eid, elem in sorted(model.elements.items()):
        etype = elem.type
        if etype in _MASSLESS:
            continue
        card = f"{etype} {eid}"
        try:
            m = float(elem.Mass())
        except AttributeError:
            ignored.append(f"{card} (no mass method in pyNastran)")
            continue
        except Exception as exc:
            raise NastranImportError(f"{bdf_label}: cannot compute the mass of {card}: {_first_line(exc)}") from None
        if not math.isfinite(m) or m < 0:
            raise NastranImportError(f"{bdf_label}: {card} has mass {m}")
        nids = [int(x) for x in elem.node_ids if x is not None]
        if not nids:
            continue
        if etype in _LINE:
            nids = nids[:2]
            end_inertia = _line_end_inertia(model, elem, nids, bar_rotary_inertia, bdf_label)
            for nid in nids:
                add(nid, 0.5 * m, end_inertia, card)
        else:
            share = m / len(nids)
            for nid in nids:
                add(nid, share, None, card)

    for eid, mass_card in sorted(model.masses.items()):
        card = f"{mass_card.type} {eid}"
        if mass_card.type == "CONM2":
            nid = int(mass_card.Nid())
            m = float(mass_card.mass)
            x_grid = model.nodes[nid].get_position()
            cid = int(mass_card.Cid())
            I_cid = _inertia_matrix(mass_card.I)
            if cid == -1:
                r = np.asarray(mass_card.X, float) - x_grid
                R = np.eye(3)
            else:
                R = _coord_axes_at(model.coords[cid], x_grid) if cid else np.eye(3)
                r = R @ np.asarray(mass_card.X, float)
            I_grid = R @ I_cid @ R.T + m * (float(r @ r) * np.eye(3) - np.outer(r, r))
            add(nid, m, I_grid, card, m * r)
        elif mass_card.type == "CONM1":
            nid = int(mass_card.Nid())
            M6 = np.asarray(mass_card.mass_matrix, float)  # pyNastran keeps the card's lower triangle
            if not np.any(np.triu(M6, 1)):
                M6 = M6 + np.tril(M6, -1).T
            elif not np.any(np.tril(M6, -1)):
                M6 = M6 + np.triu(M6, 1).T
            cid = int(mass_card.Cid())
            R = _coord_axes_at(model.coords[cid], model.nodes[nid].get_position()) if cid else np.eye(3)
            m = float(np.trace(M6[:3, :3])) / 3.0
            coupling = R @ M6[:3, 3:] @ R.T  # translation rows, rotation columns, basic: -[s x] for a point mass
            skew_part = 0.5 * (coupling - coupling.T)
            s_basic = -np.array([skew_part[2, 1], skew_part[0, 2], skew_part[1, 0]])
            if not np.allclose(M6[:3, :3], m * np.eye(3)) or np.any(coupling + coupling.T):
                notes.append(f"{card}: 6x6 mass not of a rigid body's form (translational block not m I or a symmetric "
                             f"part in the coupling block); kept as mass {m:g}, first moment "
                             f"{np.round(s_basic, 9).tolist()} and rotational block")
            add(nid, m, R @ M6[3:, 3:] @ R.T, card, s_basic)
        else:
            ignored.append(card)

    for name in ("nsms", "nsmadds"):
        for sid, cards in getattr(model, name, {}).items():
            ignored.append(f"{len(cards)} NSM card(s) in set {sid}")
    ignored.extend(f"{key} (DMIG mass in case control)" for key in _case_control_mass_matrices(model))

    if missing:
        first = ", ".join(f"{g} ({c})" for g, c in list(missing.items())[:5])
        raise NastranImportError(f"{bdf_label}: mass on grids that the eigenvector table does not have: {first}"
                                 f"{' ...' if len(missing) > 5 else ''} ({len(missing)} grids)")
    wtmass = float(getattr(model, "wtmass", 1.0) or 1.0)
    return LumpedMasses(ids, masses * wtmass, inertias * wtmass, wtmass, ignored, notes, first_moments * wtmass)


def _case_control_mass_matrices(model: Any) -> list[str]:
    """M2GG/M2PP requests (DMIG mass added by NASTRAN) in the case control deck, as 'M2GG=name'."""
    found: list[str] = []
    cc = getattr(model, "case_control_deck", None)
    if cc is None:
        return found
    for subcase in cc.subcases.values():
        for key in ("M2GG", "M2PP"):
            if subcase.has_parameter(key)[0]:
                entry = f"{key}={subcase.get_parameter(key)[0]}"
                if entry not in found:
                    found.append(entry)
    return found


def _inertia_matrix(I6: Sequence[float]) -> FloatArray:
    """The 3x3 inertia tensor from CONM2 I11, I21, I22, I31, I32, I33 (NASTRAN: products enter negated)."""
    i11, i21, i22, i31, i32, i33 = (float(v) for v in I6)
    return np.array([[i11, -i21, -i31], [-i21, i22, -i32], [-i31, -i32, i33]])


# --------------------------------------------------------------------------------------------------------------
# modal algebra
# --------------------------------------------------------------------------------------------------------------

def _grid_mass_6x6(masses: FloatArray, inertias: FloatArray, first_moments: FloatArray | None = None) -> FloatArray:
    """(N, 6, 6) lumped grid masses [[m I, -[s x]], [[s x], J]] (as ModeSet.grid_mass_matrices)."""
    n = len(masses)
    M6 = np.zeros((n, 6, 6))
    M6[:, :3, :3] = np.asarray(masses)[:, None, None] * np.eye(3)
    M6[:, 3:, 3:] = inertias
    if first_moments is not None:
        s = np.asarray(first_moments)
        S = np.zeros((n, 3, 3))
        S[:, 0, 1], S[:, 0, 2], S[:, 1, 2] = -s[:, 2], s[:, 1], -s[:, 0]
        S[:, 1, 0], S[:, 2, 0], S[:, 2, 1] = s[:, 2], -s[:, 1], s[:, 0]
        M6[:, :3, 3:] = -S
        M6[:, 3:, :3] = S
    return M6


def _modal_mass(shapes: FloatArray, M6: FloatArray) -> FloatArray:
    """Phi^T M Phi for shapes (n_modes, N, 6) and the lumped 6x6 grid masses (N, 6, 6)."""
    return np.einsum("ika,kab,jkb->ij", shapes, M6, shapes)


def _orthogonality_error(G: FloatArray) -> float:
    """Largest off-diagonal of the normalised modal mass matrix D^-1/2 G D^-1/2 (0 for exactly M-orthogonal)."""
    if len(G) < 2:
        return 0.0
    d = np.sqrt(np.diag(G))
    C = G / np.outer(d, d)
    return float(np.max(np.abs(C - np.diag(np.diag(C)))))


def _lowdin(shapes: FloatArray, G: FloatArray, target: FloatArray) -> FloatArray:
    """Shapes made exactly M-orthogonal with shapes'^T M shapes' = diag(target) (symmetric Lowdin)."""
    d = np.sqrt(np.diag(G))
    C = G / np.outer(d, d)
    w, V = np.linalg.eigh(0.5 * (C + C.T))
    if np.min(w) <= 1e-8:
        raise ValueError(f"modal mass matrix is singular (smallest eigenvalue {np.min(w):.3g})")
    C_inv_half = (V / np.sqrt(w)) @ V.T
    T = (C_inv_half / d[:, None]) * np.sqrt(target)[None, :]
    return np.einsum("ikc,ij->jkc", shapes, T)


def _rigid_body_vectors(positions: FloatArray) -> FloatArray:
    """D (N, 6, 6): grid motion (T, R) per unit rigid translation/rotation about the origin of ``positions``."""
    n = len(positions)
    D = np.zeros((n, 6, 6))
    D[:, :3, :3] = np.eye(3)
    D[:, 3:, 3:] = np.eye(3)
    x, y, z = positions[:, 0], positions[:, 1], positions[:, 2]
    # u = theta x r  ->  columns for theta_x, theta_y, theta_z
    D[:, 0, 4], D[:, 0, 5] = z, -y
    D[:, 1, 3], D[:, 1, 5] = -z, x
    D[:, 2, 3], D[:, 2, 4] = y, -x
    return D


def _participation(shapes: FloatArray, M6: FloatArray, positions: FloatArray) -> FloatArray:
    """Modal participation factors L = Phi^T M D (n_modes, 6) about the origin of ``positions``."""
    D = _rigid_body_vectors(positions)
    return np.einsum("ika,kab,kbj->ij", shapes, M6, D)


# --------------------------------------------------------------------------------------------------------------
# BDF + OP2 -> ModeSet
# --------------------------------------------------------------------------------------------------------------

def read_nastran_modes(bdf_path: str | Path, op2_path: str | Path, units: str | UnitSystem | None = None,
                       interface_grid: int | None = None, boundary: str = "auto", name: str | None = None, *,
                       frame: int | Sequence[Sequence[float]] | NDArray[np.float64] | None = None,
                       subcase: int | None = None, count: int | None = None,
                       band_hz: tuple[float, float] | None = None, damping: float | Sequence[float] = 0.0,
                       generalized_mass: str = "nastran", max_orthogonality_error: float = 0.05,
                       max_generalized_mass_error: float = 0.05, bar_rotary_inertia: bool = False) -> ModeSet:
    """Import the normal modes of a NASTRAN SOL 103 run (BDF + OP2) as an SI :class:`ModeSet`.

    Parameters
    ----------
    bdf_path, op2_path:
        The input deck (with its INCLUDEs) and the OP2 of the run.
    units:
        The NASTRAN unit system of the deck, e.g. "mm-kg-s" (see :data:`UNIT_SYSTEMS`); default: the one
        the deck's PARAM,UNITSYS names (an error if it has none). A PARAM,UNITSYS that contradicts it is an
        error (:func:`deck_unit_system`).
    interface_grid:
        The grid the appendage attaches by; default: the one grid that SPC/SPC1 cards clamp in all six
        DOF and that does not move in the modes (an error if there is none or several).
    boundary:
        "cantilevered", "free" or "auto" (cantilevered if the interface grid is fixed in every mode).
    name:
        The ModeSet name (default: the BDF file stem).
    frame:
        Axes of the appendage frame A: None for basic, a rectangular coordinate system id of the BDF,
        or the 3x3 rotation matrix C_AB (v_A = C_AB v_basic). The origin is always the interface grid.
    subcase:
        The eigenvector subcase (default: the only one).
    count, band_hz, damping:
        Mode selection (first ``count`` modes / modes within ``band_hz`` in Hz) and modal damping ratios
        (one for all or one per selected mode), applied with :meth:`ModeSet.select` after the
        re-orthogonalisation of all modes of the OP2.
    generalized_mass:
        "nastran" (default): LAMA or the EIGRL normalisation; "lumped": diag(Phi^T M Phi) of the lumped
        mass matrix (keeps NASTRAN's shape amplitudes).
    max_orthogonality_error:
        Largest acceptable off-diagonal of the normalised modal mass matrix of the OP2 shapes with the
        lumped mass matrix; larger means BDF and OP2 do not belong together (or COUPMASS far off).
    max_generalized_mass_error:
        Largest acceptable relative difference between the generalized masses the lumped mass gives the OP2
        shapes and NASTRAN's (LAMA or NORM=MASS): the check that the BDF's mass is the run's.
    bar_rotary_inertia:
        Add the CBAR/CBEAM bending rotary inertia to the lumped mass (see :func:`lumped_grid_masses`).
    """
    bdf_label = str(bdf_path)
    op2_label = str(op2_path)
    model = read_bdf_model(bdf_path)
    op2 = read_op2_results(op2_path)
    return modes_from_models(model, op2, units, interface_grid=interface_grid, boundary=boundary,
                             name=name or Path(bdf_path).stem, frame=frame, subcase=subcase, count=count,
                             band_hz=band_hz, damping=damping, generalized_mass=generalized_mass,
                             max_orthogonality_error=max_orthogonality_error,
                             max_generalized_mass_error=max_generalized_mass_error,
                             bar_rotary_inertia=bar_rotary_inertia, bdf_label=bdf_label, op2_label=op2_label)


def _select_eigenvectors(op2: Any, subcase: int | None, op2_label: str) -> tuple[int, Any]:
    vectors = {k: v for k, v in op2.eigenvectors.items() if getattr(v, "data", None) is not None}
    if not vectors:
        others = [t for t in op2.get_table_types() if t.endswith("eigenvectors") and op2.get_result(t)]
        hint = f" (only {', '.join(others)})" if others else ""
        raise NastranImportError(f"{op2_label}: no real eigenvector table (OUGV1/BOUGV1/OPHIG) in the OP2{hint}; "
                                 "was it a SOL 103 run with DISPLACEMENT output?")
    if subcase is None:
        if len(vectors) > 1:
            raise NastranImportError(f"{op2_label}: eigenvectors for several subcases {sorted(vectors)}; "
                                     "name one with subcase=")
        subcase = next(iter(vectors))
    if subcase not in vectors:
        raise NastranImportError(f"{op2_label}: no eigenvectors for subcase {subcase} (have {sorted(vectors)})")
    ev = vectors[subcase]
    if getattr(ev, "is_complex", False) or np.iscomplexobj(ev.data):
        raise NastranImportError(f"{op2_label}: eigenvector table {ev.table_name} is complex, not real modes")
    return int(subcase), ev


def _find_lama(op2: Any, eigns: FloatArray, op2_label: str) -> Any | None:
    """The LAMA table whose eigenvalues are the eigenvector table's (None if the OP2 has none)."""
    tables = list(op2.eigenvalues.values())
    if not tables:
        return None
    n = len(eigns)
    scale = max(float(np.max(np.abs(eigns))), 1e-30)
    for lama in tables:
        lam = np.asarray(getattr(lama, "eigenvalues", []), dtype=float)
        if len(lam) >= n and np.allclose(lam[:n], eigns, rtol=1e-5, atol=1e-6 * scale):
            return lama
    raise NastranImportError(f"{op2_label}: the LAMA eigenvalue table does not match the eigenvector table "
                             f"({len(tables)} LAMA table(s), {n} modes); the OP2 is inconsistent")


def _eigrl_norm(model: Any, subcase: int) -> str | None:
    """NORM of the EIGRL/EIGR used by the subcase (or of the only one): 'MASS', 'MAX', 'POINT' or None."""
    method_id = None
    try:
        cc = model.case_control_deck
        if cc is not None:
            for key in (subcase, 0):  # the subcase, else the global case control
                if key in cc.subcases and cc.subcases[key].has_parameter("METHOD")[0]:
                    method_id = int(cc.subcases[key].get_parameter("METHOD")[0])
                    break
    except Exception:
        method_id = None
    methods = model.methods
    card = methods.get(method_id) if method_id is not None else None
    if card is None and len(methods) == 1:
        card = next(iter(methods.values()))
    if card is None:
        return None
    return str(getattr(card, "norm", None) or "MASS").upper()


def _spc_clamped_grids(model: Any) -> set[int]:
    """Grids that the deck's SPC/SPC1 cards (any set) and GRID PS fields constrain in all six DOF."""
    comps: dict[int, set[str]] = {}
    for cards in model.spcs.values():
        for spc in cards:
            if spc.type == "SPC1":
                for nid in spc.node_ids:
                    comps.setdefault(int(nid), set()).update(str(spc.components))
            elif spc.type == "SPC":
                for nid, c in zip(spc.node_ids, spc.components, strict=False):
                    comps.setdefault(int(nid), set()).update(str(c))
    for nid, node in model.nodes.items():
        if getattr(node, "ps", None):
            comps.setdefault(int(nid), set()).update(str(node.ps))
    return {nid for nid, c in comps.items() if set("123456") <= c}


_UNITS_HINT = "--units on the command line, nastran_units in a scenario, units= in read_nastran_modes"


def deck_unit_system(model: Any, units: str | UnitSystem | None, bdf_label: str = "BDF") -> UnitSystem:
    """The unit system of a deck: ``units`` if given, else the one its PARAM,UNITSYS names.

    A PARAM,UNITSYS that contradicts ``units`` is an error, as is a deck with neither (nothing in a NASTRAN
    deck says its units otherwise); a UNITSYS value this importer does not know is an error without
    ``units`` and a warning with it (it cannot be checked).
    """
    param = model.params.get("UNITSYS")
    unitsys = getattr(param, "values", [None])[0] if param is not None else None
    deck = None
    if isinstance(unitsys, str) and unitsys.strip():
        deck = _UNITSYS.get(unitsys.strip().upper())
        if deck is None:
            known = ", ".join(f"{k} ({v})" for k, v in _UNITSYS.items())
            if units is None:
                raise NastranImportError(f"{bdf_label}: PARAM,UNITSYS,{unitsys} is not a unit system this importer "
                                         f"knows ({known}); name the units ({_UNITS_HINT})")
            warnings.warn(f"{bdf_label}: PARAM,UNITSYS,{unitsys} is unknown here ({known}); using "
                          f"{unit_system(units).name} as given", stacklevel=3)
    if units is None:
        if deck is None:
            raise NastranImportError(f"{bdf_label}: the deck has no PARAM,UNITSYS, so its unit system must be named "
                                     f"({_UNITS_HINT}): one of {', '.join(UNIT_SYSTEMS)}")
        return UNIT_SYSTEMS[deck]
    us = unit_system(units)
    if deck is not None and deck != us.name:
        raise NastranImportError(f"{bdf_label}: PARAM,UNITSYS,{unitsys} means {deck}, but units={us.name!r} was "
                                 "given")
    return us


def modes_from_models(model: Any, op2: Any, units: str | UnitSystem | None = None, *, interface_grid: int | None = None,
                      boundary: str = "auto", name: str = "appendage",
                      frame: int | Sequence[Sequence[float]] | NDArray[np.float64] | None = None,
                      subcase: int | None = None, count: int | None = None,
                      band_hz: tuple[float, float] | None = None, damping: float | Sequence[float] = 0.0,
                      generalized_mass: str = "nastran", max_orthogonality_error: float = 0.05,
                      max_generalized_mass_error: float = 0.05, bar_rotary_inertia: bool = False,
                      bdf_label: str = "BDF", op2_label: str = "OP2") -> ModeSet:
    """:func:`read_nastran_modes` on an already read pyNastran BDF (cross-referenced) and OP2."""
    from pyNastran.bdf.mesh_utils.mass_properties import mass_properties

    us = deck_unit_system(model, units, bdf_label)
    if boundary not in ("auto", "cantilevered", "free"):
        raise NastranImportError(f"boundary must be 'auto', 'cantilevered' or 'free', not {boundary!r}")
    if generalized_mass not in ("nastran", "lumped"):
        raise NastranImportError(f"generalized_mass must be 'nastran' or 'lumped', not {generalized_mass!r}")

    subcase, ev = _select_eigenvectors(op2, subcase, op2_label)
    data = np.asarray(ev.data, dtype=float)
    node_gridtype = np.asarray(ev.node_gridtype)
    nmodes = data.shape[0]
    if data.ndim != 3 or data.shape[2] != 6 or data.shape[1] != len(node_gridtype) or nmodes == 0:
        raise NastranImportError(f"{op2_label}: eigenvector table {ev.table_name} has shape {data.shape}")
    eigns = np.asarray(getattr(ev, "eigns", []), dtype=float)
    if len(eigns) != nmodes:
        raise NastranImportError(f"{op2_label}: eigenvector table {ev.table_name} has {nmodes} modes but "
                                 f"{len(eigns)} eigenvalues (eigns); truncated table?")
    if not (np.all(np.isfinite(data)) and np.all(np.isfinite(eigns))):
        raise NastranImportError(f"{op2_label}: eigenvector table {ev.table_name} holds non-finite values")

    is_grid = node_gridtype[:, 1] == 1
    op2_ids = node_gridtype[is_grid, 0].astype(np.int64)
    shapes_cd = data[:, is_grid, :]
    dropped_points = int(np.count_nonzero(~is_grid))
    unknown = [int(g) for g in op2_ids if int(g) not in model.nodes]
    if unknown:
        raise NastranImportError(f"{op2_label}: eigenvector table {ev.table_name} has grids that {bdf_label} "
                                 f"does not define (GRID cards): {unknown[:8]}{' ...' if len(unknown) > 8 else ''}"
                                 f" ({len(unknown)} of {len(op2_ids)}); BDF and OP2 do not match")
    nodes = [model.nodes[int(g)] for g in op2_ids]
    pos_basic = np.array([nd.get_position() for nd in nodes], dtype=float)
    _check_op2_geometry(op2, op2_ids, pos_basic, bdf_label, op2_label)

    # shapes to basic (OUGV1 is in the displacement systems CD; BOUGV1/BOPHIG already basic)
    shapes_b = shapes_cd.copy()
    table_name = str(ev.table_name)
    cd_systems = sorted({int(nd.Cd()) for nd in nodes} - {0})
    if not table_name.startswith("B") and cd_systems:
        for k, nd in enumerate(nodes):
            cd = int(nd.Cd())
            if cd:
                R = _coord_axes_at(model.coords[cd], pos_basic[k])
                shapes_b[:, k, :3] = shapes_cd[:, k, :3] @ R.T
                shapes_b[:, k, 3:] = shapes_cd[:, k, 3:] @ R.T

    lumped = lumped_grid_masses(model, op2_ids, bdf_label=bdf_label, bar_rotary_inertia=bar_rotary_inertia)
    for message in lumped.ignored:
        warnings.warn(f"{bdf_label}: mass not lumped: {message}", stacklevel=2)

    # interface and boundary
    fixed = np.all(shapes_cd == 0.0, axis=(0, 2))
    fixed_ids = [int(g) for g in op2_ids[fixed]]
    if interface_grid is None:
        candidates = sorted(set(fixed_ids) & _spc_clamped_grids(model))
        if len(candidates) != 1:
            what = f"several clamped grids {candidates[:8]}" if candidates else "no clamped grid"
            raise NastranImportError(f"{bdf_label}: {what}; name the interface grid (--interface-grid on the "
                                     "command line, interface_grid in a scenario or in read_nastran_modes)")
        interface_grid = candidates[0]
    interface_grid = int(interface_grid)
    where = np.nonzero(op2_ids == interface_grid)[0]
    if len(where) == 0:
        raise NastranImportError(f"{op2_label}: interface grid {interface_grid} is not in eigenvector table "
                                 f"{ev.table_name}")
    i_if = int(where[0])
    if_fixed = bool(fixed[i_if])
    if boundary == "auto":
        boundary = "cantilevered" if if_fixed else "free"
    elif boundary == "cantilevered" and not if_fixed:
        raise NastranImportError(f"{op2_label}: boundary='cantilevered' but interface grid {interface_grid} "
                                 "moves in the modes")
    elif boundary == "free" and if_fixed:
        raise NastranImportError(f"{op2_label}: boundary='free' but interface grid {interface_grid} is fixed in "
                                 "every mode (cantilevered modes)")

    # to SI and the appendage frame A
    C = _frame_matrix(model, frame, bdf_label)
    L = us.length_m
    positions_A = (pos_basic - pos_basic[i_if]) @ C.T * L
    shapes = np.empty_like(shapes_b)
    shapes[:, :, :3] = shapes_b[:, :, :3] @ C.T * L
    shapes[:, :, 3:] = shapes_b[:, :, 3:] @ C.T
    grid_masses = lumped.masses * us.mass_kg
    grid_inertias = np.einsum("ab,kbc,dc->kad", C, lumped.inertias, C) * us.inertia_kgm2
    grid_inertias = 0.5 * (grid_inertias + np.transpose(grid_inertias, (0, 2, 1)))
    grid_first_moments = lumped.first_moments @ C.T * (us.mass_kg * L)
    M6 = _grid_mass_6x6(grid_masses, grid_inertias, grid_first_moments)

    # generalized masses and re-orthogonalisation in double precision
    G = _modal_mass(shapes, M6)
    g_lumped = np.diag(G).copy()
    if np.any(g_lumped <= 0):
        bad = [int(m) for m in np.asarray(ev.modes)[g_lumped <= 0]]
        raise NastranImportError(f"{bdf_label} + {op2_label}: modes {bad} have no kinetic energy with the BDF's "
                                 "lumped mass (massless grids only); BDF and OP2 do not match")
    err_before = _orthogonality_error(G)
    if err_before > max_orthogonality_error:
        raise NastranImportError(f"{bdf_label} + {op2_label}: the OP2 shapes are not mass-orthogonal with the BDF's "
                                 f"lumped mass (off-diagonal {err_before:.3g} > {max_orthogonality_error}); "
                                 "the BDF and OP2 do not belong together, or the OP2 table is corrupt")
    lama = _find_lama(op2, eigns, op2_label)
    norm = _eigrl_norm(model, subcase)
    gm_scale = us.inertia_kgm2
    if generalized_mass == "lumped":
        target, gm_source = g_lumped, "lumped mass matrix (generalized_mass='lumped')"
    elif lama is not None:
        gm_nastran = np.asarray(lama.generalized_mass, dtype=float)[:nmodes]
        if np.any(~np.isfinite(gm_nastran)) or np.any(gm_nastran <= 0):
            raise NastranImportError(f"{op2_label}: LAMA generalized masses are not positive: {gm_nastran}")
        target, gm_source = gm_nastran * gm_scale, "LAMA"
    elif norm in (None, "MASS"):
        target = np.full(nmodes, gm_scale)
        gm_source = "mass normalisation (EIGRL NORM=MASS, no LAMA in the OP2)" if norm else \
            "mass normalisation assumed (no EIGRL card found, no LAMA in the OP2)"
    else:
        target, gm_source = g_lumped, f"lumped mass matrix (EIGRL NORM={norm}, no LAMA in the OP2)"
    if gm_source.startswith(("LAMA", "mass normalisation (EIGRL")):
        ratio = g_lumped / target
        bad = np.nonzero(np.abs(ratio - 1.0) > max_generalized_mass_error)[0]
        if len(bad):
            worst = int(bad[np.argmax(np.abs(ratio[bad] - 1.0))])
            raise NastranImportError(
                f"{bdf_label} + {op2_label}: the BDF's lumped mass gives generalized masses {ratio[worst]:.4g} times "
                f"those of the OP2 ({gm_source}) for mode {int(np.asarray(ev.modes)[worst])} ({len(bad)} modes off "
                f"by more than {max_generalized_mass_error:.0%}); the BDF mass does not belong to these modes "
                "(wrong deck, WTMASS or units mass scale?)")
    try:
        shapes_o = _lowdin(shapes, G, target)
    except ValueError as exc:
        raise NastranImportError(f"{op2_label}: eigenvector table {ev.table_name}: {exc}") from None
    G_after = _modal_mass(shapes_o, M6)
    err_after = _orthogonality_error(G_after)

    frequencies = np.sqrt(np.clip(eigns, 0.0, None)) / (2.0 * np.pi)
    with warnings.catch_warnings():  # pyNastran warns about the CONM2 inertia of CID > 0, which is not used here
        warnings.simplefilter("ignore")
        mass, cg, _ = mass_properties(model)
    cg_A = (np.asarray(cg, float) - pos_basic[i_if]) @ C.T * L
    coupmass = getattr(model.params.get("COUPMASS"), "values", [-1])[0]
    if coupmass is not None and int(coupmass) > 0:
        warnings.warn(f"{bdf_label}: PARAM,COUPMASS,{coupmass}: NASTRAN used coupled element mass matrices; "
                      f"the lumped mass here differs (orthogonality error before {err_before:.2g})", stacklevel=2)
    extra = {
        "nastran_units": us.name,
        "bdf": bdf_label,
        "op2": op2_label,
        "eigenvector_table": table_name,
        "subcase": str(subcase),
        "nastran_modes": json.dumps([int(m) for m in np.asarray(ev.modes)]),
        "eigenvalues_rad2_s2": json.dumps([float(x) for x in eigns]),
        "generalized_mass_source": gm_source,
        "eigrl_norm": str(norm),
        "lumped_generalized_masses": json.dumps([float(x) for x in g_lumped]),
        "orthogonality_error_before": f"{err_before:.6e}",
        "orthogonality_error_after": f"{err_after:.6e}",
        "mass_lumping": "lumped (as COUPMASS=-1): line elements half per end (CBEAM + torsional inertia"
                        + (", CBAR/CBEAM + bending rotary inertia" if bar_rotary_inertia else "")
                        + "), shells/solids equal shares, CONM2/CONM1 at the grid with their first moment m r "
                        "and their inertia about the grid (parallel axes)",
        "coupmass": str(coupmass),
        "wtmass": f"{lumped.wtmass:g}",
        "bdf_mass_kg": f"{float(mass) * us.mass_kg:.12e}",
        "bdf_cg_A_m": json.dumps([float(x) for x in cg_A]),
        "fixed_grids": json.dumps(fixed_ids),
        "dropped_scalar_points": str(dropped_points),
        "ignored_mass_cards": json.dumps(lumped.ignored),
        "lumping_notes": json.dumps(lumped.notes),
        "frame": "basic" if frame is None else (f"CID {frame}" if isinstance(frame, int | np.integer)
                                                else json.dumps(np.asarray(frame, float).tolist())),
    }
    source = (f"NASTRAN {Path(bdf_label).name} + {Path(op2_label).name} ({us.name}), subcase {subcase}, "
              f"{table_name}, {nmodes} modes, generalized masses from {gm_source.split(' (')[0]}")
    try:
        modeset = ModeSet(op2_ids, positions_A, grid_masses, grid_inertias, shapes_o, frequencies, target,
                          np.zeros(nmodes), interface_grid, boundary, source, name, extra, grid_first_moments)
        selected = modeset.select(count=count, band_hz=band_hz, damping=damping)
    except ModeSetError as exc:
        raise NastranImportError(f"{bdf_label} + {op2_label}: {exc}") from None
    keep = _selected_indices(frequencies, count, band_hz)
    if len(keep) == nmodes:
        return selected
    per_mode = ("nastran_modes", "eigenvalues_rad2_s2", "lumped_generalized_masses")
    extra_sel = {k: (json.dumps([json.loads(v)[i] for i in keep]) if k in per_mode else v) for k, v in extra.items()}
    extra_sel["selection"] = f"count={count}, band_hz={band_hz}: {len(keep)} of {nmodes} OP2 modes"
    return dataclasses.replace(selected, extra=extra_sel,
                               source=f"{source}; selected NASTRAN modes {[int(ev.modes[i]) for i in keep]}")


def _selected_indices(frequencies: FloatArray, count: int | None, band_hz: tuple[float, float] | None
                      ) -> NDArray[np.int64]:
    """The mode indices ModeSet.select keeps (band first, then the first ``count``)."""
    keep = np.arange(len(frequencies))
    if band_hz is not None:
        keep = keep[(frequencies >= band_hz[0]) & (frequencies <= band_hz[1])]
    return keep if count is None else keep[:count]


def _check_op2_geometry(op2: Any, ids: NDArray[np.int64], pos_basic: FloatArray, bdf_label: str,
                        op2_label: str) -> None:
    """Compare the BDF grid positions with the OP2's own geometry table (BGPDT) when it has a clean one."""
    bgpdt = getattr(op2.op2_results, "bgpdt", None)
    eqexin = getattr(op2.op2_results, "eqexin", None)
    if bgpdt is None or eqexin is None:
        return
    xyz = np.asarray(bgpdt.xyz)
    nids = np.asarray(eqexin.nid)
    if xyz.ndim != 2 or xyz.shape[1] != 3 or len(xyz) != len(nids) or not np.all(np.isfinite(xyz)):
        return  # pyNastran 1.4.1 does not decode every BGPDT layout; nothing to compare against
    dof = np.asarray(eqexin.dof)
    if np.any(np.diff(dof) <= 0):
        return  # resequenced model: BGPDT rows are in internal order; not worth the risk of a false alarm
    lookup = {int(n): xyz[k] for k, n in enumerate(nids)}
    extent = max(float(np.ptp(pos_basic, axis=0).max()) if len(pos_basic) else 0.0, 1e-12)
    for g, p in zip(ids, pos_basic, strict=True):
        q = lookup.get(int(g))
        if q is not None and float(np.linalg.norm(q - p)) > 1e-5 * extent + 1e-6 * float(np.linalg.norm(p)):
            raise NastranImportError(f"{bdf_label}: GRID {int(g)} is at {np.round(p, 6).tolist()} but the OP2 "
                                     f"geometry table (BGPDT) of {op2_label} has it at {np.round(q, 6).tolist()}; "
                                     "BDF and OP2 do not match")


# --------------------------------------------------------------------------------------------------------------
# mode table
# --------------------------------------------------------------------------------------------------------------

AXES = ("Tx", "Ty", "Tz", "Rx", "Ry", "Rz")


@dataclass(frozen=True)
class ModeRow:
    """One mode: frequency (Hz), generalized mass (kg m^2 per q^2), participation factors L (kg m per q for
    translations, kg m^2 per q for rotations about the interface axes), effective masses (kg, kg m^2),
    their fractions of the reference rigid-body mass and the cumulative fractions (per axis, A frame)."""

    mode: int
    frequency_hz: float
    generalized_mass: float
    participation: FloatArray
    effective_mass: FloatArray
    fraction: FloatArray
    cumulative: FloatArray
    rigid: bool


@dataclass(frozen=True)
class ModeChecks:
    """Whole-set checks: mass orthogonality (largest off-diagonal of the normalised modal mass matrix), total
    lumped mass vs the BDF mass (mass_properties, kg), the reference rigid-body mass diagonal (6,) that the
    fractions refer to (kg, kg m^2: the grids that move, about the interface), and the effective-mass sums."""

    orthogonality_max_offdiag: float
    total_mass_kg: float
    bdf_mass_kg: float | None
    reference_mass: FloatArray
    effective_mass_sum: FloatArray
    fraction_sum: FloatArray
    excluded_grids: list[int]


@dataclass(frozen=True)
class ModeTable:
    name: str
    source: str
    rows: list[ModeRow]
    checks: ModeChecks

    def __iter__(self) -> Iterator[ModeRow]:
        return iter(self.rows)

    def __len__(self) -> int:
        return len(self.rows)


def mode_table(modeset: ModeSet) -> ModeTable:
    """Per-mode frequencies, generalized and modal effective masses (fractions per axis, cumulative) and checks.

    Effective masses are L_ij^2 / m_i with L = Phi^T M D, D the rigid-body motions about the interface grid
    in the A axes. Like NASTRAN's MEFFMASS, the fractions refer to the rigid-body mass of the grids that
    move: the grids fixed in every mode (``extra['fixed_grids']``, else the interface grid of a
    cantilevered set) are left out of the reference mass, which for a clamped model is the total mass
    minus what sits on the clamped grids. For a free set the rigid-body modes, when included, carry it.
    """
    ms = modeset
    shapes = np.asarray(ms.shapes)
    M6 = ms.grid_mass_matrices()
    pos = np.asarray(ms.positions_A)
    gm = np.asarray(ms.generalized_masses)
    if "fixed_grids" in ms.extra:
        excluded = [int(g) for g in json.loads(ms.extra["fixed_grids"])]
    else:
        excluded = [int(ms.interface_grid)] if ms.boundary == "cantilevered" else []
    keep = ~np.isin(np.asarray(ms.grid_ids), excluded)
    ref = np.diag(ms.rigid_body_mass(grids=keep)).copy()
    Lp = _participation(shapes, M6, pos) if ms.n_modes else np.zeros((0, 6))
    meff = Lp**2 / gm[:, None] if ms.n_modes else np.zeros((0, 6))
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = np.where(ref > 0, meff / np.where(ref > 0, ref, 1.0), 0.0)
    cum = np.cumsum(frac, axis=0)
    fmax = float(np.max(ms.frequencies_hz)) if ms.n_modes else 0.0
    rows = [ModeRow(i + 1, float(ms.frequencies_hz[i]), float(gm[i]), Lp[i], meff[i], frac[i], cum[i],
                    bool(ms.frequencies_hz[i] <= RIGID_BODY_FREQUENCY_RATIO * fmax)) for i in range(ms.n_modes)]
    G = _modal_mass(shapes, M6) if ms.n_modes else np.zeros((0, 0))
    bdf_mass = float(ms.extra["bdf_mass_kg"]) if "bdf_mass_kg" in ms.extra else None
    checks = ModeChecks(_orthogonality_error(G), ms.total_mass, bdf_mass, ref, meff.sum(axis=0),
                        frac.sum(axis=0), excluded)
    return ModeTable(ms.name, ms.source, rows, checks)


def format_mode_table(table: ModeTable | ModeSet) -> str:
    """The mode table as text (the ``ggncs modes FILE...`` listing)."""
    if isinstance(table, ModeSet):
        table = mode_table(table)
    c = table.checks
    lines = [table.name, *textwrap.wrap(table.source, 118, initial_indent="  ", subsequent_indent="  ")]
    head = f"{'mode':>4} {'f [Hz]':>11} {'m_gen':>10} |" + "".join(f"{a:>6}" for a in AXES) + " |" \
        + "".join(f"{'S' + a:>6}" for a in AXES)
    lines += ["effective mass fractions of the reference rigid-body mass [%] per mode | cumulative [%]",
              "(m_gen: generalized mass in kg m^2 per unit modal coordinate; rotations about the interface axes)",
              head, "-" * len(head)]
    for r in table.rows:
        flag = "*" if r.rigid else " "
        lines.append(f"{r.mode:>4} {r.frequency_hz:>10.4f}{flag} {r.generalized_mass:>10.4g} |"
                     + "".join(f"{100 * x:>6.1f}" for x in r.fraction) + " |"
                     + "".join(f"{100 * x:>6.1f}" for x in r.cumulative))
    if any(r.rigid for r in table.rows):
        lines.append("  * rigid-body mode (f < 1e-4 f_max)")
    lines.append("-" * len(head))
    lines.append(f"mass orthogonality: max off-diagonal {c.orthogonality_max_offdiag:.2e}")
    bdf = f", BDF (mass_properties) {c.bdf_mass_kg:.6g} kg" if c.bdf_mass_kg is not None else ""
    diff = f" (diff {100 * (c.total_mass_kg / c.bdf_mass_kg - 1):+.3g} %)" if c.bdf_mass_kg else ""
    lines.append(f"total lumped mass {c.total_mass_kg:.6g} kg{bdf}{diff}")
    fixed = (str(c.excluded_grids[:6])[:-1] + (", ...]" if len(c.excluded_grids) > 6 else "]")) \
        if c.excluded_grids else "none"
    ref_mass = f"{c.reference_mass[0]:.6g} kg"
    ref_inertia = ", ".join(f"{x:.4g}" for x in c.reference_mass[3:])
    lines.append(f"reference rigid-body mass (grids fixed in all modes left out: {fixed}): {ref_mass},")
    lines.append(f"  inertia about the interface axes {ref_inertia} kg m^2")
    lines.append("sum of effective masses: " + ", ".join(f"{a} {100 * f:.1f} %" for a, f in zip(AXES, c.fraction_sum,
                                                                                             strict=True)))
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------------------------
# OP4 Craig-Bampton matrices
# --------------------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class CraigBamptonMatrices:
    """KAA, MAA (and MUG1) of a Craig-Bampton superelement, SI, and its fixed-interface modes.

    The a-set is ``n_boundary`` physical boundary DOF (6 per grid: T1-T3 in m, R1-R3 in rad) followed by
    ``n_modal`` fixed-interface modal coordinates (kept in NASTRAN's normalisation). KAA in N/m, N, N m
    (rows/columns by DOF kind; modal rows as generalized stiffness), MAA in kg, kg m, kg m^2 likewise;
    MUG1 (g-set displacement per a-set DOF, 6 rows per grid) in m or rad per a-set unit.
    ``frequencies_hz`` are the fixed-interface modal frequencies from the modal partition (K_qq, M_qq).
    """

    kaa: FloatArray
    maa: FloatArray
    mug1: FloatArray | None
    n_boundary: int
    n_modal: int
    frequencies_hz: FloatArray
    units: str
    source: str


def _infer_boundary_size(K: FloatArray, M: FloatArray, op4_label: str) -> int:
    """Smallest b such that the DOF after b are uncoupled in KAA (K_qb = 0), K_qq is diagonal and the
    modal DOF have positive stiffness and mass (a Craig-Bampton a-set: boundary DOF, then modes)."""
    n = len(K)
    scale = float(np.max(np.abs(K))) if n else 1.0
    tol = 1e-9 * scale
    for b in range(0, n):
        Kq = K[b:, b:]
        off = Kq - np.diag(np.diag(Kq))
        if (np.max(np.abs(K[b:, :b]), initial=0.0) <= tol and np.max(np.abs(off), initial=0.0) <= 1e-6 * scale
                and np.all(np.diag(Kq) > 0) and np.all(np.diag(M)[b:] > 0)):
            return b
    raise NastranImportError(f"{op4_label}: KAA has no uncoupled modal partition; give n_boundary=")


def read_op4_craig_bampton(op4_path: str | Path, units: str | UnitSystem, n_boundary: int | None = None
                           ) -> CraigBamptonMatrices:
    """Read KAA, MAA (and MUG1) from a NASTRAN OP4 (EXTSEOUT) with pyNastran; SI matrices and CB frequencies.

    ``n_boundary`` is the number of physical boundary DOF (default: inferred as the leading DOF that KAA
    couples, the rest being the modal DOF with diagonal stiffness); it must be a multiple of 6.
    """
    from pyNastran.op4.op4 import read_op4

    path = Path(op4_path)
    label = str(path)
    if not path.is_file():
        raise NastranImportError(f"{label}: OP4 file not found")
    us = unit_system(units)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            mats = read_op4(str(path), debug=False, log=_quiet_log())
    except Exception as exc:
        raise NastranImportError(f"{label}: cannot read the OP4 (truncated or corrupt?): {type(exc).__name__}: "
                                 f"{_first_line(exc)}") from None

    def dense(key: str) -> FloatArray | None:
        m = mats.get(key)
        if m is None:
            return None
        d = m.data
        arr = d.toarray() if hasattr(d, "toarray") else np.asarray(d)
        if np.iscomplexobj(arr):
            raise NastranImportError(f"{label}: matrix {key} is complex")
        return np.asarray(arr, dtype=float)

    K = dense("KAA")
    M = dense("MAA")
    for key, mat in (("KAA", K), ("MAA", M)):
        if mat is None:
            raise NastranImportError(f"{label}: no {key} matrix in the OP4 (has {', '.join(mats)})")
        if mat.ndim != 2 or mat.shape[0] != mat.shape[1]:
            raise NastranImportError(f"{label}: {key} is not square ({mat.shape})")
        if not np.all(np.isfinite(mat)):
            raise NastranImportError(f"{label}: {key} holds non-finite values")
    assert K is not None and M is not None
    if K.shape != M.shape:
        raise NastranImportError(f"{label}: KAA {K.shape} and MAA {M.shape} differ in size")
    n = len(K)
    b = _infer_boundary_size(K, M, label) if n_boundary is None else int(n_boundary)
    if b % 6 or not 0 <= b <= n:
        raise NastranImportError(f"{label}: {b} boundary DOF is not a whole number of 6-DOF grids (a-set {n})")
    # SI scaling: DOF unit s_i = L (translation) or 1 (rotation, modal coordinate); X_ij ~ M L^2 / (s_i s_j)
    s = np.ones(n)
    s[:b] = np.where(np.arange(b) % 6 < 3, us.length_m, 1.0)
    scale = us.inertia_kgm2 / np.outer(s, s)
    K_si = K * scale
    M_si = M * scale
    mug = dense("MUG1")
    mug_si = None
    if mug is not None:
        if mug.shape[1] != n or mug.shape[0] % 6:
            raise NastranImportError(f"{label}: MUG1 is {mug.shape}, expected (6 x grids, {n})")
        rows = np.where(np.arange(mug.shape[0]) % 6 < 3, us.length_m, 1.0)
        mug_si = mug * rows[:, None] / s[None, :]
    Kq, Mq = K_si[b:, b:], M_si[b:, b:]
    if n - b:
        import scipy.linalg

        try:
            w2 = scipy.linalg.eigh(0.5 * (Kq + Kq.T), 0.5 * (Mq + Mq.T), eigvals_only=True)
        except np.linalg.LinAlgError as exc:
            raise NastranImportError(f"{label}: modal partition of MAA is not positive definite ({exc})") from None
        freqs = np.sqrt(np.clip(w2, 0.0, None)) / (2.0 * np.pi)
    else:
        freqs = np.zeros(0)
    return CraigBamptonMatrices(K_si, M_si, mug_si, b, n - b, freqs, us.name,
                                f"NASTRAN OP4 {path.name} ({us.name}): KAA, MAA{', MUG1' if mug is not None else ''}")


def craig_bampton_appendage_problem(op4_path: str | Path, units: str | UnitSystem = "m-kg-s") -> str:
    """Why a Craig-Bampton OP4 cannot become a flexible appendage (always a reason; names the file).

    The appendage body (exudyn's FFRF reduced-order body and the G-frame reference) is built from grid
    positions, lumped grid masses and mode shapes at those grids, and is held by its joint at one interface
    grid. An OP4 of an external superelement holds the reduced matrices only: KAA and MAA over the boundary
    DOF (several grids, each to be held by the body) and the fixed-interface modal DOF, and MUG1 for the
    boundary grids; it has no interior grid geometry or masses. Turning it into an appendage would need a
    body that takes reduced mass and stiffness matrices (rigid-body mass D^T M_bb D, modal coupling
    M_qb D, K_qq, M_qq with the boundary grids clamped to the body), which ggncs-mb does not have.
    """
    path = Path(op4_path)
    try:
        cb = read_op4_craig_bampton(path, units)
    except NastranImportError as exc:
        return f"{exc}; and an OP4 (Craig-Bampton matrices) cannot be a flexible appendage in any case"
    grids = cb.n_boundary // 6
    recovered = (cb.mug1.shape[0] // 6) if cb.mug1 is not None else 0
    return (f"{path}: a Craig-Bampton OP4 (KAA, MAA: {cb.n_boundary} boundary DOF of {grids} grid(s) and "
            f"{cb.n_modal} fixed-interface modes, first {cb.frequencies_hz[0]:.4g} Hz) cannot be a flexible "
            "appendage: the appendage body is built from grid positions, grid masses and mode shapes at the "
            f"grids and is held at one interface grid, and the OP4 has no grid geometry or masses (MUG1 recovers "
            f"{recovered} boundary grid(s) only); expected a mode-set file (.h5) or the SOL 103 results (BDF and "
            "OP2) of the component clamped at its interface grid")


# --------------------------------------------------------------------------------------------------------------
# command line (future ``ggncs modes``)
# --------------------------------------------------------------------------------------------------------------

def main(argv: Sequence[str] | None = None) -> int:
    """``python nastran.py BDF OP2 [--units mm-kg-s] [--interface G] [--bar-rotary-inertia]``: the mode table."""
    import argparse

    parser = argparse.ArgumentParser(description="Import NASTRAN normal modes and print the mode table")
    parser.add_argument("bdf")
    parser.add_argument("op2")
    parser.add_argument("--units", choices=sorted(UNIT_SYSTEMS), help="default: the deck's PARAM,UNITSYS")
    parser.add_argument("--interface", type=int, default=None)
    parser.add_argument("--bar-rotary-inertia", action="store_true",
                        help="add the CBAR/CBEAM bending rotary inertia to the lumped mass")
    args = parser.parse_args(argv)
    try:
        ms = read_nastran_modes(args.bdf, args.op2, args.units, interface_grid=args.interface,
                                bar_rotary_inertia=args.bar_rotary_inertia)
    except NastranImportError as exc:
        print(f"error: {exc}")
        return 1
    print(format_mode_table(ms))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
