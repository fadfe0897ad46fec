"""The Mars areoid (MOLA reference surface) and heights above it.

The areoid is the equipotential surface of gravity plus rotation, W(r_F) = U(r_F) + omega^2 (x^2 + y^2) / 2
= W0 (U the gravitational potential in the positive convention, J/kg; r_F = (x, y, z) planet-fixed, m;
omega the rotation rate, rad/s), the zero of the Mars Orbiter Laser Altimeter's elevations and of
Mars-GRAM's ``HgtMOLA``. Its definition (NASA GSFC, "Mars Geodetic Parameters from MOLA", after
Smith et al. 1999, Science 284, 1495): "Zero elevation is defined as the gravitational equipotential
surface whose average value at the equator is equal to the mean equatorial radius as determined by
MOLA". That radius is 3396.200 +- 0.160 km on the GSFC page and 3396.000 km in the PDS MOLA MEGDR
products; this project takes 3396.000 km (:data:`MOLA_MEAN_EQUATORIAL_RADIUS_M`), the MEGDR's. The
MOLA DEM heights are "elevations above the areoid as determined from a Martian gravity field solution
GMM-2B (Lemoine et al., 2001), truncated to degree and order 50" (USGS MOLA DEM description). (These
quotations were looked up by the project's lead; the papers are not available offline here.)

Here the areoid is computed from the GMM-2B field shipped with the project (``data/GGM2B_60.txt``,
Lemoine et al. 2001) to degree and order :data:`AREOID_DEGREE` = 50 with the IAU 2009 rotation rate
of Mars (350.89198226 deg/day; the coefficient file's header says 7.4e-5 rad/s, a rounded value not
used), and tabulated as the undulation N(lat, lon): the height of the areoid above the IAU 2009
reference ellipsoid (3396.19 km, 3376.20 km) along the ellipsoid normal at geodetic latitude lat and
east longitude lon. A height above the areoid is then h_areoid = h_geodetic - N(lat, lon), to first
order in the deflection of the vertical (the areoid normal and the ellipsoid normal differ by up to
4.5e-3 rad on Mars, the undulation's steepest slope on the grid, which changes a height h by at most
theta^2 h / 2: 1 m at 100 km, 10 m at 1000 km).

Solving: :func:`equipotential_height` finds, for each geodetic (lat, lon), the height h along the
ellipsoid normal n where W = W0, by Newton's iteration h <- h - (W - W0) / (grad W . n) from h = 0
(quadratic convergence, under a millimetre after 4 steps). :func:`areoid_potential` fixes W0: the
mean of a + N(0, lon) over 360 equally spaced equatorial longitudes (exact for the degree-50 field's
longitude terms) must be the mean equatorial radius; W0 is corrected by (mean - R) times the mean
gravity until the mean is met to 1e-6 m. ``tools/make_mars_areoid.py`` does this on a 1-degree grid
and writes ``data/mola_areoid_gmm2b_50.npz`` (float32 undulations, metres); :class:`Areoid`
interpolates it bilinearly (in geodetic latitude and longitude, periodic in longitude).

Checks (tests/test_mars.py): the solver against the closed-form radii of a J2 + rotation
equipotential, Clairaut's flattening, and the Somigliana-Pizzetti level ellipsoid of Ardalan, Karimi
& Grafarend 2010 (Earth Moon Planets 106, 1: W0 = 12654875 m^2/s^2, a = 3395428 m, b = 3377678 m, +- 19
m): reproduced to a few metres. The shipped W0 is 2070 m^2/s^2 below theirs (their W0 is the
least-squares fit to the topography, not the 3396.000 km condition): 572 m further out.

Left out: the areoid's terms above degree 50 (the MOLA areoid's truncation too), the gravity of
Phobos and Deimos and the tides, the difference between the areoid normal and the ellipsoid normal
(above), a terrain height map (the areoid is the reference
surface, not the ground: Mars's terrain lies between about -8 and +22 km of it).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from importlib.resources import files

import erfa
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .atmosphere import Atmosphere, AtmosphereState

FloatArray = NDArray[np.float64]

MOLA_MEAN_EQUATORIAL_RADIUS_M = 3396.000e3
AREOID_DEGREE = 50
AREOID_FILE = "mola_areoid_gmm2b_50.npz"


def total_potential(gravity, rotation_rate: float, r_F: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(W, grad W): gravity plus centrifugal potential (J/kg) and its gradient (m/s^2, F) at r_F (m, F).
    ``gravity`` has ``potential_and_acceleration(r_F)`` (the central term included)."""
    u, g = gravity.potential_and_acceleration(r_F)
    w2 = rotation_rate**2
    centrifugal = np.stack([w2 * r_F[..., 0], w2 * r_F[..., 1], np.zeros_like(r_F[..., 0])], axis=-1)
    return u + 0.5 * w2 * (r_F[..., 0] ** 2 + r_F[..., 1] ** 2), g + centrifugal


