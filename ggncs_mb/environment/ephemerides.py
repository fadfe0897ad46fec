"""Positions of the Sun, the Moon and the planets.

Two sources:

- :class:`LowOrderSunMoon`: the analytic series of Montenbruck & Gill, Satellite Orbits (2000),
  section 3.3.2, eqs. 3.43-3.48: geocentric Sun and Moon in the mean ecliptic and equinox of J2000,
  rotated to the equator by the J2000 obliquity 23.43929111 deg (the result is EME2000, which is
  the GCRS to 0.02 arcsec). Their accuracy (M&G): Sun about 0.1-1 % in distance and 1 arcmin in
  direction; Moon several arcmin and about 500 km. Earth-centred only.
- :class:`DE421Ephemeris`: JPL's DE421 (Folkner et al. 2008) through jplephem, from the PyPI package
  ``de421`` that ships the data (nothing is downloaded). ICRF axes, TDB time argument; positions
  of any body relative to any other (Sun, Moon, Earth and the planets' barycentres).

Both answer ``position_I(body, t)`` in metres, in the inertial frame I of a central body (its
centre, ICRF/GCRS axes), for simulation time t (TT seconds after the epoch).
"""

from __future__ import annotations

from functools import cached_property
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..frames.rotation import elementary_rotation
from ..frames.time import JD_J2000, Epoch

FloatArray = NDArray[np.float64]

ARCSEC = np.pi / (180.0 * 3600.0)
DEG = np.pi / 180.0
OBLIQUITY_J2000 = 23.43929111 * DEG  # M&G eq. 3.42 (IAU 1976: 84381.448 arcsec)
AU = 149597870700.0  # m (IAU 2012 B2)


class Ephemeris(Protocol):
    def position_I(self, body: str, t: ArrayLike) -> FloatArray: ...


def _ecliptic_to_equatorial(lon: FloatArray, lat: FloatArray, radius: FloatArray) -> FloatArray:
    r_ecl = np.stack([radius * np.cos(lat) * np.cos(lon), radius * np.cos(lat) * np.sin(lon), radius * np.sin(lat)],
                     axis=-1)
    return r_ecl @ elementary_rotation(1, OBLIQUITY_J2000)  # = (C1(eps)^T r_ecl^T)^T, ecliptic -> equator


def _centuries_tt(epoch: Epoch, t: ArrayLike) -> FloatArray:
    jd1, jd2 = epoch.tt(t)
    return ((jd1 - JD_J2000) + jd2) / 36525.0


def low_order_sun(T: ArrayLike) -> FloatArray:
    """Geocentric Sun (m, EME2000) at T Julian centuries of TT from J2000 (M&G eq. 3.43-3.44)."""
    T = np.asarray(T, dtype=float)
    M = (357.5256 + 35999.049 * T) * DEG
    lon = 282.9400 * DEG + M + (6892.0 * np.sin(M) + 72.0 * np.sin(2 * M)) * ARCSEC
    radius = (149.619 - 2.499 * np.cos(M) - 0.021 * np.cos(2 * M)) * 1e9
    return _ecliptic_to_equatorial(lon, np.zeros_like(lon), radius)


def low_order_sun_longitude_of_date(T: ArrayLike) -> FloatArray:
    """Ecliptic longitude (rad) of the low-order Sun referred to the mean equinox of date.

    M&G eq. 3.43 with the precession term 1.3972 deg T that takes the J2000 equinox to that of date.
    """
    T = np.asarray(T, dtype=float)
    M = (357.5256 + 35999.049 * T) * DEG
    return np.mod(282.9400 * DEG + M + (6892.0 * np.sin(M) + 72.0 * np.sin(2 * M)) * ARCSEC + 1.3972 * DEG * T,
                  2 * np.pi)


def low_order_sun_apparent_longitude(T: ArrayLike) -> FloatArray:
    """Apparent longitude (rad, true equinox of date) of the low-order Sun.

    The longitude of date plus the annual aberration (-20.496 arcsec at 1 AU) and the four leading
    terms of the nutation in longitude (IAU 1980 series; Meeus, Astronomical Algorithms, ch. 22:
    -17.20 sin(Omega) - 1.32 sin(2 L) - 0.23 sin(2 L') + 0.21 sin(2 Omega) arcsec).
    """
    T = np.asarray(T, dtype=float)
    node = (125.04452 - 1934.136261 * T) * DEG  # Moon's ascending node
    L_sun = (280.4665 + 36000.7698 * T) * DEG
    L_moon = (218.3165 + 481267.8813 * T) * DEG
    nutation = (-17.20 * np.sin(node) - 1.32 * np.sin(2 * L_sun) - 0.23 * np.sin(2 * L_moon)
                + 0.21 * np.sin(2 * node)) * ARCSEC
    return np.mod(low_order_sun_longitude_of_date(T) - 20.496 * ARCSEC + nutation, 2 * np.pi)


