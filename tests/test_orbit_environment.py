"""Simulated orbits in the environment library's models against theory.

References: the secular J2 rate of the node, dOmega/dt = -3/2 n J2 (R/p)^2 cos i (Vallado 4th ed.
eq. 9-41), here for the spherical-harmonic field; the eclipse fraction of a circular orbit in a
cylindrical shadow, acos(sqrt(h^2 + 2 R h) / (r cos beta)) / pi, with beta the Sun's elevation
above the orbit plane.
"""

import numpy as np
import pytest

from ggncs_mb.frames import orbital_period
from ggncs_mb.post.orbit import osculating_elements
from tests.helpers import make_scenario
from tests.helpers import run_in_memory as run

MU = 3.986004415e14




def test_node_of_a_20x20_field_drifts_at_the_j2_rate():
    a = 6878.137e3
    scenario = make_scenario(
        environment={"gravity": {"model": "spherical_harmonics", "degree": 20, "order": 20}},
        spacecraft=[{"name": "sat", "vehicle": "bus",
                     "orbit": {"type": "kepler", "semi_major_axis_km": a / 1e3, "eccentricity": 0.001,
                               "inclination_deg": 97.4, "raan_deg": 45.0}}],
        simulation={"duration_s": 86400.0, "output_step_s": 60.0})
    built, rec = run(scenario)
    C_EI = built.rotation.C_EI(0.0)
    el = osculating_elements(rec["sat/position_I"], rec["sat/velocity_I"], MU, C_EI).elements
    rate = np.polyfit(rec.t, np.unwrap(el.raan), 1)[0]
    n = np.sqrt(MU / np.mean(el.a) ** 3)
    p = np.mean(el.a) * (1 - np.mean(el.e) ** 2)
    J2 = built.gravity.zonal_j[2]
    theory = -1.5 * n * J2 * (built.gravity.radius / p) ** 2 * np.cos(np.mean(el.i))
    # 1 %: J4 adds about 0.2 % to the nodal rate at this altitude, the tesseral terms average out
    # over a day, and the theory is first order in J2
    assert rate == pytest.approx(theory, rel=0.01)
    assert np.degrees(rate) * 86400 == pytest.approx(0.9856, abs=0.02)  # sun-synchronous: 360 deg a year


def test_simulated_eclipse_fraction_of_a_circular_orbit():
    h = 500e3
    a = 6378.137e3 + h
    period = float(orbital_period(a, MU))
    scenario = make_scenario(
        environment={"gravity": {"model": "point_mass"}, "ephemeris": "de421",
                     "solar_radiation": {"shadow": "cylindrical"}},
        spacecraft=[{"name": "sat", "vehicle": "bus",
                     "orbit": {"type": "kepler", "semi_major_axis_km": a / 1e3, "eccentricity": 0.0,
                               "inclination_deg": 51.6, "raan_deg": 30.0}}],
        simulation={"duration_s": 3 * period, "output_step_s": period / 2000})
    built, rec = run(scenario)
    r = rec["sat/position_I"]
    h_vec = np.cross(r[0], rec["sat/velocity_I"][0])
    sun = built.ephemeris.position_I("sun", rec.t)
    sin_beta = (sun @ (h_vec / np.linalg.norm(h_vec))) / np.linalg.norm(sun, axis=1)
    beta = np.arcsin(np.mean(sin_beta))  # the Sun moves 0.2 deg in three orbits
    expected = np.arccos(np.sqrt(h**2 + 2 * 6378.137e3 * h) / (a * np.cos(beta))) / np.pi
    fraction = 1.0 - np.mean(rec["sat/eclipse"][:, 0])
    # 2000 samples an orbit: 1/2000 resolution at each of the 6 shadow boundaries
    assert fraction == pytest.approx(expected, abs=2e-3)


def test_a_mars_orbit_with_its_own_field_atmosphere_and_sun():
    scenario = make_scenario(
        central_body={"name": "mars"},
        environment={"gravity": {"model": "spherical_harmonics", "degree": 10},
                     "atmosphere": {"model": "tabulated"},
                     "third_body": {"bodies": ["sun"]},
                     "solar_radiation": {"pressure": True, "shadow": "conical"}},
        vehicles={"bus": {"body": {"mass_kg": 500.0, "inertia_kg_m2": [100.0, 120.0, 80.0],
                                   "surface": {"model": "cannonball", "area_m2": 4.0}}}},
        spacecraft=[{"name": "sat", "vehicle": "bus",
                     "orbit": {"type": "kepler", "semi_major_axis_km": 3396.19 + 150.0, "eccentricity": 0.0,
                               "inclination_deg": 80.0}}],
        simulation={"duration_s": 3600.0, "output_step_s": 60.0})
    built, rec = run(scenario)
    assert built.ephemeris.central_body == "mars"
    # the density is the Mars-GRAM column's at the simulated height above the MOLA areoid (its
    # HgtMOLA), log-linear between rows; that height is the geodetic one less the areoid's undulation
    from ggncs_mb.environment.areoid import mola_areoid
    from ggncs_mb.environment.atmosphere import shipped_table

    table = shipped_table("mars_gram_nominal")
    alt = rec["sat/altitude"][:, 0]
    above_areoid = alt - mola_areoid().undulation(rec["sat/latitude"][:, 0], rec["sat/longitude"][:, 0])
    np.testing.assert_allclose(rec["sat/altitude_areoid"][:, 0], above_areoid, rtol=0, atol=1e-6)
    np.testing.assert_allclose(rec["sat/density"][:, 0], table.state(above_areoid).density, rtol=1e-12)
    assert alt.min() > 120e3 and alt.max() < 180e3
    # the Sun is 1.38-1.67 AU from Mars
    d = np.linalg.norm(built.ephemeris.position_I("sun", 0.0)) / 1.495978707e11
    assert 1.38 < d < 1.67


def test_a_custom_central_body():
    scenario = make_scenario(
        central_body={"name": "custom", "custom": {"label": "asteroid", "gm_m3_s2": 4.46e5,
                                                   "equatorial_radius_km": 8.4, "rotation_period_h": 5.27}},
        spacecraft=[{"name": "probe", "vehicle": "bus",
                     "orbit": {"type": "kepler", "semi_major_axis_km": 30.0, "eccentricity": 0.1,
                               "inclination_deg": 30.0}}],
        simulation={"duration_s": 2 * float(orbital_period(30e3, 4.46e5)), "output_step_s": 600.0})
    _, rec = run(scenario)
    el = osculating_elements(rec["probe/position_I"], rec["probe/velocity_I"], 4.46e5).elements
    np.testing.assert_allclose(el.a, 30e3, rtol=1e-8)  # point mass: a Kepler orbit about the custom body
