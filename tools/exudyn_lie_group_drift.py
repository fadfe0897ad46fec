"""Show the drift of exudyn's fixed-step explicit Lie-group integration on a slow gravity-gradient pitch.

A 1000 kg hub with a 50 kg panel 3.5 m out (node build: the panel shares the hub's node, which is
off the system's centre of mass), inertially at rest in a circular 7000 km orbit. The gravity
gradient across the parts turns it slowly, to about 6e-5 rad/s after 300 s. The script prints the
relative difference of that pitch rate from DOPRI5 at 1e-12, which agrees with the scipy-integrated
pitch equation to 1e-6 (tests/test_multibody.py), for RK4 at 20 and 10 ms:

- on the rotation-vector node the explicit solvers use (Lie-group integration): measured 7.4e-5 and
  2.0e-4 while exudyn's frame was I, growing with the number of steps rather than shrinking with
  the step;
- on a Tait-Bryan node (NodeType.RotationRxyz, no Lie group): 1.5e-8 at both steps.

Cause: exudyn's Lie-group composition loses rotation increments while a node's attitude is near
the identity (it takes the composed angle from the quaternion's scalar part alone;
ggncs_mb/bodies/rigid.py), and this body starts at the identity and turns slowly. The build now
turns exudyn's frame so that the node starts 2 rad from the identity: measured -4.7e-11 (20 ms)
and -4.0e-11 (10 ms) on the rotation-vector node, and the Tait-Bryan node (left at exudyn's frame
I) -4.8e-11 against the DOPRI5 reference, which the loss had put 1.5e-8 off.

Run: PYTHONPATH=. python tools/exudyn_lie_group_drift.py
"""

from __future__ import annotations

import exudyn as exu

import ggncs_mb.assembly as assembly
from ggncs_mb.results import MemoryRecorder
from ggncs_mb.scenario import scenario_from_dict
from ggncs_mb.simulation import Simulation

PANEL = {"name": "panel", "type": "rigid", "mass_kg": 50.0, "inertia_kg_m2": [4.1667, 70.833, 66.667],
         "center_of_mass_A_m": [2.0, 0, 0], "joint": {"type": "fixed", "position_G_m": [1.5, 0, 0]}}


def pitch_rate(simulation: dict) -> float:
    """The pitch rate (rad/s) after 300 s with the given [simulation] settings."""
    data = {"scenario": {"name": "lie-group drift"}, "epoch_utc": "2020-01-01T00:00:00",
            "environment": {"gravity": {"model": "point_mass"}, "solar_radiation": {"shadow": "none"}},
            "vehicles": {"v": {"body": {"mass_kg": 1000.0, "inertia_kg_m2": [800.0, 900.0, 1000.0]},
                               "appendages": [PANEL]}},
            "spacecraft": [{"name": "sc", "vehicle": "v", "orbit": {"type": "kepler", "semi_major_axis_km": 7000.0,
                                                                     "eccentricity": 0.0, "inclination_deg": 0.0}}],
            "simulation": {"duration_s": 300.0, "output_step_s": 300.0, **simulation}, "outputs": {"plots": []}}
    recorder = MemoryRecorder()
    Simulation(assembly.build(scenario_from_dict(data))).run(recorder, progress=False)
    return float(recorder["sc/omega_B"][-1, 2])


def main() -> None:
    reference = pitch_rate({"solver": "dopri5", "relative_tolerance": 1e-12, "absolute_tolerance": 1e-12})
    print(f"DOPRI5 1e-12: pitch rate {reference:.6e} rad/s after 300 s")
    node_type = assembly.rigid_body_node_type
    for label, chosen in (("rotation vector, Lie group", node_type),
                          ("Tait-Bryan angles", lambda solver: exu.NodeType.RotationRxyz)):
        assembly.rigid_body_node_type = chosen
        for step in (0.02, 0.01):
            rate = pitch_rate({"solver": "rk44", "step_s": step})
            print(f"RK4 {step * 1e3:4.0f} ms, {label:27s}: relative difference {rate / reference - 1:.2e}")
    assembly.rigid_body_node_type = node_type


if __name__ == "__main__":
    main()
