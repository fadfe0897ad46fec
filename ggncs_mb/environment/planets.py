"""Central bodies: gravitational parameter, shape, rotation, zonal harmonics, default atmosphere.

Sources of the constants:
- Earth: gravity of EGM96 (Lemoine et al., NASA/TP-1998-206861: GM = 3.986004415e14 m^3/s^2,
  reference radius 6378136.3 m, normalised zonal coefficients C_n0), shape and rotation rate of
  WGS84 (NIMA TR8350.2: a = 6378137 m, 1/f = 298.257223563, omega = 7.292115e-5 rad/s).
- Moon: GM of DE421 (4902.800066 km^3/s^2, Folkner et al. 2008), mean radius and rotation of the
  IAU WGCCRE 2009 report (Archinal et al. 2011: 1737.4 km; pole ra 269.9949, dec 66.5392 deg,
  W = 38.3213 + 13.17635815 d deg, libration terms left out), C20 of LP150Q (Konopliv et al. 2001).
- Mars: GM, reference radius and zonal terms of GMM-2B (Lemoine et al. 2001, the file shipped with
  this project), shape and rotation of IAU WGCCRE 2009 (3396.19 km equatorial, 3376.20 km polar;
  pole ra 317.68143 - 0.1061 T, dec 52.88650 - 0.0609 T deg, W = 176.630 + 350.89198226 d deg).
- Sun: GM of DE421 (1.32712440018e20 m^3/s^2), nominal radius IAU 2015 B3 (695700 km),
  rotation of IAU WGCCRE 2009 (pole ra 286.13, dec 63.87 deg, W = 84.176 + 14.1844 d deg).
Zonal terms J_n = -sqrt(2n+1) C_n0. T: Julian centuries, d: days, of TDB from J2000.0.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

DEG = np.pi / 180.0
DAY = 86400.0


@dataclass(frozen=True)
class ExponentialAtmosphereConstants:
    """rho = rho0 exp(-(h - h0) / H): a planet's default exponential atmosphere (SI)."""

    rho0: float  # kg/m^3 at h0
    h0: float  # m
    scale_height: float  # m


@dataclass(frozen=True)
class Planet:
    """Constants of a central body (SI, rad)."""

    name: str
    gm: float  # m^3/s^2
    gravity_radius: float  # reference radius of the harmonic coefficients, m
    equatorial_radius: float  # of the reference ellipsoid, m
    flattening: float
    rotation_rate: float  # rad/s about the pole
    normalized_zonal_c: dict[int, float] = field(default_factory=dict)  # n -> C_n0 (fully normalised)
    rotation_model: str = "uniform"  # "iau2006" (Earth only) or "uniform"
    pole_ra: float = 0.0  # rad at J2000.0, in the ICRF
    pole_dec: float = np.pi / 2
    pole_ra_rate: float = 0.0  # rad per Julian century
    pole_dec_rate: float = 0.0
    prime_meridian_at_j2000: float = 0.0  # rad
    exponential_atmosphere: ExponentialAtmosphereConstants | None = None
    default_atmosphere: str | None = None  # atmosphere model used when the scenario names none
    gravity_field_file: str | None = None  # spherical-harmonic coefficients shipped in ggncs_mb/data
    ephemeris_name: str | None = None  # body name in the DE421 ephemeris

    @property
    def zonal_j(self) -> dict[int, float]:
        """Unnormalised zonal coefficients J_n = -sqrt(2n+1) C_n0."""
        return {n: -np.sqrt(2 * n + 1) * c for n, c in sorted(self.normalized_zonal_c.items())}

    @property
    def polar_radius(self) -> float:
        return self.equatorial_radius * (1.0 - self.flattening)

    @property
    def max_zonal_degree(self) -> int:
        return max(self.normalized_zonal_c, default=0)


