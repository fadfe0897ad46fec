"""Mars (issue 13 item 7): the areoid (ggncs_mb.environment.areoid) against closed forms, the
shipped grid against a direct solve, the atmospheres taking heights above it, the exponential
model against the Mars-GRAM column, ground impact on the areoid, and Mars's own frames."""

from __future__ import annotations

import math
from importlib.resources import files

import numpy as np
import pytest
from scipy.optimize import brentq

from ggncs_mb.environment.areoid import (
    MOLA_MEAN_EQUATORIAL_RADIUS_M,
    areoid_of,
    equipotential_height,
    mola_areoid,
)
from ggncs_mb.environment.atmosphere import shipped_table
from ggncs_mb.environment.planets import EARTH, MARS
from ggncs_mb.environment.spherical_harmonics import SphericalHarmonicGravity, read_gravity_file
from tests.helpers import make_scenario, scenario_dict

GM, R_REF = MARS.gm, MARS.gravity_radius
A, F = MARS.equatorial_radius, MARS.flattening
OMEGA = MARS.rotation_rate
J2 = -math.sqrt(5.0) * MARS.normalized_zonal_c[2]
CANNONBALL = {"bus": {"body": {"mass_kg": 500.0, "inertia_kg_m2": [100.0, 120.0, 80.0],
                               "surface": {"model": "cannonball", "area_m2": 1.0}}}}


def j2_field() -> SphericalHarmonicGravity:
    C, S = np.zeros((3, 3)), np.zeros((3, 3))
    C[0, 0], C[2, 0] = 1.0, MARS.normalized_zonal_c[2]
    return SphericalHarmonicGravity(GM, R_REF, C, S, 2, 0)


def w_j2(r: float, sin_lat: float, cos_lat: float) -> float:
    """Closed-form gravity + rotation potential of a J2-only field at geocentric radius r and latitude:
    GM/r (1 - J2 (R/r)^2 P2(sin lat)) + omega^2 r^2 cos^2(lat) / 2 (Heiskanen & Moritz 1967, 2-9)."""
    p2 = 1.5 * sin_lat**2 - 0.5
    return GM / r * (1.0 - J2 * (R_REF / r) ** 2 * p2) + 0.5 * OMEGA**2 * r**2 * cos_lat**2


def test_equipotential_of_a_j2_field_against_closed_form_radii():
    """The solver (Newton along the ellipsoid normal, on the Pines spherical-harmonic field) against
    the closed-form J2 + rotation potential (w_j2) solved here by Brent's method: at the equator
    (every longitude alike), at the pole, and at 45 deg geodetic latitude along the normal written
    here by hand (x = (nu + h) cos phi, z = (nu (1 - e^2) + h) sin phi, nu = a / sqrt(1 - e^2 sin^2 phi)).
    W0 is the closed form's at 3396 km on the equator. Tolerance 1 mm: Newton converges to well
    under it in 6 steps; the two potentials agree to round-off (1e-15 of 1.3e7 J/kg, ~1e-8 m)."""
    w0 = w_j2(3396.0e3, 0.0, 1.0)
    field = j2_field()
    h_eq = equipotential_height(field, OMEGA, w0, np.zeros(4), np.radians([0.0, 45.0, 170.0, -100.0]), A, F)
    np.testing.assert_allclose(A + h_eq, 3396.0e3, atol=1e-3)
    r_pole = brentq(lambda r: w_j2(r, 1.0, 0.0) - w0, 3.3e6, 3.45e6, xtol=1e-9)
    h_pole = equipotential_height(field, OMEGA, w0, np.array([np.pi / 2]), np.array([0.7]), A, F)
    assert A * (1.0 - F) + float(h_pole[0]) == pytest.approx(r_pole, abs=1e-3)
    phi = math.radians(45.0)
    e2 = F * (2.0 - F)
    nu = A / math.sqrt(1.0 - e2 * math.sin(phi) ** 2)

    def w_on_normal(h: float) -> float:
        rho, z = (nu + h) * math.cos(phi), (nu * (1.0 - e2) + h) * math.sin(phi)
        r = math.hypot(rho, z)
        return w_j2(r, z / r, rho / r) - w0

    h_45 = brentq(w_on_normal, -2e4, 2e4, xtol=1e-9)
    assert float(equipotential_height(field, OMEGA, w0, np.array([phi]), np.array([1.0]), A, F)[0]) == \
        pytest.approx(h_45, abs=1e-3)