def equipotential_height(gravity, rotation_rate: float, w0: float, latitude: ArrayLike, longitude: ArrayLike,
                         equatorial_radius: float, flattening: float, iterations: int = 6) -> FloatArray:
    """Height (m) along the normal of the ellipsoid (equatorial_radius, flattening) at geodetic latitude
    and east longitude (rad) of the surface W = ``w0`` (J/kg), by Newton's iteration from h = 0."""
    lat, lon = np.broadcast_arrays(np.asarray(latitude, dtype=float), np.asarray(longitude, dtype=float))
    shape = lat.shape
    lat, lon = lat.ravel(), lon.ravel()
    n_F = np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)], axis=-1)
    h = np.zeros_like(lat)
    for _ in range(iterations):
        r_F = erfa.gd2gce(equatorial_radius, flattening, lon, lat, h)
        w, grad = total_potential(gravity, rotation_rate, r_F)
        h = h - (w - w0) / np.einsum("ki,ki->k", grad, n_F)
    return h.reshape(shape)


def areoid_potential(gravity, rotation_rate: float, equatorial_radius: float, flattening: float,
                     mean_equatorial_radius: float = MOLA_MEAN_EQUATORIAL_RADIUS_M, samples: int = 360,
                     tolerance_m: float = 1e-6) -> float:
    """W0 (J/kg) of the equipotential whose mean radius over ``samples`` equally spaced equatorial
    longitudes is ``mean_equatorial_radius`` (m)."""
    lon = np.arange(samples) * (2 * np.pi / samples)
    r0 = np.stack([mean_equatorial_radius * np.cos(lon), mean_equatorial_radius * np.sin(lon), 0 * lon], axis=-1)
    w, grad = total_potential(gravity, rotation_rate, r0)
    w0, g = float(np.mean(w)), float(np.mean(np.linalg.norm(grad, axis=-1)))
    for _ in range(20):
        h = equipotential_height(gravity, rotation_rate, w0, np.zeros(samples), lon, equatorial_radius, flattening)
        error = float(np.mean(equatorial_radius + h)) - mean_equatorial_radius
        if abs(error) < tolerance_m:
            return w0
        w0 += error * g  # W falls outward at about g: a surface too far out needs a higher W0
    raise RuntimeError("areoid potential: the mean equatorial radius did not converge")


