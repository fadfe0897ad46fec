"""Flight parameters derived from a body's state: the one place they are computed.

From the inertial state (r_I, v_I), the attitude C_IB, the planet's rotation (C_FI and the rate about
its pole, the third row of C_FI) and shape (equatorial radius, flattening), and the atmosphere's
state at the body: geodetic altitude, latitude and longitude; the velocity relative to the
atmosphere; flight-path angle and heading; angle of attack, sideslip and bank angle; Mach number,
dynamic pressure, Reynolds and Knudsen numbers; the Sutton-Graves stagnation-point convective heat
flux; the load factor. Pure numpy (and erfa for the geodetic conversion); no exudyn. Every input
may carry a leading axis of K samples (vectorised); a single sample gives arrays of one row.

Conventions
- Relative velocity: v_rel_I = v_I - omega x r_I with omega = rate * pole_I when the atmosphere
  co-rotates (``corotating``), else v_I; winds other than the co-rotation are left out.
- Local frame N (North-East-Down) on the reference ellipsoid: z_N along the geodetic normal,
  downward; x_N north; y_N east. Flight-path angle gamma = asin(-v_D / V) of the relative velocity
  (positive climbing); heading chi = atan2(v_E, v_N) in (-pi, pi] (0 north, pi/2 east); NaN where
  the relative velocity is vertical (heading) or zero.
- Aerodynamic angles (Stevens, Lewis & Johnson, "Aircraft Control and Simulation", the body, stability
  and wind axes; the same angles as ISO 1151):
  body axes x forward, y right, z down (the vehicle's B must be so defined for the names to mean
  what they say). With the relative velocity in B, (u, v, w): angle of attack alpha = atan2(w, u),
  sideslip beta = asin(v / V). The wind frame W has x_W along the relative velocity and
  z_W = -sin(alpha) x_B + cos(alpha) z_B (in the body's x-z plane): C_BW = R2(alpha) R3(-beta).
  Bank angle mu (the wind-axis bank, about the relative velocity): the angle from the vertical
  plane containing the relative velocity to z_W, i.e. C_WN = R1(mu) R2(gamma) R3(chi) with R_i the
  frame rotations of :func:`ggncs_mb.frames.rotation.elementary_rotation`; positive mu turns y_W
  downward (right wing down). NaN where the relative velocity is vertical or zero.
- Mach number V / a and dynamic pressure rho V^2 / 2 with the atmosphere's speed of sound a.
- Viscosity (Sutherland's law): air mu = beta T^1.5 / (T + S), beta = 1.458e-6 kg/(m s K^0.5),
  S = 110.4 K (US Standard Atmosphere 1976, eq. 51); CO2 (Mars) mu = mu0 (T/T0)^1.5 (T0 + S)/(T + S),
  mu0 = 1.370e-5 Pa s, T0 = 273 K, S = 222 K (White, "Viscous Fluid Flow", 3rd ed. 2006, Table 1-2).
  Reynolds number Re = rho V L / mu on the vehicle's reference length L.
- Mean free path of hard spheres, lambda = k_B T / (sqrt(2) pi d^2 p) with p = rho R T, i.e.
  m / (sqrt(2) pi d^2 rho) with the molecular mass m = k_B / R: air d = 3.65e-10 m (US76, the
  collision diameter of its mean free path), CO2 d = 3.996e-10 m (the Lennard-Jones collision
  diameter, Bird, Stewart & Lightfoot, "Transport Phenomena", Table E.1). Knudsen number lambda / L.
- Sutton-Graves (Sutton & Graves 1971, NASA TR R-376): q = k sqrt(rho / R_n) V^3 (W/m^2) on the
  nose radius R_n, k = 1.7415e-4 kg^0.5/m for air, 1.9027e-4 for the Mars CO2-N2 mixture (the SI
  values quoted from that report throughout the entry literature). Its time integral, the heat load,
  is integrated on the output side (:class:`ggncs_mb.outputs.environment.HeatLoadOutputs`).
- Load factor n = |f| / g0 with f the specific non-gravitational force (N/kg) given by the caller
  and g0 = 9.80665 m/s^2.

Left out: winds other than the co-rotation; the gas's composition changing with altitude in the
viscosity, the mean free path and the Sutton-Graves constant (one gas per planet: CO2 on Mars, air
elsewhere, Mars's 2.6 % N2 and 1.9 % Ar ignored in the transport properties; above ~100 km, where the
Earth's mean molecular mass falls, Kn >> 1 either way); radiative heating; rarefaction corrections
to the heat flux; the rates of the angles (omega_B is not an input: no alpha-dot or wind-axis
rates). The altitude is geodetic above the reference ellipsoid (for Mars the IAU 2009 one), not above
the terrain; an atmosphere whose heights are above another surface converts them itself (about Mars,
the scenario's atmosphere is wrapped to take the height above the MOLA areoid,
:class:`ggncs_mb.environment.areoid.AreoidHeightAtmosphere`), and the output channel
``altitude_areoid`` gives that height (:mod:`ggncs_mb.outputs.environment`).
"""

