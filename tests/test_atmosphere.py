"""Atmosphere models: the exponential formula, the NRLMSIS wiring, the tabulated columns.

References: hydrostatic equilibrium integrated by scipy for the exponential law; Vallado's Table 8-4
and the published US76 densities for the Earth's exponential bands; the NASA Mars Fact Sheet and
Maurice et al. 2022 for the Mars gas; pymsis called directly (the NRLMSIS 2.1 Fortran of the
US Naval Research Laboratory) for the wrapper; the rows of the shipped Mars-GRAM 2010 and
Earth-GRAM 2016 nominal columns (NASA) for the table reader and interpolation.
"""

import numpy as np
import pytest
from pymsis import msis

from ggncs_mb.environment.atmosphere import (
    EARTH_AIR,
    MARS_CO2,
    NRLMSIS,
    ExponentialAtmosphere,
    TabulatedAtmosphere,
    corotating_wind_I,
    shipped_table,
    speed_of_sound,
)


def _hydrostatic_density(rho0: float, h0: float, heights: np.ndarray, temperature: float, gas_constant: float,
                         gravity: float) -> np.ndarray:
    """Density of an isothermal perfect gas in hydrostatic equilibrium, dp/dh = -rho g with
    p = rho R T, integrated by scipy (DOP853) from rho0 at h0: an independent derivation of the
    exponential law and of its scale height H = R T / g."""
    from scipy.integrate import solve_ivp

    sol = solve_ivp(lambda h, p: -p / (gas_constant * temperature) * gravity, (h0, float(heights[-1])),
                    [rho0 * gas_constant * temperature], method="DOP853", t_eval=heights, rtol=1e-12, atol=0.0)
    return sol.y[0] / (gas_constant * temperature)


@pytest.mark.parametrize("gas,gravity", [(EARTH_AIR, 9.80665), (MARS_CO2, 3.71)])
def test_exponential_formula(gas, gravity):
    """rho0 exp(-(h - h0)/H) with its isothermal temperature T = g H / R is the hydrostatic column of
    a perfect gas at T under g (integrated independently, see above) to the integrator's 1e-10, for
    the Earth's air and the Mars gas; the formula alone would pass with any temperature."""
    atm = ExponentialAtmosphere(rho0=1.225, h0=1000.0, scale_height=8500.0, gas=gas, gravity=gravity)
    h = np.array([1000.0, 9500.0, 43500.0, 101000.0])
    temperature = float(atm.state(h[0]).temperature)
    reference = _hydrostatic_density(1.225, 1000.0, h, temperature, gas[0], gravity)
    np.testing.assert_allclose(atm.density(h), reference, rtol=1e-10)


CANNONBALL = {"bus": {"body": {"mass_kg": 500.0, "inertia_kg_m2": [100.0, 120.0, 80.0],
                              "surface": {"model": "cannonball", "area_m2": 1.0, "drag_coefficient": 2.2}}}}


def test_mars_exponential_atmosphere_has_mars_gravity_and_gas():
    """A Mars scenario's default exponential atmosphere (NASA Mars Fact Sheet: surface density 0.020
    kg/m^3, scale height 11.1 km) must be isothermal near the published mean temperature of Mars,
    ~210 K (same fact sheet), which T = g H / R gives with the Mars gravity 3.71 m/s^2 and the mean
    molecular weight 43.34 g/mol: 214.7 K (within 3 %). With the Earth's g it was 576 K, a Mach
    number 1.6 times too low. Speed of sound at 210 K: the perfect-gas sqrt(gamma_0 R T) with that
    molecular weight and CO2's low-frequency gamma_0 = 9/7 (Maurice et al. 2022, Nature 605, 653:
    "In situ recording of Mars soundscape") is 227.6 m/s, "about 228 m/s"; 1 % covers the choice
    between pure CO2 (44.01 g/mol) and the Mars mixture."""
    from ggncs_mb.scenario.instantiate import make_atmosphere
    from tests.helpers import make_scenario

    scenario = make_scenario(central_body={"name": "mars"}, vehicles=CANNONBALL,
                             environment={"gravity": {"model": "point_mass"}, "atmosphere": {"model": "exponential"}})
    atm = make_atmosphere(scenario)
    state = atm.state(np.array([0.0, 20e3]))
    np.testing.assert_allclose(state.temperature, 210.0, rtol=0.03)
    # its heights are above the MOLA areoid about Mars (height_reference's default): 0.020 on the areoid
    from ggncs_mb.environment.areoid import mola_areoid

    on_areoid = float(mola_areoid().undulation(0.3, 1.2))
    np.testing.assert_allclose(float(atm.state(on_areoid, 0.3, 1.2).density), 0.020, rtol=1e-12)
    assert float(speed_of_sound(210.0, *MARS_CO2)) == pytest.approx(228.0, rel=0.01)
    # the Mach number of 3.5 km/s at the surface: 3500 / sqrt(gamma R 214.7 K) = 15.2, not 9.4
    assert 3500.0 / float(state.speed_of_sound[0]) == pytest.approx(3500.0 / 230.1, rel=0.01)


# Vallado, Fundamentals of Astrodynamics and Applications, 4th ed. (2013), Table 8-4: base altitude
# (km) -> nominal density (kg/m^3), scale height (km), a few rows typed from the book for this test.
VALLADO_ROWS = {0: (1.225, 7.249), 150: (2.070e-9, 22.523), 400: (3.725e-12, 58.515),
                600: (1.454e-13, 71.835), 1000: (3.019e-15, 268.00)}