@dataclass(frozen=True)
class Areoid:
    """The undulation N (m, the areoid above the reference ellipsoid along its normal) on a grid of
    geodetic latitude ``latitude_deg`` (-90 to 90) and east longitude ``longitude_deg`` (-180 to 180,
    both ends), interpolated bilinearly; ``w0`` (J/kg) and ``degree`` of the surface, ``source``."""

    latitude_deg: FloatArray
    longitude_deg: FloatArray
    undulation_m: FloatArray  # (latitudes, longitudes)
    w0: float = float("nan")
    degree: int = AREOID_DEGREE
    source: str = ""
    _steps: tuple[float, float] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        lat, lon = np.asarray(self.latitude_deg, float), np.asarray(self.longitude_deg, float)
        n = np.asarray(self.undulation_m, float)
        d_lat, d_lon = np.diff(lat), np.diff(lon)
        if (n.shape != (len(lat), len(lon)) or lat[0] != -90.0 or lat[-1] != 90.0 or lon[0] != -180.0
                or lon[-1] != 180.0 or not np.allclose(d_lat, d_lat[0]) or not np.allclose(d_lon, d_lon[0])):
            raise ValueError(f"{self.source or 'areoid grid'}: expected an evenly spaced grid from -90 to 90 deg "
                             "of latitude and -180 to 180 deg of longitude, undulations (latitudes, longitudes)")
        object.__setattr__(self, "undulation_m", n)
        object.__setattr__(self, "_steps", (float(d_lat[0]), float(d_lon[0])))

    def undulation(self, latitude: ArrayLike, longitude: ArrayLike) -> FloatArray:
        """N (m) at geodetic latitude and east longitude (rad)."""
        lat = np.clip(np.degrees(np.asarray(latitude, dtype=float)), -90.0, 90.0)
        lon = np.mod(np.degrees(np.asarray(longitude, dtype=float)) + 180.0, 360.0)
        step_lat, step_lon = self._steps
        x, y = (lat + 90.0) / step_lat, lon / step_lon
        i = np.clip(np.floor(x).astype(int), 0, len(self.latitude_deg) - 2)
        j = np.clip(np.floor(y).astype(int), 0, len(self.longitude_deg) - 2)
        s, t = x - i, y - j
        n = self.undulation_m
        return ((1 - s) * ((1 - t) * n[i, j] + t * n[i, j + 1]) + s * ((1 - t) * n[i + 1, j] + t * n[i + 1, j + 1]))

    def height(self, geodetic_height: ArrayLike, latitude: ArrayLike, longitude: ArrayLike) -> FloatArray:
        """Height above the areoid (m) of a point at geodetic height (m), latitude and longitude (rad)."""
        return np.asarray(geodetic_height, dtype=float) - self.undulation(latitude, longitude)


@cache
def mola_areoid() -> Areoid:
    """The shipped areoid grid (``ggncs_mb/data/mola_areoid_gmm2b_50.npz``, made by
    ``tools/make_mars_areoid.py``)."""
    with files("ggncs_mb.data").joinpath(AREOID_FILE).open("rb") as handle, np.load(handle) as data:
        return Areoid(data["latitude_deg"].astype(float), data["longitude_deg"].astype(float),
                      data["undulation_m"].astype(float), float(data["w0"]), int(data["degree"]),
                      f"ggncs_mb/data/{AREOID_FILE}")


def areoid_of(planet) -> Areoid | None:
    """The areoid of a central body: the shipped MOLA areoid for the library's Mars (a custom body,
    whatever its name, has none), else None."""
    from .planets import MARS

    return mola_areoid() if planet == MARS else None


@dataclass(frozen=True)
class AreoidHeightAtmosphere:
    """An atmosphere whose altitudes are heights above the areoid (Mars-GRAM's ``HgtMOLA``), asked at
    geodetic heights: ``state(h, lat, lon, utc)`` is the inner model's state at h - N(lat, lon).

    Cost (Python, where the atmosphere is asked: the held drag, aerodynamic and parachute loads at
    their update intervals, the output batches): one bilinear interpolation, 15-45 us per scalar
    call and about 90 us for a batch of 256 (measured on 2026-12-22 on the shared machine); the grid
    is loaded once (4 ms)."""

    atmosphere: Atmosphere
    areoid: Areoid

    @property
    def time_dependent(self) -> bool:
        return bool(getattr(self.atmosphere, "time_dependent", False))

    def state(self, altitude: ArrayLike, latitude: ArrayLike = 0.0, longitude: ArrayLike = 0.0,
              utc: np.datetime64 | None = None) -> AtmosphereState:
        return self.atmosphere.state(self.areoid.height(altitude, latitude, longitude), latitude, longitude, utc)
