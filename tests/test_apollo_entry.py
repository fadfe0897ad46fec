"""The shipped Apollo entry (``scenarios/apollo_entry.toml``, seed 4.4, Figs. 14-15).

References: erfa's IAU 2006/2000A Earth orientation, its WGS84 geodetic conversion and the IERS
rotation rate for the entry state's meaning (velocity relative to the co-rotating air); the table's
pitching moment about the file's centre of mass, whose zero (found here by root finding on the table,
an input) is where the free capsule must trim; and a three-degree-of-freedom point-mass entry written
here from Newton's law (scipy's solve_ivp: J2 gravity, the US76 density, drag and lift of the table at
that trim angle, flown at the run's bank angle) for the trajectory and the peak load factor. Allen and
Eggers' straight-line estimate (tests/test_allen_eggers.py) does not apply to this entry: at 11 km/s
and 2-6 deg below the horizon the path's curvature and the lift set the peak (their formula at the
-5.9 deg of 122 km give 33 g with H = 7 km); a point-mass integration is the independent estimate that does.
"""

from __future__ import annotations

import math
import tomllib

import erfa
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ggncs_mb.environment.aerodatabase import load_aero_table
from ggncs_mb.environment.us76 import USStandardAtmosphere1976
from ggncs_mb.results import Results
from ggncs_mb.runner import run_to_results
from tests.helpers import ROOT_SCENARIOS, run_in_memory, shipped_scenario

FILE = ROOT_SCENARIOS / "apollo_entry.toml"
TABLE = ROOT_SCENARIOS.parent / "ggncs_mb" / "data" / "apollo_cm_newtonian.csv"
OMEGA_EARTH = 7.292115e-5  # rad/s, IERS Conventions 2010 (nominal mean angular velocity)
GM, J2, R_E = 3.986004415e14, 1.08262668e-3, 6378136.3  # EGM96 / JGM-3 (the library's zonal constants' source)
WGS84_A, WGS84_F = 6378137.0, 1.0 / 298.257223563
G0 = 9.80665


def _file():
    return tomllib.loads(FILE.read_text(encoding="utf-8"))


def _epoch_tt():
    """(tt1, tt2, ut1_1, ut1_2) of the file's epoch (UTC; DUT1 = 0 as the file has)."""
    utc = _file()["epoch_utc"]
    y, mo, d = (int(x) for x in utc[:10].split("-"))
    hh, mm, ss = (float(x) for x in utc[11:].split(":"))
    u1, u2 = erfa.dtf2d("UTC", y, mo, d, int(hh), int(mm), ss)
    t1, t2 = erfa.taitt(*erfa.utctai(u1, u2))
    return t1, t2, u1, u2


def _C_TI(dt_s: float = 0.0) -> np.ndarray:
    """GCRS -> ITRS (erfa.c2t06a, no polar motion) at dt_s after the epoch."""
    t1, t2, u1, u2 = _epoch_tt()
    return np.asarray(erfa.c2t06a(t1, t2 + dt_s / 86400.0, u1, u2 + dt_s / 86400.0, 0.0, 0.0))


def _relative_state(r_I, v_I, C_TI):
    """(geodetic altitude m, air-relative speed m/s, flight-path angle rad) from erfa's frames."""
    pole_I = C_TI[2]
    v_rel = v_I - OMEGA_EARTH * np.cross(pole_I, r_I)
    lon, lat, h = erfa.gc2gde(WGS84_A, WGS84_F, C_TI @ r_I)
    up_T = np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)])
    return h, np.linalg.norm(v_rel), math.asin(float((C_TI.T @ up_T) @ v_rel) / np.linalg.norm(v_rel))


def _pitch_moment_about_com(database, com_m, mach, alpha_deg):
    """Cm about the centre of mass (table frame = G, moment reference at its origin) at beta = 0:
    Cm + (z_cg CA - x_cg CN) / L, from M_cg = M_ref + (r_ref - r_cg) x F with F = qS (-CA, CY, -CN)."""
    c = database.interpolate(mach, alpha_deg, 0.0)
    return c["Cm"] + (com_m[2] * c["CA"] - com_m[0] * c["CN"]) / database.reference_length_m