# US Standard Atmosphere 1976 densities (kg/m^3), NASA TR R-459 table 13 and the 1976 book's table I
# (the same values as tests/test_us76.py), at geometric altitudes (km).
US76_DENSITY = {90: 3.416e-6, 100: 5.604e-7, 150: 2.076e-9, 200: 2.541e-10, 300: 1.916e-11, 400: 2.802e-12,
                500: 5.215e-13, 600: 1.137e-13, 700: 3.069e-14, 800: 1.136e-14, 900: 5.759e-15, 1000: 3.561e-15}


def _earth_exponential():
    from ggncs_mb.scenario.instantiate import make_atmosphere
    from tests.helpers import make_scenario

    return make_atmosphere(make_scenario(vehicles=CANNONBALL, environment={"gravity": {"model": "point_mass"},
                                                      "atmosphere": {"model": "exponential"}}))


def test_earth_default_exponential_atmosphere_is_vallados_table():
    """The Earth's exponential atmosphere (no rho0 or scale height given) reproduces Vallado's table:
    its nominal densities at the band bases and, inside a band, that band's scale height (to
    round-off). Before issue 10 it was one sea-level band (H = 8.5 km): 4e-21 kg/m^3 at 400 km."""
    atm = _earth_exponential()
    for base_km, (rho0, scale_km) in VALLADO_ROWS.items():
        assert float(atm.state(base_km * 1e3).density) == pytest.approx(rho0, rel=1e-12)
        inside = (base_km + 20.0) * 1e3
        assert float(atm.state(inside).density) == pytest.approx(rho0 * np.exp(-20.0 / scale_km), rel=1e-12)


def test_earth_default_exponential_atmosphere_against_us76():
    """Against the published US76 densities (90 to 1000 km): Vallado's bands are CIRA-72 at an
    exospheric temperature of 1000 K above 25 km, US76's is 1000 K as well, so the two mean models
    agree within the spread of their upper thermospheres: measured 5.5 % at 100 km, at most 34 %
    (500 km); 1.5x bounds that, while the old sea-level band was 1e9 low at 400 km. The temperature
    is the standard's (995.83 K at 400 km, TR R-459 table 13)."""
    atm = _earth_exponential()
    for z_km, rho in US76_DENSITY.items():
        ratio = float(atm.state(z_km * 1e3).density) / rho
        assert 1 / 1.5 < ratio < 1.5, (z_km, ratio)
    assert float(atm.state(400e3).temperature) == pytest.approx(995.83, abs=0.01)


def test_earth_exponential_with_one_band_field_only_is_refused():
    from ggncs_mb.scenario import ScenarioError
    from tests.helpers import make_scenario

    with pytest.raises(ScenarioError, match=r"environment\.atmosphere: for the Earth give both"):
        make_scenario(vehicles=CANNONBALL,
                      environment={"atmosphere": {"model": "exponential", "rho0_kg_m3": 1e-12, "h0_km": 400.0}})


def test_nrlmsis_wrapper_against_pymsis_directly():
    atm = NRLMSIS(f107=180.0, f107a=160.0, ap=(15.0,), version=2.1)
    when = np.datetime64("2015-03-17T12:30")
    lat, lon = np.radians(35.0), np.radians(-120.0)
    for h in (120e3, 300e3, 500e3, 800e3):
        state = atm.state(h, lat, lon, when)
        direct = msis.calculate(when, -120.0, 35.0, h / 1e3, 180.0, 160.0, [[15.0] * 7], version=2.1)
        assert float(state.density) == pytest.approx(float(direct[0, 0]), rel=1e-6)
        assert float(state.temperature) == pytest.approx(float(direct[0, 10]), rel=1e-6)


def test_nrlmsis_responds_to_solar_activity():
    quiet = NRLMSIS(70.0, 70.0, (4.0,)).state(500e3, 0.0, 0.0, np.datetime64("2020-01-01"))
    active = NRLMSIS(250.0, 250.0, (4.0,)).state(500e3, 0.0, 0.0, np.datetime64("2020-01-01"))
    assert float(active.density) > 10 * float(quiet.density)


@pytest.mark.parametrize("name,row_index", [("mars_gram_nominal", 40), ("earth_gram_nominal", 100)])
def test_shipped_tables_reproduce_their_rows(name, row_index):
    table = shipped_table(name)
    h = table.altitude[row_index]
    state = table.state(h)
    assert float(state.density) == pytest.approx(table.density[row_index], rel=1e-12)
    # midway between two rows: the geometric mean of their densities (log-linear)
    mid = 0.5 * (table.altitude[row_index] + table.altitude[row_index + 1])
    expected = np.sqrt(table.density[row_index] * table.density[row_index + 1])
    assert float(table.state(mid).density) == pytest.approx(expected, rel=1e-12)


def test_mars_gram_surface_value():
    # first row of MarsGRAMNominal.txt: 0.00 km, 1.466E-02 kg/m^3, 214.1 K
    state = shipped_table("mars_gram_nominal").state(0.0)
    assert float(state.density) == pytest.approx(1.466e-2) and float(state.temperature) == pytest.approx(214.1)


def test_table_errors_name_the_file():
    with pytest.raises(ValueError, match=r"mine\.txt: expected columns"):
        TabulatedAtmosphere.from_text("a b c\n1 2 3\n2 3 4\n", "h", "rho", "T", source="mine.txt")
    with pytest.raises(ValueError, match="at least two rows"):
        TabulatedAtmosphere(np.array([1.0]), np.array([1.0]), np.array([1.0]))


def test_corotating_wind():
    # at the equator the air moves east at omega R = 465 m/s (WGS84 rate and radius)
    wind = corotating_wind_I([6378137.0, 0, 0], [0, 0, 1], 7.292115e-5)
    np.testing.assert_allclose(wind, [0, 465.1011, 0], rtol=1e-6)
