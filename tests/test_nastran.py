"""Tests of the NASTRAN normal-modes importer against what NASTRAN itself printed or wrote.

Run: ``pytest -q tests/test_nastran.py``

References (all files under tests/data/nastran, copied unchanged from pyNastran's models; written by MSC /
Simcenter (NX) Nastran, never edited here):

[F06-BEAM]  beam_modes/beam_modes.f06 (Simcenter Nastran 2019.2): REAL EIGENVALUES table and the GRID POINT
            WEIGHT GENERATOR output (M0 about the basic origin), parsed below from the printed text.
[F06-SSB]   solid_shell_bar/mode_solid_shell_bar.f06 (MSC Nastran 2005): REAL EIGENVALUES table.
[OP2-SATK]  satk_bar/pn_mwe_s-solution_1.op2 (Simcenter Nastran 2022.1): NASTRAN's own modal effective-mass
            (MEFMASS, EFMASSS, EFMFACS, EFMFSMS), participation-factor (MPFACS) and rigid-body mass (RBMASSS)
            matrices, float64, read with pyNastran's OP2 reader.
[LAMA]      the LAMA tables of the OP2 files (float32), where present.
[MP]        pyNastran.bdf.mesh_utils.mass_properties.mass_properties of each BDF (applies WTMASS).

Neither F06 prints MODAL EFFECTIVE MASS tables (checked in ``test_f06_files_print_no_effective_mass``); the
effective-mass reference is therefore [OP2-SATK].

Tolerances are set from the precision of the reference: a printed F06 number is good to half a unit in its
last digit (``half_unit_rel``); OP2 eigenvectors and LAMA are float32 (relative 2^-24 = 6e-8 per value, a
few of those after the sums of a modal quantity); pyNastran's mass_properties and the importer sum the same
pyNastran element masses, so they agree to rounding (1e-12).
"""

from __future__ import annotations

import json
import math
import re
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

from ggncs_mb.flexible import nastran as nas
from ggncs_mb.flexible.modeset import ModeSet
from ggncs_mb.flexible.nastran import NastranImportError

DATA = Path(__file__).resolve().parent / "data" / "nastran"

BEAM_BDF = DATA / "beam_modes" / "beam_modes.dat"
BEAM_OP2 = DATA / "beam_modes" / "beam_modes_m1.op2"
BEAM_OP2_2 = DATA / "beam_modes" / "beam_modes_m2.op2"
BEAM_F06 = DATA / "beam_modes" / "beam_modes.f06"
SATK_BDF = DATA / "satk_bar" / "pn_mwe_s-solution_1.dat"
SATK_OP2 = DATA / "satk_bar" / "pn_mwe_s-solution_1.op2"
PLATE_BDF = DATA / "plate_py" / "plate_py.dat"
PLATE_OP2 = DATA / "plate_py" / "plate_py.op2"
EXTSE_BDF = DATA / "extse04c_cb_plate" / "extse04c.bdf"
EXTSE_OP2 = DATA / "extse04c_cb_plate" / "extse04c.op2"
SSB_BDF = DATA / "solid_shell_bar" / "mode_solid_shell_bar.bdf"
SSB_OP2 = DATA / "solid_shell_bar" / "mode_solid_shell_bar.op2"
SSB_F06 = DATA / "solid_shell_bar" / "mode_solid_shell_bar.f06"
CB_OP4 = DATA / "se_test_n11_cb" / "incl" / "se" / "se_test_n11.op4"

FLOAT32 = 2.0**-24  # relative rounding of a float32 value

# (bdf, op2, NASTRAN units, keyword arguments) of every model/OP2 pair that loads
MODELS = {
    "beam_modes_m1": (BEAM_BDF, BEAM_OP2, "in-lbf-s", {}),  # 0.29 steel-like rod: E 3e7 psi, rho lbf s^2/in^4
    "beam_modes_m2": (BEAM_BDF, BEAM_OP2_2, "in-lbf-s", {}),
    "satk_bar": (SATK_BDF, SATK_OP2, "mm-kg-s", {}),  # PARAM,UNITSYS,MN-MM
    "plate_py": (PLATE_BDF, PLATE_OP2, "in-lbf-s", {"interface_grid": 1}),  # free-free, no LAMA
    "extse04c": (EXTSE_BDF, EXTSE_OP2, "mm-kg-s", {"interface_grid": 1}),  # free-free, 500 SPOINTs, BOPHIG
    "solid_shell_bar": (SSB_BDF, SSB_OP2, "in-lbf-s", {"interface_grid": 22}),  # 4 clamped grids, no LAMA
}


@pytest.fixture(scope="module")
def modesets() -> dict[str, ModeSet]:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # none of the shared decks has mass cards the importer skips
        return {key: nas.read_nastran_modes(b, o, u, **kw) for key, (b, o, u, kw) in MODELS.items()}


# ------------------------------------------------------------------------------------------------------------
# F06 parsing (pyNastran 1.4.1 does not read F06 result tables)
# ------------------------------------------------------------------------------------------------------------

def half_unit_rel(printed: str) -> float:
    """Relative half unit in the last printed digit of an F06 number such as '4.566603E+02'."""
    mantissa = printed.upper().split("E")[0]
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 0.5 * 10.0**-decimals / abs(float(mantissa))


_NUM = r"[-+]?\d*\.\d+E[-+]\d+"


def f06_real_eigenvalues(path: Path) -> list[dict[str, str]]:
    """Rows of the F06 REAL EIGENVALUES table(s), as the printed strings."""
    rows: list[dict[str, str]] = []
    lines = path.read_text(errors="replace").splitlines()
    row_re = re.compile(rf"^\s+(\d+)\s+(\d+)\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s*$")
    i = 0
    while i < len(lines):
        if "R E A L   E I G E N V A L U E S" in lines[i]:
            i += 3  # title, two header lines
            while i < len(lines) and (m := row_re.match(lines[i])):
                rows.append(dict(zip(("mode", "order", "eigenvalue", "radians", "cycles", "gen_mass", "gen_stiff"),
                                     m.groups(), strict=True)))
                i += 1
        i += 1
    return rows


def f06_gpwg_m0(path: Path) -> tuple[np.ndarray, list[list[str]]]:
    """The 6x6 rigid-body mass matrix M0 of the F06 grid point weight generator (values and printed strings)."""
    lines = path.read_text(errors="replace").splitlines()
    start = next(i for i, x in enumerate(lines) if "G R I D   P O I N T   W E I G H T" in x)
    m0 = next(i for i in range(start, len(lines)) if lines[i].strip() == "M O")
    printed = [re.findall(_NUM, lines[m0 + 1 + k]) for k in range(6)]
    return np.array([[float(x) for x in row] for row in printed]), printed


def satk_matrices() -> dict[str, np.ndarray]:
    from pyNastran.op2.op2 import read_op2

    op2 = read_op2(str(SATK_OP2), debug=None, build_dataframe=False)
    return {k: np.asarray(v.data.toarray() if hasattr(v.data, "toarray") else v.data, dtype=float)
            for k, v in op2.matrices.items()}


def rigid_body_mass(ms: ModeSet, grids: np.ndarray | None = None) -> np.ndarray:
    """D^T M D (6x6) about the A origin, written out independently of the module (u = t + theta x r)."""
    keep = np.ones(ms.n_grids, bool) if grids is None else np.isin(ms.grid_ids, grids)
    out = np.zeros((6, 6))
    for r, m, J in zip(ms.positions_A[keep], ms.grid_masses[keep], ms.grid_inertias[keep], strict=True):
        S = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        D = np.block([[np.eye(3), -S], [np.zeros((3, 3)), np.eye(3)]])
        M = np.zeros((6, 6))
        M[:3, :3] = m * np.eye(3)
        M[3:, 3:] = J
        out += D.T @ M @ D
    return out


def to_nastran_6x6(us: nas.UnitSystem) -> np.ndarray:
    """Elementwise factors from a SI 6x6 rigid-body matrix (kg, kg m, kg m^2) to NASTRAN units."""
    s = np.array([1.0] * 3 + [us.length_m] * 3)
    return 1.0 / (us.mass_kg * np.outer(s, s))


# ------------------------------------------------------------------------------------------------------------
# units
# ------------------------------------------------------------------------------------------------------------

def test_unit_systems() -> None:
    """Conversion factors from the definitions: 1 lbf = 4.4482216152605 N and 1 in = 0.0254 m exactly (NIST SP 811),
    1 ft = 0.3048 m; the consistent force of mm-kg-s is 1 kg mm/s^2 = 1e-3 N, of mm-t-s 1 t mm/s^2 = 1 N."""
    assert nas.unit_system("in-lbf-s").mass_kg == pytest.approx(175.126835246, rel=1e-10)
    assert nas.unit_system("ft-slug-s").mass_kg == pytest.approx(14.5939029372, rel=1e-10)
    assert nas.unit_system("mm-kg-s").force_n == pytest.approx(1e-3, rel=1e-15)
    assert nas.unit_system("mm-t-s").force_n == pytest.approx(1.0, rel=1e-15)
    assert nas.unit_system("in-lbf-s").force_n == pytest.approx(4.4482216152605, rel=1e-15)
    assert nas.unit_system("MN-MM").name == "mm-kg-s"
    assert nas.unit_system("SI").name == "m-kg-s"
    with pytest.raises(NastranImportError, match="unknown NASTRAN unit system"):
        nas.unit_system("furlong-firkin-fortnight")


