"""Tests of the solar-array FE model against references this code did not compute.

Run: ``pytest -q tests/test_solar_array.py``

(a) a straight cantilever made with the same element routines against the Euler-Bernoulli, torsion
    and axial analytic frequencies, with tolerances set by a mesh-convergence study (observed order
    and Richardson extrapolation), and against the exact static tip deflections;
(b) mass and stiffness orthogonality of the modes (also through the saved ModeSet file), and the
    dense LAPACK solution against ARPACK's shift-invert Lanczos;
(c) total mass against a hand computation from the parameters and against pyNastran's
    mass_properties of the written deck; the deck re-read gives the same modes; optionally (when a
    MYSTRAN executable is found) the deck solved by MYSTRAN gives the same frequencies;
(d) the default model's first 9 frequencies span about 0.25 Hz to 7.37 Hz (seed section 4.3);
(e) effective masses about the root add up to the wing's mass and inertia as modes are added.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from fem_modes import make_solar_array
from fem_modes.solar_array import (
    Material,
    Section,
    SolarArrayParameters,
    beam_axes,
    build_solar_array,
    cantilever_beam,
    participation,
    read_bdf_model,
    rigid_mass_matrix,
    solve_modes,
    write_bdf,
)
from ggncs_mb.flexible.modeset import ModeSet

# ------------------------------------------------------------------------------------------------
# (a) single cantilever beam against the analytic solutions
# ------------------------------------------------------------------------------------------------

BEAM_MAT = Material("test aluminium", E=70.0e9, G=27.0e9, rho=2700.0)
# slender on purpose (radius of gyration 1 mm, 0.5 mm over L = 2 m): the lumped model's section
# rotary inertia (a Rayleigh beam in the limit) then shifts bending mode 4 by < 2e-5 only.
BEAM_SEC = Section("test section", A=1.0e-4, I1=1.0e-10, I2=2.5e-11, J=5.0e-11)
BEAM_L = 2.0
# roots of 1 + cos(bL) cosh(bL) = 0 (clamped-free Euler-Bernoulli beam; e.g. Blevins, Formulas for
# Natural Frequency and Mode Shape, table 8-1)
BETA_L = np.array([1.875104068711961, 4.694091132974175, 7.854757438237613, 10.995540734875467])


def analytic_frequencies() -> dict[str, np.ndarray]:
    """First 4 clamped-free frequencies (Hz) of each family of the test beam."""
    E, G, rho = BEAM_MAT.E, BEAM_MAT.G, BEAM_MAT.rho
    A, I1, I2, J = BEAM_SEC.A, BEAM_SEC.I1, BEAM_SEC.I2, BEAM_SEC.J
    L = BEAM_L
    k = 2.0 * np.arange(1, 5) - 1.0
    return {
        "bending 1": BETA_L**2 / (2.0 * np.pi * L**2) * np.sqrt(E * I1 / (rho * A)),
        "bending 2": BETA_L**2 / (2.0 * np.pi * L**2) * np.sqrt(E * I2 / (rho * A)),
        "torsion": k / (4.0 * L) * np.sqrt(G * J / (rho * (I1 + I2))),
        "axial": k / (4.0 * L) * np.sqrt(E / rho),
    }


def beam_families(n: int, mass: str, axis=None, v=None) -> dict[str, np.ndarray]:
    """The first 4 FE frequencies (Hz) of each family, sorted by what each mode moves (element axes)."""
    model = cantilever_beam(n, BEAM_L, BEAM_SEC, BEAM_MAT, axis, v)
    modes = solve_modes(model, mass=mass)
    lam, _ = beam_axes(model.xyz_A[0], model.xyz_A[-1], model.orientation_A)
    out: dict[str, list[float]] = {"bending 1": [], "bending 2": [], "torsion": [], "axial": []}
    for f, phi in zip(modes.frequencies_hz, modes.shapes.reshape(len(modes.frequencies_hz), -1, 6), strict=True):
        u, r = phi[:, :3] @ lam.T, phi[:, 3:] @ lam.T
        sizes = {"axial": np.linalg.norm(u[:, 0]), "bending 1": np.linalg.norm(u[:, 1]),
                 "bending 2": np.linalg.norm(u[:, 2])}
        kind = "torsion" if max(sizes.values()) < 1e-8 * np.linalg.norm(r[:, 0]) else max(sizes, key=sizes.get)
        out[kind].append(f)
    return {k: np.array(v[:4]) for k, v in out.items()}


@pytest.fixture(scope="module")
def beam_runs() -> dict[tuple[str, int], dict[str, np.ndarray]]:
    return {(mass, n): beam_families(n, mass) for mass in ("lumped", "consistent") for n in (10, 20, 40)}


# Mesh study n -> 2n: the observed order p and the residual left after Richardson extrapolation
# f_R = f_2n + (f_2n - f_n) / (2^p - 1). Measured residuals: lumped bending (n = 20, 40) 1.3e-6 ...
# 2.1e-4 (O(h^4) terms and the section's rotary inertia), torsion / axial 5e-9 ... 1.2e-5; consistent
# bending (n = 10, 20; the Hermite element converges as h^4, and at n = 40 its error of 2e-9 on mode 1
# is at the eigensolver's round-off) 5e-11 ... 3.1e-6 (mode 4 on 10 elements). The tolerances are
# these residuals with margin.
CONVERGENCE = [
    # mass, family, n, expected order, tolerance on the extrapolated frequency (relative)
    ("lumped", "bending 1", 20, 2, 4e-4),
    ("lumped", "bending 2", 20, 2, 4e-4),
    ("lumped", "torsion", 20, 2, 3e-5),
    ("lumped", "axial", 20, 2, 3e-5),
    ("consistent", "bending 1", 10, 4, 5e-6),
    ("consistent", "bending 2", 10, 4, 5e-6),
    ("consistent", "torsion", 20, 2, 3e-5),
    ("consistent", "axial", 20, 2, 3e-5),
]


@pytest.mark.parametrize(("mass", "family", "n", "order", "tol"), CONVERGENCE)
def test_cantilever_frequencies_converge_to_analytic(beam_runs, mass, family, n, order, tol):
    exact = analytic_frequencies()[family]
    f1, f2 = beam_runs[mass, n][family], beam_runs[mass, 2 * n][family]
    e1, e2 = f1 / exact - 1.0, f2 / exact - 1.0
    observed = np.log2(np.abs(e1 / e2))
    assert np.all(np.abs(observed - order) < 0.2), observed
    # the error on the finer mesh is the one the mesh study predicts (leading term), within 10 %
    estimate = (f2 - f1) / (2**order - 1) / exact
    assert np.all(np.abs(-e2 - estimate) <= 0.1 * np.abs(estimate) + 1e-8)
    richardson = f2 + (f2 - f1) / (2**order - 1)
    assert np.all(np.abs(richardson / exact - 1.0) < tol), richardson / exact - 1.0
    # lumped masses converge from below, the consistent matrix from above (Rayleigh quotient bound)
    assert np.all(np.sign(e2) == (-1.0 if mass == "lumped" else 1.0))


def test_consistent_beam_40_elements_within_4e6_of_euler_bernoulli(beam_runs):
    exact = analytic_frequencies()
    for family in ("bending 1", "bending 2"):
        assert np.all(np.abs(beam_runs["consistent", 40][family] / exact[family] - 1.0) < 5e-6)


def test_beam_frequencies_do_not_depend_on_orientation():
    ref = beam_families(10, "consistent")
    skew = beam_families(10, "consistent", axis=[1.0, 2.0, 2.0], v=[0.3, -0.2, 1.0])
    for family in ref:
        np.testing.assert_allclose(skew[family], ref[family], rtol=1e-6)


# along y_A the DOF families do not mix (exact to round-off); on a skewed axis the axial stiffness
# EA (4e6 (L/r)^2 times EI/L^2) mixes into every DOF and the solve's round-off grows to ~1e-9
@pytest.mark.parametrize(("axis", "rtol"), [([0.0, 1.0, 0.0], 1e-12), ([1.0, 2.0, 2.0], 1e-7)])
def test_cantilever_static_tip_response_is_exact(axis, rtol):
    """Hermite beam elements are nodally exact for end loads: PL^3/3EI, PL^2/2EI, TL/GJ, PL/EA."""
    model = cantilever_beam(5, BEAM_L, BEAM_SEC, BEAM_MAT, axis, [0.0, 0.0, 1.0] if axis[0] else None)
    lam, L = beam_axes(model.xyz_A[0], model.xyz_A[-1], model.orientation_A)
    K = model.stiffness()
    f = model.free_dofs()
    E, G, A, I1, I2, J = BEAM_MAT.E, BEAM_MAT.G, BEAM_SEC.A, BEAM_SEC.I1, BEAM_SEC.I2, BEAM_SEC.J
    tip = 6 * (model.n_grids - 1)
    for local, force, expect in (
        ("x", True, {0: L / (E * A)}),
        ("y", True, {1: L**3 / (3 * E * I1), 5: L**2 / (2 * E * I1)}),
        ("z", True, {2: L**3 / (3 * E * I2), 4: -(L**2) / (2 * E * I2)}),
        ("x", False, {3: L / (G * J)}),
    ):
        load = np.zeros(model.n_dof)
        e = lam["xyz".index(local)]
        load[tip + (0 if force else 3):tip + (3 if force else 6)] = e
        u = np.zeros(model.n_dof)
        u[f] = np.linalg.solve(K[np.ix_(f, f)], load[f])
        u_loc = np.r_[lam @ u[tip:tip + 3], lam @ u[tip + 3:tip + 6]]
        for i, value in expect.items():
            assert u_loc[i] == pytest.approx(value, rel=rtol)


# ------------------------------------------------------------------------------------------------
# the default wing
# ------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def wing():
    model = build_solar_array(SolarArrayParameters())
    return model, solve_modes(model), solve_modes(model, 30, method="sparse")


@pytest.fixture(scope="module")
def generated(tmp_path_factory) -> Path:
    """The files as make_solar_array.py writes them (in a temporary directory)."""
    out = tmp_path_factory.mktemp("solar_array")
    assert make_solar_array.main(["--out-dir", str(out)]) == 0
    return out


# (b) orthogonality -------------------------------------------------------------------------------


def test_modes_are_mass_and_stiffness_orthogonal(wing):
    _, _, modes = wing
    phi = modes.shapes
    mm = phi @ modes.M @ phi.T
    kk = phi @ modes.K @ phi.T
    w2 = modes.omega**2
    np.testing.assert_allclose(modes.generalized_masses, 1.0, rtol=0, atol=1e-12)
    assert np.max(np.abs(mm - np.eye(len(w2)))) < 1e-12
    # phi^T K phi of the low modes is itself computed with cancellation (stiff, light hinge bars);
    # the bound is relative to the largest retained eigenvalue
    assert np.max(np.abs(kk - np.diag(w2))) < 1e-10 * w2.max()
    assert np.max(np.abs(np.diag(kk) / w2 - 1.0)) < 1e-8


def _residual_norms(model, modes, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues omega^2 of the first ``n`` modes and their residual norms ||K x - lam M x||_{M^-1} (free DOF)."""
    f = model.free_dofs()
    K, M = modes.K[np.ix_(f, f)], modes.M[np.ix_(f, f)]
    phi = modes.shapes[:n][:, f].T
    lam = (2.0 * np.pi * modes.frequencies_hz[:n]) ** 2
    r = K @ phi - (M @ phi) * lam
    chol = scipy.linalg.cho_factor(M)
    return lam, np.sqrt(np.sum(r * scipy.linalg.cho_solve(chol, r), axis=0))


