"""The shipped Mars lander scenarios (``scenarios/mars_lander_*.toml``: seed 4.4, Fig. 16), each run
in full (the descent from 125 km to the ground is 320 s of flight, a few seconds of wall time).

References: the scenario's own timers as the seed states them (drogue inflated 0.5 s after the Mach
2.1 trigger, 5.5 s when delayed; released at 17 s or 14 s; main inflated at 18 s or 15 s); the Mach
crossing from the recorded Mach channel; the descent under the main, from its full inflation to the
ground, integrated here from Newton's law (scipy's solve_ivp): J2 gravity with the GMM-2B constants
about the IAU pole, the velocity relative to the air turning with Mars at the IAU rate, the drag
-1/2 rho CD S |v_rel| v_rel of the main and the aeroshell. The inputs taken from the run's models,
not checked here: the density (Mars-GRAM at the areoid height) and the areoid and Mars's orientation
that place the ground (tests/test_mars.py checks them).
"""

from __future__ import annotations

import math
import tomllib

import erfa
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ggncs_mb.assembly import build
from ggncs_mb.environment.areoid import mola_areoid
from ggncs_mb.results import Results
from ggncs_mb.runner import run_to_results
from tests.helpers import ROOT_SCENARIOS, shipped_scenario

GM = 4.2828371901284e13  # m^3/s^2, Mars (GMM-2B)
J2 = 8.745054708184201e-04 * math.sqrt(5.0)  # unnormalised, from GMM-2B's normalised C20
R_REF = 3397.0e3  # m, GMM-2B's reference radius
OMEGA = math.radians(350.89198226) / 86400.0  # rad/s, IAU 2009 rotation of Mars
A_MARS, F_MARS = 3396.19e3, (3396.19 - 3376.20) / 3396.19  # IAU 2009 ellipsoid

CASES = {  # file: (release and main trigger after the drogue's trigger, drogue inflated after it)
    "mars_lander_50": (17.0, 0.5), "mars_lander_50_drogue_delayed": (17.0, 5.5),
    "mars_lander_80": (14.0, 0.5), "mars_lander_80_drogue_delayed": (14.0, 5.5),
}


def _events(results: Results) -> dict[tuple[str, str], float]:
    return {(e["parachute"], e["kind"].removeprefix("parachute_")): float(e["time_s"]) for e in results.events
            if str(e.get("kind", "")).startswith("parachute_")}


def _descent_under_the_main(built, t0, r0, v0, mass, cds_main, cd_a, held):
    """Impact speed relative to the ground of a point mass from (t0, r0, v0) (s, m, m/s in I) to the
    areoid; with ``held`` the main's drag is evaluated every 0.05 s and the aeroshell's every 0.1 s and
    held between, as the run applies them (both grids through t0), else continuously."""
    atmosphere, areoid, rotation = built.probe.atmosphere, mola_areoid(), built.rotation
    pole = rotation.C_FI(t0).reshape(3, 3)[2]

    def geodetic(t, r):
        lon, lat, h = erfa.gc2gde(A_MARS, F_MARS, rotation.C_FI(t).reshape(3, 3) @ r)
        return lat, lon, h

    def drag(t, y, area):
        r, v = y[:3], y[3:]
        lat, lon, h = geodetic(t, r)
        rho = float(np.squeeze(atmosphere.state(h, lat, lon).density))
        v_rel = v - OMEGA * np.cross(pole, r)
        return -0.5 * rho * area * np.linalg.norm(v_rel) * v_rel / mass

    def gravity(r):
        rn = np.linalg.norm(r)
        z, k = r @ pole, 1.5 * J2 * (R_REF / rn) ** 2
        return -GM / rn**3 * (r * (1.0 - k * (5.0 * z**2 / rn**2 - 1.0)) + 2.0 * k * z * pole)

    def ground(t, y):
        lat, lon, h = geodetic(t, y[:3])
        return float(areoid.height(h, lat, lon))
    ground.terminal, ground.direction = True, -1

    y, t = np.concatenate([r0, v0]), t0
    a_main = a_shell = np.zeros(3)
    for k in range(20000):
        if held:
            a_main = drag(t, y, cds_main)
            if k % 2 == 0:
                a_shell = drag(t, y, cd_a)
            sol = solve_ivp(lambda _t, s, a=a_main + a_shell: np.concatenate([s[3:], gravity(s[:3]) + a]),
                            (t, t + 0.05), y, method="DOP853", rtol=1e-11, atol=1e-8, events=ground)
        else:
            sol = solve_ivp(lambda _t, s: np.concatenate([s[3:], gravity(s[:3]) + drag(_t, s, cds_main + cd_a)]),
                            (t, t + 1.0), y, method="DOP853", rtol=1e-11, atol=1e-8, events=ground)
        if sol.t_events[0].size:
            r, v = sol.y_events[0][0][:3], sol.y_events[0][0][3:]
            return float(np.linalg.norm(v - OMEGA * np.cross(pole, r)))
        t, y = float(sol.t[-1]), sol.y[:, -1]
    raise AssertionError("no ground impact")