def test_units_must_agree_with_param_unitsys() -> None:
    """satk_bar has PARAM,UNITSYS,MN-MM: asking for m-kg-s is an error naming the PARAM."""
    with pytest.raises(NastranImportError, match=r"PARAM,UNITSYS,MN-MM means mm-kg-s"):
        nas.read_nastran_modes(SATK_BDF, SATK_OP2, "m-kg-s")


# ------------------------------------------------------------------------------------------------------------
# frequencies and generalized masses against the F06
# ------------------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("key", ["beam_modes_m1", "beam_modes_m2"])
def test_beam_frequencies_against_f06(modesets: dict[str, ModeSet], key: str) -> None:
    """[F06-BEAM] CYCLES of all 10 modes. Tolerance: half a unit of the 7 printed digits plus float32 of eigns."""
    rows = f06_real_eigenvalues(BEAM_F06)
    assert len(rows) == 10
    ms = modesets[key]
    for row, f in zip(rows, ms.frequencies_hz, strict=True):
        assert f == pytest.approx(float(row["cycles"]), rel=half_unit_rel(row["cycles"]) + FLOAT32)
    eig = json.loads(ms.extra["eigenvalues_rad2_s2"])
    for row, lam in zip(rows, eig, strict=True):
        assert lam == pytest.approx(float(row["eigenvalue"]), rel=half_unit_rel(row["eigenvalue"]) + FLOAT32)


def test_beam_generalized_masses_against_f06(modesets: dict[str, ModeSet]) -> None:
    """[F06-BEAM] GENERALIZED MASS (EIGRL NORM=MAX) of the non-degenerate modes 5 (torsion) and 6 (axial).

    The round rod's bending modes come in degenerate pairs (1-2, 3-4, 7-8, 9-10); within a pair NASTRAN's
    basis is arbitrary and MAX normalisation makes the generalized mass basis-dependent, and the F06 run
    chose another basis than the OP2 run (its values 8.801022E-03 vs LAMA 8.71917E-03 for mode 1), so only
    the non-degenerate modes can be compared. Both the imported generalized masses (from LAMA) and the ones
    this importer's lumped mass matrix gives the float32 OP2 shapes are checked: the second is the test of
    the mass lumping (CBAR half-half, CBEAM with torsional inertia, CONM2 with inertia). Tolerance: half a
    printed unit plus two float32 roundings (shape squared / LAMA value).
    """
    rows = f06_real_eigenvalues(BEAM_F06)
    ms = modesets["beam_modes_m1"]
    gm_unit = nas.unit_system("in-lbf-s").inertia_kgm2
    lumped = np.array(json.loads(ms.extra["lumped_generalized_masses"]))
    assert ms.extra["generalized_mass_source"] == "LAMA"
    for i in (4, 5):
        printed = rows[i]["gen_mass"]
        tol = half_unit_rel(printed) + 2 * FLOAT32
        assert ms.generalized_masses[i] / gm_unit == pytest.approx(float(printed), rel=tol)
        assert lumped[i] / gm_unit == pytest.approx(float(printed), rel=tol)
    # the README calls m1/m2 mass- and max-normalised; both hold the same MAX-normalised vectors and LAMA
    m2 = modesets["beam_modes_m2"]
    assert np.array_equal(m2.shapes, ms.shapes) and np.array_equal(m2.generalized_masses, ms.generalized_masses)
    assert ms.extra["eigrl_norm"] == "MAX"
    # all modes: the lumped matrix reproduces the OP2's own LAMA (same run) to float32 precision
    assert np.allclose(lumped, ms.generalized_masses, rtol=1e-7, atol=0)
    assert float(ms.extra["orthogonality_error_before"]) < 1e-7


def test_beam_rigid_body_mass_against_f06_gpwg(modesets: dict[str, ModeSet]) -> None:
    """[F06-BEAM] grid point weight generator M0 (about the basic origin = grid 1 = the interface) against the
    importer's lumped masses. NASTRAN's Ixx 3.765757E-03 is CONM2 I11 2.59E-03 plus the CBEAM's torsional
    inertia rho (I1 + I2) L = 1.1758E-03 (the nine CBARs add none), which is what the lumping reproduces.
    Tolerance: half a unit of the printed digits (relative to the largest entry for the printed zeros)."""
    m0, printed = f06_gpwg_m0(BEAM_F06)
    ms = modesets["beam_modes_m1"]
    ours = rigid_body_mass(ms) * to_nastran_6x6(nas.unit_system("in-lbf-s"))
    for i in range(6):
        for j in range(6):
            tol = half_unit_rel(printed[i][j]) * abs(m0[i, j]) if m0[i, j] else 1e-9 * np.abs(m0).max()
            assert abs(ours[i, j] - m0[i, j]) <= tol + 1e-12, (i, j, ours[i, j], m0[i, j])


def test_solid_shell_bar_against_f06(modesets: dict[str, ModeSet]) -> None:
    """[F06-SSB] CYCLES and GENERALIZED MASS (NORM=MASS: 1.000000E+00) of the 3 modes of the mixed CHEXA /
    CPENTA / CTETRA / CQUAD4 / CTRIA3 / PCOMP / CBEAM / CBAR / CROD model. The OP2 has no LAMA, so the imported
    generalized masses come from the EIGRL normalisation; the lumped ones (equal shares per element grid) test
    that this lumping is MSC's lumped mass for these elements. Tolerance: half a printed unit + float32."""
    rows = f06_real_eigenvalues(SSB_F06)
    ms = modesets["solid_shell_bar"]
    gm_unit = nas.unit_system("in-lbf-s").inertia_kgm2
    lumped = np.array(json.loads(ms.extra["lumped_generalized_masses"])) / gm_unit
    assert len(rows) == ms.n_modes == 3
    assert ms.extra["generalized_mass_source"].startswith("mass normalisation (EIGRL NORM=MASS")
    for row, f, g, gl in zip(rows, ms.frequencies_hz, ms.generalized_masses / gm_unit, lumped, strict=True):
        assert f == pytest.approx(float(row["cycles"]), rel=half_unit_rel(row["cycles"]) + FLOAT32)
        assert g == pytest.approx(float(row["gen_mass"]), rel=half_unit_rel(row["gen_mass"]))
        assert gl == pytest.approx(float(row["gen_mass"]), rel=half_unit_rel(row["gen_mass"]) + 2 * FLOAT32)


def test_f06_files_print_no_effective_mass() -> None:
    """Neither F06 has a MODAL EFFECTIVE MASS table (no MEFFMASS request), hence [OP2-SATK] as the reference."""
    for path in (BEAM_F06, SSB_F06):
        assert "E F F E C T I V E" not in path.read_text(errors="replace")
        assert "EFFECTIVE MASS" not in path.read_text(errors="replace")


# ------------------------------------------------------------------------------------------------------------
# effective masses against NASTRAN's own tables
# ------------------------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def satk_tables() -> dict[str, np.ndarray]:
    return satk_matrices()


def satk_table_in_nastran_units(ms: ModeSet) -> dict[str, np.ndarray]:
    """MEFMASS/MPFACS-like arrays from the importer's mode table, in NASTRAN mm-kg-s units (DOF x mode)."""
    table = nas.mode_table(ms)
    us = nas.unit_system("mm-kg-s")
    dof_scale = np.array([us.length_m] * 3 + [us.length_m**2] * 3) * us.mass_kg  # L (SI) per L (NASTRAN)
    meff_scale = np.array([1.0] * 3 + [us.length_m**2] * 3) * us.mass_kg
    L = np.array([r.participation for r in table.rows]).T / dof_scale[:, None]
    meff = np.array([r.effective_mass for r in table.rows]).T / meff_scale[:, None]
    frac = np.array([r.fraction for r in table.rows]).T
    cum = np.array([r.cumulative for r in table.rows]).T
    efm = sum(np.outer(r.participation, r.participation) / r.generalized_mass for r in table.rows)
    efm = efm / np.outer(dof_scale, dof_scale) * (us.mass_kg * us.length_m**2)
    ref = table.checks.reference_mass / meff_scale
    return {"MPFACS": L, "MEFMASS": meff, "EFMFACS": frac, "CUM": cum, "EFMASSS": efm, "RBMASSS": ref}