def test_flattening_of_the_equipotential_is_clairauts():
    """Clairaut's first-order theorem for a rotating body's equipotential (Heiskanen & Moritz 1967,
    2-10): f = 3/2 J2 (R/a)^2 + m/2 with m = omega^2 a^3 / GM, a its equatorial radius. The solver's
    J2-only surface through 3396 km on the equator has (a - c)/a within f^2 of it (the terms the
    first-order theory leaves out are of order f^2 = 2.7e-5; the actual difference is ~3.5e-6)."""
    w0 = w_j2(3396.0e3, 0.0, 1.0)
    field = j2_field()
    h = equipotential_height(field, OMEGA, w0, np.array([0.0, np.pi / 2]), np.zeros(2), A, F)
    a, c = A + h[0], A * (1.0 - F) + h[1]
    f = (a - c) / a
    m = OMEGA**2 * a**3 / GM
    clairaut = 1.5 * J2 * (R_REF / a) ** 2 + 0.5 * m
    assert f == pytest.approx(clairaut, abs=clairaut**2)
    assert 4e-3 < f < 6e-3  # Mars's dynamical flattening, 1/191: about 1/170 for the IAU shape ellipsoid


# Ardalan, Karimi & Grafarend, Earth Moon Planets 106, 1-13 (2010), as the lead quoted them: the
# best-fitting areoid potential (GGM2BC80, i.e. GMM-2B, and the shape model GTM090AA) and the
# Somigliana-Pizzetti level ellipsoid of {W0, GM, omega, J2}.
ARDALAN_W0, ARDALAN_W0_SIGMA = 12654875.0, 69.0  # m^2/s^2
ARDALAN_A, ARDALAN_B, ARDALAN_AB_SIGMA = 3395428.0, 3377678.0, 19.0  # m


def level_ellipsoid_j4(a: float, b: float, j2_a: float) -> float:
    """J4 (referred to a) of the level ellipsoid with semi-axes a, b and J2 (referred to a):
    J_2n = (-1)^(n+1) 3 e^2n / ((2n+1)(2n+3)) (1 - n + 5 n J2 / e^2) (Heiskanen & Moritz 1967, 2-92)."""
    e2 = 1.0 - (b / a) ** 2
    return -3.0 * e2**2 / 35.0 * (1.0 - 2.0 + 10.0 * j2_a / e2)


def test_solver_reproduces_a_published_level_ellipsoid():
    """Ardalan et al. 2010's level ellipsoid for Mars: the surface W = W0 of a field with GMM-2B's J2
    and the level ellipsoid's own J4 (level_ellipsoid_j4, -8.2e-6; J6 and above of a level ellipsoid
    are ~1e-8, under 0.1 m here) with Mars's rotation has the semi-axes a = 3395428 m and b = 3377678
    m (+- 19 m, their uncertainty; 1 m added for the J6 left out). Then the full GMM-2B field to
    degree 50 at their W0: its mean equatorial radius against their a, within their 19 m, their
    W0's 69 m^2/s^2 over g (19 m), and the equatorial height of the difference between GMM-2B's J4
    and the level one, a |dJ4| P4(0) (9 m); this W0 is the least-squares fit to the topography, not
    the 3396.000 km condition, whence the shipped areoid's W0 is 2070 m^2/s^2 lower (572 m out)."""
    j2_a = J2 * (R_REF / ARDALAN_A) ** 2
    j4_a = level_ellipsoid_j4(ARDALAN_A, ARDALAN_B, j2_a)
    C, S = np.zeros((5, 5)), np.zeros((5, 5))
    C[0, 0], C[2, 0] = 1.0, MARS.normalized_zonal_c[2]
    C[4, 0] = -j4_a * (ARDALAN_A / R_REF) ** 4 / 3.0  # J4 referred to R_REF, normalised by sqrt(9)
    field = SphericalHarmonicGravity(GM, R_REF, C, S, 4, 0)
    h = equipotential_height(field, OMEGA, ARDALAN_W0, np.array([0.0, np.pi / 2]), np.zeros(2), A, F)
    assert A + h[0] == pytest.approx(ARDALAN_A, abs=ARDALAN_AB_SIGMA + 1.0)
    assert A * (1.0 - F) + h[1] == pytest.approx(ARDALAN_B, abs=ARDALAN_AB_SIGMA + 1.0)

    coefficients = read_gravity_file(files("ggncs_mb.data").joinpath("GGM2B_60.txt"))
    gmm2b = SphericalHarmonicGravity.from_coefficients(coefficients, 50)
    lon = np.radians(np.arange(360.0))
    mean_radius = A + float(np.mean(equipotential_height(gmm2b, OMEGA, ARDALAN_W0, np.zeros(360), lon, A, F)))
    g_equator = GM / ARDALAN_A**2 - OMEGA**2 * ARDALAN_A
    j4_gmm2b = -3.0 * MARS.normalized_zonal_c[4] * (R_REF / ARDALAN_A) ** 4
    tolerance = ARDALAN_AB_SIGMA + ARDALAN_W0_SIGMA / g_equator + ARDALAN_A * abs(j4_gmm2b - j4_a) * 3.0 / 8.0
    assert mean_radius == pytest.approx(ARDALAN_A, abs=tolerance)


