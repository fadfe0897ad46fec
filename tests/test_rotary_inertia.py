"""The grids' rotary inertia in exudyn's translational FFRF body (issue 10 item 2).

References, none computed by the code under test:
- the seed wing's mode set (fem_modes/solar_array.modeset.h5), whose frequencies and generalized
  masses come from the finite-element eigen-solve of fem_modes/solar_array.py with the grids' 3x3
  rotary inertia in the lumped mass matrix (ModeSet.mass_matrix_6n is that matrix);
- NASTRAN's own eigenvalues (OP2 LAMA/eigns of the beam_modes and satk_bar runs in tests/data/nastran, the torsion
  mode of beam_modes is all rotation: CBEAM torsional inertia and no translational mass);
- the G-frame reference (validation/gframe.py), which holds the grids' rotations in its own terms
  (rotation rate Phi_R eta_dot, 3x3 inertia, the linear field of the rotation), not offset points.

Tolerances: 1e-6 relative on frequencies, as the issue asks; the algebra itself holds to round-off
(1e-12 of the largest entry) and is checked there.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import exudyn as exu
import numpy as np
import pytest

from ggncs_mb.bodies.appendages import add_flexible_appendage, field_force_weights
from ggncs_mb.flexible import point_masses as pm_module
from ggncs_mb.flexible.energy import ModalInvariants
from ggncs_mb.flexible.modeset import ModeSet
from ggncs_mb.flexible.point_masses import point_masses
from ggncs_mb.scenario import load_scenario
from tests.helpers import run_in_memory

ROOT = Path(__file__).resolve().parents[1]
WING = ROOT / "fem_modes" / "solar_array.modeset.h5"
SEED = ROOT / "scenarios" / "flexible_satellite.toml"
NASTRAN = ROOT / "tests" / "data" / "nastran"


def rigid_body_mass(masses: np.ndarray, positions: np.ndarray, inertias: np.ndarray | None = None) -> np.ndarray:
    """6x6 mass matrix of the rigid motion (translation, rotation about the origin) of lumped grids."""
    M = np.zeros((6, 6))
    for k, (m, x) in enumerate(zip(masses, positions, strict=True)):
        X = np.array([[0.0, -x[2], x[1]], [x[2], 0.0, -x[0]], [-x[1], x[0], 0.0]])
        D = np.hstack([np.eye(3), -X])  # velocity of the grid: v - x x omega
        M += m * D.T @ D
        if inertias is not None:
            M[3:, 3:] += inertias[k]
    return M


def test_offset_points_hold_the_grids_rotary_inertia(monkeypatch):
    """The seed wing's points: Phi^T M Phi equals the FE model's generalized masses (it was 8.4 % short
    on mode 9 without the rotary inertia), the rigid-body mass matrix equals the lumped 6N model's,
    and the sums the field-force weights reproduce (mass, first moment, sum m Psi) are the grids'."""
    ms = ModeSet.load(WING)
    pts = point_masses(ms)
    mu = ms.generalized_masses
    assert pts.n_grids == ms.n_grids and np.array_equal(pts.positions_A[:ms.n_grids], ms.positions_A)
    assert np.max(np.abs(pts.modal_mass() - np.diag(mu))) < 1e-12 * mu.max()
    old = point_masses(ms, "left_out").modal_mass()
    assert np.max(np.abs(np.diag(old) - mu) / mu) > 0.08  # the term that was lost
    # the 6N lumped mass matrix of the FE model, for a rigid motion of all grids
    rigid = rigid_body_mass(ms.grid_masses, ms.positions_A, ms.grid_inertias)
    rigid_points = rigid_body_mass(pts.masses, pts.positions_A)
    assert np.max(np.abs(rigid_points - rigid)) < 1e-12 * np.abs(rigid).max()
    # the 6N lumped matrix again, for the coupling of rigid motion and modes (Phi^T M D)
    M6 = ms.mass_matrix_6n()
    phi = ms.shapes.reshape(ms.n_modes, -1)
    D6 = np.zeros((6 * ms.n_grids, 6))
    for k, x in enumerate(ms.positions_A):
        D6[6 * k:6 * k + 3, :3] = np.eye(3)
        D6[6 * k:6 * k + 3, 3:] = -np.array([[0.0, -x[2], x[1]], [x[2], 0.0, -x[0]], [-x[1], x[0], 0.0]])
        D6[6 * k + 3:6 * k + 6, 3:] = np.eye(3)
    D3 = np.zeros((3 * pts.n_points, 6))
    for k, x in enumerate(pts.positions_A):
        D3[3 * k:3 * k + 3, :3] = np.eye(3)
        D3[3 * k:3 * k + 3, 3:] = -np.array([[0.0, -x[2], x[1]], [x[2], 0.0, -x[0]], [-x[1], x[0], 0.0]])
    coupling = phi @ M6 @ D6
    coupling_points = pts.shapes_A.reshape(ms.n_modes, -1) @ (np.repeat(pts.masses, 3)[:, None] * D3)
    assert np.max(np.abs(coupling_points - coupling)) < 1e-12 * np.abs(coupling).max()
    # the field-force weights are computed on the grids alone: their targets are unchanged
    assert pts.masses.sum() == pytest.approx(ms.total_mass, rel=1e-14)
    np.testing.assert_allclose(pts.masses @ pts.positions_A, ms.grid_masses @ ms.positions_A, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("p,ipa->ia", pts.masses, pts.shapes_A),
                               np.einsum("n,ina->ia", ms.grid_masses, ms.shapes[:, :, :3]), rtol=0, atol=1e-12)
    grids, weights = field_force_weights(ms.grid_masses, ms.positions_A, ms.shapes[:, :, :3])
    np.testing.assert_allclose(np.einsum("n,ina->ia", weights, ms.shapes[:, grids, :3]),
                               np.einsum("p,ipa->ia", pts.masses, pts.shapes_A) / ms.total_mass, atol=1e-11)
    # the offset d only shares the mass between a grid and its points: the FFRF invariants do not move
    base = ModalInvariants.of(pts.masses, pts.positions_A, pts.shapes_A)
    monkeypatch.setattr(pm_module, "OFFSET_MASS_SHARE", 0.05)
    other = point_masses(ms)
    assert other.masses.min() > 0 and not np.allclose(other.positions_A, pts.positions_A)
    moved = ModalInvariants.of(other.masses, other.positions_A, other.shapes_A)
    for name in ("mass", "s0", "s1", "q0", "a", "b", "c", "d", "g"):
        a, b = np.asarray(getattr(base, name)), np.asarray(getattr(moved, name))
        assert np.max(np.abs(a - b)) <= 1e-10 * max(np.abs(a).max(), 1e-300), name