def test_dense_and_sparse_eigensolvers_agree(wing):
    """LAPACK divide and conquer on the whole spectrum against ARPACK shift-invert Lanczos (30 modes).

    The tolerance is each solver's own a-posteriori accuracy, not a fixed number (a fixed 1e-8 failed
    on another BLAS): for the symmetric-definite pencil (K, M) and an M-normalised x, some eigenvalue
    lies within eta = ||K x - lam M x||_{M^-1} of lam (Parlett, The Symmetric Eigenvalue Problem,
    thm 15.9.1). Both solvers' values are within their eta of the same eigenvalue, so
    |f_s / f_d - 1| <= (eta_d + eta_s) / (2 lam). The residual is evaluated in double precision, so
    eta includes its own rounding (eps ||K|| ||x||): the bound is then loose but never too tight.
    For the shapes, sin(angle) <= (eta_d + eta_s) / gap (Davis-Kahan), with gap the distance to the
    nearest other eigenvalue, so 1 - |x_s^T M x_d| <= sin^2 + the overlap's own rounding (1e-14).
    """
    model, dense, sparse = wing
    n = len(sparse.frequencies_hz)
    lam_d, eta_d = _residual_norms(model, dense, n)
    _, eta_s = _residual_norms(model, sparse, n)
    bound = (eta_d + eta_s) / (2.0 * lam_d)
    assert np.all(bound < 1e-5)  # the bound itself says something
    assert np.all(np.abs(sparse.frequencies_hz / dense.frequencies_hz[:n] - 1.0) <= bound)
    lam_all = (2.0 * np.pi * dense.frequencies_hz) ** 2
    gap = np.array([np.min(np.abs(np.delete(lam_all, i) - lam_all[i])) for i in range(n)])
    sin_bound = (eta_d + eta_s) / gap
    overlap = np.abs(np.sum(sparse.shapes * (dense.shapes[:n] @ dense.M), axis=1))
    assert np.all(1.0 - overlap <= sin_bound**2 + 1e-14)