def close_rows(ours: np.ndarray, ref: np.ndarray, rtol: float) -> float:
    """Largest error relative to the largest entry of each row (the printed cross terms are numerical zeros)."""
    scale = np.maximum(np.abs(ref).max(axis=1, keepdims=True), 1e-300)
    err = float(np.max(np.abs(ours - ref) / scale))
    assert err <= rtol, err
    return err


def test_satk_effective_masses_against_nastran_tables(satk_tables: dict[str, np.ndarray]) -> None:
    """[OP2-SATK] MEFMASS, MPFACS, EFMASSS, RBMASSS, EFMFACS, EFMFSMS with the bending rotary inertia in the
    CBAR lumping (``bar_rotary_inertia=True``): NASTRAN's RBMASSS R2 = R3 = 5.029149E+04 kg mm^2 exceeds the
    point-mass value by rho I L over the a-set (1.92 kg mm^2), so this Simcenter 2022 run's lumped CBAR mass
    carries rho I L / 2 per end. Tolerance 1e-6 of each row's largest entry: NASTRAN works from double
    eigenvectors, the importer from the float32 OP2 ones (measured ~6e-8)."""
    ms = nas.read_nastran_modes(SATK_BDF, SATK_OP2, "mm-kg-s", bar_rotary_inertia=True)
    ours = satk_table_in_nastran_units(ms)
    close_rows(ours["MEFMASS"], satk_tables["MEFMASS"], 1e-6)
    close_rows(ours["MPFACS"], satk_tables["MPFACS"], 1e-6)  # signs too: the shapes are not re-signed
    close_rows(ours["EFMASSS"], satk_tables["EFMASSS"], 1e-6)
    assert np.allclose(ours["RBMASSS"], np.diag(satk_tables["RBMASSS"]), rtol=1e-9, atol=0)
    rows = np.diag(satk_tables["RBMASSS"]) > 0  # EFMFACS/EFMFSMS list the DOF with rigid-body mass: T1-T3, R2, R3
    close_rows(ours["EFMFACS"][rows], satk_tables["EFMFACS"], 1e-6)
    assert np.allclose(ours["CUM"][rows, -1], satk_tables["EFMFSMS"][:, 0], rtol=1e-6, atol=0)
    # with that lumping the float32 shapes are mass-normalised as LAMA says (1.0) to float32 precision
    lumped = np.array(json.loads(ms.extra["lumped_generalized_masses"])) / 1e-6
    assert np.allclose(lumped, 1.0, rtol=0, atol=1e-7)


def test_satk_default_lumping_effect(modesets: dict[str, ModeSet], satk_tables: dict[str, np.ndarray]) -> None:
    """Default lumping (no CBAR rotary inertia, as beam_modes and solid_shell_bar show NASTRAN doing) against
    [OP2-SATK]/[LAMA]: the bending modes lose the rotations' share of their kinetic energy, so their lumped
    generalized masses are 4.9e-5 low and their effective masses (L^2 / m_gen, translations and rotations)
    4.9e-5 / 3.3e-5 off; the axial mode has no rotation and still agrees to float32 precision."""
    ms = modesets["satk_bar"]
    ours = satk_table_in_nastran_units(ms)
    ref = satk_tables["MEFMASS"]
    rows = [1, 2, 4, 5]  # T2, T3, R2, R3: the DOF the bending modes move (T1, R1 entries are numerical zeros)
    bending = np.abs(ours["MEFMASS"][rows, :2] - ref[rows, :2]).max(axis=1) / np.abs(ref[rows, :2]).max(axis=1)
    assert bending.min() > 1e-5 and bending.max() < 1e-4
    assert ours["MEFMASS"][0, 2] == pytest.approx(ref[0, 2], rel=1e-6)
    lumped = np.array(json.loads(ms.extra["lumped_generalized_masses"])) / 1e-6
    assert 2e-5 < 1.0 - lumped[0] < 1e-4
    assert abs(1.0 - lumped[2]) < 1e-7


def test_effective_masses_sum_towards_total(modesets: dict[str, ModeSet]) -> None:
    """Physics: effective masses over all modes sum to the rigid-body mass of the moving grids. Free-free sets
    with their 6 rigid-body modes reach 100 % in every axis (to the float32 orthogonality of the OP2, 1e-5);
    cantilevered sets stay below and rise monotonically; fractions are never negative."""
    for key, ms in modesets.items():
        table = nas.mode_table(ms)
        cum = np.array([r.cumulative for r in table.rows])
        assert np.all(np.diff(cum, axis=0) >= -1e-15), key
        assert np.all(cum[-1] <= 1.0 + 1e-9), key
        if ms.boundary == "free":
            assert np.allclose(table.checks.fraction_sum, 1.0, atol=1e-5), key
            assert sum(r.rigid for r in table.rows) == 6, key
    beam = nas.mode_table(modesets["beam_modes_m1"]).checks
    assert beam.fraction_sum[3] > 0.99 and beam.fraction_sum[1] > 0.95  # 10 modes of a clamped rod


# ------------------------------------------------------------------------------------------------------------
# masses against mass_properties
# ------------------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("key", sorted(MODELS))
def test_total_mass_against_mass_properties(modesets: dict[str, ModeSet], key: str) -> None:
    """[MP] total mass and centre of mass. Same pyNastran element masses summed in another order: 1e-12. The
    centre of mass is exact for these meshes (half-half on lines, equal shares on parallelogram shells and
    regular solids place each element's mass at its centroid)."""
    from pyNastran.bdf.mesh_utils.mass_properties import mass_properties

    bdf, _, units, _ = MODELS[key]
    us = nas.unit_system(units)
    model = nas.read_bdf_model(bdf)
    mass, cg, _ = mass_properties(model)
    ms = modesets[key]
    assert ms.total_mass == pytest.approx(mass * us.mass_kg, rel=1e-12)
    table = nas.mode_table(ms)
    assert table.checks.total_mass_kg == pytest.approx(table.checks.bdf_mass_kg, rel=1e-12)
    cg_ours = ms.grid_masses @ ms.positions_A / ms.total_mass
    cg_ref = (cg - model.nodes[ms.interface_grid].get_position()) * us.length_m  # A axes = basic here
    extent = float(np.ptp(ms.positions_A, axis=0).max())
    assert np.allclose(cg_ours, cg_ref, rtol=0, atol=1e-12 * extent)
    assert np.allclose(json.loads(ms.extra["bdf_cg_A_m"]), cg_ref, rtol=0, atol=1e-12 * extent)


@pytest.mark.filterwarnings("ignore:CONM2 .* inertia method for CID != 0 is not implemented")
def test_wtmass_and_conm2_offset_inertia(tmp_path: Path) -> None:
    """CONM2 with offset and inertia, in basic (CID 0), in a rotated CORD2R, and at a basic location (CID -1),
    plus PARAM,WTMASS: the grid inertia is I_cg + m (|r|^2 1 - r r^T) (parallel axes) and the first moment m r,
    all scaled by WTMASS; [MP] (which applies WTMASS too) gives the same total mass."""
    from pyNastran.bdf.bdf import read_bdf
    from pyNastran.bdf.mesh_utils.mass_properties import mass_properties

    model = read_bdf(str(SATK_BDF), xref=False, debug=None)
    conm2 = model.masses[7]
    conm2.X = np.array([3.0, 4.0, 0.0])
    conm2.I = np.array([10.0, 1.0, 20.0, 0.0, 0.0, 30.0])  # I11 I21 I22 I31 I32 I33 (products negated)
    model.add_cord2r(50, [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0])  # x_50 = y, y_50 = -x
    model.add_conm2(8, 7, 2.0, cid=50, X=[1.0, 0.0, 0.0], I=[4.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    model.add_conm2(9, 6, 1.0, cid=-1, X=[60.0, 0.0, 2.0])
    conm1 = np.zeros((6, 6))
    conm1[[0, 1, 2, 3, 4, 5], [0, 1, 2, 3, 4, 5]] = [3.0, 3.0, 3.0, 1.0, 2.0, 5.0]
    conm1[5, 3] = 0.5  # M64: a product of inertia, lower triangle as on the card
    model.add_conm1(10, 5, conm1, cid=50)
    model.add_param("WTMASS", [0.5])
    path = tmp_path / "satk_conm2.bdf"
    model.write_bdf(str(path), size=16)
    m2 = nas.read_bdf_model(path)
    ids = np.array(sorted(m2.nodes))
    lumped = nas.lumped_grid_masses(m2, ids)
    k3, k7, k6 = (int(np.nonzero(ids == g)[0][0]) for g in (3, 7, 6))
    r = np.array([3.0, 4.0, 0.0])
    I_cg = np.array([[10.0, -1.0, 0.0], [-1.0, 20.0, 0.0], [0.0, 0.0, 30.0]])
    assert np.allclose(lumped.inertias[k3], 0.5 * (I_cg + 5.0 * (r @ r * np.eye(3) - np.outer(r, r))))
    r50 = np.array([0.0, 1.0, 0.0])  # X1 = 1 along x_50 = basic y
    I50 = np.diag([0.0, 4.0, 0.0])  # I11 about x_50 = basic y
    assert np.allclose(lumped.inertias[k7], 0.5 * (I50 + 2.0 * (np.eye(3) - np.outer(r50, r50))))
    r9 = np.array([0.0, 0.0, 2.0])  # CID -1: X is the basic position; grid 6 is at (60, 0, 0)
    assert np.allclose(lumped.inertias[k6], 0.5 * 1.0 * (4.0 * np.eye(3) - np.outer(r9, r9)))
    k5 = int(np.nonzero(ids == 5)[0][0])
    R50 = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])  # columns: x_50, y_50, z_50 in basic
    J50 = np.array([[1.0, 0, 0.5], [0, 2, 0], [0.5, 0, 5]])
    assert np.allclose(lumped.inertias[k5], 0.5 * R50 @ J50 @ R50.T)
    assert lumped.masses[k5] == pytest.approx(0.5 * (3.0 + 0.0170342), rel=1e-5)  # + two CBAR halves
    mass, _, _ = mass_properties(m2)
    assert lumped.masses.sum() == pytest.approx(mass, rel=1e-12)  # CONM1 mass = trace(M_tt) / 3 in both
    assert lumped.wtmass == 0.5
    # the static moment m r of each offset CONM2 is kept (it was dropped: the mass moved to its grid), x WTMASS
    np.testing.assert_allclose(lumped.first_moments[k3], 0.5 * 5.0 * r, rtol=0, atol=1e-12)
    np.testing.assert_allclose(lumped.first_moments[k7], 0.5 * 2.0 * r50, rtol=0, atol=1e-12)
    np.testing.assert_allclose(lumped.first_moments[k6], 0.5 * 1.0 * r9, rtol=0, atol=1e-12)
    assert not np.any(lumped.first_moments[k5])  # the CONM1 has no translation-rotation coupling


