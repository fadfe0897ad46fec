"""Speed of the closed loop: simulated seconds per wall second, and what the Python avionics cost.

The sensors, GNC and actuators are Python blocks run between solver calls at their own rates (not
inside a solver stage): their cost is per avionics instant, not per step. This script runs the
seed's example 4.1 scenarios for a stretch and reports:

- simulated seconds per wall second of the whole run;
- the wall time per avionics instant spent in the avionics (truth sampling, sensors, GNC,
  actuators, setting the loads), measured by wrapping ``Simulation.update_avionics``;
- the same run with the avionics instants but nothing done at them (the solver restarts alone).

Run: python benchmarks/closed_loop.py [--duration 1200]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from ggncs_mb.assembly import build
from ggncs_mb.results import MemoryRecorder
from ggncs_mb.scenario import load_scenario
from ggncs_mb.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ("nadir_pointing", "nadir_pointing_realistic", "flexible_slew")


class TimedSimulation(Simulation):
    """A run that times its avionics updates (or skips them, with ``skip``)."""

    def __init__(self, built, skip: bool = False):
        super().__init__(built)
        self.skip = skip
        self.avionics_wall = 0.0
        self.avionics_calls = 0

    def update_avionics(self, t, due, ctx):
        if self.skip:
            return
        start = time.perf_counter()
        super().update_avionics(t, due, ctx)
        self.avionics_wall += time.perf_counter() - start
        self.avionics_calls += 1


def measure(name: str, duration: float | None, skip: bool) -> tuple[float, float, float, int]:
    scenario = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    if duration is not None:
        scenario.simulation.duration_s = min(duration, scenario.simulation.duration_s)
    simulation = TimedSimulation(build(scenario), skip)
    start = time.perf_counter()
    simulation.run(MemoryRecorder(), progress=False)
    wall = time.perf_counter() - start
    return scenario.simulation.duration_s, wall, simulation.avionics_wall, simulation.avionics_calls


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1200.0, help="simulated seconds per scenario (at most "
                        "the scenario's own)")
    args = parser.parse_args()
    print(f"{'scenario':28s} {'sim s':>7s} {'wall s':>7s} {'sim s/wall s':>12s} {'avionics us/instant':>20s} "
          f"{'avionics share':>14s} {'sim s/wall s without':>21s}")
    for name in SCENARIOS:
        sim_s, wall, avionics, calls = measure(name, args.duration, skip=False)
        _, wall_bare, _, _ = measure(name, args.duration, skip=True)
        print(f"{name:28s} {sim_s:7.0f} {wall:7.2f} {sim_s / wall:12.4g} {1e6 * avionics / max(calls, 1):20.0f} "
              f"{avionics / wall:14.0%} {sim_s / wall_bare:21.4g}")


if __name__ == "__main__":
    main()
