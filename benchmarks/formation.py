"""Cost against the number of spacecraft: 1, 4, 16 and 64 rigid satellites in one system.

Built in Python from scenarios/formation.toml: its vehicle (a central body with two rigid solar
panels on fixed joints, the node build: one rigid-body node each) instantiated N times, the k-th
on the master's orbit with its eccentricity raised by 1e-4 k / N ... (small element offsets; all
within a few km of each other), point-mass gravity, rk67 with a 10 s step, outputs every 30 s,
one orbit (5828 s), relative outputs of every satellite about the first. Prints, the fastest of
three runs (outputs recorded in memory), the wall time, simulated seconds per wall second and the
cost per spacecraft (wall s per simulated s per spacecraft: constant if the cost is linear in N).

``--linear-solver NAME`` sets exudyn's linear solver for all runs instead of the project's choice
(``EigenDense`` or ``EigenSparse``; the project's: :func:`ggncs_mb.simulation.linear_solver`), to
compare them. The machine is shared: a second run of a few per cent different is noise.

Run: python benchmarks/formation.py [--counts 1 4 16 64] [--linear-solver EigenSparse]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import exudyn as exu

from ggncs_mb import simulation as simulation_module
from ggncs_mb.assembly import build
from ggncs_mb.results import MemoryRecorder
from ggncs_mb.scenario import load_scenario
from ggncs_mb.scenario.schema import Scenario
from ggncs_mb.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]
REPEATS = 3
ORBIT_S = 5828.5


def formation_of(count: int) -> Scenario:
    """formation.toml with ``count`` instances of its satellite, offsets in eccentricity and anomaly."""
    base = load_scenario(ROOT / "scenarios" / "formation.toml")
    data = base.model_dump(mode="json", exclude_none=True)
    template = data["spacecraft"][0]
    data["spacecraft"] = []
    for k in range(count):
        orbit = {**template["orbit"], "eccentricity": 1e-4 * (k % 8) / 2, "true_anomaly_deg": 1e-3 * k}
        data["spacecraft"].append({**template, "name": f"sat{k:02d}", "orbit": orbit})
    data["simulation"] = {**data["simulation"], "duration_s": ORBIT_S}
    data["outputs"] = {"plots": [], "relative_to": "sat00" if count > 1 else None}
    if count == 1:
        del data["outputs"]["relative_to"]
    return Scenario.model_validate(data)


def best_wall(scenario: Scenario) -> float:
    wall = float("inf")
    for _ in range(REPEATS):  # the fastest of a few runs: the others measured the machine's other work
        built = build(scenario)
        start = time.perf_counter()
        Simulation(built).run(MemoryRecorder(), progress=False)
        wall = min(wall, time.perf_counter() - start)
    return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--counts", type=int, nargs="+", default=[1, 4, 16, 64])
    parser.add_argument("--linear-solver", choices=["EigenDense", "EigenSparse"], default=None)
    args = parser.parse_args()
    if args.linear_solver is not None:
        chosen = getattr(exu.LinearSolverType, args.linear_solver)
        simulation_module.linear_solver = lambda sim, coordinates, spacecraft, default: chosen
    print(f"linear solver: {args.linear_solver or 'the project choice (simulation.linear_solver)'}")
    print(f"{'spacecraft':>10s} {'coordinates':>11s} {'wall s':>8s} {'sim s / wall s':>15s} "
          f"{'wall s / sim s / spacecraft':>28s}")
    for count in args.counts:
        scenario = formation_of(count)
        built = build(scenario)  # kept: its system container owns the mbs
        coordinates = built.mbs.systemData.ODE2Size()
        wall = best_wall(scenario)
        rate = ORBIT_S / wall
        print(f"{count:10d} {coordinates:11d} {wall:8.3f} {rate:15.4g} {wall / ORBIT_S / count:28.3e}")


if __name__ == "__main__":
    main()
