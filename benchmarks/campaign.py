"""Speed of the campaign machinery: runs per second on 1 and 2 Dask workers, the parallel efficiency, and the
per-run overhead of a campaign run beside a bare run of the same scenario (issue 14: under 5 % for a 10 s run).

The scenario (default scenarios/nadir_pointing_realistic.toml: Molniya, gyro, star tracker, GPS, MEKF and
orbit EKF, four wheels; RK44 at 0.1 s, GNC at 10 Hz) is run for ``--duration`` (10 s) seconds, in memory.
A generated campaign disperses the bus inertia (one normal factor) so that every run is a different
scenario. Measured, median of ``--repeat`` interleaved runs each:

- bare: ``build(scenario)`` and ``Simulation(built).run(MemoryRecorder())`` on the already-loaded
  scenario: what a run costs without a campaign (the in-memory path ``ggncs campaign run`` takes when
  no HDF5 is kept); ``run_to_results`` (the HDF5 file written) beside it for reference;
- campaign, serial: ``execute.run_one`` (run k's draws, the scenario dict set and validated,
  ``scenario_from_dict``, the run, the summary of what ``[keep]`` asks) and ``store.write_record``
  (the atomic JSON record): overhead = campaign / bare - 1;
- Dask: ``run_campaign`` over ``--runs`` runs on a LocalCluster of 1 and of 2 worker processes (one
  thread each; the cluster started before the clock, as on a cluster that is already up), runs per
  second, the 1-worker per-run overhead beside bare (scheduling, pickling the campaign and the base
  scenario dict, the record written by the client), and the efficiency (runs/s on 2) / (2 x runs/s on 1).

On this machine the 2 cores are shared with other sessions: the 2-worker efficiency is a lower bound.

Run: python benchmarks/campaign.py [--scenario FILE] [--duration 10 | --wall 10] [--runs 16] [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from contextlib import ExitStack
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "nadir_pointing_realistic.toml"


def campaign_text(scenario: Path, runs: int, duration_s: float) -> str:
    return f"""[campaign]
name = "benchmark"
scenario = "{scenario.resolve()}"
runs = {runs}
seed = 14
duration_s = {duration_s}

[[parameters]]
path = "vehicles.molniya_bus.body.inertia_kg_m2[0]"
distribution = "normal"
mean = 1.0
std = 0.02
scale = true

[keep]
final = ["molniya/pointing_error"]
extrema = ["molniya/pointing_error"]
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", type=Path, default=SCENARIO)
    ap.add_argument("--duration", type=float, default=10.0, help="simulated seconds a run (default 10)")
    ap.add_argument("--wall", type=float, help="instead: the simulated duration that makes a bare run take this "
                                               "many wall seconds (a '10 s run' read as 10 s of wall time)")
    ap.add_argument("--runs", type=int, default=16, help="runs of each Dask campaign (default 16)")
    ap.add_argument("--repeat", type=int, default=5, help="serial repeats, median taken (default 5)")
    args = ap.parse_args()

    from ggncs_mb.assembly import build
    from ggncs_mb.results import MemoryRecorder
    from ggncs_mb.runner import run_to_results
    from ggncs_mb.scenario import load_scenario
    from ggncs_mb.simulation import Simulation

    print("loading the campaign runner", flush=True)
    from ggncs_mb.campaign.dask_runner import make_client, run_campaign
    from ggncs_mb.campaign.execute import run_one
    from ggncs_mb.campaign.sampling import base_scenario
    from ggncs_mb.campaign.schema import load_campaign
    from ggncs_mb.campaign.store import start_folder, write_record

    if "molniya_bus" not in args.scenario.read_text(encoding="utf-8"):
        ap.error("--scenario: the generated campaign disperses vehicles.molniya_bus; give a scenario with it")
    tmp = Path(tempfile.mkdtemp(prefix="ggncs_campaign_bench_"))
    scenario = load_scenario(args.scenario)
    duration = args.duration
    if args.wall is not None:  # calibrate: the run's wall time is close to linear in its duration
        for _ in range(2):
            scenario.simulation.duration_s = duration
            t0 = time.perf_counter()
            Simulation(build(scenario)).run(MemoryRecorder(), progress=False)
            duration *= args.wall / (time.perf_counter() - t0)
    scenario.simulation.duration_s = duration
    path = tmp / "benchmark.toml"
    path.write_text(campaign_text(args.scenario, max(args.runs, args.repeat), duration), encoding="utf-8")
    campaign = load_campaign(path)
    base = base_scenario(campaign)

    def bare() -> None:
        Simulation(build(scenario)).run(MemoryRecorder(), progress=False)

    def bare_h5() -> None:
        run_to_results(scenario, tmp / "bare")

    serial = tmp / "serial"
    start_folder(campaign, serial, resume=False)
    k = iter(range(10**9))

    def in_campaign() -> None:
        record = run_one(campaign, next(k) % campaign.campaign.runs, serial, base)
        if record["status"] != "ok":
            raise RuntimeError(f"run failed: {record['error']}")
        write_record(serial, record)

    bare()  # warm-up: imports, exudyn's first system, the mode files' caches
    in_campaign()
    times: dict[str, list[float]] = {"bare": [], "bare_h5": [], "campaign": []}
    for _ in range(args.repeat):
        for name, fn in (("bare", bare), ("campaign", in_campaign), ("bare_h5", bare_h5)):
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    t_bare, t_h5, t_camp = (statistics.median(times[n]) for n in ("bare", "bare_h5", "campaign"))
    print(f"scenario {args.scenario.name}, {duration:.4g} s a run, median of {args.repeat}:")
    print(f"  bare run (in memory)        {t_bare:8.3f} s")
    print(f"  bare run_to_results (HDF5)  {t_h5:8.3f} s")
    print(f"  campaign run_one + record   {t_camp:8.3f} s   overhead {100 * (t_camp / t_bare - 1):+6.2f} %")

    rates = {}
    for workers in (1, 2):
        folder = tmp / f"dask_{workers}"
        start_folder(campaign, folder, resume=False)
        with ExitStack() as stack:
            client = make_client(stack, workers=workers)
            client.run(lambda: __import__("ggncs_mb.assembly"))  # the workers' imports before the clock
            t0 = time.perf_counter()
            outcome = run_campaign(campaign, folder, list(range(args.runs)), client=client, progress=False)
            wall = time.perf_counter() - t0
        rates[workers] = args.runs / wall
        extra = (f"   per-run overhead beside bare {100 * (wall / args.runs / t_bare - 1):+6.2f} %"
                 if workers == 1 else "")
        print(f"  Dask, {workers} worker{'s' if workers > 1 else ' '}  {args.runs} runs in {wall:7.2f} s: "
              f"{rates[workers]:6.3f} runs/s ({outcome.failed} failed){extra}")
    print(f"  parallel efficiency on 2 workers: {100 * rates[2] / (2 * rates[1]):5.1f} %")


if __name__ == "__main__":
    main()
