"""Speed of the seed's flexible example (section 4.3): simulated seconds per wall second.

scenarios/flexible_satellite.toml: a 1500 kg hub with two 9-mode flexible solar arrays (273 grids
each) on locked joints, 1 N m about G z from t = 1 s, 20 s, no environment. Runs it with the
scenario's own settings and with cheaper ones, and prints for each the rate (the fastest of three
runs, outputs recorded in memory) and the error of the energy balance |Delta E - W| / W (W the work
of the torque and of the modal damping, integrated from the output samples: with outputs 250 ms
apart that integration, not the run, sets the error).

The Basilisk hinged-panel case is benchmarks/hinged_panels.py.

Run: python benchmarks/flexible.py
"""

from __future__ import annotations

import time
from pathlib import Path

from scipy.integrate import simpson

from ggncs_mb.assembly import build
from ggncs_mb.results import MemoryRecorder
from ggncs_mb.scenario import load_scenario
from ggncs_mb.scenario.schema import SimulationSection
from ggncs_mb.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]
REPEATS = 3

VARIANTS = {
    "scenario (dopri5 1e-12, out 10 ms)": {},
    "dopri5 1e-10, out 50 ms": {"relative_tolerance": 1e-10, "absolute_tolerance": 1e-10, "output_step_s": 0.05},
    "rk44 10 ms, out 50 ms": {"solver": "rk44", "step_s": 0.01, "output_step_s": 0.05},
    "rk44 25 ms, out 50 ms": {"solver": "rk44", "step_s": 0.025, "output_step_s": 0.05},
    "rk44 25 ms, out 250 ms": {"solver": "rk44", "step_s": 0.025, "output_step_s": 0.25},
}


def main() -> None:
    base = load_scenario(ROOT / "scenarios" / "flexible_satellite.toml")
    print(f"{'settings':36s} {'wall s':>8s} {'sim s / wall s':>15s} {'|dE - W| / W':>14s}")
    for label, changes in VARIANTS.items():
        scenario = base.model_copy(deep=True)
        scenario.simulation = SimulationSection(**{**base.simulation.model_dump(), **changes})
        wall = float("inf")
        for _ in range(REPEATS):  # the fastest of a few runs: the others measured the machine's other work
            built = build(scenario)
            rec = MemoryRecorder()
            start = time.perf_counter()
            Simulation(built).run(rec, progress=False)
            wall = min(wall, time.perf_counter() - start)
        name = scenario.spacecraft[0].name
        energy = rec[f"{name}/kinetic_energy"][:, 0] + rec[f"{name}/elastic_energy"][:, 0]
        work = simpson(rec[f"{name}/power_external"][:, 0] + rec[f"{name}/power_damping"][:, 0], x=rec.t)
        error = abs((energy[-1] - energy[0]) - work) / abs(work)
        print(f"{label:36s} {wall:8.3f} {scenario.simulation.duration_s / wall:15.4g} {error:14.2e}")


if __name__ == "__main__":
    main()