# ------------------------------------------------------------------------------------------------------------
# unit conversion: the same model in mm and in m
# ------------------------------------------------------------------------------------------------------------

def write_satk_in_metres(tmp_path: Path) -> tuple[Path, Path]:
    """satk_bar rewritten in m-kg-s: what NASTRAN would have been given and would have written in SI.

    BDF: grid coordinates and the ROD radius x 1e-3, density kg/mm^3 -> kg/m^3 (x 1e9), E mN/mm^2 -> Pa
    (x 1e3), CONM2 mass unchanged (kg), PARAM,UNITSYS dropped. OP2: a mass-normalised SI run has
    Phi_SI^T M_SI Phi_SI = 1 kg m^2; the mm shapes give 1 kg mm^2 = 1e-6 kg m^2 after T x 1e-3 m/mm, so
    renormalising by 1e3 leaves the translations' numbers unchanged and multiplies the rotations by 1e3.
    Written with pyNastran's OP2 writer (eigenvectors only: no LAMA, which exercises the EIGRL NORM path).
    """
    from pyNastran.bdf.bdf import read_bdf
    from pyNastran.op2.op2 import read_op2

    model = read_bdf(str(SATK_BDF), xref=False, debug=None)
    for node in model.nodes.values():
        node.xyz = np.asarray(node.xyz, float) * 1e-3
    for prop in model.properties.values():
        prop.dim = [d * 1e-3 for d in prop.dim]  # PBARL: one station
    for mat in model.materials.values():
        mat.rho *= 1e9
        mat.e *= 1e3
    del model.params["UNITSYS"]
    bdf_si = tmp_path / "satk_si.bdf"
    model.write_bdf(str(bdf_si), size=16)
    op2 = read_op2(str(SATK_OP2), debug=None, build_dataframe=False, include_results=["eigenvectors"])
    op2.eigenvalues.clear()
    ev = op2.eigenvectors[3]
    ev.data[:, :, 3:] *= 1e3
    op2_si = tmp_path / "satk_si.op2"
    op2.write_op2(str(op2_si), post=-1, endian=b"<", nastran_format="nx")
    return bdf_si, op2_si


def test_unit_conversion_mm_against_m(modesets: dict[str, ModeSet], tmp_path: Path) -> None:
    """The mm-kg-s import of satk_bar equals the m-kg-s import of the same model written in metres: positions,
    masses and frequencies to the 16-digit BDF fields (1e-12); the modal coordinate differs by the SI mass
    normalisation (generalized masses 1e-6 vs 1 kg m^2), so shapes / sqrt(m_gen) and effective masses are
    compared, to float32 (the SI OP2 re-rounds the scaled rotations: 1e-6)."""
    mm = modesets["satk_bar"]
    bdf_si, op2_si = write_satk_in_metres(tmp_path)
    si = nas.read_nastran_modes(bdf_si, op2_si, "m-kg-s")
    assert si.extra["generalized_mass_source"].startswith("mass normalisation (EIGRL NORM=MASS")
    assert np.array_equal(si.frequencies_hz, mm.frequencies_hz)
    assert np.allclose(si.positions_A, mm.positions_A, rtol=0, atol=1e-15)
    assert np.allclose(si.grid_masses, mm.grid_masses, rtol=1e-12)
    assert np.allclose(si.generalized_masses, 1.0) and np.allclose(mm.generalized_masses, 1e-6)
    a = si.shapes / np.sqrt(si.generalized_masses)[:, None, None]
    b = mm.shapes / np.sqrt(mm.generalized_masses)[:, None, None]
    assert np.allclose(a, b, rtol=0, atol=1e-6 * np.abs(b).max())
    ta, tb = nas.mode_table(si), nas.mode_table(mm)
    for ra, rb in zip(ta.rows, tb.rows, strict=True):
        assert np.allclose(ra.effective_mass, rb.effective_mass, rtol=1e-6, atol=1e-6 * rb.effective_mass.max())
    assert ta.checks.total_mass_kg == pytest.approx(tb.checks.total_mass_kg, rel=1e-12)


def test_unit_system_scales_only_units() -> None:
    """The same files read as mm-t-s instead of mm-kg-s (no UNITSYS check: the PARAM is stripped by reading the
    model and removing it): masses x 1000, lengths unchanged, effective-mass fractions and frequencies equal."""
    model = nas.read_bdf_model(SATK_BDF)
    del model.params["UNITSYS"]
    op2 = nas.read_op2_results(SATK_OP2)
    kg = nas.modes_from_models(model, op2, "mm-kg-s")
    t = nas.modes_from_models(model, op2, "mm-t-s")
    assert np.allclose(t.grid_masses, 1e3 * kg.grid_masses, rtol=1e-15)
    assert np.allclose(t.generalized_masses, 1e3 * kg.generalized_masses, rtol=1e-15)
    assert np.array_equal(t.positions_A, kg.positions_A)
    fa = [r.fraction for r in nas.mode_table(t).rows]
    fb = [r.fraction for r in nas.mode_table(kg).rows]
    assert np.allclose(fa, fb, rtol=1e-12, atol=1e-15)


# ------------------------------------------------------------------------------------------------------------
# coordinate systems
# ------------------------------------------------------------------------------------------------------------

def test_grid_positions_through_cylindrical_and_spherical_cp(modesets: dict[str, ModeSet], tmp_path: Path) -> None:
    """satk_bar with its grids written in a rotated, shifted CORD2C and CORD2S (pyNastran computes the local
    coordinates) imports to the same positions: CP resolution through pyNastran's get_position."""
    from pyNastran.bdf.bdf import read_bdf

    model = read_bdf(str(SATK_BDF), xref=True, debug=None)
    model.add_cord2c(10, [5.0, -3.0, 2.0], [5.0, -3.0, 12.0], [15.0, 7.0, 2.0])
    model.add_cord2s(11, [-20.0, 1.0, 0.0], [-20.0, 11.0, 0.0], [-10.0, 1.0, 0.0])
    model.cross_reference()
    for nid, node in model.nodes.items():
        cid = 10 if nid % 2 else 11
        node.xyz = model.coords[cid].transform_node_to_local(node.get_position())
        node.cp, node.cp_ref = cid, model.coords[cid]
    path = tmp_path / "satk_cp.bdf"
    model.write_bdf(str(path), size=16)
    ms = nas.read_nastran_modes(path, SATK_OP2, "mm-kg-s")
    ref = modesets["satk_bar"]
    assert np.allclose(ms.positions_A, ref.positions_A, rtol=0, atol=1e-12)
    assert np.allclose(ms.shapes, ref.shapes, rtol=0, atol=1e-12)


def _cord2r_axes(origin: np.ndarray, zpoint: np.ndarray, xzpoint: np.ndarray) -> np.ndarray:
    """Columns: the CORD2R unit axes in basic (NASTRAN's definition: k along A->B, i in the plane of C)."""
    k = (zpoint - origin) / np.linalg.norm(zpoint - origin)
    j = np.cross(k, xzpoint - origin)
    j /= np.linalg.norm(j)
    return np.column_stack([np.cross(j, k), j, k])


