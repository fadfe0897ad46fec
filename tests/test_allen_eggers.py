"""Allen-Eggers: a ballistic entry through an exponential atmosphere run through the simulator and
compared with the closed form of H. J. Allen and A. J. Eggers, "A study of the motion and aerodynamic
heating of ballistic missiles entering the Earth's atmosphere at high supersonic speeds", NACA
Report 1381, 1958 (their eqs. 8-10 with gravity neglected and a straight path).

With constant drag (ballistic coefficient beta = m / (CD A)), no lift, no gravity and a straight path
at the angle gamma below the horizontal through rho(h) = rho0 exp(-h / H), dV/dh = rho V / (2 beta
sin gamma), so

    V(h) = V_E exp(-(rho(h) - rho_E) H / (2 beta sin gamma)),
    a_max = V_E^2 sin gamma / (2 e H) * exp(rho_E / rho*),   at rho* = beta sin gamma / H,

rho_E the density at the start (Allen and Eggers start where it is zero: the factor exp(rho_E / rho*)
is 1 + 2e-5 here, kept for exactness). The simulator's version: a custom central body of 1e10 m
radius (a flat planet to the path's 0.2 m curvature drop over its 60 km), GM 1 m^3/s^2 (gravity
1e-20 m/s^2), no rotation (a period of 1e12 h), no co-rotating air; a cannonball of CD A = 1.2 m^2
with 500 kg entering at 6 km/s and 45 deg from 100 km, its drag held every 2.5 ms (the atmosphere's
update interval), outputs every 50 ms.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.helpers import make_scenario
from tests.helpers import run_in_memory as run

RADIUS = 1e10  # m
RHO0, H = 1.225, 7000.0  # kg/m^3, m
MASS, CD, AREA = 500.0, 1.2, 1.0
V_E, GAMMA = 6000.0, math.radians(45.0)
H_E = 100e3  # start altitude: 14 scale heights


def _entry():
    sin_g, cos_g = math.sin(GAMMA), math.cos(GAMMA)
    return make_scenario(
        central_body={"name": "custom", "custom": {"gm_m3_s2": 1.0, "equatorial_radius_km": RADIUS / 1e3,
                                                   "rotation_period_h": 1e12}},
        environment={"gravity": {"model": "point_mass"},
                     "atmosphere": {"model": "exponential", "rho0_kg_m3": RHO0, "scale_height_km": H / 1e3,
                                    "corotating": False, "update_interval_s": 2.5e-3}},
        vehicles={"capsule": {"body": {"mass_kg": MASS, "inertia_kg_m2": [100.0, 100.0, 100.0],
                                       "surface": {"model": "cannonball", "area_m2": AREA,
                                                   "drag_coefficient": CD}}}},
        spacecraft=[{"name": "capsule", "vehicle": "capsule",
                     "orbit": {"type": "cartesian", "position_km": [0.0, 0.0, (RADIUS + H_E) / 1e3],
                               "velocity_km_s": [V_E * cos_g / 1e3, 0.0, -V_E * sin_g / 1e3]}}],
        simulation={"duration_s": 20.0, "output_step_s": 0.05, "relative_tolerance": 1e-10,
                    "absolute_tolerance": 1e-6})


def test_ballistic_entry_matches_allen_and_eggers():
    """The peak deceleration, its altitude and V(h) within 0.5 % (the issue's tolerance) of the closed
    form. What is left between them: the hold of the drag over 2.5 ms, first order in the interval (found
    1.6e-4 in V and 3.2e-4 in the peak, a ~ V^2; 1.3e-4 and 2.5e-4 with 2 ms, half that with 1 ms), the
    curvature of the big planet (0.2 m of altitude, 3e-5 of density) and for the peak its sampling every
    50 ms (a parabola through the largest sample and its neighbours, the peak being 2 s wide: 5e-6 in its
    altitude)."""
    _, rec = run(_entry())
    beta, sin_g = MASS / (CD * AREA), math.sin(GAMMA)
    r = np.linalg.norm(rec["capsule/position_I"], axis=1)
    h = r - RADIUS
    v = np.linalg.norm(rec["capsule/velocity_I"], axis=1)
    rho, rho_e = RHO0 * np.exp(-h / H), RHO0 * math.exp(-H_E / H)
    assert h[-1] < 25e3  # the run passes the peak (at 28.7 km)

    expected_v = V_E * np.exp(-(rho - rho_e) * H / (2 * beta * sin_g))
    assert np.max(np.abs(v / expected_v - 1.0)) < 5e-3

    decel = np.linalg.norm(rec["capsule/force_drag_I"], axis=1) / MASS
    k = int(np.argmax(decel))
    t3, a3 = rec.t[k - 1:k + 2], decel[k - 1:k + 2]
    c2, c1, c0 = np.polyfit(t3 - t3[1], a3, 2)
    t_peak = t3[1] - c1 / (2 * c2)
    a_peak = c0 - c1**2 / (4 * c2)
    h_peak = float(np.interp(t_peak, rec.t, h))
    rho_star = beta * sin_g / H
    assert a_peak == pytest.approx(V_E**2 * sin_g / (2 * math.e * H) * math.exp(rho_e / rho_star), rel=5e-3)
    assert h_peak == pytest.approx(H * math.log(RHO0 / rho_star), rel=5e-3)
