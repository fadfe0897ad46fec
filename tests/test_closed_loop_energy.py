"""The energy balance of a closed-loop run: every load that acts is in ``power_external``.

Reference: conservation of energy. For the central body with flexible appendages, d(T + V)/dt =
P_external + P_damping, so Delta(T + V) over the run equals the work W of the external loads and of
the modal damping. Before issue 10, ``power_external`` left out the avionics' actuator torque: on
``scenarios/flexible_slew.toml`` Delta E was 0.864 J against W = -3e-4 J.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
from scipy.integrate import simpson

from ggncs_mb.scenario import scenario_from_dict
from tests.helpers import run_in_memory

ROOT = Path(__file__).resolve().parents[1]


def test_energy_balance_of_the_flexible_slew_in_closed_loop():
    """scenarios/flexible_slew.toml (hub, two 9-mode flexible arrays, PD law at 10 Hz on a torquer),
    its slew started at 1 s and the run cut to 15 s; outputs every 10 ms.

    The actuator torque is held over each 0.1 s GNC period, so the power jumps at the updates: W is
    integrated period by period (Simpson's rule on the 11 samples of a period, where the power is
    smooth), with the power at a period's end taken with the torque of that period (the sample
    there already shows the next one: P- = P+ - (tau_next - tau) . omega_B). Simpson's error on
    10 ms samples of a power whose fastest part is the arrays' 7.4 Hz mode is (omega h)^4 / 180 =
    1.2e-7 of that part's (small) share; DOPRI5 at rtol 1e-10 adds its own ~1e-10: measured
    agreement 2.5e-10 of the work. Integrated across the jumps at once (plain Simpson), the
    balance would be off by 7e-4, which is why the test does not."""
    data = tomllib.loads((ROOT / "scenarios" / "flexible_slew.toml").read_text())
    for appendage in data["vehicles"]["flexsat"]["appendages"]:
        appendage["modes_file"] = str(ROOT / "fem_modes" / "solar_array.modeset.h5")
    data["simulation"].update(duration_s=15.0, output_step_s=0.01)
    data["spacecraft"][0]["gnc"]["events"][0]["at_s"] = 1.0
    scenario = scenario_from_dict(data)
    gnc_period = 1.0 / scenario.spacecraft[0].gnc.rate_hz
    _, rec = run_in_memory(scenario)
    t = rec.t
    energy = rec["flexsat/kinetic_energy"][:, 0] + rec["flexsat/elastic_energy"][:, 0]
    power = rec["flexsat/power_external"][:, 0] + rec["flexsat/power_damping"][:, 0]
    torque_B, omega_B = rec["flexsat/torque_actuators_B"], rec["flexsat/omega_B"]
    per_period = round(gnc_period / scenario.simulation.output_step_s)
    assert per_period == 10 and (len(t) - 1) % per_period == 0
    work = _work_per_hold_period(t, power, torque_B, omega_B, per_period)
    scale = max(abs(work), float(np.max(np.abs(energy - energy[0]))))
    assert abs((energy[-1] - energy[0]) - work) / scale <= 1e-6, (energy[-1] - energy[0], work)
    assert abs(work) > 0.5  # J: the slew did work (a run with no motion would pass trivially)


def _work_per_hold_period(t, power, torque_B, omega_B, per_period):
    """W from samples of a power whose actuator torque is held over ``per_period`` samples (see the
    test above): Simpson per period, the last sample of a period taken with that period's torque."""
    work = 0.0
    for k in range(0, len(t) - 1, per_period):
        end = k + per_period
        p = power[k:end + 1].copy()
        p[-1] -= float((torque_B[end] - torque_B[k]) @ omega_B[end])
        work += simpson(p, x=t[k:end + 1])
    return work


def test_energy_balance_of_a_wheeled_spacecraft_slewing_on_a_torquer():
    """The kinematic-tree build: a rigid hub with four free-spinning wheels (a pyramid at 400-1000
    rpm) slewing 20 deg on a torquer at 10 Hz in free space. d(T + V_joints)/dt = P_external +
    P_joints; measured agreement 5e-12 of the work, bound 1e-6 as above (RK44 at 10 ms holds the
    tree's energy to ~1e-12 without loads). Before the fix P_external was zero here."""
    from tests.test_closed_loop import HUB, IDEAL_SENSORS, PYRAMID, free_flyer, slew_gnc

    vehicle = {"body": HUB, "wheels": PYRAMID, "sensors": IDEAL_SENSORS,
               "actuators": [{"type": "torquer", "name": "tq", "rate_hz": 10.0}]}
    _, rec = run_in_memory(scenario_from_dict(free_flyer(vehicle, slew_gnc(), duration=20.0, step=0.01,
                                                         output=0.01)))
    t = rec.t
    energy = rec["sc/kinetic_energy"][:, 0] + rec["sc/joint_spring_energy"][:, 0]
    power = rec["sc/power_external"][:, 0] + rec["sc/power_joints"][:, 0]
    work = _work_per_hold_period(t, power, rec["sc/torque_actuators_B"], rec["sc/omega_B"], 10)
    scale = max(abs(work), float(np.max(np.abs(energy - energy[0]))))
    assert abs((energy[-1] - energy[0]) - work) / scale <= 1e-6, (energy[-1] - energy[0], work)
    assert scale > 0.1  # J: the slew did work (0.32 J of kinetic energy at its peak)