def test_displacement_coordinate_systems(modesets: dict[str, ModeSet]) -> None:
    """Eigenvectors given in CD systems are rotated to basic. satk_bar's grids get CD = a rotated CORD2R
    (grids 4, 5), a tilted CORD2C (grids 6, 7) and a tilted CORD2S (tip grid 3 with its 5 kg): the test
    expresses the basic eigenvectors in those systems with its own axes (CORD2R definition; e_r, e_theta,
    e_z and e_R, e_theta, e_phi at the grid), and the import of the CD data must give back the original
    ModeSet (float32 data: 1e-6). For the rectangular system, pyNastran's own
    OP2.transform_displacements_to_global is an independent check of the same rotation."""
    model = nas.read_bdf_model(SATK_BDF)
    o_r, z_r, x_r = np.array([1.0, 2, 3]), np.array([2.0, 3, 5]), np.array([4.0, -1, 0])
    o_c, z_c, x_c = np.array([0.0, 10, 0]), np.array([1.0, 10, 10]), np.array([10.0, 0, 0])
    model.add_cord2r(20, o_r, z_r, x_r)
    model.add_cord2c(21, o_c, z_c, x_c)
    o_s, z_s, x_s = np.array([50.0, -20, 30]), np.array([50.0, -10, 30]), np.array([60.0, 0, 35])
    model.add_cord2s(22, o_s, z_s, x_s)
    model.cross_reference()
    op2 = nas.read_op2_results(SATK_OP2)
    ev = op2.eigenvectors[3]
    basic = np.array(ev.data, dtype=float)
    ids = ev.node_gridtype[:, 0]
    R_r = _cord2r_axes(o_r, z_r, x_r)
    R_cbase = _cord2r_axes(o_c, z_c, x_c)
    local = basic.copy()
    for k, nid in enumerate(ids):
        node = model.nodes[int(nid)]
        if nid in (4, 5):
            node.cd, node.cd_ref, R = 20, model.coords[20], R_r
        elif nid in (6, 7):
            p = R_cbase.T @ (node.get_position() - o_c)
            th = math.atan2(p[1], p[0])
            e = np.array([[math.cos(th), -math.sin(th), 0], [math.sin(th), math.cos(th), 0], [0, 0, 1]])
            node.cd, node.cd_ref, R = 21, model.coords[21], R_cbase @ e
        elif nid == 3:  # spherical (R, theta from z, phi): e_R, e_theta, e_phi
            R_sbase = _cord2r_axes(o_s, z_s, x_s)
            p = R_sbase.T @ (node.get_position() - o_s)
            th, ph = math.atan2(math.hypot(p[0], p[1]), p[2]), math.atan2(p[1], p[0])
            e_r = [math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)]
            e_t = [math.cos(th) * math.cos(ph), math.cos(th) * math.sin(ph), -math.sin(th)]
            e_p = [-math.sin(ph), math.cos(ph), 0.0]
            node.cd, node.cd_ref, R = 22, model.coords[22], R_sbase @ np.column_stack([e_r, e_t, e_p])
        else:
            continue
        local[:, k, :3] = basic[:, k, :3] @ R  # components along the local axes: R^T v
        local[:, k, 3:] = basic[:, k, 3:] @ R
    ev.data = local.astype(np.float32)
    ms = nas.modes_from_models(model, op2, "mm-kg-s", name=modesets["satk_bar"].name)
    ref = modesets["satk_bar"]
    assert np.allclose(ms.shapes, ref.shapes, rtol=0, atol=1e-6 * np.abs(ref.shapes).max())
    assert np.allclose(ms.generalized_masses, ref.generalized_masses, rtol=1e-12)

    # pyNastran's transform (rectangular CD only: its non-global cylindrical branch is not a reference)
    for nid in (6, 7, 3):
        model.nodes[nid].cd, model.nodes[nid].cd_ref = 0, model.coords[0]
    del model.coords[21], model.coords[22]
    op2b = nas.read_op2_results(SATK_OP2)
    data = np.array(op2b.eigenvectors[3].data, dtype=float)
    for k, nid in enumerate(ids):
        if nid in (4, 5):
            data[:, k, :3] = data[:, k, :3] @ R_r
            data[:, k, 3:] = data[:, k, 3:] @ R_r
    op2b.eigenvectors[3].data = data
    _, _, icd_transform = model.get_displacement_index()
    op2b.transform_displacements_to_global(icd_transform, model.coords, xyz_cid0=model.get_xyz_in_coord(cid=0))
    assert np.allclose(op2b.eigenvectors[3].data, basic, rtol=0, atol=1e-12)