from __future__ import annotations

from dataclasses import dataclass

import erfa
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..frames.rotation import cross
from .atmosphere import BOLTZMANN, Atmosphere, corotating_wind_I

FloatArray = NDArray[np.float64]

STANDARD_GRAVITY = 9.80665  # m/s^2


@dataclass(frozen=True)
class Gas:
    """Transport properties of an atmosphere's gas (SI): Sutherland viscosity
    mu = mu_ref (T / T_ref)^1.5 (T_ref + S) / (T + S), hard-sphere diameter, Sutton-Graves k."""

    name: str
    gas_constant: float  # J/(kg K)
    mu_ref: float  # Pa s at t_ref
    t_ref: float  # K
    sutherland: float  # K
    collision_diameter: float  # m
    sutton_graves_k: float  # kg^0.5 / m

    def viscosity(self, temperature: ArrayLike) -> FloatArray:
        """Dynamic viscosity (Pa s) at temperature (K), Sutherland's law."""
        T = np.asarray(temperature, dtype=float)
        return self.mu_ref * (T / self.t_ref) ** 1.5 * (self.t_ref + self.sutherland) / (T + self.sutherland)

    def mean_free_path(self, density: ArrayLike) -> FloatArray:
        """Hard-sphere mean free path (m) at density (kg/m^3): m / (sqrt(2) pi d^2 rho)."""
        molecular_mass = BOLTZMANN / self.gas_constant
        return molecular_mass / (np.sqrt(2.0) * np.pi * self.collision_diameter**2 * np.asarray(density, dtype=float))


# US76: beta = 1.458e-6 kg/(m s K^0.5), S = 110.4 K; written in the mu_ref form at T_ref = S so that
# mu_ref (T/S)^1.5 (2 S)/(T + S) = beta T^1.5 / (T + S): mu_ref = beta S^0.5 / 2.
AIR = Gas("air", 287.05287, 1.458e-6 * np.sqrt(110.4) / 2.0, 110.4, 110.4, 3.65e-10, 1.7415e-4)
# CO2 viscosity of White's Table 1-2 and its Lennard-Jones diameter; the gas constant of the Mars
# atmosphere's mean molecular weight, 43.34 g/mol (as atmosphere.MARS_CO2).
CO2 = Gas("co2", 8.314462618 / 43.34e-3, 1.370e-5, 273.0, 222.0, 3.996e-10, 1.9027e-4)


def gas_of(planet_name: str) -> Gas:
    """The gas of a planet's atmosphere: CO2 for Mars, air otherwise."""
    return CO2 if planet_name.lower() == "mars" else AIR


