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
    args = parser.parse_args()
    built = build(_probe_scenario(args.scenario))
    deg = math.pi / 180.0
    r_I, v_I = entry_state(built.rotation, built.planet, args.altitude_km * 1e3, args.latitude_deg * deg,
                           args.longitude_deg * deg, args.speed_km_s * 1e3, args.flight_path_deg * deg,
                           args.heading_deg * deg)
    print(f"position_km = [{', '.join(f'{x:.6f}' for x in r_I / 1e3)}]")
    print(f"velocity_km_s = [{', '.join(f'{x:.9f}' for x in v_I / 1e3)}]")
    planet = built.planet
    flight = flight_parameters(r_I, v_I, np.eye(3), built.rotation.C_FI(0.0).reshape(3, 3),
                               rotation_rate=planet.rotation_rate, equatorial_radius=planet.equatorial_radius,
                               flattening=planet.flattening, atmosphere=built.probe.atmosphere,
                               gas=gas_of(planet.name))
    print(f"# check: altitude {flight.altitude[0] / 1e3:.6f} km, airspeed {flight.airspeed[0] / 1e3:.9f} km/s, "
          f"gamma {flight.flight_path_angle[0] / deg:.6f} deg, heading {flight.heading[0] / deg:.6f} deg, "
          f"|v_I| {np.linalg.norm(v_I) / 1e3:.6f} km/s")


if __name__ == "__main__":
    main()
