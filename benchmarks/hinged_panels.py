"""Speed and conservation on the Basilisk hinged-panel case, beside Basilisk itself where it is installed.

scenarios/hinged_panels.toml: a 1000 kg hub, two 50 kg panels on 100 N m/rad hinges along body z,
7000 km circular orbit, 1 N m about z from 1 s, 600 s. For several integrator settings of each
tool it prints the simulated seconds per wall second of the torque run (outputs every 1 s; the
fastest of three runs), and, from a torque-free run with the panels started at 5 deg and the hub at
(0.01, -0.01, 0.005) rad/s, the relative change over 600 s of the angular momentum about the centre
of mass and of the rotational energy (kinetic about the centre of mass plus the hinge springs).

Then two comparisons: at the same RK4 step (the issue's Basilisk set-up: ``spacecraft`` with two
``hingedRigidBodyStateEffector``s, RK4), and at equal or better conservation: for each Basilisk
setting, the fastest ggncs-mb setting whose momentum and energy changes are no larger, and the ratio
of speeds. Basilisk's adaptive RKF78 is listed too, as the strongest integrator it offers.

Basilisk (PyPI ``bsk``) needs numpy 2 and pyNastran numpy 1, so it lives in an environment of its
own: give its interpreter with ``--basilisk-python`` (or BASILISK_PYTHON). The same cases then run
there (benchmarks/basilisk_hinged.py, its loggers every 1 s), and the benchmark also prints the
largest difference of the hub rate and hinge angles between the two tools at RK4 10 ms.

Run: python benchmarks/hinged_panels.py [--basilisk-python /path/to/bsk-venv/bin/python]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from ggncs_mb.assembly import build
from ggncs_mb.results import MemoryRecorder
from ggncs_mb.scenario import load_scenario
from ggncs_mb.scenario.schema import SimulationSection
from ggncs_mb.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]
HERE = Path(__file__).resolve().parent
REPEATS = 3  # each tool's fastest of three runs is compared


OMEGA0 = (0.01, -0.01, 0.005)  # rad/s, the torque-free runs' initial body rate


def run_ours(step: float, output: float, torque: bool, theta0_deg: float = 0.0,
             omega0: tuple[float, float, float] = (0.0, 0.0, 0.0), solver: str = "rk44",
             repeats: int = REPEATS) -> dict:
    scenario = load_scenario(ROOT / "scenarios" / "hinged_panels.toml")
    scenario.simulation = SimulationSection(**{**scenario.simulation.model_dump(), "step_s": step,
                                               "output_step_s": output, "solver": solver})
    for appendage in scenario.vehicles["hub"].appendages:
        appendage.joint.angle_deg = theta0_deg
    instance = scenario.spacecraft[0]
    instance.attitude.omega_B_deg_s = np.degrees(omega0).tolist()
    if not torque:
        instance.loads = []
    wall = float("inf")
    for _ in range(repeats):  # the fastest of a few runs: the others measured the machine's other work
        built = build(scenario)
        rec = MemoryRecorder()
        start = time.perf_counter()
        Simulation(built).run(rec, progress=False)
        wall = min(wall, time.perf_counter() - start)
    h = rec["sc/angular_momentum_I"]
    energy = rec["sc/kinetic_energy_about_com"][:, 0] + rec["sc/joint_spring_energy"][:, 0]
    return {"wall_s": wall, "sim_per_wall": scenario.simulation.duration_s / wall, "rec": rec,
            "dH": float(np.linalg.norm(h[-1] - h[0]) / np.linalg.norm(h[0])) if np.any(h[0]) else np.nan,
            "dE": float(abs(energy[-1] - energy[0]) / energy[0]) if energy[0] > 0 else np.nan}


def run_basilisk(python: str, dt: float, torque: bool, theta0_deg: float = 0.0,
                 omega0: tuple[float, float, float] = (0.0, 0.0, 0.0), integrator: str = "rk4",
                 tolerance: float = 1e-10, repeats: int = REPEATS) -> dict:
    command = [python, str(HERE / "basilisk_hinged.py"), "--dt", str(dt), "--duration", "600",
               "--theta0-deg", str(theta0_deg), "--omega0", *map(str, omega0), "--integrator", integrator,
               "--tolerance", str(tolerance)] + ([] if torque else ["--torque-free"])
    runs = [json.loads(subprocess.run(command, capture_output=True, text=True, check=True).stdout.strip()
                       .splitlines()[-1]) for _ in range(repeats)]
    return max(runs, key=lambda run: run["sim_per_wall"])


# (label, solver, step s): exudyn's fixed-step RK4 and RK67 (RK67: 7 stages per step, 6th order)
OURS = [("RK4 10 ms", "rk44", 0.01), ("RK4 50 ms", "rk44", 0.05), ("RK67 40 ms", "rk67", 0.04),
        ("RK67 50 ms", "rk67", 0.05), ("RK67 80 ms", "rk67", 0.08), ("RK67 100 ms", "rk67", 0.1),
        ("RK67 150 ms", "rk67", 0.15)]
# (label, integrator, task step s, tolerance)
BASILISK = [("RK4 10 ms", "rk4", 0.01, 0.0), ("RK4 50 ms", "rk4", 0.05, 0.0),
            ("RKF78 1e-10, 0.1 s", "rkf78", 0.1, 1e-10), ("RKF78 1e-12, 1 s", "rkf78", 1.0, 1e-12)]


def _row(tool: str, label: str, speed: float, dH: float, dE: float) -> str:
    return f"{tool:10s} {label:20s} {speed:15.1f} {dH:12.2e} {dE:12.2e}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--basilisk-python", default=os.environ.get("BASILISK_PYTHON"))
    args = parser.parse_args()
    print(f"{'tool':10s} {'integrator':20s} {'sim s / wall s':>15s} {'dH/H (free)':>12s} {'dE/E (free)':>12s}")
    ours = {}
    for label, solver, step in OURS:
        torque_run = run_ours(step, 1.0, True, solver=solver)
        free = run_ours(step, 1.0, False, theta0_deg=5.0, omega0=OMEGA0, solver=solver, repeats=1)
        ours[label] = (torque_run, free)
        print(_row("ggncs-mb", label, torque_run["sim_per_wall"], free["dH"], free["dE"]))
    quiet = run_ours(0.01, 600.0, True)
    print(f"{'ggncs-mb':10s} {'RK4 10 ms, no output':20s} {quiet['sim_per_wall']:15.1f}")
    if not args.basilisk_python:
        print("(Basilisk not run: give --basilisk-python or BASILISK_PYTHON)", file=sys.stderr)
        return
    theirs = {}
    for label, integrator, dt, tolerance in BASILISK:
        run = run_basilisk(args.basilisk_python, dt, True, integrator=integrator, tolerance=tolerance)
        free = run_basilisk(args.basilisk_python, dt, False, 5.0, OMEGA0, integrator, tolerance, repeats=1)
        theirs[label] = (run, free)
        print(_row("Basilisk", label, run["sim_per_wall"], free["dH_rel_end"], abs(free["dErot_rel_end"])))

    print("\nsame RK4 step:")
    for label in ("RK4 10 ms", "RK4 50 ms"):
        ratio = ours[label][0]["sim_per_wall"] / theirs[label][0]["sim_per_wall"]
        print(f"  {label}: ggncs-mb / Basilisk = {ratio:.2f}")
    rec, bsk = ours["RK4 10 ms"][0]["rec"], theirs["RK4 10 ms"][0]
    d_omega = np.max(np.abs(rec["sc/omega_B"] - np.asarray(bsk["omega_BN_B"])))
    d_theta = max(np.max(np.abs(rec[f"sc/joint_angle_panel_{k}"][:, 0] - np.asarray(bsk[f"theta{k}"]))) for k in (1, 2))
    print(f"  RK4 10 ms, largest difference between the tools: hub rate {d_omega:.2e} rad/s, hinge angle "
          f"{d_theta:.2e} rad")
    print("equal or better conservation (the fastest ggncs-mb setting with dH and dE no larger):")
    for label, (run, free) in theirs.items():
        good = [(name, torque_run) for name, (torque_run, mine) in ours.items()
                if mine["dH"] <= free["dH_rel_end"] and mine["dE"] <= abs(free["dErot_rel_end"])]
        if not good:
            print(f"  Basilisk {label}: no ggncs-mb setting listed is as conservative")
            continue
        name, best = max(good, key=lambda item: item[1]["sim_per_wall"])
        print(f"  Basilisk {label}: ggncs-mb {name}, ggncs-mb / Basilisk = "
              f"{best['sim_per_wall'] / run['sim_per_wall']:.2f}")


if __name__ == "__main__":
    main()
