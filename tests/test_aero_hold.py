"""The hold of the aerodynamic load against the closed form of a held linear pitch oscillator.

A body flies a circular 400 km orbit through air of constant density (no drag: the table has only
Cm = -alpha, alpha in rad), so its pitch obeys theta'' = -w^2 theta with w^2 = q S L / I_yy, chosen
as (2 pi rad/s)^2, and starts 2 deg nose up. The table is evaluated every h = 0.02 s and held:
- ``hold = "sample"``: the held moment is -w^2 theta_k, so over one interval (constant angular
  acceleration, integrated exactly by the solver) the state maps by [[1 - x/2, h], [-w^2 h, 1]],
  x = w^2 h^2, whose determinant is 1 + x/2: the amplitude grows by (1 + x/2)^(1/2) per interval,
  (1 + x/2)^(T / 2h) over T (a factor 7.3 over 10 s here);
- ``hold = "midpoint"``: the table is read half an interval on at the body's rate, the moment
  -w^2 (theta_k + h theta'_k / 2); the map [[1 - x/2, h - w^2 h^3 / 4], [-w^2 h, 1 - x/2]] has
  determinant exactly 1: the amplitude stays.
Both closed forms are this test's own algebra of the discrete map (environment/aero_load.py states
them), not the code's. The tolerances: 1 % on the sample hold's growth factor (found 0.3 %), for the
orbit's pitch rate (1.1e-3 rad/s against w = 6.3 rad/s), the amplitude's sin(alpha) against alpha
and the 0.01 s output sampling of the peaks (1 - cos(w 0.005) = 5e-4); 1e-3 on the midpoint hold's
(found 2.4e-4), the same causes.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.helpers import make_scenario
from tests.helpers import run_in_memory as run

OMEGA = 2.0 * math.pi  # rad/s, the pitch frequency
H = 0.02  # s, the hold
DURATION = 10.0
I_YY = 100.0  # kg m^2
SPEED = 7668.6  # m/s, circular at 400 km (sqrt(mu / r))


def _pitch_amplitudes(tmp_path, hold: str) -> tuple[float, float]:
    """(peak |alpha| over the first second, over the last second) of the run, rad."""
    table = tmp_path / f"pitch_{hold}.csv"
    rows = [f"{m},{a},{b},0,0,0,0,{-math.radians(a)},0" for m in (0.0, 50.0) for a in (-180.0, 180.0)
            for b in (-90.0, 90.0)]
    table.write_text("# axes = body\n# reference_area_m2 = 1\n# reference_length_m = 1\n"
                     "# moment_reference_B_m = 0, 0, 0\nmach,alpha_deg,beta_deg,CA,CY,CN,Cl,Cm,Cn\n"
                     + "\n".join(rows) + "\n")
    dynamic_pressure = OMEGA**2 * I_YY  # q S L = w^2 I_yy with S = L = 1
    rho = 2.0 * dynamic_pressure / SPEED**2
    pitch0 = math.radians(2.0)
    scenario = make_scenario(
        environment={"gravity": {"model": "point_mass"},
                     "atmosphere": {"model": "exponential", "rho0_kg_m3": rho, "scale_height_km": 1e9,
                                    "corotating": False}},
        vehicles={"bus": {"body": {"mass_kg": 500.0, "inertia_kg_m2": [100.0, I_YY, 100.0]},
                          "aerodynamics": {"table_file": str(table), "update_interval_s": H, "hold": hold}}},
        spacecraft=[{"name": "sat", "vehicle": "bus",
                     "orbit": {"type": "kepler", "semi_major_axis_km": 6778.137, "eccentricity": 0.0,
                               "inclination_deg": 0.0},
                     "attitude": {"frame": "lvlh", "q_IB": [math.cos(pitch0 / 2), 0.0, math.sin(pitch0 / 2), 0.0]}}],
        simulation={"duration_s": DURATION, "output_step_s": 0.01, "solver": "rk44", "step_s": 1e-3})
    _, rec = run(scenario)
    alpha = np.abs(rec["sat/angle_of_attack"][:, 0])
    t = np.asarray(rec.t)
    return float(alpha[t <= 1.0].max()), float(alpha[t >= DURATION - 1.0].max())


@pytest.mark.parametrize("hold", ["sample", "midpoint"])
def test_the_held_pitch_oscillation_grows_as_the_discrete_map_says(tmp_path, hold):
    """See the module docstring: the growth factor from the first second to the last (9 s apart)."""
    first, last = _pitch_amplitudes(tmp_path, hold)
    x = (OMEGA * H) ** 2
    expected = (1.0 + x / 2.0) ** ((DURATION - 1.0) / (2.0 * H)) if hold == "sample" else 1.0
    assert last / first == pytest.approx(expected, rel=0.01 if hold == "sample" else 1e-3), (first, last)