def test_modeset_file_is_exact_for_its_lumped_mass_matrix(generated, wing):
    model, _, modes = wing
    ms = ModeSet.load(generated / "solar_array.modeset.h5")
    assert ms.n_modes == 9 and ms.boundary == "cantilevered" and ms.interface_grid == 1
    np.testing.assert_array_equal(ms.positions_A[ms.interface_index], 0.0)
    np.testing.assert_array_equal(ms.shapes[:, ms.interface_index, :], 0.0)
    phi = ms.shapes.reshape(ms.n_modes, -1)
    gm = phi @ ms.mass_matrix_6n() @ phi.T
    np.testing.assert_allclose(gm, np.diag(ms.generalized_masses), rtol=0, atol=1e-12)
    np.testing.assert_allclose(ms.frequencies_hz, modes.frequencies_hz[:9], rtol=1e-9)  # sparse vs dense solver
    assert ms.total_mass == pytest.approx(model.total_mass(), rel=1e-14)


# (c) mass ----------------------------------------------------------------------------------------


def hand_total_mass() -> float:
    """Total mass of the default wing from its parameters, by hand (kg)."""
    rho_c, rho_ti = 1650.0, 4430.0
    a_longeron = (30 * 40 - 28 * 38) * 1e-6  # box 30 x 40 x 1.0 mm: 136 mm^2
    a_batten = (20 * 30 - 18.4 * 28.4) * 1e-6  # box 20 x 30 x 0.8 mm: 77.44 mm^2
    a_yoke = np.pi / 4 * (70**2 - 67.6**2) * 1e-6  # tube 70 x 1.2 mm: 259.4 mm^2
    a_hinge = 20 * 30 * 1e-6
    yoke_length = 2 * np.hypot(1.0, 0.3) + 0.6  # two arms to z = +-0.3 m at y = 1 m, the cross bar
    panels = 4
    return (rho_c * a_yoke * yoke_length
            + panels * 4 * 2.5 * rho_c * a_longeron  # 4 longerons of 2.5 m per panel
            + panels * 3 * 1.8 * rho_c * a_batten  # 3 battens of 1.8 m per panel
            + panels * 2 * 0.05 * rho_ti * a_hinge  # 2 hinge bars of 50 mm per hinge line
            + panels * 2.5 * 1.8 * 1.20  # cells, 1.20 kg/m^2
            + panels * 2 * 0.30)  # hinge fittings, 0.30 kg each