def test_the_entry_state_is_relative_to_the_air_and_the_capsule_trims_where_cm_is_zero():
    """A 1 s run: at t = 0 the geodetic altitude is 220 km, the speed relative to the co-rotating air
    11 km/s and its flight-path angle -9.536 deg (the seed's numbers), computed here with erfa's
    frames and the IERS rate (1 m, 1 mm/s, 1e-5 deg: the library's Earth rotation is the same model,
    interpolated), while the inertial speed is 11.41 km/s: the file's 11 km/s is the relative one;
    the flight channels say the same. The table's Cm about the file's centre of mass crosses zero at
    -20 deg (where the Newtonian table's L/D is 0.30, the flight's hypersonic value) with a negative
    slope (statically stable) at every Mach of the table, to 0.05 deg."""
    scenario = shipped_scenario("apollo_entry", simulation={**_file()["simulation"], "duration_s": 1.0})
    _, rec = run_in_memory(scenario)
    r_I, v_I = rec["capsule/position_I"][0], rec["capsule/velocity_I"][0]
    h, speed, gamma = _relative_state(r_I, v_I, _C_TI())
    assert h == pytest.approx(220e3, abs=1.0)
    assert speed == pytest.approx(11e3, abs=1e-3)
    assert math.degrees(gamma) == pytest.approx(-9.536, abs=1e-5)
    assert np.linalg.norm(v_I) == pytest.approx(11.41e3, abs=10.0)
    assert rec["capsule/airspeed"][0, 0] == pytest.approx(11e3, abs=1e-3)
    assert rec["capsule/altitude"][0, 0] == pytest.approx(220e3, abs=1.0)
    assert math.degrees(rec["capsule/flight_path_angle"][0, 0]) == pytest.approx(-9.536, abs=1e-5)

    database = load_aero_table(TABLE)
    com = _file()["vehicles"]["capsule"]["body"]["center_of_mass_G_m"]
    for mach in database.mach:
        trim = brentq(lambda a, m=mach: _pitch_moment_about_com(database, com, m, a), -30.0, -10.0)
        assert trim == pytest.approx(-20.0, abs=0.05)
        assert _pitch_moment_about_com(database, com, mach, trim + 1.0) < 0.0


def _point_mass_entry(r0_I, v0_I, mass, area, trim_deg, bank_of_t, t_end, database):
    """3-DOF entry in GCRS at the trim angle: J2 gravity about the CIP pole (the epoch's; it moves
    by 1e-9 rad in the run), drag and lift of the table at the trim angle and the local Mach (US76,
    geodetic altitude of the WGS84 ellipsoid, the ITRS turning at OMEGA_EARTH about the pole),
    the bank ``bank_of_t(t)`` (rad; lift = -cos mu z_H + sin mu y_H, z_H down and perpendicular to v_rel,
    y_H = z_H x x_W: the wind-frame convention of flight.py's docstring). Returns (t, specific force /
    g0, altitude) every 0.1 s."""
    atmosphere = USStandardAtmosphere1976()
    C_TI0 = _C_TI()
    pole = C_TI0[2]
    alpha = math.radians(trim_deg)

    def coefficients(mach):
        c = database.interpolate(min(max(mach, database.mach[0]), database.mach[-1]), trim_deg, 0.0)
        f_B = np.array([-c["CA"], 0.0, -c["CN"]])  # alpha < 0: the wind frame is B turned by alpha about y
        x_W = np.array([math.cos(alpha), 0.0, math.sin(alpha)])
        z_W = np.array([-math.sin(alpha), 0.0, math.cos(alpha)])
        return -f_B @ x_W, -f_B @ z_W  # CD, CL (lift along -z_W)

    def frame(t, r):
        angle = OMEGA_EARTH * t
        c, s = math.cos(angle), math.sin(angle)
        turn = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        return turn @ C_TI0

    def rhs(t, y):
        r, v = y[:3], y[3:]
        rn = np.linalg.norm(r)
        z = r @ pole
        k = 1.5 * J2 * (R_E / rn) ** 2
        a_g = -GM / rn**3 * (r * (1.0 - k * (5.0 * z**2 / rn**2 - 1.0)) + 2.0 * k * z * pole)
        C_TI = frame(t, r)
        lon, lat, h = erfa.gc2gde(WGS84_A, WGS84_F, C_TI @ r)
        rho, _, sound = (float(np.squeeze(x)) for x in atmosphere.state(h, lat, lon))
        v_rel = v - OMEGA_EARTH * np.cross(pole, r)
        speed = np.linalg.norm(v_rel)
        cd, cl = coefficients(speed / sound)
        x_W = v_rel / speed
        down = -(C_TI.T @ np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)]))
        z_H = down - (down @ x_W) * x_W
        z_H /= np.linalg.norm(z_H)
        y_H = np.cross(z_H, x_W)
        q_s = 0.5 * rho * speed**2 * area / mass
        bank = bank_of_t(t)
        a_aero = q_s * (-cd * x_W + cl * (-math.cos(bank) * z_H + math.sin(bank) * y_H))
        return np.concatenate([v, a_g + a_aero]), np.linalg.norm(a_aero) / G0, h

    sol = solve_ivp(lambda t, y: rhs(t, y)[0], (0.0, t_end), np.concatenate([r0_I, v0_I]), method="DOP853",
                    rtol=1e-9, atol=1e-6, max_step=0.5, dense_output=True)
    t = np.arange(0.0, t_end, 0.1)
    load, altitude = zip(*(rhs(tk, sol.sol(tk))[1:] for tk in t), strict=True)
    return t, np.array(load), np.array(altitude)