@dataclass(frozen=True)
class FlightParameters:
    """Flight parameters of K samples (SI, rad). Vectors are (K, 3), scalars (K,)."""

    latitude: FloatArray  # geodetic, rad
    longitude: FloatArray  # east, rad
    altitude: FloatArray  # above the reference ellipsoid, m
    v_rel_I: FloatArray  # velocity relative to the atmosphere, m/s, in I
    v_rel_B: FloatArray  # the same in B
    airspeed: FloatArray  # |v_rel|, m/s
    flight_path_angle: FloatArray  # rad, positive climbing
    heading: FloatArray  # rad, from north toward east
    angle_of_attack: FloatArray  # rad
    sideslip: FloatArray  # rad
    bank_angle: FloatArray  # rad, about the relative velocity
    density: FloatArray  # kg/m^3
    temperature: FloatArray  # K
    mach: FloatArray
    dynamic_pressure: FloatArray  # Pa
    reynolds: FloatArray
    knudsen: FloatArray
    mean_free_path: FloatArray  # m
    heat_flux: FloatArray  # W/m^2, Sutton-Graves
    load_factor: FloatArray  # |f| / g0 (NaN without a specific force)


def ned_matrix(latitude: ArrayLike, longitude: ArrayLike) -> FloatArray:
    """C_NF (rows: north, east, down in planet-fixed components) of geodetic latitude and longitude."""
    lat, lon = np.asarray(latitude, dtype=float), np.asarray(longitude, dtype=float)
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    zero = np.zeros_like(lat)
    return np.stack([np.stack([-sl * co, -sl * so, cl], axis=-1),
                     np.stack([-so, co, zero], axis=-1),
                     np.stack([-cl * co, -cl * so, -sl], axis=-1)], axis=-2)


def relative_velocity_I(r_I: ArrayLike, v_I: ArrayLike, C_FI: ArrayLike, rotation_rate: float,
                        corotating: bool = True) -> FloatArray:
    """v_I - omega x r_I (m/s, I): the velocity relative to an atmosphere turning with the planet about
    its pole (the third row of C_FI) at ``rotation_rate`` (rad/s); v_I if not ``corotating``."""
    r, v = np.asarray(r_I, dtype=float), np.asarray(v_I, dtype=float)
    if not corotating:
        return v.copy()
    return v - corotating_wind_I(r, np.asarray(C_FI, dtype=float)[..., 2, :], rotation_rate)