def test_shipped_areoid_grid_against_a_direct_solve():
    """The shipped grid (tools/make_mars_areoid.py) interpolated at 200 random points against the
    solver on GMM-2B to degree 50 with the file's W0: within the bilinear interpolation bound
    (max second difference in latitude + in longitude) / 8, from the grid's own second differences
    (26 m; the measured error is ~2 m); and the defining condition: a + mean N on the equator is
    3396.000 km (to 1 mm, the float32 rounding of the file being 0.1 mm)."""
    areoid = mola_areoid()
    coefficients = read_gravity_file(files("ggncs_mb.data").joinpath("GGM2B_60.txt"))
    field = SphericalHarmonicGravity.from_coefficients(coefficients, areoid.degree)
    rng = np.random.default_rng(13)
    lat, lon = np.radians(rng.uniform(-90.0, 90.0, 200)), np.radians(rng.uniform(-180.0, 180.0, 200))
    direct = equipotential_height(field, OMEGA, areoid.w0, lat, lon, A, F)
    n = areoid.undulation_m
    bound = (np.abs(np.diff(n, 2, axis=0)).max() + np.abs(np.diff(n, 2, axis=1)).max()) / 8.0
    assert bound < 50.0
    np.testing.assert_allclose(areoid.undulation(lat, lon), direct, atol=bound)
    equator = int(np.flatnonzero(areoid.latitude_deg == 0.0)[0])
    assert A + np.mean(n[equator, :-1]) == pytest.approx(MOLA_MEAN_EQUATORIAL_RADIUS_M, abs=1e-3)
    # periodic in longitude, one value at each pole
    np.testing.assert_array_equal(n[:, 0], n[:, -1])
    assert np.ptp(n[0]) < 1e-3 and np.ptp(n[-1]) < 1e-3


def test_areoid_belongs_to_the_library_mars_only():
    assert areoid_of(MARS) is mola_areoid() and areoid_of(EARTH) is None
    custom = make_scenario(central_body={"name": "custom", "custom": {"label": "mars", "gm_m3_s2": 4.28e13,
                                                                      "equatorial_radius_km": 3396.0,
                                                                      "rotation_period_h": 24.6}})
    assert areoid_of(custom.central_body.planet()) is None


def _atmosphere(model: str, **settings):
    from ggncs_mb.scenario.instantiate import make_atmosphere

    scenario = make_scenario(central_body={"name": "mars"}, vehicles=CANNONBALL,
                             environment={"gravity": {"model": "point_mass"},
                                          "atmosphere": {"model": model, **settings}})
    return make_atmosphere(scenario)