@pytest.mark.slow
def test_the_free_capsule_trims_and_flies_the_point_mass_entry(tmp_path):
    """The whole file (to Mach 1.5, 262 s of flight; about 20 s of wall time: the table's load is held every 20 ms
    at the midpoint attitude, see the file). While the dynamic pressure is above 2 kPa and the flight
    hypersonic (Mach above 5, down to 28 km) the angle of attack stays within 1.5 deg of the table's trim
    (-20 deg) and its mean within 0.05 deg of it; the sideslip within 5 deg (found 0.16 deg, 0.005 deg and
    0.58 deg; with the sample hold at 2 ms 0.85, 0.005 and 3.0 deg: the oscillation grows as the pressure
    falls after the peak, with no pitch damping in the table). The peak load factor, its time and its
    altitude against the 3-DOF point-mass entry at the trim angle flown at the run's own bank angle (its
    recorded history: the free capsule's bank is not constant, the local vertical turning under it, 120 deg
    at the start and 115 deg at the peak; at a constant 120 deg the point mass peaks at 20.5 g, 10 % above):
    within 2 %, 1 s and 500 m, for the capsule's oscillation about the trim (a few tenths of a degree in
    alpha and beta, its lift and drag turning with it) and the 20 ms hold. Found on 2026-12-22: 18.56 g at
    226.1 s and 35.53 km against the point mass's 18.53 g at 226.0 s and 35.57 km."""
    data = _file()
    rec = Results.load(run_to_results(shipped_scenario("apollo_entry"), tmp_path).results_path)
    assert rec.stop["condition"] == "mach_below"
    q = rec["capsule/dynamic_pressure"][:, 0]
    alpha = np.degrees(rec["capsule/angle_of_attack"][:, 0])
    beta = np.degrees(rec["capsule/sideslip"][:, 0])
    dense = (q > 2e3) & (rec["capsule/mach"][:, 0] > 5.0)
    assert dense.sum() > 200
    assert np.max(np.abs(alpha[dense] + 20.0)) < 1.5
    assert np.mean(alpha[dense]) == pytest.approx(-20.0, abs=0.05)
    assert np.max(np.abs(beta[dense])) < 5.0

    database = load_aero_table(TABLE)
    bank = np.unwrap(rec["capsule/bank_angle"][:, 0])
    t3, load3, h3 = _point_mass_entry(rec["capsule/position_I"][0], rec["capsule/velocity_I"][0],
                                      data["vehicles"]["capsule"]["body"]["mass_kg"], database.reference_area_m2,
                                      -20.0, lambda t: float(np.interp(t, rec.time, bank)), float(rec.time[-1]),
                                      database)
    n6 = rec["capsule/load_factor"][:, 0]
    k6, k3 = int(np.nanargmax(n6)), int(np.argmax(load3))
    assert n6[k6] == pytest.approx(load3[k3], rel=0.02)
    assert rec.time[k6] == pytest.approx(t3[k3], abs=1.0)
    assert rec["capsule/altitude"][k6, 0] == pytest.approx(h3[k3], abs=500.0)
