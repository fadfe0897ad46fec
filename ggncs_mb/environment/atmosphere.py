"""Atmosphere models: density and temperature along the trajectory, and the wind.

Every model answers :meth:`state` for geodetic altitude h (m), latitude and longitude (rad) and a
UTC instant (numpy datetime64), returning density (kg/m^3), temperature (K) and the speed of sound
(m/s, from the perfect-gas relation with the model's or the planet's gas constants).

- :class:`ExponentialAtmosphere`: rho0 exp(-(h - h0)/H), per planet or from the scenario.
- :class:`PiecewiseExponentialAtmosphere`: the Earth's default exponential model, Vallado's table of
  bands from 0 to 1000 km (and above), with the US76 temperature.
- :class:`NRLMSIS`: NRLMSIS 2.0/2.1 through ``pymsis`` with F10.7, its 81-day mean and Ap given
  (so nothing is read from a space-weather file or downloaded).
- :class:`TabulatedAtmosphere`: a column read from a file (the Mars-GRAM and Earth-GRAM nominal
  columns are shipped), log-linear in density, linear in temperature. Its altitudes are whatever the
  file's column is: Mars-GRAM's ``HgtMOLA`` is the height above the MOLA areoid (one column, at
  18.44 N 77.45 E, Ls 5.5 deg, 07:15 local solar time, read as if everywhere), which a Mars scenario
  gives it through :class:`ggncs_mb.environment.areoid.AreoidHeightAtmosphere`; Earth-GRAM's
  ``Hgtkm`` is taken as the geodetic height.
- US Standard Atmosphere 1976: ``us76.py``.

The co-rotating atmosphere's wind in I is omega x r_I (:func:`corotating_wind_I`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from importlib.resources import files
from pathlib import Path
from typing import NamedTuple, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..frames.rotation import cross

FloatArray = NDArray[np.float64]

BOLTZMANN = 1.380649e-23  # J/K
AVOGADRO = 6.02214076e23
UNIVERSAL_GAS = 8.314462618  # J/(mol K)

# Perfect-gas constants for the speed of sound where a model gives no composition.
EARTH_AIR = (287.05287, 1.4)  # J/(kg K), cp/cv (US76 sea level)
# Mars: the mean molecular weight of its atmosphere, 43.34 g/mol (95 % CO2, 2.6 % N2, 1.9 % Ar; NASA
# Mars Fact Sheet), and the low-frequency ratio of specific heats of CO2 at Mars temperatures with
# the bending mode excited, gamma_0 = 9/7 (Maurice et al. 2022, Nature 605, 653: sound below the CO2
# relaxation frequency, ~240 Hz, travels at sqrt(gamma_0 R T); measured ~240 m/s at Jezero).
MARS_CO2 = (UNIVERSAL_GAS / 43.34e-3, 9.0 / 7.0)


class AtmosphereState(NamedTuple):
    density: FloatArray  # kg/m^3
    temperature: FloatArray  # K
    speed_of_sound: FloatArray  # m/s


class Atmosphere(Protocol):
    def state(self, altitude: ArrayLike, latitude: ArrayLike, longitude: ArrayLike,
              utc: np.datetime64) -> AtmosphereState: ...


def speed_of_sound(temperature: ArrayLike, gas_constant: float, gamma: float) -> FloatArray:
    return np.sqrt(gamma * gas_constant * np.asarray(temperature, dtype=float))


@dataclass(frozen=True)
class ExponentialAtmosphere:
    """rho = rho0 exp(-(h - h0)/H); isothermal at the temperature of that scale height, T = g H / R,
    with g the central body's gravity at h0 (``gravity``, m/s^2: GM / (R + h0)^2 of the planet; the
    default is the Earth's standard gravity) and R the gas constant of its atmosphere (``gas``:
    (R in J/(kg K), gamma))."""

    rho0: float
    h0: float
    scale_height: float
    gas: tuple[float, float] = EARTH_AIR
    gravity: float = 9.80665

    def density(self, altitude: ArrayLike) -> FloatArray:
        return self.rho0 * np.exp(-(np.asarray(altitude, dtype=float) - self.h0) / self.scale_height)

    def state(self, altitude: ArrayLike, latitude: ArrayLike = 0.0, longitude: ArrayLike = 0.0,
              utc: np.datetime64 | None = None) -> AtmosphereState:
        rho = self.density(altitude)
        temperature = np.full_like(rho, self.gravity * self.scale_height / self.gas[0])
        return AtmosphereState(rho, temperature, speed_of_sound(temperature, *self.gas))


# Vallado, D. A., Fundamentals of Astrodynamics and Applications, 4th ed. (2013), Table 8-4,
# "Exponential Atmospheric Model": base altitude h0 (km), nominal density rho0 (kg/m^3), scale height
# H (km). The band of h0 holds from h0 to the next base; the last from 1000 km up. Vallado builds
# it from the US Standard Atmosphere 1976 below 25 km and CIRA-72 above (exospheric temperature
# 1000 K, i.e. a moderate solar activity): a mean atmosphere, off by factors of several from the
# actual one above ~200 km as solar activity changes (use nrlmsis for that).
VALLADO_TABLE_8_4 = (
    (0.0, 1.225, 7.249), (25.0, 3.899e-2, 6.349), (30.0, 1.774e-2, 6.682), (40.0, 3.972e-3, 7.554),
    (50.0, 1.057e-3, 8.382), (60.0, 3.206e-4, 7.714), (70.0, 8.770e-5, 6.549), (80.0, 1.905e-5, 5.799),
    (90.0, 3.396e-6, 5.382), (100.0, 5.297e-7, 5.877), (110.0, 9.661e-8, 7.263), (120.0, 2.438e-8, 9.473),
    (130.0, 8.484e-9, 12.636), (140.0, 3.845e-9, 16.149), (150.0, 2.070e-9, 22.523), (180.0, 5.464e-10, 29.740),
    (200.0, 2.789e-10, 37.105), (250.0, 7.248e-11, 45.546), (300.0, 2.418e-11, 53.628), (350.0, 9.518e-12, 53.298),
    (400.0, 3.725e-12, 58.515), (450.0, 1.585e-12, 60.828), (500.0, 6.967e-13, 63.822), (600.0, 1.454e-13, 71.835),
    (700.0, 3.614e-14, 88.667), (800.0, 1.170e-14, 124.64), (900.0, 5.245e-15, 181.05), (1000.0, 3.019e-15, 268.00),
)


@dataclass(frozen=True)
class PiecewiseExponentialAtmosphere:
    """Density rho0_k exp(-(h - h0_k)/H_k) in the band k with h0_k <= h < h0_(k+1) (the first band
    also below its base, the last also above its base); temperature and speed of sound of the US
    Standard Atmosphere 1976 at h (kept at their 1000 km values above, their -5 km values below).

    ``bands``: rows (h0 in km, rho0 in kg/m^3, H in km), increasing in h0. The default is the Earth's,
    :data:`VALLADO_TABLE_8_4`. The density is discontinuous at the band edges by up to a few per
    cent, as Vallado's table is.
    """

    bands: tuple[tuple[float, float, float], ...] = VALLADO_TABLE_8_4
    _table: FloatArray = field(init=False, repr=False, compare=False)  # SI: h0 (m), rho0, H (m)

    def __post_init__(self) -> None:
        table = np.array(self.bands, dtype=float).reshape(-1, 3) * [1e3, 1.0, 1e3]
        if len(table) < 1 or np.any(np.diff(table[:, 0]) <= 0) or np.any(table[:, 1:] <= 0):
            raise ValueError("piecewise exponential atmosphere: expected bands with increasing base altitudes "
                             "and positive densities and scale heights")
        object.__setattr__(self, "_table", table)

    def density(self, altitude: ArrayLike) -> FloatArray:
        """Density (kg/m^3) at geodetic altitude ``altitude`` (m)."""
        h = np.asarray(altitude, dtype=float)
        table = self._table
        k = np.clip(np.searchsorted(table[:, 0], h, side="right") - 1, 0, len(table) - 1)
        return table[k, 1] * np.exp(-(h - table[k, 0]) / table[k, 2])

    def state(self, altitude: ArrayLike, latitude: ArrayLike = 0.0, longitude: ArrayLike = 0.0,
              utc: np.datetime64 | None = None) -> AtmosphereState:
        from .us76 import Z_MIN, USStandardAtmosphere1976

        h = np.asarray(altitude, dtype=float)
        us76 = USStandardAtmosphere1976().state(np.maximum(h, Z_MIN))
        return AtmosphereState(self.density(h), us76.temperature, us76.speed_of_sound)


@dataclass(frozen=True)
class NRLMSIS:
    """NRLMSIS 2.x (Emmert et al. 2021) through pymsis, with given solar and geomagnetic activity.

    ``f107``: daily F10.7 of the previous day (sfu), ``f107a``: its 81-day centred mean, ``ap``:
    the daily Ap (or the 7-element Ap history of the model). ``version`` 2.0 or 2.1.
    """

    f107: float = 150.0
    f107a: float = 150.0
    ap: tuple[float, ...] = (4.0,)
    version: float = 2.1
    time_dependent = True  # (not a field) its state depends on the instant: asked one sample at a time

    def _aps(self) -> list[list[float]]:
        values = list(self.ap)
        return [values * 7 if len(values) == 1 else values]

    def state(self, altitude: ArrayLike, latitude: ArrayLike, longitude: ArrayLike,
              utc: np.datetime64) -> AtmosphereState:
        from pymsis import msis

        alt_km = np.asarray(altitude, dtype=float) / 1e3
        out = msis.calculate(np.atleast_1d(np.asarray(utc, dtype="datetime64[us]")),
                             np.degrees(longitude), np.degrees(latitude), alt_km,
                             self.f107, self.f107a, self._aps(), version=self.version)
        out = np.asarray(out, dtype=float).reshape((*np.shape(alt_km), out.shape[-1]))
        rho, temperature = out[..., 0], out[..., 10]
        # mean molecular mass from the species number densities (N2, O2, O, He, H, Ar, N, anomalous O, NO)
        masses_amu = np.array([28.0134, 31.9988, 15.9994, 4.0026, 1.00794, 39.948, 14.0067, 15.9994, 30.0061])
        n = np.nan_to_num(out[..., 1:10])
        mean_mass = np.sum(n * masses_amu, axis=-1) / np.maximum(np.sum(n, axis=-1), 1e-300) / 1e3  # kg/mol
        gamma = 1.4  # the speed of sound is meaningful where the flow is continuum, i.e. below ~90 km
        return AtmosphereState(rho, temperature, np.sqrt(gamma * UNIVERSAL_GAS / mean_mass * temperature))


@dataclass(frozen=True)
class TabulatedAtmosphere:
    """Density and temperature interpolated in a column over altitude.

    Density is interpolated in log, temperature linearly. Above the table the density follows the
    scale height of its top two rows and the temperature stays at the top value; below it, the
    same with the bottom two rows.
    """

    altitude: FloatArray  # m, increasing
    density: FloatArray  # kg/m^3
    temperature: FloatArray  # K
    gas: tuple[float, float] = EARTH_AIR
    source: str = ""
    _log_density: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        order = np.argsort(self.altitude)
        alt, rho, temp = (np.asarray(a, dtype=float)[order] for a in (self.altitude, self.density, self.temperature))
        if len(alt) < 2 or np.any(np.diff(alt) <= 0) or np.any(rho <= 0):
            raise ValueError(f"{self.source or 'atmosphere table'}: expected at least two rows with distinct "
                             "altitudes and positive densities")
        object.__setattr__(self, "altitude", alt)
        object.__setattr__(self, "density", rho)
        object.__setattr__(self, "temperature", temp)
        object.__setattr__(self, "_log_density", np.log(rho))

    def state(self, altitude: ArrayLike, latitude: ArrayLike = 0.0, longitude: ArrayLike = 0.0,
              utc: np.datetime64 | None = None) -> AtmosphereState:
        h = np.asarray(altitude, dtype=float)
        alt, log_rho = self.altitude, self._log_density
        inside = np.interp(h, alt, log_rho)
        top_slope = (log_rho[-1] - log_rho[-2]) / (alt[-1] - alt[-2])
        bottom_slope = (log_rho[1] - log_rho[0]) / (alt[1] - alt[0])
        log_value = np.where(h > alt[-1], log_rho[-1] + top_slope * (h - alt[-1]),
                             np.where(h < alt[0], log_rho[0] + bottom_slope * (h - alt[0]), inside))
        temperature = np.interp(h, alt, self.temperature)
        return AtmosphereState(np.exp(log_value), temperature, speed_of_sound(temperature, *self.gas))

    @classmethod
    def from_text(cls, text: str, altitude_column: str, density_column: str, temperature_column: str,
                  altitude_unit_m: float = 1e3, gas: tuple[float, float] = EARTH_AIR,
                  source: str = "<table>") -> TabulatedAtmosphere:
        """Read a whitespace table whose first non-empty row names the columns."""
        rows = [ln.split() for ln in text.splitlines() if ln.strip()]
        header = rows[0] if rows else []
        missing = [c for c in (altitude_column, density_column, temperature_column) if c not in header]
        if missing:  # the file's own text is not echoed: it may be any file
            raise ValueError(f"{source}: expected columns {altitude_column!r}, {density_column!r}, "
                             f"{temperature_column!r} in the header (the first non-empty row); not found: "
                             f"{', '.join(map(repr, missing))}")
        cols = [header.index(c) for c in (altitude_column, density_column, temperature_column)]
        data = []
        for number, row in enumerate(rows[1:], start=2):
            try:
                data.append([float(row[c]) for c in cols])
            except (IndexError, ValueError):
                raise ValueError(f"{source}: data row {number} is not numeric in the chosen columns") from None
        arr = np.asarray(data).reshape(-1, 3)
        if not np.all(np.isfinite(arr)) or np.any(arr[:, 2] <= 0):
            raise ValueError(f"{source}: expected finite numbers and positive temperatures in the chosen columns")
        return cls(arr[:, 0] * altitude_unit_m, arr[:, 1], arr[:, 2], gas, source)

    @classmethod
    def from_file(cls, path: str | Path, **kwargs) -> TabulatedAtmosphere:
        path = Path(path)
        return cls.from_text(path.read_text(encoding="utf-8"), source=str(path), **kwargs)


SHIPPED_TABLES = {
    # name: (file in ggncs_mb/data, altitude column, density column, temperature column, gas)
    "mars_gram_nominal": ("MarsGRAMNominal.txt", "HgtMOLA", "Denkgm3", "Temp", MARS_CO2),
    "earth_gram_nominal": ("EarthGRAMNominal.txt", "Hgtkm", "DensMean", "Tmean", EARTH_AIR),
}


@cache
def shipped_table(name: str) -> TabulatedAtmosphere:
    """One of the atmosphere columns shipped in ggncs_mb/data."""
    try:
        filename, alt, rho, temp, gas = SHIPPED_TABLES[name]
    except KeyError:
        raise ValueError(f"no shipped atmosphere table {name!r}; known: {', '.join(SHIPPED_TABLES)}") from None
    text = files("ggncs_mb.data").joinpath(filename).read_text(encoding="utf-8")
    return TabulatedAtmosphere.from_text(text, alt, rho, temp, gas=gas, source=f"ggncs_mb/data/{filename}")


def corotating_wind_I(r_I: ArrayLike, pole_I: ArrayLike, rotation_rate: float) -> FloatArray:
    """Velocity (m/s, in I) of an atmosphere turning with the planet: omega x r_I."""
    omega = rotation_rate * np.asarray(pole_I, dtype=float)
    return cross(omega, np.asarray(r_I, dtype=float))