def test_mars_gram_takes_the_height_above_the_areoid():
    """At one geodetic height, the Mars-GRAM density at the areoid's highest and lowest points differs
    by the shift of their undulations N: each is the column's value (ggncs_mb/data/MarsGRAMNominal.txt,
    HgtMOLA = height above the MOLA areoid) at h - N; the ratio of the two is then the column's
    density ratio over the 3 km between them (about exp(3.2 km / 10 km)), not 1. With
    height_reference = 'ellipsoid' the column is read at h (the project's earlier behaviour)."""
    atm = _atmosphere("tabulated")
    column = shipped_table("mars_gram_nominal")
    areoid = mola_areoid()
    n = areoid.undulation_m
    hi, lo = np.unravel_index(np.argmax(n), n.shape), np.unravel_index(np.argmin(n), n.shape)
    lat = np.radians([areoid.latitude_deg[hi[0]], areoid.latitude_deg[lo[0]]])
    lon = np.radians([areoid.longitude_deg[hi[1]], areoid.longitude_deg[lo[1]]])
    N = areoid.undulation(lat, lon)
    assert N[0] - N[1] > 2500.0  # the areoid's relief above the ellipsoid: -0.9 to +2.3 km
    h = 10e3
    rho = atm.state(np.full(2, h), lat, lon).density
    np.testing.assert_allclose(rho, column.state(h - N).density, rtol=1e-12)
    assert rho[0] / rho[1] == pytest.approx(float(column.state(h - N[0]).density / column.state(h - N[1]).density),
                                            rel=1e-12)
    assert rho[0] / rho[1] > 1.2
    plain = _atmosphere("tabulated", height_reference="ellipsoid")
    np.testing.assert_allclose(plain.state(np.full(2, h), lat, lon).density, column.state(np.full(2, h)).density,
                               rtol=1e-12)


def test_exponential_mars_atmosphere_against_the_mars_gram_column():
    """The exponential model with Mars's constants (0.020 kg/m^3 at the areoid, H = 11.1 km; NASA Mars
    Fact Sheet) against the Mars-GRAM nominal column, both as a Mars scenario builds them (heights
    above the areoid), 0-40 km every 0.5 km. The exponential model is a global mean fit, so the
    tolerance is the model's own spread as the same fact sheet gives it: the surface pressure (and at
    one temperature the density) varies from 4.0 to 8.7 mb about its 6.36 mb with the season, and
    the scale height R T / g from 9.5 to 12.5 km over the diurnal range 184-242 K (Viking 1 site;
    R = 191.8 J/(kg K), g = 3.71 m/s^2). The column's density must lie in the envelope those give,
    0.020 (4.0/6.36) exp(-h / 9.5 km) to 0.020 (8.7/6.36) exp(-h / 12.5 km) about the model. (The
    fact sheet is quoted as the project's planets.py has it; no copy of it is available offline to
    check its wording.) The column lies at 0.73 of the model at the surface and 0.50 at 40 km (its
    own scale height over 0-40 km is ~10.1 km): inside, and a column read in the wrong unit or at the
    wrong height reference by kilometres would not be."""
    exponential, gram = _atmosphere("exponential"), _atmosphere("tabulated")
    h = np.arange(0.0, 40e3 + 1.0, 500.0)
    lat, lon = np.full_like(h, 0.3), np.full_like(h, -1.9)
    N = mola_areoid().undulation(lat, lon)
    rho_exp = exponential.state(h + N, lat, lon).density
    rho_gram = gram.state(h + N, lat, lon).density
    np.testing.assert_allclose(rho_exp, 0.020 * np.exp(-h / 11.1e3), rtol=1e-12)
    lower = 0.020 * (4.0 / 6.36) * np.exp(-h / 9.5e3)
    upper = 0.020 * (8.7 / 6.36) * np.exp(-h / 12.5e3)
    assert np.all(rho_gram >= lower) and np.all(rho_gram <= upper)


def test_areoid_height_on_another_body_is_refused(tmp_path, capsys):
    """height_reference = 'areoid' and a stop's surface = 'areoid' about the Earth: `ggncs check`
    exits 2 naming the file and the field."""
    import tomli_w

    from ggncs_mb.cli import main

    cases = {
        "environment.atmosphere.height_reference": scenario_dict(
            vehicles=CANNONBALL, environment={"gravity": {"model": "point_mass"},
                                              "atmosphere": {"model": "exponential", "height_reference": "areoid"}}),
        "simulation.stop[0].surface": scenario_dict(
            simulation={"duration_s": 60.0, "output_step_s": 10.0,
                        "stop": [{"when": "ground_impact", "surface": "areoid"}]}),
    }
    for field, data in cases.items():
        path = tmp_path / "case.toml"
        path.write_text(tomli_w.dumps(data))
        assert main(["check", str(path)]) == 2
        err = capsys.readouterr().err
        assert f"{path}: {field}" in err and "Mars (MOLA) areoid" in err and "Traceback" not in err, err