def assert_last_sample_follows_the_reference(rec, model, x) -> None:
    """The run's last energies (1e-7) and system inertia (1e-9 of its largest entry) against the G-frame
    reference's at its state ``x``: the outputs come from the FFRF points' invariants, the reference's
    from its own grid masses, inertias and first moments."""
    energies = model.energies(x)
    for ours, theirs in (("kinetic_energy", "kinetic"), ("kinetic_energy_elastic", "kinetic_elastic"),
                         ("elastic_energy", "elastic")):
        assert rec[f"flexsat/{ours}"][-1, 0] == pytest.approx(energies[theirs], rel=1e-7), ours
    inertia = model.mass_properties(x)["inertia_G"]
    six = inertia[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]
    assert np.max(np.abs(rec["flexsat/system_inertia_G"][-1] - six)) < 1e-9 * np.abs(six).max()


def clamped_frequencies(modeset: ModeSet, rotary_inertia: str = "offset_points") -> np.ndarray:
    """exudyn's frequencies (Hz) of an FFRF body built from ``modeset`` on a rigid node held fixed."""
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    from exudyn.utilities import RigidBodyInertia

    hub = mbs.CreateRigidBody(inertia=RigidBodyInertia(mass=100.0, inertiaTensor=np.eye(3) * 10.0),
                              nodeType=exu.NodeType.RotationRotationVector, referencePosition=[0.0, 0.0, 0.0],
                              gravity=[0.0, 0.0, 0.0], create2D=False, returnDict=True)
    app = add_flexible_appendage(mbs, int(hub["nodeNumber"]), "app", modeset, np.array([0.2, 0.5, -0.1]),
                                 np.eye(3), exu.NodeType.RotationRotationVector, rotary_inertia=rotary_inertia)
    mbs.Assemble()
    start = int(mbs.GetNodeODE2Index(app.modal_node))
    held = [k for k in range(int(mbs.systemData.ODE2Size())) if not start <= k < start + modeset.n_modes]
    values = np.asarray(mbs.ComputeODE2Eigenvalues(constrainedCoordinates=held, useAbsoluteValues=True)[0])
    return np.sort(np.sqrt(values) / (2 * np.pi))