def seasons_low_order(year: int) -> dict[str, float]:
    """TT Julian dates of the equinoxes and solstices of a year, from the low-order Sun.

    Roots of its apparent longitude = 0, 90, 180, 270 deg (Brent's method to 1e-7 day). The
    series' own error (about 1 arcmin, i.e. up to 24 min of the Sun's motion; 2-12 min measured
    for 2001 against DE421) bounds how close the instants come to the true ones.
    """
    from scipy.optimize import brentq

    jd0 = 2451545.0 + (year - 2000) * 365.25 - 0.5
    names = {0: "march_equinox", 90: "june_solstice", 180: "september_equinox", 270: "december_solstice"}
    out = {}
    for target, name in names.items():
        guess = jd0 + 79.5 + target / 360.0 * 365.2422  # 20 March + the fraction of a year

        def offset(jd: float, target: float = target) -> float:
            diff = low_order_sun_apparent_longitude((jd - JD_J2000) / 36525.0) - target * DEG
            return float((diff + np.pi) % (2 * np.pi) - np.pi)

        out[name] = brentq(offset, guess - 10.0, guess + 10.0, xtol=1e-7)
    return out


C_LIGHT = 299792458.0  # m/s


def _de421_file():
    import de421
    from jplephem import Ephemeris as JplEphemeris

    return JplEphemeris(de421)


def apparent_sun_longitude_de421(jd_tt: float, ephemeris=None) -> float:
    """Apparent geocentric ecliptic longitude (rad, true equinox and ecliptic of date) of the Sun
    from JPL DE421, at the TT Julian date ``jd_tt``.

    The reduction (IERS Conventions 2010 ch. 7 / Explanatory Supplement 3rd ed. ch. 7): barycentric
    Earth from DE421 (Earth-Moon barycentre less the Moon's share); the Sun at the time its light
    left it (light time iterated three times, 8.3 min); the annual aberration of the geocentre's
    barycentric velocity by the Lorentz transformation of the direction, u' = (u / gamma + beta +
    (u . beta) beta / (1 + 1/gamma)) / (1 + u . beta); then the GCRS -> true equator and equinox of
    date matrix (IAU 2006/2000A, erfa.pnm06a) and the true obliquity (erfa.obl06 + nutation
    erfa.nut06a). Left out: the gravitational deflection (zero for the Sun itself), the diurnal
    aberration and parallax (a geocentric place), the 1.7 ms of TDB - TT in the time argument (the
    Sun moves 7e-5 arcsec in it).
    """
    import erfa

    eph = ephemeris if ephemeris is not None else _de421_file()
    emrat = float(eph.EMRAT)
    jd1, jd2 = 2400000.5, float(jd_tt) - 2400000.5
    emb, emb_v = eph.position_and_velocity("earthmoon", jd1, jd2)
    moon, moon_v = eph.position_and_velocity("moon", jd1, jd2)
    earth_km = (emb - moon / (1.0 + emrat)).ravel()
    beta = ((emb_v - moon_v / (1.0 + emrat)).ravel() * 1e3 / 86400.0) / C_LIGHT  # km/day -> v / c
    tau = 0.0
    for _ in range(3):
        rel = eph.position("sun", jd1, jd2 - tau).ravel() - earth_km
        tau = float(np.linalg.norm(rel)) * 1e3 / C_LIGHT / 86400.0
    u = rel / np.linalg.norm(rel)
    inv_gamma = np.sqrt(1.0 - beta @ beta)
    apparent = (u * inv_gamma + beta + (u @ beta) * beta / (1.0 + inv_gamma)) / (1.0 + u @ beta)
    x, y, z = erfa.pnm06a(jd1, jd2) @ apparent
    eps = erfa.obl06(jd1, jd2) + erfa.nut06a(jd1, jd2)[1]
    return float(np.mod(np.arctan2(y * np.cos(eps) + z * np.sin(eps), x), 2 * np.pi))


