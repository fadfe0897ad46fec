"""Tests of spherical_harmonics.py. Each test names the source of its reference and the reason of its tolerance.

Run: ``pytest -q tests/test_spherical_harmonics.py``. The full GGM03S and GMM-2B files are copies in
tests/data/environment-data (provenance and licence in its README).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from scipy.special import lpmv

from ggncs_mb.environment.spherical_harmonics import (
    GravityCoefficients,
    GravityFileError,
    SphericalHarmonicGravity,
    read_gravity_file,
    write_truncated_gravity_file,
)

HERE = Path(__file__).resolve().parent / "data"
ROOT = Path(__file__).resolve().parents[1]
SHARED = HERE / "environment-data"
GGM03S_60 = ROOT / "ggncs_mb" / "data" / "GGM03S_60.txt"
GGM2B_60 = ROOT / "ggncs_mb" / "data" / "GGM2B_60.txt"


def need(path: Path) -> Path:
    """A reference file of tests/data; its absence is a broken checkout, so it fails the test."""
    assert path.exists(), f"{path} is missing from the checkout"
    return path
EPS = np.finfo(float).eps

# WGS84 (NIMA TR8350.2): ellipsoid, normal potential on it, Somigliana normal gravity constants.
WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
WGS84_U0 = 62636851.7146  # m^2/s^2
WGS84_GAMMA_E = 9.7803253359  # m/s^2
WGS84_K = 0.00193185265241


@pytest.fixture(scope="module")
def ggm03s() -> GravityCoefficients:
    return read_gravity_file(GGM03S_60)


@pytest.fixture(scope="module")
def ggm03s_field(ggm03s: GravityCoefficients) -> SphericalHarmonicGravity:
    return SphericalHarmonicGravity.from_coefficients(ggm03s)


def random_positions(rng: np.random.Generator, count: int, r_min: float, r_max: float) -> np.ndarray:
    d = rng.normal(size=(count, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    return d * rng.uniform(r_min, r_max, size=(count, 1))


def geodetic_to_fixed(lat: np.ndarray, lon: np.ndarray) -> np.ndarray:
    """Points on the WGS84 ellipsoid (height 0) at geodetic latitude/longitude (rad), in F (m)."""
    n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * np.sin(lat) ** 2)
    return np.stack([n * np.cos(lat) * np.cos(lon), n * np.cos(lat) * np.sin(lon),
                     n * (1.0 - WGS84_E2) * np.sin(lat)], axis=-1)


# ---------------------------------------------------------------------------------------------------------------
# a. zonal field against the closed forms of J2, J3, J4
# ---------------------------------------------------------------------------------------------------------------


def j_accelerations(mu: float, radius: float, j2: float, j3: float, j4: float, r: np.ndarray) -> np.ndarray:
    """Accelerations of J2, J3, J4 (each (N, 3)) from grad of U_n = -mu J_n R^n P_n(z/r) / r^(n+1).

    Differentiated by hand from P_2, P_3, P_4; they are the expressions of Vallado, Fundamentals of
    Astrodynamics and Applications, eqs. 8-30 ff. (J2, J3, J4 accelerations in Cartesian coordinates).
    """
    x, y, z = r[:, 0], r[:, 1], r[:, 2]
    rn = np.linalg.norm(r, axis=1)
    w = z / rn
    k2 = -1.5 * j2 * mu * radius**2 / rn**5
    a2 = np.stack([k2 * x * (1 - 5 * w**2), k2 * y * (1 - 5 * w**2), k2 * z * (3 - 5 * w**2)], axis=1)
    k3 = -2.5 * j3 * mu * radius**3 / rn**7
    a3 = np.stack([k3 * x * (3 * z - 7 * z * w**2), k3 * y * (3 * z - 7 * z * w**2),
                   k3 * (6 * z**2 - 7 * z**2 * w**2 - 0.6 * rn**2)], axis=1)
    k4 = 15.0 / 8.0 * j4 * mu * radius**4 / rn**7
    p = 1 - 14 * w**2 + 21 * w**4
    a4 = np.stack([k4 * x * p, k4 * y * p, k4 * z * (5 - 70.0 / 3.0 * w**2 + 21 * w**4)], axis=1)
    return np.stack([a2, a3, a4])


def test_zonal_field_matches_closed_form_j2_j3_j4(ggm03s: GravityCoefficients) -> None:
    """Reference: the closed forms above, with J_n = -sqrt(2n + 1) Cbar_n0 of GGM03S.

    Tolerance 1e-13 of the size of each J_n term: both sides evaluate the same expression in double precision
    (the closed forms in a handful of operations, the recursion in a few tens), so they differ by rounding,
    observed ~1e-16 relative.
    """
    mu, R = ggm03s.gm, ggm03s.radius
    j = {n: -math.sqrt(2 * n + 1) * ggm03s.C[n, 0] for n in (2, 3, 4)}
    rng = np.random.default_rng(1)
    r = random_positions(rng, 200, R, 4.0 * R)
    r[:3] = [[0.0, 0.0, 1.1 * R], [0.0, 0.0, -1.3 * R], [1.2 * R, 0.0, 0.0]]  # poles and equator
    terms = j_accelerations(mu, R, j[2], j[3], j[4], r)
    for n in (2, 3, 4):
        C = np.zeros((5, 5))
        C[0, 0] = 1.0
        C[n, 0] = ggm03s.C[n, 0]
        field = SphericalHarmonicGravity(mu, R, C, np.zeros((5, 5)), 4, 0)
        got = field.perturbation(r)
        scale = np.linalg.norm(terms[n - 2], axis=1)
        assert np.all(np.linalg.norm(got - terms[n - 2], axis=1) <= 1e-13 * scale + 1e-30)
    C = np.zeros((5, 5))
    C[:, 0] = ggm03s.C[:5, 0]
    field = SphericalHarmonicGravity(mu, R, C, np.zeros((5, 5)), 4, 4)
    total = terms.sum(axis=0)
    assert np.all(np.linalg.norm(field.perturbation(r) - total, axis=1) <= 1e-13 * np.linalg.norm(total, axis=1))
    point_mass = -mu * r / np.linalg.norm(r, axis=1)[:, None] ** 3
    np.testing.assert_allclose(field.acceleration(r), point_mass + total, rtol=0, atol=4 * EPS * mu / R**2)


def test_exclude_zonal_and_central_options(ggm03s: GravityCoefficients) -> None:
    """Reference: the full field minus the closed-form J2..J4 (as above) and minus GM r / r^3.

    ``exclude_zonal_through=4`` must leave out exactly C_20, C_30, C_40. Tolerance 1e-13 of |J2 term|: the
    difference of two double-precision sums of magnitude |J2 term| (~1e-2 m/s^2 at 1 R) is rounding only.
    """
    rng = np.random.default_rng(2)
    r = random_positions(rng, 50, ggm03s.radius, 2.0 * ggm03s.radius)
    mu, R = ggm03s.gm, ggm03s.radius
    full = SphericalHarmonicGravity.from_coefficients(ggm03s, 20)
    cut = SphericalHarmonicGravity.from_coefficients(ggm03s, 20, exclude_zonal_through=4, include_central=False)
    j = [-math.sqrt(2 * n + 1) * ggm03s.C[n, 0] for n in (2, 3, 4)]
    zonal = j_accelerations(mu, R, *j, r).sum(axis=0)
    tol = 1e-13 * np.linalg.norm(zonal, axis=1).max()
    np.testing.assert_allclose(cut.acceleration(r), full.perturbation(r) - zonal, rtol=0, atol=tol)
    np.testing.assert_array_equal(cut.acceleration(r), cut.perturbation(r))  # central excluded
    # acceleration = perturbation + point mass, to the rounding of the 9.8 m/s^2 sum
    point_mass = -mu * r / np.linalg.norm(r, axis=1)[:, None] ** 3
    np.testing.assert_allclose(full.acceleration(r), full.perturbation(r) + point_mass, rtol=0, atol=4 * EPS * 10)
    np.testing.assert_allclose(full.potential(r), full.perturbation_potential(r) + mu / np.linalg.norm(r, axis=1),
                               rtol=4 * EPS)
    assert cut.potential(r).shape == (50,)


# ---------------------------------------------------------------------------------------------------------------
# b. acceleration against a central-difference gradient of the module's own potential
# ---------------------------------------------------------------------------------------------------------------


def third_derivative_bound(field: SphericalHarmonicGravity, C: np.ndarray, S: np.ndarray, r: float) -> float:
    """Rough bound (m^2/s^2 / m^3) on third derivatives of the non-central potential at radius >= r.

    Degree n contributes at most (n + 1)(n + 2)(n + 3) / r^3 * GM/r (R/r)^n * sqrt(2 (2n + 1)) sum_m |C, S|
    (|Pbar_nm| <= sqrt(2 (2n + 1)); each derivative brings at most a factor (n + k) / r).
    """
    total = 0.0
    for n in range(1, field.degree + 1):
        amp = np.sum(np.hypot(C[n, : n + 1], S[n, : n + 1]))
        total += (n + 1) * (n + 2) * (n + 3) / r**3 * field.gm / r * (field.radius / r) ** n * math.sqrt(
            2 * (2 * n + 1)) * amp
    return total


@pytest.mark.parametrize("path", [GGM03S_60, GGM2B_60, SHARED / "GGM2BData.txt"], ids=lambda p: p.name)
def test_acceleration_is_gradient_of_potential(path: Path) -> None:
    need(path)
    """Reference: central differences (U(r + h e_i) - U(r - h e_i)) / 2h of the module's own potential.

    The step is taken as the exact difference of the two rounded positions. Tolerance: truncation h^2 / 6 |U^(3)|
    (bound above) plus round-off 10 eps max|U| / h per component (the potential is a sum rounded to a few eps,
    partly correlated between two points 2h apart), with h = 2 m; for the non-central potential of the Earth
    (|U| ~ 7e4 m^2/s^2) that is ~8e-11 m/s^2, below 1e-7 of the perturbing acceleration (observed ~2e-11). The
    points include latitudes within 1e-6 rad of the poles and radii from 1 to 1.5 R.
    """
    co = read_gravity_file(path)
    field = SphericalHarmonicGravity.from_coefficients(co)
    rng = np.random.default_rng(3)
    r = random_positions(rng, 30, co.radius, 1.5 * co.radius)
    R = co.radius
    r[:4] = [[1e-6 * R, 0.0, R], [0.0, -1e-6 * R, -1.01 * R], [0.0, 0.0, 1.02 * R], [R, 0.0, 0.0]]

    def gradient(f: Callable[[np.ndarray], np.ndarray], h: float) -> np.ndarray:
        cols = []
        for e in np.eye(3):
            plus, minus = r + h * e, r - h * e
            cols.append((f(plus) - f(minus)) / ((plus - minus) @ e))
        return np.stack(cols, axis=1)

    h = 2.0
    fd = gradient(field.perturbation_potential, h)
    U = np.abs(field.perturbation_potential(r)).max()
    tol = h**2 / 6 * third_derivative_bound(field, co.C, co.S, R) + 10 * EPS * U / h
    err = np.abs(fd - field.perturbation(r)).max()
    assert err <= tol, (err, tol)
    assert tol < 1e-7 * np.linalg.norm(field.perturbation(r), axis=1).min()  # the test is sharp

    # the full potential (central term included): round-off 10 eps GM/R / h dominates
    h = 20.0
    fd = gradient(field.potential, h)
    tol = h**2 / 6 * (6 * co.gm / R**4 + third_derivative_bound(field, co.C, co.S, R)) + 10 * EPS * co.gm / R / h
    assert np.abs(fd - field.acceleration(r)).max() <= tol


# ---------------------------------------------------------------------------------------------------------------
# c. independent implementations
# ---------------------------------------------------------------------------------------------------------------


def naive_field(gm: float, R: float, C: np.ndarray, S: np.ndarray, degree: int, r_F: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
    """Non-central potential and gravitation by direct summation in spherical coordinates (scipy.special.lpmv).

    lpmv(m, n, x) includes the Condon-Shortley phase (-1)^m, removed here; the normalisation factor is
    sqrt((2 - delta_m0)(2n + 1)(n - m)! / (n + m)!) with exact factorials; dP/dphi from
    (1 - x^2) dP_nm/dx = (n + m) P_{n-1,m} - n x P_nm. Singular at the poles (1 / cos phi): use away from them.
    """
    x, y, z = r_F.T
    r = np.linalg.norm(r_F, axis=1)
    phi = np.arcsin(z / r)
    lam = np.arctan2(y, x)
    sp, cp = np.sin(phi), np.cos(phi)
    U = np.zeros_like(r)
    dU_dr = np.zeros_like(r)
    dU_dphi = np.zeros_like(r)
    dU_dlam = np.zeros_like(r)
    for n in range(1, degree + 1):
        for m in range(n + 1):
            norm = math.sqrt((2 - (m == 0)) * (2 * n + 1) * math.factorial(n - m) / math.factorial(n + m))
            p = (-1) ** m * lpmv(m, n, sp) * norm
            p_prev = (-1) ** m * lpmv(m, n - 1, sp) * norm if n - 1 >= m else 0.0
            dp = ((n + m) * p_prev - n * sp * p) / cp
            cs = C[n, m] * np.cos(m * lam) + S[n, m] * np.sin(m * lam)
            dcs = m * (-C[n, m] * np.sin(m * lam) + S[n, m] * np.cos(m * lam))
            f = gm / r * (R / r) ** n
            U = U + f * p * cs
            dU_dr = dU_dr - (n + 1) / r * f * p * cs
            dU_dphi = dU_dphi + f * dp * cs
            dU_dlam = dU_dlam + f * p * dcs
    e_r = np.stack([cp * np.cos(lam), cp * np.sin(lam), sp], axis=1)
    e_north = np.stack([-sp * np.cos(lam), -sp * np.sin(lam), cp], axis=1)
    e_east = np.stack([-np.sin(lam), np.cos(lam), np.zeros_like(lam)], axis=1)
    acc = dU_dr[:, None] * e_r + (dU_dphi / r)[:, None] * e_north + (dU_dlam / (r * cp))[:, None] * e_east
    return U, acc


@pytest.mark.parametrize("path", [GGM03S_60, GGM2B_60], ids=lambda p: p.name)
def test_against_naive_lpmv_summation(path: Path) -> None:
    """Reference: ``naive_field`` above (scipy.special.lpmv, spherical coordinates), degree and order 12.

    Points at |latitude| < 80 deg (the naive form divides by cos phi). Tolerance 1e-13 relative, for the
    non-central potential (observed 2e-14: it crosses zero, so near its zeros the relative rounding of ~100 terms
    grows) and for the perturbing acceleration (observed 3e-15; the naive gradient also goes through arcsin,
    arctan2 and the dP/dphi identity).
    """
    co = read_gravity_file(path, 12)
    field = SphericalHarmonicGravity.from_coefficients(co)
    rng = np.random.default_rng(4)
    r = random_positions(rng, 60, co.radius, 2.0 * co.radius)
    r = r[np.abs(r[:, 2]) / np.linalg.norm(r, axis=1) < math.sin(math.radians(80.0))]
    U_ref, a_ref = naive_field(co.gm, co.radius, co.C, co.S, 12, r)
    np.testing.assert_allclose(field.perturbation_potential(r), U_ref, rtol=1e-13)
    a = field.perturbation(r)
    assert np.all(np.linalg.norm(a - a_ref, axis=1) <= 1e-13 * np.linalg.norm(a, axis=1))


PYSHTOOLS = np.load(HERE / "reference_pyshtools.npz")
PYSHTOOLS_CASES = {"ggm03s_180": (SHARED / "GGM03S.txt", 180), "ggm03s_60": (GGM03S_60, 60),
                   "ggm2b_80": (SHARED / "GGM2BData.txt", 80), "ggm2b_60": (GGM2B_60, 60)}


@pytest.mark.parametrize("case", sorted(PYSHTOOLS_CASES))
def test_against_pyshtools(case: str) -> None:
    """Reference: pyshtools 4.14.1 (SHTOOLS Fortran: MakeGridPoint for U, MakeGravGridPoint for grad U), stored in
    reference_pyshtools.npz by make_pyshtools_reference.py, which reads the files with numpy.loadtxt. The
    non-central part is computed by pyshtools with C_00 = 0, so its own size sets pyshtools' rounding.

    Points: 24 random directions at 1, 1.07 and 2 R, and three within 0.001 deg of the poles.
    Away from the poles, tolerances: potential 1e-14 relative (observed 2e-16); non-central potential 1e-14 of
    its largest value (it crosses zero; observed 2.4e-15); accelerations 1e-13 of their size (observed 1.2e-14 at
    degree 180: sums of ~16000 terms, rounding ~sqrt(16000) eps = 3e-14 at worst).
    Within 0.001 deg of the poles pyshtools itself loses accuracy (by 2e-7 m^2/s^2 and 3.5e-7 m/s^2 at 1e-7 deg
    from the pole, where this module agrees with the 80-digit reference to 1e-15, test_against_80_digit_sum),
    so there the check is only 1e-6 (m^2/s^2, m/s^2) absolute.
    """
    path, degree = PYSHTOOLS_CASES[case]
    need(path)
    field = SphericalHarmonicGravity.from_coefficients(read_gravity_file(path), degree)
    x = PYSHTOOLS[f"{case}_position"]
    polar = np.abs(x[:, 2]) / np.linalg.norm(x, axis=1) > math.sin(math.radians(89.999 - 1e-6))
    assert polar.sum() == 3
    U, a = field.potential_and_acceleration(x)
    Up, ap = field.perturbation_potential(x), field.perturbation(x)
    ref = {k: PYSHTOOLS[f"{case}_{k}"] for k in ("potential", "acceleration", "perturbation_potential",
                                                    "perturbation")}
    ok = ~polar
    np.testing.assert_allclose(U[ok], ref["potential"][ok], rtol=1e-14)
    assert np.abs(Up - ref["perturbation_potential"])[ok].max() <= 1e-14 * np.abs(Up).max()
    for got, want in ((a, ref["acceleration"]), (ap, ref["perturbation"])):
        err = np.linalg.norm(got - want, axis=1)
        size = np.linalg.norm(got, axis=1)
        assert np.all(err[ok] <= 1e-13 * size[ok]), (err[ok] / size[ok]).max()
        assert np.all(err[polar] <= 1e-6)
    assert np.abs(U - ref["potential"])[polar].max() <= 1e-6
    assert np.abs(Up - ref["perturbation_potential"])[polar].max() <= 1e-6


MPMATH = np.load(HERE / "reference_mpmath.npz")


@pytest.mark.parametrize(("case", "path"), [("ggm03s_60", GGM03S_60), ("ggm2b_60", GGM2B_60)])
def test_against_80_digit_sum(case: str, path: Path) -> None:
    """Reference: reference_mpmath.npz, from make_mpmath_reference.py: an 80-digit mpmath sum with Pbar_nm from
    the explicit finite (Rodrigues) sum, no recursion, and an 80-digit central-difference gradient.

    Points: three generic, three within 1e-3 and 1e-7 deg of the poles, and exactly the two poles.
    Tolerances: non-central potential 1e-14 relative, acceleration 2e-14 of its size (observed <= 9e-16 and
    3e-15: the reference is exact to double precision, so this is the module's own rounding, a few tens of eps).
    """
    field = SphericalHarmonicGravity.from_coefficients(read_gravity_file(path))
    x = MPMATH[f"{case}_position"]
    assert np.sum(x[:, 0] == 0.0) == 2
    np.testing.assert_allclose(field.perturbation_potential(x), MPMATH[f"{case}_perturbation_potential"],
                               rtol=1e-14)
    a = field.perturbation(x)
    err = np.linalg.norm(a - MPMATH[f"{case}_perturbation"], axis=1)
    assert np.all(err <= 2e-14 * np.linalg.norm(a, axis=1)), (err / np.linalg.norm(a, axis=1)).max()


def test_banded_and_loop_recursions_agree(ggm03s: GravityCoefficients) -> None:
    """Reference: the module's code paths (LAPACK dtbtrs for <= 8 positions, the numpy loop over n above; blocks).

    Same recursion, same operations up to their order: agreement to 1e-14 of |perturbation|.
    """
    field = SphericalHarmonicGravity.from_coefficients(ggm03s)
    rng = np.random.default_rng(5)
    r = random_positions(rng, 40, ggm03s.radius, 3.0 * ggm03s.radius)
    r[0] = [0.0, 0.0, ggm03s.radius]
    together = field.perturbation(r)  # loop path
    one_by_one = np.array([field.perturbation(p) for p in r])  # banded path
    scale = np.linalg.norm(together, axis=1)
    assert np.all(np.linalg.norm(together - one_by_one, axis=1) <= 1e-14 * scale)
    np.testing.assert_allclose(field.potential(r), [field.potential(p) for p in r], rtol=1e-15)
    # more positions than one block (2^21 / (62 * 61) = 554 at degree 60): blocks joined in order
    r = random_positions(rng, 1500, ggm03s.radius, 3.0 * ggm03s.radius)
    whole = field.perturbation(r)
    pieces = np.concatenate([field.perturbation(r[i : i + 100]) for i in range(0, 1500, 100)])
    assert np.all(np.linalg.norm(whole - pieces, axis=1) <= 1e-14 * np.linalg.norm(whole, axis=1))


# ---------------------------------------------------------------------------------------------------------------
# d. GGM03S at degree 60: surface gravity, geoid, poles
# ---------------------------------------------------------------------------------------------------------------


def test_surface_gravity_and_geoid(ggm03s: GravityCoefficients, ggm03s_field: SphericalHarmonicGravity) -> None:
    """Reference: WGS84 normal gravity (Somigliana) and normal potential U0; the known geoid extrema.

    On a 1 deg grid of the WGS84 ellipsoid: gravity = gravitation + centrifugal (omega of the file header).
    Its magnitude is between 9.7794 (equator) and 9.8323 m/s^2 (poles), here checked to lie in 9.775..9.835;
    its departure from normal gravity (the gravity disturbance, observed -114..+130 mGal at degree 60) must be
    within 200 mGal, the size of the largest long-wavelength anomalies. Geoid height N = (W - U0) / gamma
    (Bruns): minimum near -106 m south of India (3 N, 79 E on this grid), maximum near +80 m over New Guinea
    (4 S, 149 E), the published features of the GRACE geoids (EGM2008: -106 m, +86 m at full resolution).
    Bounds: -110..-100 m and 75..90 m, within 10 deg of those places.
    """
    lat = np.radians(np.arange(-89.0, 90.0, 1.0))
    lon = np.radians(np.arange(-180.0, 180.0, 1.0))
    LA, LO = np.meshgrid(lat, lon, indexing="ij")
    x = geodetic_to_fixed(LA, LO)
    W, acc = ggm03s_field.potential_and_acceleration(x)
    w = ggm03s.rotation_rate
    W = W + 0.5 * w**2 * (x[..., 0] ** 2 + x[..., 1] ** 2)
    gravity = acc + w**2 * x * np.array([1.0, 1.0, 0.0])
    g = np.linalg.norm(gravity, axis=-1)
    gamma = WGS84_GAMMA_E * (1 + WGS84_K * np.sin(LA) ** 2) / np.sqrt(1 - WGS84_E2 * np.sin(LA) ** 2)
    assert 9.775 < g.min() < 9.785
    assert 9.83 < g.max() < 9.835
    assert np.abs(g - gamma).max() < 200e-5
    geoid = (W - WGS84_U0) / gamma

    def near(index: tuple[int, ...], lat0: float, lon0: float) -> bool:
        la, lo = LA[index], LO[index]
        c = math.sin(la) * math.sin(math.radians(lat0)) + math.cos(la) * math.cos(math.radians(lat0)) * math.cos(
            lo - math.radians(lon0))
        return math.degrees(math.acos(min(1.0, c))) < 10.0

    low = np.unravel_index(geoid.argmin(), geoid.shape)
    high = np.unravel_index(geoid.argmax(), geoid.shape)
    assert -110.0 < geoid[low] < -100.0 and near(low, 5.0, 78.0)
    assert 75.0 < geoid[high] < 90.0 and near(high, -5.0, 145.0)


@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["north", "south"])
def test_poles_finite_and_continuous(ggm03s: GravityCoefficients, sign: float) -> None:
    """Reference: continuity. At exactly the pole and 1e-9 rad from it (at 8 longitudes, same radius):

    the displacement is d = 1e-9 b = 6.4 mm, so the acceleration may change by at most |grad grad U| d:
    2 GM / b^3 d ~ 2e-8 m/s^2 for the total (tolerance: 3 GM / b^3 d), and for the perturbation, whose gradient
    is below 1e-7 s^-2 at degree 60 (J2 part ~5e-8, anomalies tens of Eotvos), 1e-7 d = 6.4e-10 m/s^2. The
    potential may change by |g_horizontal| d < 1e-3 m/s^2 * d. Also at degree 180 (the full file).
    """
    b = WGS84_A * (1 - WGS84_F)
    d = 1e-9 * b
    lon = np.radians(np.arange(0.0, 360.0, 45.0))
    pole = np.array([0.0, 0.0, sign * b])
    near = np.stack([b * math.sin(1e-9) * np.cos(lon), b * math.sin(1e-9) * np.sin(lon),
                     np.full(lon.shape, sign * b * math.cos(1e-9))], axis=1)
    for degree in (60, 180):
        co = ggm03s if degree == 60 else read_gravity_file(need(SHARED / "GGM03S.txt"))
        field = SphericalHarmonicGravity.from_coefficients(co, degree)
        U0, a0 = field.potential_and_acceleration(pole)
        U1, a1 = field.potential_and_acceleration(near)
        assert np.all(np.isfinite(a0)) and np.all(np.isfinite(a1)) and np.isfinite(U0)
        assert 9.8 < np.linalg.norm(a0) < 9.9
        assert np.abs(a1 - a0).max() < 3 * co.gm / b**3 * d
        assert np.abs(field.perturbation(near) - field.perturbation(pole)).max() < 1e-7 * d
        assert np.abs(U1 - U0).max() < 1e-3 * d + 4 * EPS * U0


def test_high_degree_no_overflow() -> None:
    """Reference: finiteness, and the two recursion paths agreeing, at degree and order 360.

    Kaula-like random coefficients (1e-5 / n^2); at the poles, the equator, r = 0.9 R (inside the reference
    sphere: terms grow as (R/r)^n = 3e16 at n = 360, still finite) and r = 1000 R (high terms underflow to 0).
    Agreement 1e-12 relative: the same recursion in two orders of operation.
    """
    L = 360
    rng = np.random.default_rng(6)
    n = np.arange(L + 1)[:, None]
    C = np.tril(rng.normal(size=(L + 1, L + 1))) * 1e-5 / np.maximum(n, 1) ** 2
    S = np.tril(rng.normal(size=(L + 1, L + 1))) * 1e-5 / np.maximum(n, 1) ** 2
    C[0, 0], C[1] = 1.0, 0.0
    field = SphericalHarmonicGravity(4e14, 6.4e6, C, S, L, L)
    R = 6.4e6
    r = np.array([[0, 0, R], [0, 0, -R], [R, 0, 0], [0, 0.9 * R, 0], [0.6 * R, 0, 0.8 * 0.9 * R],
                  [1000 * R, 0, 0], [0.3 * R, 0.4 * R, 0.866 * R], [1e-9 * R, 0, R], [2 * R, 2 * R, 2 * R]])
    many = np.repeat(r, 2, axis=0)  # > 8 positions: loop path
    a_loop = field.perturbation(many)[::2]
    a_band = np.array([field.perturbation(p) for p in r])
    assert np.all(np.isfinite(a_loop)) and np.all(np.isfinite(a_band))
    scale = np.linalg.norm(a_loop, axis=1)
    assert np.all(np.linalg.norm(a_loop - a_band, axis=1) <= 1e-12 * scale + 1e-300)
    assert np.all(np.isfinite(field.potential(many)))


def test_shapes_and_immutability(ggm03s_field: SphericalHarmonicGravity) -> None:
    """Interface: (3,) -> (3,) and scalar potential; (..., 3) -> (..., 3); origin rejected; no mutation."""
    r = np.array([7.0e6, 1.0e5, -2.0e6])
    assert ggm03s_field.acceleration(r).shape == (3,)
    assert ggm03s_field.potential(r).shape == ()
    block = np.tile(r, (2, 5, 1))
    assert ggm03s_field.acceleration(block).shape == (2, 5, 3)
    assert ggm03s_field.perturbation_potential(block).shape == (2, 5)
    np.testing.assert_array_equal(ggm03s_field.acceleration(block)[1, 3], ggm03s_field.acceleration(r))
    assert ggm03s_field.acceleration(r.tolist()).shape == (3,)
    with pytest.raises(ValueError, match="singular at the centre"):
        ggm03s_field.acceleration([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        ggm03s_field.acceleration([1.0, 2.0])
    with pytest.raises(AttributeError, match="immutable"):
        ggm03s_field.degree = 3  # type: ignore[misc]
    with pytest.raises(ValueError, match="C\\[0, 0\\] must be 1"):
        SphericalHarmonicGravity(1.0, 1.0, np.zeros((3, 3)), np.zeros((3, 3)), 2, 2)
    with pytest.raises(ValueError, match="order 3 must not exceed degree 2"):
        SphericalHarmonicGravity(1.0, 1.0, np.eye(4), np.zeros((4, 4)), 2, 3)
    low = SphericalHarmonicGravity(1.0, 1.0, np.eye(1), np.zeros((1, 1)), 0, 0)
    np.testing.assert_allclose(low.acceleration([2.0, 0, 0]), [-0.25, 0, 0], rtol=1e-15)


# ---------------------------------------------------------------------------------------------------------------
# truncated files and the reader
# ---------------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("small", "full"), [(GGM03S_60, "GGM03S.txt"), (GGM2B_60, "GGM2BData.txt")])
def test_truncated_files_match_the_full_files(small: Path, full: Path) -> None:
    """Reference: the shared full files. Same header but max degree/order 60, rows copied unchanged."""
    src = need(SHARED / full).read_text().splitlines()
    dst = small.read_text().splitlines()
    src_head, dst_head = src[0].split(","), dst[0].split(",")
    assert [f.strip() for f in dst_head[3:5]] == ["60", "60"]
    assert [len(f) for f in dst_head] == [len(f) for f in src_head]
    assert dst_head[:3] + dst_head[5:] == src_head[:3] + src_head[5:]
    kept = [line for line in src[1:] if line.strip() and int(line.split(",")[0]) <= 60]
    assert dst[1:] == kept
    a, b = read_gravity_file(small), read_gravity_file(SHARED / full, 60, 60)
    for name in ("C", "S", "sigma_C", "sigma_S"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert (a.gm, a.radius, a.rotation_rate, a.degree, a.order) == (b.gm, b.radius, b.rotation_rate, 60, 60)


def test_reader_values() -> None:
    """Reference: the first rows of the shared files (read by eye)."""
    e = read_gravity_file(GGM03S_60, 10, 5)
    assert (e.radius, e.gm, e.rotation_rate, e.degree, e.order) == (6378136.3, 3.986004415e14, 7.292115e-5, 10, 5)
    assert e.C.shape == (11, 11) and e.C[2, 0] == -4.841692638330e-04 and e.S[2, 2] == -1.400296540441e-06
    assert e.C[10, 6] == 0.0 and e.C[0, 0] == 1.0 and not e.C.flags.writeable
    m = read_gravity_file(GGM2B_60)
    assert m.C[0, 0] == 1.0 and m.C[1, 0] == 0.0 and m.C[2, 0] == -8.7450547081842009e-04  # no n < 2 rows
    assert m.sigma_C[2, 1] == 7.3039927797648007e-11
    assert read_gravity_file(GGM2B_60, 7).order == 7


GOOD_HEADER = "6378136.3, 3.986004415e14, 7.292115e-5, 2, 2, 1, 0.0, 0.0\n"
GOOD_ROWS = ["2, 0, -4.8e-4, 0.0, 0.0, 0.0\n", "2, 1, 1e-10, 1e-9, 0.0, 0.0\n", "2, 2, 2.4e-6, -1.4e-6, 0.0, 0.0\n"]


@pytest.mark.parametrize(("text", "line", "expected"), [
    ("", 1, "expected the header line"),
    ("6378136.3, 3.986e14, 7.29e-5, 2, 2\n", 1, "expected at least 6 comma-separated fields"),
    ("6378136.3, abc, 7.29e-5, 2, 2, 1\n", 1, "field 'GM [m^3/s^2]': expected a number, got 'abc'"),
    ("6378136.3, 3.986e14, 7.29e-5, 2.5, 2, 1\n", 1, "field 'max degree': expected an integer, got '2.5'"),
    ("6378136.3, 3.986e14, 7.29e-5, 2, 2, 0\n", 1, "normalisation flag 1 (fully normalised coefficients) expected"),
    ("-1.0, 3.986e14, 7.29e-5, 2, 2, 1\n", 1, "reference radius must be positive"),
    ("6378136.3, 3.986e14, 7.29e-5, 2, 3, 1\n", 1, "expected 0 <= max order <= max degree"),
    (GOOD_HEADER + GOOD_ROWS[0] + "2, 1, 1e-10, 1e-9, 0.0\n", 3, "expected 6 comma-separated fields"),
    (GOOD_HEADER + "2, 0, -4.8e-4, x, 0.0, 0.0\n", 2, "field 'S': expected a number, got 'x'"),
    (GOOD_HEADER + "2, 0, nan, 0.0, 0.0, 0.0\n", 2, "field 'C': expected a finite number, got 'nan'"),
    (GOOD_HEADER + "2.0, 0, 1.0, 0.0, 0.0, 0.0\n", 2, "field 'degree n': expected an integer, got '2.0'"),
    (GOOD_HEADER + "2, 3, 1.0, 0.0, 0.0, 0.0\n", 2, "order m = 3 outside 0..2"),
    (GOOD_HEADER + "3, 0, 1.0, 0.0, 0.0, 0.0\n", 2, "degree n = 3 outside 0..2 (max degree in the header)"),
    (GOOD_HEADER + GOOD_ROWS[0] + "\n" + GOOD_ROWS[0], 4, "duplicate row for n = 2, m = 0 (first on line 2)"),
    (GOOD_HEADER + GOOD_ROWS[0] + GOOD_ROWS[2], None, "no row for n = 2, m = 1 (1 rows missing"),
])
def test_reader_errors(tmp_path: Path, text: str, line: int | None, expected: str) -> None:
    """Reference: the messages promised by read_gravity_file: file name, line number, what was expected."""
    path = tmp_path / "bad_field.txt"
    path.write_text(text)
    with pytest.raises(GravityFileError) as info:
        read_gravity_file(path)
    message = str(info.value)
    where = f"{path}, line {line}: " if line is not None else f"{path}: "
    assert message.startswith(where), message
    assert expected in message, message
    assert info.value.line == line and info.value.path == str(path)


def test_reader_degree_order_and_missing_file(tmp_path: Path) -> None:
    """Reference: read_gravity_file's docstring (ValueError / FileNotFoundError with the file's name)."""
    path = tmp_path / "ok.txt"
    path.write_text(GOOD_HEADER + "".join(GOOD_ROWS) + "\n\n")
    co = read_gravity_file(path)
    assert co.degree == 2 and co.C[2, 1] == 1e-10
    assert read_gravity_file(path, 2, 0).S[2, 1] == 0.0
    with pytest.raises(ValueError, match=r"ok\.txt: degree 3 requested but the field goes only to degree 2"):
        read_gravity_file(path, 3)
    with pytest.raises(ValueError, match=r"order 2 must not exceed degree 1"):
        read_gravity_file(path, 1, 2)
    with pytest.raises(ValueError, match=r"degree must be a non-negative integer, got -1"):
        read_gravity_file(path, -1)
    with pytest.raises(FileNotFoundError, match=r"missing\.txt"):
        read_gravity_file(tmp_path / "missing.txt")
    with pytest.raises(ValueError, match=r"degree 5 requested"):
        co.truncated(5)
    # rows beyond the requested truncation may be absent only if above it
    path.write_text(GOOD_HEADER + GOOD_ROWS[0])
    assert read_gravity_file(path, 2, 0).C[2, 0] == -4.8e-4
    with pytest.raises(GravityFileError, match="no row for n = 2, m = 1"):
        read_gravity_file(path)
    path.write_bytes(GOOD_HEADER.encode() + b"2, 0, -4.8e-4, 0.0, 0.0, \xb5\n")
    with pytest.raises(GravityFileError, match="expected a plain ASCII text file"):
        read_gravity_file(path)


def test_write_truncated_file(tmp_path: Path) -> None:
    """Reference: the source file itself (header widths kept, rows unchanged) and a re-read of the copy."""
    path = tmp_path / "ok.txt"
    path.write_text(GOOD_HEADER + "".join(GOOD_ROWS))
    out = tmp_path / "cut.txt"
    write_truncated_gravity_file(path, out, 2, 1)
    lines = out.read_text().splitlines(keepends=True)
    assert lines[0] == GOOD_HEADER.replace(" 2, 2,", " 2, 1,")
    assert lines[1:] == GOOD_ROWS[:2]
    assert read_gravity_file(out).order == 1
    with pytest.raises(ValueError, match="degree 4 requested"):
        write_truncated_gravity_file(path, out, 4)