def _polar_drop(h0_m: float, surface: str | None, tmp_path):
    from ggncs_mb.runner import run_to_results
    from ggncs_mb.scenario.instantiate import make_planet_rotation

    stop = {"when": "ground_impact", **({"surface": surface} if surface else {})}
    probe = make_scenario(central_body={"name": "mars"})
    pole_I = make_planet_rotation(probe).pole_I()
    r0 = A * (1.0 - F) + h0_m
    scenario = make_scenario(
        central_body={"name": "mars"},
        spacecraft=[{"name": "sat", "vehicle": "bus",
                     "orbit": {"type": "cartesian", "position_km": list(r0 * pole_I / 1e3),
                               "velocity_km_s": [0.0, 0.0, 0.0]}}],
        simulation={"duration_s": 400.0, "output_step_s": 5.0, "stop": [stop]})
    return r0, run_to_results(scenario, tmp_path / (surface or "default"))


def test_ground_impact_on_mars_is_on_the_areoid(tmp_path):
    """A body at rest 30 km above Mars's north pole (on the rotation axis: the ground turns under it
    without moving it) falls radially in Mars's point-mass field; the ground impact by default (and
    with surface = 'areoid') is where the radius reaches the polar radius plus the areoid's N at the
    pole (2.0 km above the IAU ellipsoid there), with surface = 'ellipsoid' the polar radius itself:
    both impact times against the closed-form radial fall (tests/test_stops.py radial_fall, here with
    Mars's GM) to 1e-6 relative, the Hermite crossing's accuracy at a 5 s output step; they differ by
    N / v, about 5 s. The altitude_areoid channel is altitude - N at every instant."""
    from ggncs_mb.results import Results

    def radial_fall_time(r0: float, r: float) -> float:
        x = r / r0
        return math.sqrt(r0**3 / (2.0 * GM)) * (math.sqrt(x * (1.0 - x)) + math.acos(math.sqrt(x)))

    n_pole = float(mola_areoid().undulation(np.pi / 2, 0.0))
    assert 1000.0 < n_pole < 3000.0
    times = {}
    for surface in (None, "areoid", "ellipsoid"):
        r0, outcome = _polar_drop(30e3, surface, tmp_path)
        res = Results.load(outcome.results_path)
        stop = res.stop
        assert stop["condition"] == "ground_impact" and stop["surface"] == (surface or "areoid")
        ground = A * (1.0 - F) + (n_pole if stop["surface"] == "areoid" else 0.0)
        assert stop["time_s"] == pytest.approx(radial_fall_time(r0, ground), rel=1e-6)
        times[surface] = stop["time_s"]
        alt, lat, lon = (res[f"sat/{name}"][:, 0] for name in ("altitude", "latitude", "longitude"))
        np.testing.assert_allclose(res["sat/altitude_areoid"][:, 0],
                                   alt - mola_areoid().undulation(lat, lon), atol=1e-6)
    assert times[None] == times["areoid"] and times["ellipsoid"] - times["areoid"] > 3.0