SEASON_LONGITUDES_DEG = {"march_equinox": 0.0, "june_solstice": 90.0, "september_equinox": 180.0,
                         "december_solstice": 270.0}


def seasons_de421(year: int) -> dict[str, float]:
    """TT Julian dates of the equinoxes and solstices of a year from DE421's apparent Sun.

    Roots of :func:`apparent_sun_longitude_de421` = 0, 90, 180, 270 deg by Brent's method to 1e-8
    day (1 ms), bracketed around the low-order series' instants (within 15 min of these).
    """
    from scipy.optimize import brentq

    eph = _de421_file()
    out = {}
    for name, jd_low in seasons_low_order(year).items():
        target = SEASON_LONGITUDES_DEG[name] * DEG

        def offset(jd: float, target: float = target) -> float:
            diff = apparent_sun_longitude_de421(jd, eph) - target
            return float((diff + np.pi) % (2 * np.pi) - np.pi)

        out[name] = brentq(offset, jd_low - 1.0, jd_low + 1.0, xtol=1e-8)
    return out


def low_order_moon(T: ArrayLike) -> FloatArray:
    """Geocentric Moon (m, EME2000) at T Julian centuries of TT from J2000 (M&G eq. 3.45-3.48)."""
    T = np.asarray(T, dtype=float)
    L0 = (218.31617 + 481267.88088 * T - 1.3972 * T) * DEG  # the last term: equinox of date -> J2000
    l = (134.96292 + 477198.86753 * T) * DEG  # noqa: E741 - Moon's mean anomaly, the book's symbol
    lp = (357.52543 + 35999.04944 * T) * DEG  # Sun's mean anomaly
    F = (93.27283 + 483202.01873 * T) * DEG
    D = (297.85027 + 445267.11135 * T) * DEG
    s = np.sin
    dlon = (22640 * s(l) + 769 * s(2 * l) - 4586 * s(l - 2 * D) + 2370 * s(2 * D) - 668 * s(lp) - 412 * s(2 * F)
            - 212 * s(2 * l - 2 * D) - 206 * s(l + lp - 2 * D) + 192 * s(l + 2 * D) - 165 * s(lp - 2 * D)
            + 148 * s(l - lp) - 125 * s(D) - 110 * s(l + lp) - 55 * s(2 * F - 2 * D))
    lon = L0 + dlon * ARCSEC
    lat = (18520 * s(F + lon - L0 + (412 * s(2 * F) + 541 * s(lp)) * ARCSEC) - 526 * s(F - 2 * D)
           + 44 * s(l + F - 2 * D) - 31 * s(-l + F - 2 * D) - 25 * s(-2 * l + F) - 23 * s(lp + F - 2 * D)
           + 21 * s(-l + F) + 11 * s(-lp + F - 2 * D)) * ARCSEC
    c = np.cos
    radius = (385000 - 20905 * c(l) - 3699 * c(2 * D - l) - 2956 * c(2 * D) - 570 * c(2 * l)
              + 246 * c(2 * l - 2 * D) - 205 * c(lp - 2 * D) - 171 * c(l + 2 * D) - 152 * c(l + lp - 2 * D)) * 1e3
    return _ecliptic_to_equatorial(lon, lat, radius)


class LowOrderSunMoon:
    """Analytic Sun and Moon of Montenbruck & Gill, for an Earth-centred inertial frame."""

    BODIES = ("sun", "moon")

    def __init__(self, epoch: Epoch, central_body: str = "earth"):
        if central_body != "earth":
            raise ValueError("the low-order Sun and Moon series are geocentric; use the DE421 ephemeris "
                             f"for a {central_body}-centred frame")
        self.epoch = epoch

    def position_I(self, body: str, t: ArrayLike) -> FloatArray:
        T = _centuries_tt(self.epoch, t)
        if body == "sun":
            return low_order_sun(T)
        if body == "moon":
            return low_order_moon(T)
        raise ValueError(f"the low-order ephemeris has the Sun and the Moon only, not {body!r}")


# DE421 segments of the `de421` package (old jplephem layout): barycentric planets, the Earth-Moon
# barycentre, and the geocentric Moon.
_DE421_BARYCENTRIC = ("mercury", "venus", "earthmoon", "mars", "jupiter", "saturn", "uranus", "neptune", "pluto",
                      "sun")