@pytest.mark.parametrize("stem", sorted(CASES))
def test_mars_lander_timers_and_the_descent_under_the_main(stem, tmp_path):
    """The drogue fires within one parachute update (0.05 s) of the Mach 2.1 crossing (a cubic through
    the four 0.5 s samples around it: a line is 0.03 s early, Mach's curvature being what it is; the
    cubic is within 1e-3 s of a 0.01 s-sampled run), the release and the main follow the seed's
    timers to rounding, and the impact speed of the run's stop record is that of the point-mass
    descent from the first sample after the main's full inflation, with the drag held as the run holds
    it, to 5e-4: what is left is the stop's linear interpolation of the velocity inside the 0.5 s
    output step, |d2v/dt2| dt^2 / 8, the lander still slowing hard at the ground in the delayed cases
    (found 4e-6 to 1.3e-4). The hold itself: the same descent with continuous drag lands within 0.5 %
    of it (found 0.1-0.4 %, first order in the 0.05 s interval), the issue's terminal-velocity
    tolerance. The nominal impact is above the main's terminal velocity at the ground and the delayed
    one faster still (the seed's sensitivity; its numbers in the files)."""
    release_s, inflated_s = CASES[stem]
    data = tomllib.loads((ROOT_SCENARIOS / f"{stem}.toml").read_text(encoding="utf-8"))
    scenario = shipped_scenario(stem)
    outcome = run_to_results(scenario, tmp_path)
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

    assert stop["condition"] == "ground_impact" and stop["surface"] == "areoid"
    body = data["vehicles"]["lander"]["body"]
    main = next(p for p in data["vehicles"]["lander"]["parachutes"] if p["name"] == "main")
    cd_a = body["surface"]["drag_coefficient"] * body["surface"]["area_m2"]
    k0 = int(np.searchsorted(t, events[("main", "inflated")] + 1e-9))
    built = build(scenario)
    state = (float(t[k0]), results["lander/position_I"][k0], results["lander/velocity_I"][k0], body["mass_kg"],
             main["drag_area_m2"], cd_a)
    held = _descent_under_the_main(built, *state, held=True)
    assert stop["impact_speed_m_s"] == pytest.approx(held, rel=5e-4)
    assert _descent_under_the_main(built, *state, held=False) == pytest.approx(held, rel=5e-3)

    r_end = results["lander/position_I"][-1]
    lon, lat, _ = erfa.gc2gde(A_MARS, F_MARS, built.rotation.C_FI(float(t[-1])).reshape(3, 3) @ r_end)
    rho_ground = float(np.squeeze(built.probe.atmosphere.state(float(mola_areoid().undulation(lat, lon)), lat,
                                                                lon).density))
    g = GM / float(r_end @ r_end)
    terminal = math.sqrt(2.0 * body["mass_kg"] * g / (rho_ground * (main["drag_area_m2"] + cd_a)))
    assert stop["impact_speed_m_s"] > 1.02 * terminal


def test_descent_comparison_draws_each_run_with_its_label(tmp_path):
    """tools/descent_figure.py's figure (seed Fig. 16) from two short runs (the nominal and delayed
    files cut to 2 s): one altitude-Mach curve per run, labelled with its scenario's name, the
    parachute-event legend entries, and a PNG written."""
    import matplotlib.pyplot as plt

    from ggncs_mb.post import entry_figures, figure_files

    figures = []
    original = figure_files.save_figure

    def record(fig, path, dpi=40):
        figures.append(fig)
        return original(fig, path, dpi=dpi)

    runs = []
    for stem in ("mars_lander_50", "mars_lander_50_drogue_delayed"):
        data = tomllib.loads((ROOT_SCENARIOS / f"{stem}.toml").read_text(encoding="utf-8"))
        scenario = shipped_scenario(stem, simulation={**data["simulation"], "duration_s": 2.0})
        runs.append(Results.load(run_to_results(scenario, tmp_path / stem).results_path))
    figure_files.save_figure = record
    try:
        path = entry_figures.descent_comparison(runs, tmp_path / "fig16.png")
    finally:
        figure_files.save_figure = original
    assert path.exists() and len(figures) == 1
    labels = [line.get_label() for line in figures[0].axes[0].get_lines()]
    assert labels[:2] == ["mars_lander_50", "mars_lander_50_drogue_delayed"]
    assert "parachute trigger" in labels and "parachute release" in labels
    plt.close("all")