def test_ground_impact_on_the_areoid_under_a_turning_ground(tmp_path):
    """A body at rest in I 30 km above Mars's equator (in its equatorial plane at the epoch) falls
    radially while the ground turns under it at 240 m/s, so the areoid's N under it changes during
    the fall (its rate enters the crossing). On the equator the ellipsoid normal is radial and the
    latitude stays 0: the impact is where r(t) - a = N(0, lon0 - omega t), solved here by Brent's
    method with the closed-form radial fall t(r) and the areoid's own interpolation (the reference
    is the grid's surface, not the run's arithmetic). To 1e-6 relative, as the polar case."""
    from ggncs_mb.results import Results
    from ggncs_mb.runner import run_to_results
    from ggncs_mb.scenario.instantiate import make_planet_rotation

    areoid = mola_areoid()
    x_F_in_I = make_planet_rotation(make_scenario(central_body={"name": "mars"})).C_FI(0.0)[0]
    lon0 = 0.0  # the start is over the prime meridian
    r0 = A + 30e3
    scenario = make_scenario(
        central_body={"name": "mars"},
        spacecraft=[{"name": "sat", "vehicle": "bus",
                     "orbit": {"type": "cartesian", "position_km": list(r0 * x_F_in_I / 1e3),
                               "velocity_km_s": [0.0, 0.0, 0.0]}}],
        simulation={"duration_s": 400.0, "output_step_s": 5.0, "stop": [{"when": "ground_impact"}]})
    stop = Results.load(run_to_results(scenario, tmp_path).results_path).stop

    def fall_time(r: float) -> float:
        x = r / r0
        return math.sqrt(r0**3 / (2.0 * GM)) * (math.sqrt(x * (1.0 - x)) + math.acos(math.sqrt(x)))

    r_impact = brentq(lambda r: r - A - float(areoid.undulation(0.0, lon0 - OMEGA * fall_time(r))),
                      A - 5e3, A + 5e3, xtol=1e-6)
    assert stop["surface"] == "areoid"
    assert stop["time_s"] == pytest.approx(fall_time(r_impact), rel=1e-6)


def test_a_mars_run_uses_mars_frames():
    """A Mars-centred run: the inertial frame has the ICRF axes at Mars (the Sun's position from the
    run's ephemeris is DE421's Sun - Mars barycentre, read here with jplephem directly; DE421 puts
    Mars's centre at its barycentre to within metres, Phobos and Deimos being 1e-8 of its mass), and
    the planet-fixed frame turns about Mars's pole. Independent checks of the IAU 2009 rotation
    against published numbers (NASA Mars Fact Sheet, as remembered: no copy offline): the sidereal
    rotation period 24.6229 h (to its last digit, 1e-4 h), and the obliquity 25.19 deg, the angle
    between the pole and the normal of Mars's orbit (DE421, at J2000; to 0.01 deg, the digits given,
    the pole's precession since J2000 being 1e-3 deg/yr). Missing: an independent value of the
    IAU_MARS matrix itself (a SPICE-computed one needs NAIF's kernels, not available offline); a
    hand computation of the WGCCRE formula would not be independent."""
    import de421
    from jplephem import Ephemeris as JplEphemeris

    from ggncs_mb.assembly import build
    from ggncs_mb.frames.planet_rotation import UniformRotation

    scenario = make_scenario(central_body={"name": "mars"},
                             spacecraft=[{"name": "sat", "vehicle": "bus",
                                          "orbit": {"type": "kepler", "semi_major_axis_km": 3800.0,
                                                    "eccentricity": 0.0, "inclination_deg": 30.0}}],
                             environment={"gravity": {"model": "point_mass"}, "third_body": {"bodies": ["sun"]}})
    built = build(scenario)
    assert isinstance(built.rotation, UniformRotation) and built.rotation.rate == MARS.rotation_rate
    np.testing.assert_allclose(built.rotation.C_FI(0.0)[2], built.rotation.pole_I(), atol=1e-15)
    assert 2 * math.pi / MARS.rotation_rate / 3600.0 == pytest.approx(24.6229, abs=1e-4)

    eph = JplEphemeris(de421)
    jd = np.array([built.epoch.jd_tdb[0]]), np.array([built.epoch.jd_tdb[1]])
    sun_from_mars = (eph.position("sun", *jd) - eph.position("mars", *jd))[:, 0] * 1e3
    np.testing.assert_allclose(built.ephemeris.position_I("sun", 0.0), sun_from_mars, rtol=1e-9)

    def heliocentric_mars_km(jd_tdb: float) -> np.ndarray:
        return (eph.position("mars", jd_tdb) - eph.position("sun", jd_tdb)).ravel()

    r = heliocentric_mars_km(2451545.0)
    v = (heliocentric_mars_km(2451545.0 + 0.01) - heliocentric_mars_km(2451545.0 - 0.01)) / 0.02
    normal = np.cross(r, v)
    cd = math.cos(MARS.pole_dec)
    pole = np.array([cd * math.cos(MARS.pole_ra), cd * math.sin(MARS.pole_ra), math.sin(MARS.pole_dec)])
    obliquity = math.degrees(math.acos(pole @ normal / np.linalg.norm(normal)))
    assert obliquity == pytest.approx(25.19, abs=0.01)