def test_frame_from_coordinate_system(modesets: dict[str, ModeSet], tmp_path: Path) -> None:
    """frame=CID: A axes = the CORD2R's axes (here x_A = basic y, y_A = basic z, z_A = basic x); positions and
    shapes rotate, masses do not, effective-mass fractions permute with the axes."""
    from pyNastran.bdf.bdf import read_bdf

    model = read_bdf(str(SATK_BDF), xref=False, debug=None)
    model.add_cord2r(30, [7.0, 8.0, 9.0], [8.0, 8.0, 9.0], [7.0, 9.0, 9.0])
    path = tmp_path / "satk_frame.bdf"
    model.write_bdf(str(path), size=16)
    ms = nas.read_nastran_modes(path, SATK_OP2, "mm-kg-s", frame=30)
    ref = modesets["satk_bar"]
    C = np.array([[0.0, 1, 0], [0, 0, 1], [1, 0, 0]])
    assert np.allclose(ms.positions_A, ref.positions_A @ C.T, atol=1e-15)
    assert np.allclose(ms.shapes[:, :, :3], ref.shapes[:, :, :3] @ C.T, atol=1e-15)
    fa = np.array([r.fraction for r in nas.mode_table(ms).rows])
    fb = np.array([r.fraction for r in nas.mode_table(ref).rows])
    perm = [1, 2, 0, 4, 5, 3]
    assert np.allclose(fa, fb[:, perm], atol=1e-12)
    by_matrix = nas.read_nastran_modes(path, SATK_OP2, "mm-kg-s", frame=C)
    assert np.allclose(by_matrix.shapes, ms.shapes, rtol=0, atol=1e-15)
    assert np.allclose(by_matrix.grid_inertias, ms.grid_inertias, rtol=0, atol=1e-15)
    with pytest.raises(NastranImportError, match="frame must be a coordinate system id or a proper"):
        nas.read_nastran_modes(path, SATK_OP2, "mm-kg-s", frame=np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(NastranImportError, match="frame coordinate system 99"):
        nas.read_nastran_modes(path, SATK_OP2, "mm-kg-s", frame=99)


# ------------------------------------------------------------------------------------------------------------
# orthogonality, selection, the ModeSet invariants, save/load
# ------------------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("key", sorted(MODELS))
def test_reorthonormalisation(modesets: dict[str, ModeSet], key: str) -> None:
    """Before: float32 shapes against the lumped mass (beam/satk/plate/solid < 1e-7; extse04c's rigid-body
    modes 1.6e-5). After: exactly diag(m_gen) to double rounding, which the ModeSet invariant needs."""
    ms = modesets[key]
    before, after = float(ms.extra["orthogonality_error_before"]), float(ms.extra["orthogonality_error_after"])
    assert before < (1e-4 if key == "extse04c" else 1e-7)
    assert after < 1e-13
    G = np.einsum("ikc,k,jkc->ij", ms.shapes[:, :, :3], ms.grid_masses, ms.shapes[:, :, :3]) + np.einsum(
        "ika,kab,jkb->ij", ms.shapes[:, :, 3:], ms.grid_inertias, ms.shapes[:, :, 3:])
    assert np.allclose(G, np.diag(ms.generalized_masses), rtol=0, atol=1e-12 * ms.generalized_masses.max())
    assert nas.mode_table(ms).checks.orthogonality_max_offdiag < 1e-13


def test_reorthonormalisation_of_perturbed_shapes() -> None:
    """Shapes mixed by 1e-3 (as a poor float32 or a coupled-mass run could leave them): the error is reported
    before (about 1e-3), removed after, and the symmetric (Lowdin) correction moves the shapes by ~1e-3 only."""
    model = nas.read_bdf_model(BEAM_BDF)
    op2 = nas.read_op2_results(BEAM_OP2)
    ev = op2.eigenvectors[1]
    data = np.array(ev.data, dtype=float)
    mix = np.eye(10)
    mix[5, 0] = mix[0, 5] = 1e-3  # axial and first bending mode mixed: no effect on this cantilever
    mix[4, 6] = mix[6, 4] = 1e-3  # torsion mixed into bending
    mix[1, 3] = mix[3, 1] = 1e-3  # two bending modes in the same plane
    ev.data = np.einsum("ij,jkc->ikc", mix, data).astype(np.float32)
    ms = nas.modes_from_models(model, op2, "in-lbf-s")
    assert 1e-4 < float(ms.extra["orthogonality_error_before"]) < 1e-2
    assert float(ms.extra["orthogonality_error_after"]) < 1e-13
    ref = nas.modes_from_models(model, nas.read_op2_results(BEAM_OP2), "in-lbf-s")
    change = np.abs(ms.shapes - ref.shapes).max() / np.abs(ref.shapes).max()
    assert change < 5e-3


def test_selection_and_damping(modesets: dict[str, ModeSet]) -> None:
    """count / band_hz / damping go through ModeSet.select; 'count' beyond the OP2's modes is an error."""
    ms = nas.read_nastran_modes(BEAM_BDF, BEAM_OP2, "in-lbf-s", count=4, damping=[0.01, 0.02, 0.03, 0.04])
    assert ms.n_modes == 4 and np.allclose(ms.damping_ratios, [0.01, 0.02, 0.03, 0.04])
    assert np.array_equal(ms.frequencies_hz, modesets["beam_modes_m1"].frequencies_hz[:4])
    band = nas.read_nastran_modes(BEAM_BDF, BEAM_OP2, "in-lbf-s", band_hz=(1000.0, 5000.0), damping=0.005)
    assert band.n_modes == 4 and np.all(band.damping_ratios == 0.005)
    assert band.frequencies_hz.min() > 1000.0 and band.frequencies_hz.max() < 5000.0
    assert json.loads(band.extra["nastran_modes"]) == [3, 4, 5, 6]  # per-mode records follow the selection
    lumped = json.loads(band.extra["lumped_generalized_masses"])
    assert np.allclose(lumped, band.generalized_masses, rtol=1e-7)
    assert "selected NASTRAN modes [3, 4, 5, 6]" in band.source
    with pytest.raises(NastranImportError, match="20 modes asked, 10 available"):
        nas.read_nastran_modes(BEAM_BDF, BEAM_OP2, "in-lbf-s", count=20)


def test_interface_and_boundary(modesets: dict[str, ModeSet]) -> None:
    """The interface is the single SPC-clamped grid when there is one (grid 1 of beam and satk), positions are
    relative to it; free-free models need it named; 'cantilevered' for a free set is an error."""
    for key in ("beam_modes_m1", "satk_bar"):
        ms = modesets[key]
        assert ms.interface_grid == 1 and ms.boundary == "cantilevered"
        assert np.allclose(ms.positions_A[ms.interface_index], 0.0)
        assert np.all(ms.shapes[:, ms.interface_index, :] == 0.0)
    assert modesets["plate_py"].boundary == "free"
    assert modesets["solid_shell_bar"].boundary == "cantilevered"
    with pytest.raises(NastranImportError, match="no clamped grid; name the interface grid"):
        nas.read_nastran_modes(PLATE_BDF, PLATE_OP2, "in-lbf-s")
    with pytest.raises(NastranImportError, match=r"several clamped grids \[22, 23, 24, 25\]"):
        nas.read_nastran_modes(SSB_BDF, SSB_OP2, "in-lbf-s")
    with pytest.raises(NastranImportError, match="boundary='cantilevered' but interface grid 1 moves"):
        nas.read_nastran_modes(PLATE_BDF, PLATE_OP2, "in-lbf-s", interface_grid=1, boundary="cantilevered")
    with pytest.raises(NastranImportError, match="interface grid 999 is not in eigenvector table"):
        nas.read_nastran_modes(PLATE_BDF, PLATE_OP2, "in-lbf-s", interface_grid=999)


def test_scalar_points_and_basic_table(modesets: dict[str, ModeSet]) -> None:
    """extse04c: the 500 q-set SPOINTs of the eigenvector table are dropped, its BOPHIG table is already in
    basic, its 6 rigid-body modes come out at f ~ 0 (eigenvalues -3e-7 .. 9e-7 clipped)."""
    ms = modesets["extse04c"]
    assert ms.n_grids == 169 and ms.extra["dropped_scalar_points"] == "500"
    assert ms.extra["eigenvector_table"] == "BOPHIG"
    assert np.all(ms.frequencies_hz[:6] < 1e-3) and ms.frequencies_hz[6] > 100.0


def test_save_load_round_trip(modesets: dict[str, ModeSet], tmp_path: Path) -> None:
    """ModeSet.save/load keeps every array bit for bit, the extra record (strings) and the mode table."""
    for key, ms in modesets.items():
        path = ms.save(tmp_path / f"{key}.h5")
        back = ModeSet.load(path)
        for name in ("grid_ids", "positions_A", "grid_masses", "grid_inertias", "shapes", "frequencies_hz",
                     "generalized_masses", "damping_ratios"):
            assert np.array_equal(getattr(back, name), getattr(ms, name)), (key, name)
        assert (back.interface_grid, back.boundary, back.source, back.name) == \
            (ms.interface_grid, ms.boundary, ms.source, ms.name)
        assert back.extra == ms.extra
        assert nas.format_mode_table(back) == nas.format_mode_table(ms)


def test_format_mode_table(modesets: dict[str, ModeSet]) -> None:
    """The printed table: one line per mode with frequency, generalized mass and the six fractions and their
    cumulative sums; the checks (orthogonality, total vs BDF mass, reference mass, sums) below it."""
    text = nas.format_mode_table(modesets["satk_bar"])
    lines = text.splitlines()
    assert lines[0] == "pn_mwe_s-solution_1"
    assert lines[1].startswith("  NASTRAN pn_mwe_s-solution_1.dat + pn_mwe_s-solution_1.op2 (mm-kg-s)")
    mode_lines = [x for x in lines if re.match(r"^\s+\d+\s+\d+\.\d{4}", x)]
    assert len(mode_lines) == 3
    assert "89.5607" in mode_lines[0] and "1044.7596" in mode_lines[2]
    assert "total lumped mass 5.08517 kg, BDF (mass_properties) 5.08517 kg" in text
    assert "mass orthogonality: max off-diagonal" in text
    assert "rigid-body mode" in nas.format_mode_table(modesets["plate_py"])
    assert max(len(x) for x in lines) <= 120


# ------------------------------------------------------------------------------------------------------------
# corrupt, truncated and inconsistent files
# ------------------------------------------------------------------------------------------------------------

def test_truncated_op2(tmp_path: Path) -> None:
    """An OP2 cut at 30/60/90 % is an error naming the file (and the table pyNastran was in, when known)."""
    raw = SATK_OP2.read_bytes()
    for frac in (0.3, 0.6, 0.9):
        path = tmp_path / f"cut{int(100 * frac)}.op2"
        path.write_bytes(raw[: int(len(raw) * frac)])
        with pytest.raises(NastranImportError, match=rf"{re.escape(str(path))}: truncated or corrupt"):
            nas.read_nastran_modes(SATK_BDF, path, "mm-kg-s")


def test_not_an_op2(tmp_path: Path) -> None:
    path = tmp_path / "text.op2"
    path.write_text("this is not an OP2\n" * 20)
    with pytest.raises(NastranImportError, match="not a readable OP2"):
        nas.read_nastran_modes(SATK_BDF, path, "mm-kg-s")
    with pytest.raises(NastranImportError, match="OP2 file not found"):
        nas.read_nastran_modes(SATK_BDF, tmp_path / "missing.op2", "mm-kg-s")


@pytest.mark.parametrize("op2", [DATA / "solid_shell_bar" / "static_solid_shell_bar_kelm.op2",
                                 DATA / "extse04c_cb_plate" / "extse04c_cnv2_0.op2"])
def test_op2_without_eigenvectors(op2: Path) -> None:
    """Real OP2 files without a real-eigenvector table (a SOL 101 run with KGG, an external-SE conversion)."""
    with pytest.raises(NastranImportError, match=rf"{re.escape(str(op2))}: no real eigenvector table"):
        nas.read_nastran_modes(SATK_BDF, op2, "mm-kg-s")


def test_op2_with_nan_or_inconsistent_lama() -> None:
    """In-memory corruption of a read OP2: NaN in the eigenvectors; LAMA eigenvalues that are not the table's."""
    model = nas.read_bdf_model(SATK_BDF)
    op2 = nas.read_op2_results(SATK_OP2)
    op2.eigenvectors[3].data[1, 3, 2] = np.nan
    with pytest.raises(NastranImportError, match="OUGV1 holds non-finite values"):
        nas.modes_from_models(model, op2, "mm-kg-s")
    op2 = nas.read_op2_results(SATK_OP2)
    next(iter(op2.eigenvalues.values())).eigenvalues[2] *= 1.5
    with pytest.raises(NastranImportError, match="LAMA eigenvalue table does not match the eigenvector table"):
        nas.modes_from_models(model, op2, "mm-kg-s")


def test_bdf_and_op2_that_do_not_match(tmp_path: Path) -> None:
    """Mismatched pairs, each reported with the file and the cards or table concerned:
    - the beam OP2 with the satk BDF: OP2 grids 8-12 have no GRID card;
    - the satk OP2 with the beam BDF: CBAR/CBEAM mass on grids 8-11 that the eigenvector table lacks;
    - the beam deck with grid 5 moved: the OP2's geometry table (BGPDT) has it elsewhere;
    - satk with a 10x heavier tip CONM2: the modes were mass-normalised with another mass (generalized mass
      check, since the shapes of this simple model stay mass-orthogonal for any tip mass)."""
    with pytest.raises(NastranImportError, match=r"has grids that .*pn_mwe_s-solution_1.dat does not define "
                                                 r"\(GRID cards\): \[8, 9, 10, 11, 12\]"):
        nas.read_nastran_modes(SATK_BDF, BEAM_OP2, "mm-kg-s")
    with pytest.raises(NastranImportError, match=r"beam_modes.dat: mass on grids that the eigenvector table does "
                                                 r"not have: 8 \(CBAR 7\)"):
        nas.read_nastran_modes(BEAM_BDF, SATK_OP2, "in-lbf-s")
    shutil.copy(BEAM_BDF, tmp_path / "beam_modes.dat")
    blk = (DATA / "beam_modes" / "cbar_cbeam.blk").read_text()
    (tmp_path / "cbar_cbeam.blk").write_text(blk.replace("GRID           5       0 4.00000",
                                                         "GRID           5       0 4.20000"))
    with pytest.raises(NastranImportError, match=r"GRID 5 is at \[4.2, 0.0, 0.0\] but the OP2 geometry table "
                                                 r"\(BGPDT\)"):
        nas.read_nastran_modes(tmp_path / "beam_modes.dat", BEAM_OP2, "in-lbf-s")
    heavy = tmp_path / "satk_heavy.dat"
    heavy.write_text(SATK_BDF.read_text().replace("CONM2          7       3       05.000000",
                                                  "CONM2          7       3       050.00000"))
    with pytest.raises(NastranImportError, match=r"lumped mass gives generalized masses 9.96\d* times those of "
                                                 r"the OP2 \(LAMA\)"):
        nas.read_nastran_modes(heavy, SATK_OP2, "mm-kg-s")


def test_corrupt_or_truncated_bdf(tmp_path: Path) -> None:
    """BDF problems name the file and, where pyNastran says, the card: a CBAR whose PBARL is missing, a deck
    cut in the middle of a card, a cut before the bulk data, a missing file."""
    text = SATK_BDF.read_text()
    bad = tmp_path / "missing_prop.dat"
    bad.write_text(text.replace("PBARL          1       1", "PBARL          9       1"))
    with pytest.raises(NastranImportError, match=r"missing_prop.dat: cannot read the BDF: CrossReferenceError.*"
                                                 r"pid=1 not found, which is required by CBAR eid=2"):
        nas.read_nastran_modes(bad, SATK_OP2, "mm-kg-s")
    cut = tmp_path / "cut.dat"
    cut.write_text(text[: int(0.62 * len(text))])
    with pytest.raises(NastranImportError, match=r"cut.dat: cannot read the BDF"):
        nas.read_nastran_modes(cut, SATK_OP2, "mm-kg-s")
    cut.write_text(text[: int(0.3 * len(text))])
    with pytest.raises(NastranImportError, match=r"cut.dat: cannot read the BDF"):
        nas.read_nastran_modes(cut, SATK_OP2, "mm-kg-s")
    with pytest.raises(NastranImportError, match="BDF file not found"):
        nas.read_nastran_modes(tmp_path / "nope.dat", SATK_OP2, "mm-kg-s")


# ------------------------------------------------------------------------------------------------------------
# OP4 Craig-Bampton matrices
# ------------------------------------------------------------------------------------------------------------

def test_op4_craig_bampton() -> None:
    """se_test_n11.op4: 11 boundary grids (SECONCT/EXTRN of se_test_n11.asm/.pch) = 66 DOF, then 39 modal DOF
    (SPOINT 20111101 THRU 20111139). KAA and MAA are symmetric (as written: exactly); the fixed-interface
    frequencies are those of (K_qq, M_qq): M_qq = 1 and K_qq diagonal (off-diagonals 1e-3 of entries 1e6-1e8
    are the OP4's rounding), so f = sqrt(K_ii)/2 pi to 1e-9, and every (omega^2, phi) solves K phi = omega^2 M phi.
    Units: the deck is m-kg-s (metre grid coordinates, GRAV 9.81); read as mm-t-s the matrices scale
    (K_tt x 1e3 N/m per N/mm, modal K x 1e-3 for t mm^2) and the frequencies do not change."""
    import scipy.linalg

    cb = nas.read_op4_craig_bampton(CB_OP4, "m-kg-s")
    assert (cb.n_boundary, cb.n_modal) == (66, 39)
    assert cb.mug1 is not None and cb.mug1.shape == (66, 105)
    for A in (cb.kaa, cb.maa):
        assert np.abs(A - A.T).max() <= 1e-12 * np.abs(A).max()
    Kq, Mq = cb.kaa[66:, 66:], cb.maa[66:, 66:]
    assert np.allclose(Mq, np.eye(39), atol=1e-12)
    assert np.allclose(cb.frequencies_hz, np.sort(np.sqrt(np.diag(Kq))) / (2 * np.pi), rtol=1e-9)
    w2, phi = scipy.linalg.eigh(Kq, Mq)
    assert np.allclose(np.sqrt(w2) / (2 * np.pi), cb.frequencies_hz, rtol=1e-12)
    assert np.abs(Kq @ phi - Mq @ phi * w2).max() <= 1e-9 * w2.max()
    assert 365.0 < cb.frequencies_hz[0] < 366.0
    mm = nas.read_op4_craig_bampton(CB_OP4, "mm-t-s")
    assert np.allclose(mm.frequencies_hz, cb.frequencies_hz, rtol=1e-12)
    assert mm.kaa[0, 0] == pytest.approx(1e3 * cb.kaa[0, 0], rel=1e-12)
    assert mm.kaa[-1, -1] == pytest.approx(1e-3 * cb.kaa[-1, -1], rel=1e-12)
    assert mm.maa[0, 3] == pytest.approx(cb.maa[0, 3], rel=1e-12)  # kg m <- t mm: 1e3 * 1e-3


def test_op4_errors(tmp_path: Path) -> None:
    """A truncated OP4, and an OP4 that lacks KAA (its first matrix cut off), name the file and the matrix."""
    lines = CB_OP4.read_text().splitlines(keepends=True)
    cut = tmp_path / "cut.op4"
    cut.write_text("".join(lines[: len(lines) // 2]))
    with pytest.raises(NastranImportError, match=r"cut.op4: cannot read the OP4"):
        nas.read_op4_craig_bampton(cut, "m-kg-s")
    start = next(i for i, x in enumerate(lines) if "MAA" in x[:40])
    no_kaa = tmp_path / "no_kaa.op4"
    no_kaa.write_text("".join(lines[start:]))
    with pytest.raises(NastranImportError, match=r"no_kaa.op4: no KAA matrix in the OP4"):
        nas.read_op4_craig_bampton(no_kaa, "m-kg-s")


def test_command_line(capsys: pytest.CaptureFixture[str]) -> None:
    """``python nastran.py BDF OP2 --units ...`` prints the mode table; import errors print and return 1."""
    assert nas.main([str(SATK_BDF), str(SATK_OP2), "--units", "mm-kg-s"]) == 0
    assert "1044.7596" in capsys.readouterr().out
    assert nas.main([str(PLATE_BDF), str(PLATE_OP2), "--units", "in-lbf-s"]) == 1
    assert "name the interface grid" in capsys.readouterr().out


# ------------------------------------------------------------------------------------------------------------
# unit system from PARAM,UNITSYS; boundary checks; Craig-Bampton OP4 as an appendage
# ------------------------------------------------------------------------------------------------------------

def test_units_from_param_unitsys(satk_tables: dict[str, np.ndarray], tmp_path: Path) -> None:
    """Without ``units`` the unit system is the deck's PARAM,UNITSYS. The shared satk_bar and extse04c decks say
    ``PARAM UNITSYS MN-MM`` (mm, kg, s, mN). The reference that the units came out right is NASTRAN's own: the
    satk OP2's RBMASSS (kg, kg mm, kg mm^2) against the mode table's reference rigid-body mass converted back
    with the mm-kg-s factors written out here, 1e-9 (the same sums, float64, as in
    test_satk_effective_masses_against_nastran_tables; a wrong length unit is off by 1e3 to 1e6), and its LAMA
    generalized masses (1.0, NORM=MASS) as 1.0 kg mm^2 = 1e-6 kg m^2 to float32 precision.

    No shared deck has another UNITSYS than MN-MM, so a copy of beam_modes (Simcenter 2019.2, in-lbf-s: E 3e7 psi)
    with ``PARAM,UNITSYS,LBF-IN`` added is written in a temporary folder: it must read as in-lbf-s (F06
    frequencies) and refuse mm-kg-s; with an unknown UNITSYS value the units must be named."""
    ms = nas.read_nastran_modes(SATK_BDF, SATK_OP2, bar_rotary_inertia=True)
    assert ms.extra["nastran_units"] == "mm-kg-s"
    ref = nas.mode_table(ms).checks.reference_mass
    to_nastran = np.array([1.0] * 3 + [1e6] * 3)  # kg -> kg, kg m^2 -> kg mm^2
    assert np.allclose(ref * to_nastran, np.diag(satk_tables["RBMASSS"]), rtol=1e-9, atol=0)
    assert np.allclose(ms.generalized_masses, 1e-6, rtol=4 * FLOAT32, atol=0)
    extse = nas.read_nastran_modes(EXTSE_BDF, EXTSE_OP2, interface_grid=1)
    assert extse.extra["nastran_units"] == "mm-kg-s"

    for name in ("beam_modes.dat", "cbar_cbeam.blk"):
        shutil.copy(DATA / "beam_modes" / name, tmp_path / name)
    deck = tmp_path / "beam_modes.dat"
    text = BEAM_BDF.read_text()
    start = text.upper().index("BEGIN BULK")
    line_end = text.index("\n", start) + 1
    deck.write_text(text[:line_end] + "PARAM,UNITSYS,LBF-IN\n" + text[line_end:])
    beam = nas.read_nastran_modes(deck, BEAM_OP2)
    assert beam.extra["nastran_units"] == "in-lbf-s"
    rows = f06_real_eigenvalues(BEAM_F06)
    assert beam.frequencies_hz[0] == pytest.approx(float(rows[0]["cycles"]), rel=half_unit_rel(rows[0]["cycles"])
                                                   + FLOAT32)
    with pytest.raises(NastranImportError, match=r"beam_modes.dat: PARAM,UNITSYS,LBF-IN means in-lbf-s, but "
                                                 r"units='mm-kg-s' was given"):
        nas.read_nastran_modes(deck, BEAM_OP2, "mm-kg-s")
    deck.write_text(text[:line_end] + "PARAM,UNITSYS,KGF-CM\n" + text[line_end:])
    with pytest.raises(NastranImportError, match=r"PARAM,UNITSYS,KGF-CM is not a unit system this importer knows"):
        nas.read_nastran_modes(deck, BEAM_OP2)
    with pytest.warns(UserWarning, match="KGF-CM is unknown here"):
        nas.read_nastran_modes(deck, BEAM_OP2, "in-lbf-s")
    # a deck without PARAM,UNITSYS and no units: the error names the ways to give them
    with pytest.raises(NastranImportError, match=r"plate_py.dat: the deck has no PARAM,UNITSYS.*--units on the "
                                                 r"command line, nastran_units in a scenario"):
        nas.read_nastran_modes(PLATE_BDF, PLATE_OP2, interface_grid=1)


def rigid_motion_share(ms: ModeSet) -> np.ndarray:
    """Per mode, the share of its kinetic energy (mass-weighted norm) that rigid motions about the interface
    carry: the M-orthogonal projection onto the six rigid-body vectors, written out here (u = t + theta x r)."""
    n = ms.n_grids
    D = np.zeros((6 * n, 6))
    M = np.zeros((6 * n, 6 * n))
    for k, (r, m, J) in enumerate(zip(ms.positions_A, ms.grid_masses, ms.grid_inertias, strict=True)):
        S = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        D[6 * k:6 * k + 6] = np.block([[np.eye(3), -S], [np.zeros((3, 3)), np.eye(3)]])
        M[6 * k:6 * k + 3, 6 * k:6 * k + 3] = m * np.eye(3)
        M[6 * k + 3:6 * k + 6, 6 * k + 3:6 * k + 6] = J
    Phi = ms.shapes.reshape(ms.n_modes, 6 * n).T
    L = D.T @ M @ Phi
    return np.einsum("ji,jk,ki->i", L, np.linalg.pinv(D.T @ M @ D), L) / np.einsum("ji,jk,ki->i", Phi, M, Phi)


def test_free_free_sets_are_refused_as_appendages(modesets: dict[str, ModeSet]) -> None:
    """plate_py and extse04c are free-free (README: 'free-free' plates): a free body has six rigid-body DOF, so
    NASTRAN finds six ~0 Hz modes. The refusal names exactly those six: checked independently here, their shapes
    are rigid motions (rigid_motion_share 1 to the float32 orthogonality of the OP2, 1e-5) and the next mode is
    elastic (share < 0.5). Keeping only the elastic modes does not help: the interface grid still moves."""
    for key in ("plate_py", "extse04c"):
        ms = modesets[key]
        share = rigid_motion_share(ms)
        assert np.allclose(share[:6], 1.0, atol=1e-5) and share[6] < 0.5, key
        assert ms.rigid_body_modes() == [0, 1, 2, 3, 4, 5], key
        assert ms.boundary_problem() is None  # 'free' is what the data are
        problem = ms.appendage_problem()
        assert problem is not None and problem.startswith("a free-free mode set (boundary 'free': 6 rigid-body")
        assert "1 (0 Hz)" in problem and "expected the modes of the appendage clamped at its interface grid" in problem
        elastic = ms.select(band_hz=(1.0, 1e9))
        assert elastic.rigid_body_modes() == []
        assert "interface grid moves in the elastic modes" in elastic.appendage_problem()
    for key in ("beam_modes_m1", "satk_bar", "solid_shell_bar"):  # clamped in NASTRAN: accepted
        assert modesets[key].appendage_problem() is None, key
        assert rigid_motion_share(modesets[key]).max() < 1 - 1e-5, key


def test_boundary_is_checked_at_load(modesets: dict[str, ModeSet], tmp_path: Path) -> None:
    """A mode-set file whose 'boundary' contradicts its data fails at ModeSet.load, naming the file and what was
    expected: plate_py relabelled 'cantilevered' (its 6 rigid-body modes and its moving interface grid), its
    elastic modes relabelled (the interface grid moves), satk_bar relabelled 'free' (NASTRAN clamped grid 1 with
    an SPC1 123456: it is fixed in every mode and nothing is at 0 Hz)."""
    import dataclasses

    from ggncs_mb.flexible.modeset import ModeSetError

    plate = modesets["plate_py"]
    path = dataclasses.replace(plate, boundary="cantilevered").save(tmp_path / "plate_as_cantilever.h5")
    with pytest.raises(ModeSetError, match=rf"{re.escape(str(path))}: boundary 'cantilevered' but the mode set has 6 "
                                           r"rigid-body \(~0 Hz\) mode\(s\): 1 \(0 Hz\).* and the interface grid 1 "
                                           r"moves in mode\(s\) .*expected the modes of the appendage clamped"):
        ModeSet.load(path)
    elastic = dataclasses.replace(plate.select(band_hz=(1.0, 1e9)), boundary="cantilevered")
    path = elastic.save(tmp_path / "plate_elastic.h5")
    with pytest.raises(ModeSetError, match=r"plate_elastic.h5: boundary 'cantilevered' but the interface "
                                           r"grid 1 moves in mode\(s\) 1 \(6.33e\+03 Hz\)"):
        ModeSet.load(path)
    path = dataclasses.replace(modesets["satk_bar"], boundary="free").save(tmp_path / "satk_as_free.h5")
    with pytest.raises(ModeSetError, match=r"satk_as_free.h5: boundary 'free' but the interface grid 1 is fixed in "
                                           r"every mode .*expected boundary 'cantilevered'"):
        ModeSet.load(path)
    for key, ms in modesets.items():  # every consistent set still loads
        assert ModeSet.load(ms.save(tmp_path / f"{key}.h5")).boundary == ms.boundary


def test_craig_bampton_op4_is_refused_as_an_appendage() -> None:
    """se_test_n11.op4 holds KAA/MAA of 66 boundary DOF (11 grids, SECONCT of se_test_n11.asm) and 39 modal DOF
    (SPOINTs), MUG1 for the 11 boundary grids only (test_op4_craig_bampton): nothing to build a grid-based
    appendage from. The reason names the file, the sizes and what is expected instead."""
    text = nas.craig_bampton_appendage_problem(CB_OP4, "m-kg-s")
    assert text.startswith(f"{CB_OP4}: a Craig-Bampton OP4 (KAA, MAA: 66 boundary DOF of 11 grid(s) and 39 "
                           "fixed-interface modes")
    assert "MUG1 recovers 11 boundary grid(s) only" in text
    assert "expected a mode-set file (.h5) or the SOL 103 results (BDF and OP2)" in text


def test_command_line_units_from_the_deck(capsys: pytest.CaptureFixture[str]) -> None:
    """The module's own command line: --units is optional for a deck with PARAM,UNITSYS (satk_bar: MN-MM)."""
    assert nas.main([str(SATK_BDF), str(SATK_OP2)]) == 0
    assert "(mm-kg-s)" in capsys.readouterr().out
    assert nas.main([str(SATK_BDF), str(SATK_OP2), "--bar-rotary-inertia"]) == 0