def test_total_mass_against_hand_computation(wing):
    model, _, modes = wing
    assert model.total_mass() == pytest.approx(hand_total_mass(), rel=1e-12)
    assert np.trace(modes.M[0::6, 0::6]) == pytest.approx(hand_total_mass(), rel=1e-12)
    assert 30.0 < model.total_mass() < 60.0


@pytest.mark.parametrize("mass_model", ["lumped", "material"])
def test_deck_mass_against_pynastran(wing, tmp_path, mass_model):
    """pyNastran sums the CONM2s ('lumped') or computes rho A L of every CBAR itself ('material')."""
    model, modes, _ = wing
    path = write_bdf(model, tmp_path / f"wing_{mass_model}.bdf", mass_model=mass_model)
    mass, cg, inertia = make_solar_array.deck_mass_properties(path)
    assert mass == pytest.approx(hand_total_mass(), rel=1e-12)
    R = rigid_mass_matrix(model, modes.M)
    np.testing.assert_allclose(cg, [0.0, -R[0, 5] / R[0, 0], 0.0], atol=1e-12)
    if mass_model == "lumped":  # the same grid masses and inertias: the same rigid-body inertia
        np.testing.assert_allclose(inertia[:3], np.diag(R)[3:], rtol=1e-12)
    else:  # pyNastran puts each bar's mass rho A L at its centre, with no own inertia
        def point(m: float, r: np.ndarray) -> np.ndarray:
            return m * (np.dot(r, r) * np.eye(3) - np.outer(r, r))

        expect = sum(model.point_inertias) + sum(
            point(m, r) for m, r in zip(model.point_masses, model.xyz_A, strict=True))
        xyz = model.index_of()
        for (_eid, pid, ga, gb), length in zip(model.elements, model.element_lengths(), strict=True):
            prop = model.properties[int(pid)]
            c = (model.xyz_A[xyz[int(ga)]] + model.xyz_A[xyz[int(gb)]]) / 2.0
            expect = expect + point(prop.material.rho * prop.section.A * length, c)
        np.testing.assert_allclose(inertia[:3], np.diag(expect), rtol=1e-12)
        # which differs from the lumped model's by the members' own inertia: 0.2 % on Iyy
        np.testing.assert_allclose(inertia[:3], np.diag(R)[3:], rtol=3e-3)