EARTH = Planet(
    name="earth",
    gm=3.986004415e14,
    gravity_radius=6378136.3,
    equatorial_radius=6378137.0,
    flattening=1.0 / 298.257223563,
    rotation_rate=7.292115e-5,
    normalized_zonal_c={
        2: -0.484165371736e-03,
        3: 0.957254173792e-06,
        4: 0.539873863789e-06,
        5: 0.685323475630e-07,
        6: -0.149957994714e-06,
    },
    rotation_model="iau2006",
    pole_ra=0.0, pole_dec=90.0 * DEG, pole_ra_rate=-0.641 * DEG, pole_dec_rate=-0.557 * DEG,
    prime_meridian_at_j2000=190.147 * DEG,
    # US76 sea-level density and the 8.5 km scale height of the NASA Earth fact sheet: the default of a
    # one-band exponential atmosphere's missing field only; with neither rho0 nor the scale height
    # given, the Earth's exponential atmosphere is Vallado's table of bands (atmosphere.py).
    exponential_atmosphere=ExponentialAtmosphereConstants(1.225, 0.0, 8500.0),
    default_atmosphere="nrlmsis",
    gravity_field_file="GGM03S_60.txt",
    ephemeris_name="earth",
)

MOON = Planet(
    name="moon",
    gm=4.902800066e12,
    gravity_radius=1738.0e3,
    equatorial_radius=1737.4e3,
    flattening=0.0,
    rotation_rate=13.17635815 * DEG / DAY,
    normalized_zonal_c={2: -9.0880e-05},
    pole_ra=269.9949 * DEG, pole_dec=66.5392 * DEG,
    prime_meridian_at_j2000=38.3213 * DEG,
    ephemeris_name="moon",
)

MARS = Planet(
    name="mars",
    gm=4.2828371901284e13,
    gravity_radius=3397.0e3,
    equatorial_radius=3396.19e3,
    flattening=(3396.19 - 3376.20) / 3396.19,
    rotation_rate=350.89198226 * DEG / DAY,
    normalized_zonal_c={
        2: -8.745054708184201e-04,
        3: -1.188691064601564e-05,
        4: 5.125798717546559e-06,
        5: -1.7242068505339e-06,
        6: 1.344826751062148e-06,
    },
    pole_ra=317.68143 * DEG, pole_dec=52.88650 * DEG, pole_ra_rate=-0.1061 * DEG, pole_dec_rate=-0.0609 * DEG,
    prime_meridian_at_j2000=176.630 * DEG,
    # NASA Mars fact sheet: surface density about 0.020 kg/m^3, scale height 11.1 km (the sheet's
    # surface pressure, 6.36 mb, is "at mean radius"; its wording could not be checked offline here).
    # h0 = 0 is taken at the MOLA areoid, the datum of Mars's elevations and of the Mars-GRAM column
    # (a Mars scenario's atmospheres take heights above it: environment/areoid.py); the model lies
    # within the fact sheet's own seasonal and diurnal spread of that column over 0-40 km
    # (tests/test_mars.py).
    exponential_atmosphere=ExponentialAtmosphereConstants(0.020, 0.0, 11100.0),
    default_atmosphere="mars_gram_nominal",
    gravity_field_file="GGM2B_60.txt",
    ephemeris_name="mars",
)

SUN = Planet(
    name="sun",
    gm=1.32712440018e20,
    gravity_radius=695700e3,
    equatorial_radius=695700e3,
    flattening=0.0,
    rotation_rate=14.1844 * DEG / DAY,
    pole_ra=286.13 * DEG, pole_dec=63.87 * DEG,
    prime_meridian_at_j2000=84.176 * DEG,
    ephemeris_name="sun",
)

PLANETS: dict[str, Planet] = {p.name: p for p in (EARTH, MOON, MARS, SUN)}


def get_planet(name: str) -> Planet:
    """The planet registered under ``name`` (case-insensitive)."""
    try:
        return PLANETS[name.lower()]
    except KeyError:
        raise KeyError(f"unknown central body {name!r}; known: {', '.join(sorted(PLANETS))}") from None
