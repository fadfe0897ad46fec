"""Grid accelerations of a flexible appendage against the independent G-frame reference.

Reference: validation/gframe.py (scipy DOP853 at 1e-12) gives the state's time derivative, whose
modal part times the grid's translational mode shapes is the grid's elastic acceleration in A. The
exudyn build matches that reference's histories to 1e-6 of their range; accelerations carry the
same error, taken here as 1e-5 of their range (the highest mode, 7.4 Hz, weighs most in them;
measured 6e-7).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ggncs_mb.scenario import load_scenario
from tests.helpers import run_in_memory
from validation import gframe
from validation.compare import reference_spacecraft

ROOT = Path(__file__).resolve().parents[1]


def test_tip_grid_acceleration_agrees_with_the_reference():
    scenario = load_scenario(ROOT / "scenarios" / "flexible_satellite.toml")
    scenario.simulation.duration_s = 3.0
    from ggncs_mb.scenario.instantiate import load_appendage_modes

    wing = scenario.vehicles["flexsat"].appendages[0]
    tip = int(load_appendage_modes(wing, scenario.base_dir).grid_ids[-1])
    wing.output_grids = [tip]
    built, rec = run_in_memory(scenario)
    modeset = built.spacecraft[0].build.flexible_appendages()[0].modeset
    shapes = modeset.shapes[:, list(modeset.grid_ids).index(tip), :3]
    model = gframe.GFrameModel(reference_spacecraft(scenario))
    result = model.simulate(model.initial_state(), 3.0, t_eval=rec.t)
    reference = []
    for t, x in zip(rec.t, result.x, strict=True):
        rates = np.array(x, dtype=float)
        rates[model.nq:model.nx] = model.accelerations(t, x)
        reference.append(model.unpack(rates).eta_dot[wing.name] @ shapes)
    reference = np.array(reference)
    ours = rec[f"flexsat/grid_{wing.name}_{tip}_a_A"]
    after = rec.t > 1.02  # the torque steps on at 1 s: both jump there, sampled a step apart
    assert np.ptp(reference[after], axis=0).max() > 1e-4  # the tip does accelerate
    error = np.max(np.abs(ours[after] - reference[after])) / np.ptp(reference[after], axis=0).max()
    assert error < 1e-5, error
