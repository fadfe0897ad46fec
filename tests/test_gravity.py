"""Central gravity: point mass and zonal harmonics.

References: the closed-form J2 acceleration (Vallado 4th ed. eq. 8-30); the zonal potential summed
with scipy's Legendre polynomials (scipy.special.eval_legendre, not this code's recursion) and
differentiated numerically; the GGM03S field of the University of Texas CSR (shipped in the
project's shared data folder) for the EGM96 zonal coefficients.
"""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import eval_legendre

from ggncs_mb.environment.gravity import PointMassGravity, ZonalGravity
from ggncs_mb.environment.planets import EARTH

MU, R = EARTH.gm, EARTH.gravity_radius
GGM03S = Path(__file__).resolve().parent / "data" / "environment-data" / "GGM03S.txt"


def independent_zonal_part(r, pole, J):
    """-mu/r sum J_n (R/r)^n P_n(sin phi), with scipy's Legendre polynomials."""
    rn = np.linalg.norm(r)
    s = np.dot(r, pole) / rn
    return -MU / rn * sum(j * (R / rn) ** n * eval_legendre(n, s) for n, j in J.items())


def test_point_mass():
    r = np.array([7e6, -2e6, 1e6])
    a = PointMassGravity(MU).acceleration(r)
    np.testing.assert_allclose(a, -MU * r / np.linalg.norm(r) ** 3, rtol=1e-15)


def test_j2_closed_form():
    J2 = EARTH.zonal_j[2]
    g = ZonalGravity(MU, R, {2: J2})
    r = np.array([5000e3, -3000e3, 4000e3])
    x, y, z = r
    rn = np.linalg.norm(r)
    k = -1.5 * J2 * MU * R**2 / rn**5
    expected = k * np.array([x * (1 - 5 * z**2 / rn**2), y * (1 - 5 * z**2 / rn**2), z * (3 - 5 * z**2 / rn**2)])
    np.testing.assert_allclose(g.perturbation(r), expected, rtol=1e-13)


positions = st.tuples(st.floats(-4e7, 4e7), st.floats(-4e7, 4e7), st.floats(-4e7, 4e7)).map(np.array).filter(
    lambda r: np.linalg.norm(r) > 6.5e6)


@settings(max_examples=40)
@given(positions, st.floats(-0.3, 0.3), st.floats(-0.3, 0.3))
def test_zonal_acceleration_is_gradient_of_independent_potential(r, px, py):
    pole = np.array([px, py, 1.0]) / np.linalg.norm([px, py, 1.0])
    J = EARTH.zonal_j
    g = ZonalGravity(MU, R, J, tuple(pole))
    # Central differences with h = 10 m: truncation error ~ (h/r)^2 ~ 1e-12 relative, round-off
    # ~ 1e-16 |U_zonal| / h, both far below the 1e-8 asked.
    h = 10.0
    grad = np.array([(independent_zonal_part(r + h * e, pole, J) - independent_zonal_part(r - h * e, pole, J))
                     / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(g.perturbation(r), grad, rtol=1e-8, atol=1e-8 * np.linalg.norm(grad))
    expected_U = MU / np.linalg.norm(r) + independent_zonal_part(r, pole, J)
    assert g.potential(r) == pytest.approx(expected_U, rel=1e-14)


def test_zonal_field_is_axisymmetric_about_its_pole():
    pole = np.array([0.1, -0.2, 0.97])
    pole /= np.linalg.norm(pole)
    g = ZonalGravity(MU, R, EARTH.zonal_j, tuple(pole))
    from ggncs_mb.frames import quat_from_axis_angle, quat_rotate

    r = np.array([7e6, 1e6, 2e6])
    q = quat_from_axis_angle(pole, 1.234)
    np.testing.assert_allclose(g.acceleration(quat_rotate(q, r)), quat_rotate(q, g.acceleration(r)), rtol=1e-12)


def test_egm96_zonals_agree_with_ggm03s():
    header, *rows = GGM03S.read_text().splitlines()[:40]
    ggm_c = {}
    for row in rows:
        n, m, c, *_ = (float(x) for x in row.replace(",", " ").split())
        if m == 0 and 2 <= n <= 6:
            ggm_c[int(n)] = c
    assert float(header.split(",")[1]) == EARTH.gm  # both use GM = 3.986004415e14
    for n, c in EARTH.normalized_zonal_c.items():
        # the two fields differ by secular change and data (C20 by 8e-6, C50 by 2e-3 relative)
        assert c == pytest.approx(ggm_c[n], rel=5e-3), n


def test_j_from_normalized_coefficients():
    # J2 = -sqrt(5) C20: the widely quoted EGM96 J2 = 1.08262668355e-3 (Vallado table D-1)
    assert EARTH.zonal_j[2] == pytest.approx(1.08262668355e-3, rel=1e-10)


def test_symbolic_factored_form_equals_the_recursion():
    # The factored Horner form that exudyn's C++ evaluates against the Legendre recursion above
    # (itself checked against scipy's polynomials): equal to round-off.
    from ggncs_mb.environment.gravity import zonal_perturbation_factors

    pole = np.array([0.1, 0.2, 0.97])
    pole /= np.linalg.norm(pole)
    g = ZonalGravity(MU, R, EARTH.zonal_j, tuple(pole))
    for r in ([7000e3, -1200e3, 3000e3], [0.0, 0.0, 7e6], [4e7, 1e6, -2e7]):
        k, a, b = zonal_perturbation_factors(*r, MU, R, EARTH.zonal_j, pole, np.sqrt)
        np.testing.assert_allclose(k * (a * np.asarray(r) - b * pole), g.perturbation(r), rtol=1e-12)


def test_exudyn_symbolic_force_equals_the_model():
    import exudyn as exu

    from ggncs_mb.assembly import build
    from tests.helpers import make_scenario

    scenario = make_scenario(environment={"gravity": {"model": "zonal", "degree": 6}})
    built = build(scenario)
    symbolic = built.keep_alive[0]
    r = np.array([5e6, -4e6, 3e6])
    mass = built.spacecraft[0].mass
    # the body's mass reaches the function as the spring's stiffness[0] (so that a burn can change it)
    stiffness = [mass, 0.0, 0.0]
    # exudyn's frame E may be turned from I (rotation-vector nodes: assembly.exudyn_frame_C_IE): the function
    # takes and returns E components
    C_IE = built.spacecraft[0].build.C_IE
    force_E = np.array(symbolic.Evaluate(built.mbs, 0.0, 0, list(C_IE.T @ r), [0.0] * 3, stiffness, [0.0] * 3,
                                         [0.0] * 3))
    np.testing.assert_allclose(C_IE @ force_E, -mass * built.gravity.perturbation(r), rtol=1e-12)
    assert exu.__version__
