"""Prints the inertial Cartesian state (``[spacecraft.orbit] type = "cartesian"``) of an entry given as
geodetic altitude, latitude, longitude and the velocity relative to the co-rotating atmosphere (speed,
flight-path angle, heading), for a scenario file's central body and epoch:

    python tools/entry_state.py scenarios/apollo_entry.toml --altitude-km 220 --latitude-deg 0 \
        --longitude-deg 180 --speed-km-s 11 --flight-path-deg -9.536 --heading-deg 90

The local frame and angles are those of ``ggncs_mb/environment/flight.py`` (North-East-Down on the
ellipsoid, gamma positive climbing, heading from north toward east), and v_I = v_rel + omega x r with
the planet's rotation at t = 0; the script then feeds the state back through
:func:`ggncs_mb.environment.flight.flight_parameters` and prints what the flight outputs will say at the
start (the scenario tests check the same on a run).
"""

from __future__ import annotations

import argparse
import math
import tomllib
from pathlib import Path

import erfa
import numpy as np

from ggncs_mb.assembly import build
from ggncs_mb.environment.flight import flight_parameters, gas_of, ned_matrix, relative_velocity_I
from ggncs_mb.frames.quaternion import matrix_to_quat
from ggncs_mb.frames.rotation import elementary_rotation
from ggncs_mb.scenario import scenario_from_dict
from ggncs_mb.scenario.schema import CentralBodySection


def entry_state(rotation, planet, altitude_m: float, latitude_rad: float, longitude_rad: float, speed_m_s: float,
                gamma_rad: float, heading_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """(r_I m, v_I m/s) at t = 0 of the given geodetic point and air-relative velocity."""
    r_F = np.asarray(erfa.gd2gce(planet.equatorial_radius, planet.flattening, longitude_rad, latitude_rad,
                                 altitude_m))
    C_FI = rotation.C_FI(0.0).reshape(3, 3)
    r_I = C_FI.T @ r_F
    v_N = speed_m_s * np.array([math.cos(gamma_rad) * math.cos(heading_rad),
                                math.cos(gamma_rad) * math.sin(heading_rad), -math.sin(gamma_rad)])
    v_rel_I = C_FI.T @ ned_matrix(latitude_rad, longitude_rad).T @ v_N
    wind_I = v_rel_I - relative_velocity_I(r_I, v_rel_I, C_FI, planet.rotation_rate)  # omega x r
    return r_I, v_rel_I + wind_I


def attitude_C_IB(rotation, r_I, v_I, planet, alpha: float, beta: float, bank: float) -> np.ndarray:
    """C_IB at t = 0 of the angle of attack, sideslip and bank angle (rad) of flight.py's conventions:
    C_BN = R2(alpha) R3(-beta) R1(mu) R2(gamma) R3(chi) of the air-relative velocity's gamma and chi."""
    C_FI = rotation.C_FI(0.0).reshape(3, 3)
    flight = flight_parameters(r_I, v_I, np.eye(3), C_FI, rotation_rate=planet.rotation_rate,
                               equatorial_radius=planet.equatorial_radius, flattening=planet.flattening,
                               atmosphere=_NoAir())
    R = elementary_rotation
    C_WN = R(1, bank) @ R(2, flight.flight_path_angle[0]) @ R(3, flight.heading[0])
    C_BN = R(2, alpha) @ R(3, -beta) @ C_WN
    C_NI = ned_matrix(flight.latitude[0], flight.longitude[0]) @ C_FI
    return (C_BN @ C_NI).T


class _NoAir:
    def state(self, altitude, latitude, longitude, utc=None):
        one = np.ones_like(np.asarray(altitude, dtype=float))
        return one, one, one


def _probe_scenario(path: str):
    """The scenario with its spacecraft on a high circular orbit and no stop conditions: only its central
    body, epoch and atmosphere are used (its own entry state may not exist yet, or not load)."""
    data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    radius_km = 3.0 * load_planet(data).equatorial_radius / 1e3
    for instance in data.get("spacecraft", []):
        instance["orbit"] = {"type": "kepler", "semi_major_axis_km": radius_km, "eccentricity": 0.0,
                             "inclination_deg": 0.0}
    data.get("simulation", {}).pop("stop", None)
    return scenario_from_dict(data, path)


def load_planet(data: dict):
    return CentralBodySection(**data.get("central_body", {})).planet()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario")
    for name in ("altitude-km", "latitude-deg", "longitude-deg", "speed-km-s", "flight-path-deg", "heading-deg"):
        parser.add_argument(f"--{name}", type=float, required=True)
    for name in ("alpha-deg", "beta-deg", "bank-deg"):
        parser.add_argument(f"--{name}", type=float, default=None, help="with all three: print q_IB too")
    args = parser.parse_args()
    built = build(_probe_scenario(args.scenario))
    deg = math.pi / 180.0
    r_I, v_I = entry_state(built.rotation, built.planet, args.altitude_km * 1e3, args.latitude_deg * deg,
                           args.longitude_deg * deg, args.speed_km_s * 1e3, args.flight_path_deg * deg,
                           args.heading_deg * deg)
    print(f"position_km = [{', '.join(f'{x:.6f}' for x in r_I / 1e3)}]")
    print(f"velocity_km_s = [{', '.join(f'{x:.9f}' for x in v_I / 1e3)}]")
    planet = built.planet
    C_IB = np.eye(3)
    if args.alpha_deg is not None:
        C_IB = attitude_C_IB(built.rotation, r_I, v_I, planet, args.alpha_deg * deg, args.beta_deg * deg,
                             args.bank_deg * deg)
        print(f"q_IB = [{', '.join(f'{x:.9f}' for x in matrix_to_quat(C_IB))}]")
    flight = flight_parameters(r_I, v_I, C_IB, built.rotation.C_FI(0.0).reshape(3, 3),
                               rotation_rate=planet.rotation_rate, equatorial_radius=planet.equatorial_radius,
                               flattening=planet.flattening, atmosphere=built.probe.atmosphere,
                               gas=gas_of(planet.name))
    print(f"# check: altitude {flight.altitude[0] / 1e3:.6f} km, airspeed {flight.airspeed[0] / 1e3:.9f} km/s, "
          f"gamma {flight.flight_path_angle[0] / deg:.6f} deg, heading {flight.heading[0] / deg:.6f} deg, "
          f"|v_I| {np.linalg.norm(v_I) / 1e3:.6f} km/s, alpha {flight.angle_of_attack[0] / deg:.6f} deg, "
          f"beta {flight.sideslip[0] / deg:.6f} deg, bank {flight.bank_angle[0] / deg:.6f} deg")


if __name__ == "__main__":
    main()
