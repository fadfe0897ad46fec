"""A flexible appendage with ``mode_count = 1``: exudyn gives a one-coordinate node's coordinates as
a float, not an array, and the outputs (energies, momentum, grid outputs) crashed on it: in
ggncs_mb/flexible/energy.kinetic_energy_parts (node build, a matmul of shape (K,) with (1, 3))
and in ggncs_mb/builds/joints.py (joints build, an einsum). Both now read modal nodes through
``ggncs_mb.outputs.appendages.modal_coordinates``.

References: conservation of energy and angular momentum (torque-free, undamped), and the
independent G-frame formulation (validation/gframe.py, scipy DOP853 at 1e-12) for the hub rate and
modal histories, with the issue's 1e-6 of their ranges.
"""

from __future__ import annotations

import copy

import numpy as np

from ggncs_mb.scenario import scenario_from_dict
from tests.helpers import run_in_memory, scenario_dict
from tests.test_gyrostat import HUB, WING


def one_mode_wing(attitude: dict, loads: list, duration: float):
    wing = copy.deepcopy(WING)
    wing["mode_count"] = 1
    wing["output_grids"] = [104]
    return scenario_from_dict(scenario_dict(
        environment={"gravity": {"model": "none"}, "solar_radiation": {"shadow": "none"}},
        vehicles={"v": {"body": HUB, "appendages": [wing]}},
        spacecraft=[{"name": "sc", "vehicle": "v", "attitude": attitude, "loads": loads,
                     "orbit": {"type": "cartesian", "position_km": [7000.0, 0, 0], "velocity_km_s": [0, 0, 0]}}],
        simulation={"duration_s": duration, "solver": "rk44", "step_s": 1e-3, "output_step_s": 0.1}))


def test_a_tumbling_spacecraft_with_a_one_mode_wing_keeps_its_energy_and_momentum():
    """Torque-free and undamped: kinetic + elastic energy and the angular momentum in I hold. RK4 at
    1 ms on a 0.25 Hz mode and 0.5 deg/s: truncation error ~(omega h)^4, far below the bounds of
    1e-10 (measured 1.5e-14 and 5e-13)."""
    _, rec = run_in_memory(one_mode_wing({"omega_B_deg_s": [0.5, -0.5, 0.3]}, [], 5.0))
    eta = rec["sc/modal_wing"]
    assert eta.shape == (len(rec.t), 1) and np.ptp(eta) > 1e-4  # the mode moves
    assert rec["sc/grid_wing_104_u_A"].shape == (len(rec.t), 3)
    energy = rec["sc/kinetic_energy"][:, 0] + rec["sc/elastic_energy"][:, 0]
    assert np.ptp(energy) < 1e-10 * energy[0]
    momentum = rec["sc/angular_momentum_I"]
    assert np.max(np.linalg.norm(momentum - momentum[0], axis=1)) < 1e-10 * np.linalg.norm(momentum[0])


def test_validate_compares_a_one_mode_wing_with_the_reference():
    """`ggncs validate`'s rows for the system mass matrix (1e-9), frequencies (1e-6) and the hub
    rate and modal histories (1e-6 of their ranges) against the G-frame reference, after a 1 N m
    step torque from 0.5 to 2 s. (Its exudyn energy-balance row is left out here: it fails the same
    way with two modes and before this fix, 2.8e-2, a matter of its own.)"""
    from validation.compare import compare

    loads = [{"type": "step_torque", "torque_G_N_m": [0.3, 0.0, 1.0], "start_s": 0.5, "end_s": 2.0}]
    rows = {r.name: r for r in compare(one_mode_wing({}, loads, 5.0))[0]}
    for name in ("system mass matrix at rest", "coupled eigenfrequencies", "central body angular rate history",
                 "modal coordinate histories"):
        assert rows[name].passed, rows[name]


def test_a_one_mode_wing_on_a_free_hinge_follows_the_reference():
    """The joints build (the wing a body of its own on a revolute joint, generalized-alpha at 1 ms;
    ggncs_mb/builds/joints.py, which crashed on the one-coordinate node too) against the G-frame
    reference for 5 s of tumbling: hub rate and joint angle within the issue's 1e-6 of their ranges
    (measured 1.4e-7 and 1.1e-7), modal coordinates within generalized-alpha's second-order error
    (measured 7.7e-5; bound 4e-4, tests/test_jointed.py's)."""
    from tests.test_jointed import errors_against_reference, free_floating, wing

    appendage = wing()
    appendage["mode_count"] = 1
    appendage["output_grids"] = [104]
    errors, rec = errors_against_reference(free_floating([appendage], 0.001, duration=5.0), "wing")
    assert rec["sc/modal_wing"].shape == (len(rec.t), 1)
    assert rec["sc/grid_wing_104_u_A"].shape == (len(rec.t), 3)
    assert errors["hub rate"] < 1e-6 and errors["joint angle"] < 1e-6, errors
    assert errors["modes"] < 4e-4, errors