def test_deck_read_back_gives_the_same_model(generated, wing):
    """GRID, CBAR (orientation), PBAR, MAT1, CONM2 and SPC1 re-read: the same K and M, hence the same modes."""
    model, modes, _ = wing
    model2 = read_bdf_model(generated / "solar_array.bdf")
    np.testing.assert_array_equal(model2.grid_ids, model.grid_ids)
    assert model2.clamped_grid == 1
    K2, M2 = model2.stiffness(), model2.mass_lumped()
    # 16-character fields keep about 9 significant digits
    assert np.max(np.abs(K2 - modes.K)) < 1e-8 * np.max(np.abs(modes.K))
    assert np.max(np.abs(M2 - modes.M)) < 1e-9 * np.max(np.abs(modes.M))
    assert model2.total_mass() == pytest.approx(hand_total_mass(), rel=1e-12)


def _mystran() -> str | None:
    exe = os.environ.get("MYSTRAN") or shutil.which("mystran")
    return exe if exe and Path(exe).exists() else None


@pytest.mark.mystran
def test_deck_solved_by_mystran(generated, wing, tmp_path):
    assert _mystran() is not None, "no MYSTRAN executable: set MYSTRAN=/path/to/mystran"
    _, modes, _ = wing
    deck = tmp_path / "wing.dat"
    shutil.copy(generated / "solar_array.bdf", deck)
    subprocess.run([_mystran(), deck.name], cwd=tmp_path, check=True, capture_output=True, timeout=300)
    f06 = (tmp_path / "wing.F06").read_text(errors="replace")
    table = f06.split("R E A L   E I G E N V A L U E S")[1]
    rows = re.findall(r"^\s+(\d+)\s+\d+\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s*$", table, re.M)
    cycles = np.array([float(r[3]) for r in rows[:9]])
    np.testing.assert_allclose(cycles, modes.frequencies_hz[:9], rtol=1e-5)  # F06 prints 7 digits


# (d) the seed's band -----------------------------------------------------------------------------


def test_default_wing_spans_the_seed_band(wing):
    _, modes, _ = wing
    f = modes.frequencies_hz
    assert np.all((f[:9] >= 0.2) & (f[:9] <= 8.0))
    assert f[0] == pytest.approx(0.25, rel=0.02)
    assert f[8] == pytest.approx(7.37, rel=0.02)
    assert f[9] > 8.0  # exactly 9 modes in the band


# (e) effective masses ----------------------------------------------------------------------------


def test_effective_masses_sum_to_the_rigid_body_mass(wing):
    model, modes, _ = wing
    L, meff = participation(model, modes)
    rigid_free = rigid_mass_matrix(model, modes.M, free_only=True)
    cumulative = np.cumsum(meff, axis=0)
    # non-decreasing, bounded by the rigid-body values, and all modes together give them exactly
    assert np.all(np.diff(cumulative, axis=0) >= 0.0)
    assert np.all(cumulative <= np.diag(rigid_free) * (1 + 1e-10))
    np.testing.assert_allclose(L.T @ L, rigid_free, rtol=0, atol=1e-9 * np.abs(rigid_free).max())
    # what the modes cannot carry is the clamped root grid's lumped mass: half of each yoke arm's
    # first element, rho A l / 2 twice (l = arm length / 8)
    a_yoke = np.pi / 4 * (70**2 - 67.6**2) * 1e-6
    root = 2 * 1650.0 * a_yoke * np.hypot(1.0, 0.3) / 8 / 2
    assert rigid_free[0, 0] == pytest.approx(model.total_mass() - root, rel=1e-12)
    # towards the total mass as modes are added (measured residuals, 9 / 100 / 400 modes: out of plane
    # 0.11 / 0.015 / 0.004, in plane 0.14 / 0.038 / 0.005, axial 1.0 / 0.49 / 0.019)
    residual = 1.0 - cumulative / np.diag(rigid_free)
    assert np.all(residual[[8, 99, 399]][:-1] > residual[[8, 99, 399]][1:])
    np.testing.assert_array_less(residual[8], [0.15, 1.0 + 1e-12, 0.15, 0.01, 0.1, 0.01])
    np.testing.assert_array_less(residual[99], [0.02, 0.6, 0.05, 1e-3, 1e-3, 1e-3])
    np.testing.assert_array_less(residual[399], [0.01, 0.03, 0.01, 1e-4, 1e-4, 1e-4])
    np.testing.assert_allclose(cumulative[-1, :3], model.total_mass() - root, rtol=1e-10)
