"""The shipped Mars lander scenarios (``scenarios/mars_lander_*.toml``: seed 4.4, Fig. 16), each run
in full (a few seconds: the descent from 121 km to the ground is 300-340 s of flight).

References: the scenario's own timers as the seed states them (drogue inflated 0.5 s after the Mach
2.1 trigger, 5.5 s when delayed; released at 17 s or 14 s; main inflated at 18 s or 15 s); the Mach
crossing from the recorded Mach channel; the impact speed against the terminal velocity
sqrt(2 m g / (rho CD S)) (Knacke, "Parachute Recovery Systems Design Manual", NWC TP 6575, 1992,
eq. 5-1's steady form) with the gravity of Mars's J2 field and the centrifugal term of its rotation
written here from the IAU/GMM-2B constants, and the lag of a descent through air that thickens.
"""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from ggncs_mb.results import Results
from ggncs_mb.runner import run_to_results
from tests.helpers import ROOT_SCENARIOS, shipped_scenario

GM = 4.2828371901284e13  # m^3/s^2, Mars (GMM-2B)
J2 = 8.745054708184201e-04 * math.sqrt(5.0)  # unnormalised, from GMM-2B's normalised C20
R_REF = 3397.0e3  # m, GMM-2B's reference radius
OMEGA = math.radians(350.89198226) / 86400.0  # rad/s, IAU 2009 rotation of Mars
POLE_RA, POLE_DEC = math.radians(317.68143), math.radians(52.88650)  # IAU 2009 at J2000 (rates: < 0.02 deg here)

CASES = {  # file: (release and main trigger after the drogue's trigger, drogue inflated after it)
    "mars_lander_50": (17.0, 0.5), "mars_lander_50_drogue_delayed": (17.0, 5.5),
    "mars_lander_80": (14.0, 0.5), "mars_lander_80_drogue_delayed": (14.0, 5.5),
}


def _events(results: Results) -> dict[tuple[str, str], float]:
    return {(e["parachute"], e["kind"].removeprefix("parachute_")): float(e["time_s"]) for e in results.events
            if str(e.get("kind", "")).startswith("parachute_")}


@pytest.mark.parametrize("stem", sorted(CASES))
def test_mars_lander_timers_and_impact_at_the_terminal_velocity(stem, tmp_path):
    """The drogue fires within one parachute update (0.05 s) of the Mach 2.1 crossing (a cubic through
    the four 0.5 s samples around it: a line is 0.03 s early, Mach's curvature being what it is; the
    cubic is within 1e-3 s of a 0.01 s-sampled run), the release and the main follow the
    seed's timers to rounding, and the lander hits the ground at its terminal velocity under the main
    and the aeroshell, V_t = sqrt(2 m g / (rho (CDS_main + CD A))), within 0.5 %: g the radial
    gravity of the J2 field, GM/r^2 (1 - 3/2 J2 (R/r)^2 (3 sin^2 phi - 1)), less the centrifugal
    omega^2 r cos^2 phi (together -0.2 % against GM/r^2); rho at the ground from the density channel
    (ln rho extrapolated from the last samples); and V = V_t (1 + V_t^2 / (4 g H)), the lag of a body
    that keeps slowing as the air thickens (V_t ~ exp(h / 2H) falls at V_t^2 / 2H, which a drag
    excess of 2 m g (V - V_t) / V_t sustains; 1.5 % at 50 m/s, 3.6 % at 80 m/s), H the density's
    scale height over the last 30 s (1.5-2.5 km). Left: the second-order lag, the 80 m/s cases' last
    sideways drift (4 m/s) and the hold of the parachute force (0.05 s): found 0.03-0.12 %."""
    release_s, inflated_s = CASES[stem]
    data = tomllib.loads((ROOT_SCENARIOS / f"{stem}.toml").read_text(encoding="utf-8"))
    outcome = run_to_results(shipped_scenario(stem), tmp_path)
    results = Results.load(outcome.results_path)
    events, stop = _events(results), results.stop
    t, mach = results.time, results["lander/mach"][:, 0]

    k = int(np.argmax(mach < 2.1))
    cubic = np.polynomial.Polynomial.fit(t[k - 2:k + 2], mach[k - 2:k + 2] - 2.1, 3)
    t_cross = min(r.real for r in cubic.roots() if abs(r.imag) < 1e-9 and t[k - 1] <= r.real <= t[k])
    t_trigger = events[("drogue", "trigger")]
    assert t_cross - 1e-3 <= t_trigger <= t_cross + 0.05 + 1e-3
    assert events[("drogue", "inflated")] - t_trigger == pytest.approx(inflated_s, abs=1e-9)
    assert events[("drogue", "release")] - t_trigger == pytest.approx(release_s, abs=1e-9)
    assert events[("main", "inflated")] - t_trigger == pytest.approx(release_s + 1.0, abs=1e-9)

    assert stop["condition"] == "ground_impact"
    body = data["vehicles"]["lander"]["body"]
    mass = body["mass_kg"]
    main = next(p for p in data["vehicles"]["lander"]["parachutes"] if p["name"] == "main")
    cds = main["drag_area_m2"] + body["surface"]["drag_coefficient"] * body["surface"]["area_m2"]
    h, rho = results["lander/altitude"][:, 0], results["lander/density"][:, 0]
    last = t > stop["time_s"] - 30.0
    slope, intercept = np.polyfit(h[last], np.log(rho[last]), 1)
    rho_ground, scale_height = math.exp(intercept), -1.0 / slope
    r_I = results["lander/position_I"][-1]
    pole_I = np.array([math.cos(POLE_DEC) * math.cos(POLE_RA), math.cos(POLE_DEC) * math.sin(POLE_RA),
                       math.sin(POLE_DEC)])
    r = float(np.linalg.norm(r_I))
    sin_phi = float(r_I @ pole_I) / r
    g = GM / r**2 * (1.0 - 1.5 * J2 * (R_REF / r) ** 2 * (3.0 * sin_phi**2 - 1.0)) - OMEGA**2 * r * (1.0 - sin_phi**2)
    v_terminal = math.sqrt(2.0 * mass * g / (rho_ground * cds))
    expected = v_terminal * (1.0 + v_terminal**2 / (4.0 * g * scale_height))
    assert stop["impact_speed_m_s"] == pytest.approx(expected, rel=5e-3)