def test_seed_wing_clamped_in_exudyn_has_the_mode_set_s_frequencies():
    """The FFRF body on a held node vibrates at the FE model's own frequencies to 1e-6; the former
    translational-only body (kept as rotary_inertia="left_out") ran 4.5 % stiff on mode 9."""
    ms = ModeSet.load(WING)
    f = clamped_frequencies(ms)
    assert np.max(np.abs(f / ms.frequencies_hz - 1.0)) < 1e-6
    f_old = clamped_frequencies(ms, "left_out")
    assert f_old[-1] / ms.frequencies_hz[-1] - 1.0 == pytest.approx(0.0449, abs=5e-4)


@pytest.mark.parametrize("case", ["beam_modes", "satk_bar"])
def test_nastran_beam_in_exudyn_has_nastran_s_frequencies(case):
    """NASTRAN's cantilevers through the importer (keeping the CBEAM torsional inertia of beam_modes, the
    CBAR bending rotary inertia of satk_bar with bar_rotary_inertia) into exudyn: the FFRF body's
    clamped frequencies are NASTRAN's eigenvalues (OP2) to 1e-6, the torsion mode of beam_modes (5th,
    3555 Hz, all rotation: the translational-only body had 0 Hz or 7e19 Hz) included."""
    from ggncs_mb.flexible.ffrf_checks import dropped_terms
    from ggncs_mb.flexible.nastran import read_nastran_modes

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if case == "beam_modes":
            ms = read_nastran_modes(NASTRAN / case / "beam_modes.dat", NASTRAN / case / "beam_modes_m1.op2", "m-kg-s")
        else:
            ms = read_nastran_modes(NASTRAN / case / "pn_mwe_s-solution_1.dat", NASTRAN / case /
                                    "pn_mwe_s-solution_1.op2", "mm-kg-s", bar_rotary_inertia=True)
    import json

    nastran_hz = np.sqrt(np.array(json.loads(ms.extra["eigenvalues_rad2_s2"]))) / (2 * np.pi)
    f = clamped_frequencies(ms)
    assert np.max(np.abs(f / nastran_hz - 1.0)) < 1e-6
    if case == "beam_modes":
        share = dropped_terms(ms).generalized_mass_share
        assert share[4] > 0.999  # the torsion mode: all rotation
        assert np.any(point_masses(ms).masses < 0)  # torsion-only inertia: negative offset masses, exact sums


def test_seed_example_coupled_frequencies_agree_with_the_reference():
    """The seed 4.3 example (hub and two wings): exudyn's coupled frequencies against the G-frame
    reference with the grids' rotary inertia, to 1e-6, and every wing clamped against the mode set's
    frequencies (validate's row); without the rotary inertia the reference moves them by up to 4.4 %."""
    from ggncs_mb.assembly import build
    from validation import gframe
    from validation.compare import cantilever_frequencies, reference_spacecraft

    scenario = load_scenario(SEED)
    built = build(scenario)
    model = gframe.GFrameModel(reference_spacecraft(scenario))
    x0 = model.initial_state()
    values = np.asarray(built.mbs.ComputeODE2Eigenvalues(useAbsoluteValues=True)[0])
    f_exu = np.sort(np.sqrt(values) / (2 * np.pi))
    f_ref = model.eigenfrequencies(x0)
    elastic = f_ref > 1e-6
    assert elastic.sum() == 18
    assert np.max(np.abs(f_exu[elastic] / f_ref[elastic] - 1.0)) < 1e-6
    translational = gframe.GFrameModel(reference_spacecraft(scenario, translational=True))
    f_old = translational.eigenfrequencies(translational.initial_state())
    assert np.max(np.abs(f_old[elastic] / f_ref[elastic] - 1.0)) > 0.03
    row = cantilever_frequencies(built, model, x0)
    assert row is not None and row.passed and row.error < 1e-6
    assert not cantilever_frequencies(built, translational, translational.initial_state()).passed


def test_seed_example_energies_and_inertia_follow_the_reference():
    """2 s of the seed example (the torque acts from 1 s): the system inertia and the kinetic energy (and
    its modal-rate part) of the exudyn run at the end, from the FFRF points' invariants, against the
    reference's at its own final state (the rotary inertia's share of the modal kinetic energy is up to
    8 %: without it they would be off by that); DOPRI5 at 1e-12 both: 1e-7."""
    from validation import gframe
    from validation.compare import reference_spacecraft

    scenario = load_scenario(SEED)
    scenario.simulation.duration_s = 2.0
    _, rec = run_in_memory(scenario)
    model = gframe.GFrameModel(reference_spacecraft(scenario))
    x = model.simulate(model.initial_state(), 2.0, t_eval=rec.t).x[-1]
    assert_last_sample_follows_the_reference(rec, model, x)