class DE421Ephemeris:
    """JPL DE421 positions relative to the central body, ICRF axes (jplephem + the de421 package)."""

    BODIES = ("sun", "moon", "earth", "mercury", "venus", "mars", "jupiter", "saturn", "uranus", "neptune", "pluto")

    def __init__(self, epoch: Epoch, central_body: str = "earth"):
        if central_body not in self.BODIES:
            raise ValueError(f"DE421 has no body {central_body!r}; known: {', '.join(self.BODIES)}")
        self.epoch = epoch
        self.central_body = central_body

    @cached_property
    def _ephemeris(self):
        import de421
        from jplephem import Ephemeris as JplEphemeris

        return JplEphemeris(de421)

    @cached_property
    def _earth_moon_ratio(self) -> float:
        return float(self._ephemeris.EMRAT)

    def _barycentric_km(self, body: str, jd1: FloatArray, jd2: FloatArray) -> FloatArray:
        # two-part TDB: one float64 JD resolves only 47 us, in which the Moon moves 5 cm
        eph = self._ephemeris
        if body in _DE421_BARYCENTRIC:
            return eph.position(body, jd1, jd2)
        emb = eph.position("earthmoon", jd1, jd2)
        moon_geo = eph.position("moon", jd1, jd2)
        earth = emb - moon_geo / (1.0 + self._earth_moon_ratio)
        if body == "earth":
            return earth
        if body == "moon":
            return earth + moon_geo
        raise ValueError(f"DE421 has no body {body!r}; known: {', '.join(self.BODIES)}")

    GRID_S = 600.0  # interpolation nodes for single instants
    BLOCK = 144  # nodes computed in one vectorised call (one day)

    def position_I(self, body: str, t: ArrayLike) -> FloatArray:
        """Position (m) of ``body`` relative to the central body at simulation time t.

        A single instant (the simulation's per-update call) is interpolated with a 4-point
        Lagrange cubic between nodes 600 s apart that are computed a day at a time; for the Moon,
        the fastest body, that errs by under 1 mm (|d^4 r/dt^4| h^4 / 24 < 1e-4 m), below the
        centimetre to which jplephem's time argument resolves the Sun. Arrays of instants
        (post-processing) are computed directly.
        """
        if np.ndim(t) == 0:
            return self._interpolated(body, float(t))
        return self._direct(body, t)

    def _interpolated(self, body: str, t: float) -> FloatArray:
        x = t / self.GRID_S
        k = int(np.floor(x))
        u = x - k
        nodes = np.array([self._node(body, i) for i in range(k - 1, k + 3)])
        # Lagrange weights of the nodes k-1, k, k+1, k+2 at k + u
        w = np.array([-u * (u - 1) * (u - 2) / 6, (u + 1) * (u - 1) * (u - 2) / 2,
                      -(u + 1) * u * (u - 2) / 2, (u + 1) * u * (u - 1) / 6])
        return w @ nodes

    def _node(self, body: str, i: int) -> FloatArray:
        block = i // self.BLOCK
        key = (body, block)
        cache = self.__dict__.setdefault("_node_cache", {})
        if key not in cache:
            if len(cache) > 64:
                cache.clear()
            times = (block * self.BLOCK + np.arange(self.BLOCK)) * self.GRID_S
            cache[key] = self._direct(body, times)
        return cache[key][i - block * self.BLOCK]

    def _direct(self, body: str, t: ArrayLike) -> FloatArray:
        if body == self.central_body:
            return np.zeros((*np.shape(t), 3))
        tdb1, tdb2 = self.epoch.tdb(t)
        jd1 = np.atleast_1d(np.asarray(tdb1, dtype=float))
        jd2 = np.atleast_1d(np.asarray(tdb2, dtype=float))
        rel_km = self._barycentric_km(body, jd1, jd2) - self._barycentric_km(self.central_body, jd1, jd2)
        out = np.moveaxis(rel_km, 0, -1) * 1e3
        return out.reshape((*np.shape(t), 3))


def make_ephemeris(model: str, epoch: Epoch, central_body: str) -> LowOrderSunMoon | DE421Ephemeris:
    """The ephemeris named in a scenario: 'low_order' or 'de421'."""
    if model == "low_order":
        return LowOrderSunMoon(epoch, central_body)
    if model == "de421":
        return DE421Ephemeris(epoch, central_body)
    raise ValueError(f"unknown ephemeris {model!r}; expected 'low_order' or 'de421'")