def _unit(x: FloatArray) -> tuple[FloatArray, FloatArray]:
    n = np.linalg.norm(x, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return x / n[..., None], n


def _atmosphere_state(atmosphere: Atmosphere, altitude: FloatArray, latitude: FloatArray, longitude: FloatArray,
                      utc, K: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Density, temperature and speed of sound of K samples: one call on the arrays, or one call per
    sample for an atmosphere whose state depends on the instant (``time_dependent``, NRLMSIS: pymsis
    makes a grid of its array arguments), at one instant for all or one per sample (``utc``)."""
    instants = np.atleast_1d(np.asarray(utc)) if utc is not None else None
    if getattr(atmosphere, "time_dependent", False) and K > 1:
        if instants is None or len(instants) not in (1, K):
            raise ValueError(f"expected one UTC instant or {K}, one per sample, for a time-dependent atmosphere")
        instants = np.broadcast_to(instants, (K,))
        rows = [atmosphere.state(altitude[k], latitude[k], longitude[k], instants[k]) for k in range(K)]
        return tuple(np.array([float(np.squeeze(row[i])) for row in rows]) for i in range(3))
    state = atmosphere.state(altitude, latitude, longitude, instants[0] if instants is not None else None)
    return tuple(np.broadcast_to(np.asarray(x, dtype=float).reshape(-1), (K,)) for x in state)


def flight_parameters(r_I: ArrayLike, v_I: ArrayLike, C_IB: ArrayLike, C_FI: ArrayLike, *,
                      rotation_rate: float, equatorial_radius: float, flattening: float,
                      atmosphere: Atmosphere, utc: np.datetime64 | None = None, gas: Gas = AIR,
                      corotating: bool = True, reference_length: float = 1.0, nose_radius: float = 1.0,
                      specific_force_B: ArrayLike | None = None) -> FlightParameters:
    """The flight parameters of K samples: r_I (m), v_I (m/s) (K, 3) or (3,); C_IB, C_FI (K, 3, 3)
    or (3, 3); ``atmosphere.state`` is asked at the samples' geodetic coordinates and ``utc`` (one UTC
    instant, numpy datetime64, or one per sample: used by an atmosphere depending on it only);
    ``reference_length`` (m) for Re and Kn, ``nose_radius`` (m) for the heat flux,
    ``specific_force_B`` (N/kg, B) for the load factor. See the module docstring for the conventions."""
    r = np.atleast_2d(np.asarray(r_I, dtype=float))
    v = np.atleast_2d(np.asarray(v_I, dtype=float))
    C_IB = np.asarray(C_IB, dtype=float).reshape(-1, 3, 3)
    C_FI = np.asarray(C_FI, dtype=float).reshape(-1, 3, 3)
    K = max(len(r), len(v), len(C_IB), len(C_FI))
    r, v = np.broadcast_to(r, (K, 3)), np.broadcast_to(v, (K, 3))
    C_IB, C_FI = np.broadcast_to(C_IB, (K, 3, 3)), np.broadcast_to(C_FI, (K, 3, 3))

    r_F = np.einsum("kij,kj->ki", C_FI, r)
    longitude, latitude, altitude = erfa.gc2gde(equatorial_radius, flattening, r_F)
    v_rel_I = relative_velocity_I(r, v, C_FI, rotation_rate, corotating)
    v_rel_B = np.einsum("kji,kj->ki", C_IB, v_rel_I)
    x_W_I, speed = _unit(v_rel_I)

    C_NF = ned_matrix(latitude, longitude)
    C_NI = np.einsum("kij,kjl->kil", C_NF, C_FI)
    v_N = np.einsum("kij,kj->ki", C_NI, v_rel_I)
    horizontal = np.hypot(v_N[:, 0], v_N[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        gamma = np.arcsin(np.clip(-v_N[:, 2] / speed, -1.0, 1.0))
        undefined = ~(horizontal > 1e-12 * speed)  # vertical or zero relative velocity
        heading = np.where(undefined, np.nan, np.arctan2(v_N[:, 1], v_N[:, 0]))

        u, vb, w = v_rel_B.T
        alpha = np.where(speed > 0.0, np.arctan2(w, u), np.nan)
        beta = np.arcsin(np.clip(vb / speed, -1.0, 1.0))

        # bank angle: z_H in the vertical plane through the relative velocity, perpendicular to it and
        # downward; y_H = z_H x x_W horizontal; z_W, y_W of the wind frame; mu = atan2(y_W . z_H, z_W . z_H)
        down_I = C_NI[:, 2, :]
        z_H, _ = _unit(down_I - np.sum(down_I * x_W_I, axis=-1)[:, None] * x_W_I)
        z_W_B = np.stack([-np.sin(alpha), np.zeros_like(alpha), np.cos(alpha)], axis=-1)
        z_W_I = np.einsum("kij,kj->ki", C_IB, z_W_B)
        y_W_I = cross(z_W_I, x_W_I)
        mu = np.arctan2(np.sum(y_W_I * z_H, axis=-1), np.sum(z_W_I * z_H, axis=-1))
        mu = np.where(undefined, np.nan, mu)

    rho, temperature, sound = _atmosphere_state(atmosphere, altitude, latitude, longitude, utc, K)
    mean_free_path = gas.mean_free_path(rho)
    if specific_force_B is None:
        load_factor = np.full(K, np.nan)
    else:
        f = np.broadcast_to(np.atleast_2d(np.asarray(specific_force_B, dtype=float)), (K, 3))
        load_factor = np.linalg.norm(f, axis=-1) / STANDARD_GRAVITY
    with np.errstate(invalid="ignore", divide="ignore"):
        return FlightParameters(
            latitude=np.asarray(latitude), longitude=np.asarray(longitude), altitude=np.asarray(altitude),
            v_rel_I=v_rel_I, v_rel_B=v_rel_B, airspeed=speed, flight_path_angle=gamma, heading=heading,
            angle_of_attack=alpha, sideslip=beta, bank_angle=mu, density=rho, temperature=temperature,
            mach=speed / sound, dynamic_pressure=0.5 * rho * speed**2,
            reynolds=rho * speed * reference_length / gas.viscosity(temperature),
            knudsen=mean_free_path / reference_length, mean_free_path=mean_free_path,
            heat_flux=gas.sutton_graves_k * np.sqrt(rho / nose_radius) * speed**3, load_factor=load_factor)
