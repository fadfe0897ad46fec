"""Speed and conservation on the Basilisk hinged-panel case, beside Basilisk itself where it is installed.

scenarios/hinged_panels.toml: a 1000 kg hub, two 50 kg panels on 100 N m/rad hinges along body z,
7000 km circular orbit, 1 N m about z from 1 s, 600 s. Prints, for RK4 steps of 10 and 50 ms:
simulated seconds per wall second of the torque run (output every 1 s, and once at the end; the
fastest of three runs, for Basilisk too), and
of a torque-free run with the panels started at 5 deg and the hub at (0.01, -0.01, 0.005) rad/s,
the relative change over 600 s of the angular momentum about the centre of mass and of the
rotational energy (kinetic about the centre of mass plus the hinge springs).

Basilisk (PyPI ``bsk``) needs numpy 2 and pyNastran numpy 1, so it lives in an environment of its
own: give its interpreter with ``--basilisk-python`` (or BASILISK_PYTHON). The same cases then run
there (benchmarks/basilisk_hinged.py, RK4, its loggers every 1 s), and the benchmark prints the
ratio of speeds and the largest difference of the hub rate and hinge angles between the two tools.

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
             omega0: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> dict:
    scenario = load_scenario(ROOT / "scenarios" / "hinged_panels.toml")
    scenario.simulation = SimulationSection(**{**scenario.simulation.model_dump(), "step_s": step,
                                               "output_step_s": output})
    for appendage in scenario.vehicles["hub"].appendages:
        appendage.joint.angle_deg = theta0_deg
    instance = scenario.spacecraft[0]
    instance.attitude.omega_B_deg_s = np.degrees(omega0).tolist()
    if not torque:
        instance.loads = []
    wall = float("inf")
    for _ in range(REPEATS):  # the fastest of a few runs: the others measured the machine's other work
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
                 omega0: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> dict:
    command = [python, str(HERE / "basilisk_hinged.py"), "--dt", str(dt), "--duration", "600",
               "--theta0-deg", str(theta0_deg), "--omega0", *map(str, omega0)] + ([] if torque else ["--torque-free"])
    runs = [json.loads(subprocess.run(command, capture_output=True, text=True, check=True).stdout.strip()
                       .splitlines()[-1]) for _ in range(REPEATS)]
    return max(runs, key=lambda run: run["sim_per_wall"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--basilisk-python", default=os.environ.get("BASILISK_PYTHON"))
    args = parser.parse_args()
    print(f"{'tool':10s} {'RK4 step':>8s} {'output':>7s} {'sim s / wall s':>15s} "
          f"{'dH/H (free)':>12s} {'dE/E (free)':>12s}")
    for step in (0.01, 0.05):
        torque_run = run_ours(step, 1.0, True)
        quiet = run_ours(step, 600.0, True)
        free = run_ours(step, 1.0, False, theta0_deg=5.0, omega0=OMEGA0)
        print(f"{'ggncs-mb':10s} {step:8.3g} {'1 s':>7s} {torque_run['sim_per_wall']:15.1f} "
              f"{free['dH']:12.2e} {free['dE']:12.2e}")
        print(f"{'ggncs-mb':10s} {step:8.3g} {'end':>7s} {quiet['sim_per_wall']:15.1f}")
        if not args.basilisk_python:
            continue
        bsk = run_basilisk(args.basilisk_python, step, True)
        bsk_free = run_basilisk(args.basilisk_python, step, False, theta0_deg=5.0, omega0=OMEGA0)
        print(f"{'Basilisk':10s} {step:8.3g} {'1 s':>7s} {bsk['sim_per_wall']:15.1f} "
              f"{bsk_free['dH_rel_end']:12.2e} {abs(bsk_free['dErot_rel_end']):12.2e}")
        rec = torque_run["rec"]
        d_omega = np.max(np.abs(rec["sc/omega_B"] - np.asarray(bsk["omega_BN_B"])))
        d_theta = max(np.max(np.abs(rec[f"sc/joint_angle_panel_{k}"][:, 0] - np.asarray(bsk[f"theta{k}"])))
                      for k in (1, 2))
        print(f"{'':10s} speed ratio ggncs-mb / Basilisk {torque_run['sim_per_wall'] / bsk['sim_per_wall']:.2f}; "
              f"largest difference: hub rate {d_omega:.2e} rad/s, hinge angle {d_theta:.2e} rad")
    if not args.basilisk_python:
        print("(Basilisk not run: give --basilisk-python or BASILISK_PYTHON)", file=sys.stderr)


if __name__ == "__main__":
    main()
