"""Masses mounted off their grid (an offset CONM2's static moment m r) reach the FFRF body and the
G-frame reference (issue 10 item 2: "the grid rotational inertia (and CONM2 inertia, offsets) reaches
the FFRF body").

References, none computed by the code under test:
- the project's own finite-element solver (fem_modes/solar_array.py): a cantilevered aluminium tube
  with a tip mass and a mid-span mass mounted off their grids, whose lumped 6x6 grid masses carry the
  coupling blocks -[s x] of a rigid body attached to the grid; scipy's eigh solves K phi = w^2 M phi
  with that M and mass-normalises the shapes (Phi^T M Phi = I), so its frequencies and unit generalized
  masses are the reference for the mode set, the FFRF body and the reference formulation;
- pyNastran's mass_properties (its own CONM2 offsets, coordinate systems and parallel axes) for the
  mass, centre of mass and inertia about the basic origin of a NASTRAN deck with offset CONM2s;
- the G-frame reference (validation/gframe.py), which holds a grid's first moment in its kinetic
  energy and virtual power (T_s = v_g . (Omega x (s + theta x s) + theta_dot x s)), not via points.

Tolerances: 1e-6 relative on frequencies (the issue's), 1e-9 on the system mass matrix (validate's
row), round-off (1e-12 of the largest entry) on algebraic identities. Before this work the importer and
the ModeSet dropped s: the centre of mass of the tip mass sat at its grid, the modal masses were off
by the percentages asserted below and the clamped frequencies by more than 1e-3.
"""

from __future__ import annotations

import dataclasses
import json
import warnings
from pathlib import Path

import h5py
import numpy as np
import pytest

from fem_modes.solar_array import ALUMINIUM_7075, Section, cantilever_beam, rigid_mass_matrix, solve_modes, to_modeset
from ggncs_mb.flexible.modeset import ModeSet, ModeSetError
from ggncs_mb.flexible.point_masses import point_masses
from tests.test_rotary_inertia import assert_last_sample_follows_the_reference, clamped_frequencies

ROOT = Path(__file__).resolve().parents[1]
SATK = ROOT / "tests" / "data" / "nastran" / "satk_bar"
SATK_BDF = SATK / "pn_mwe_s-solution_1.dat"
SATK_OP2 = SATK / "pn_mwe_s-solution_1.op2"
SEED = ROOT / "scenarios" / "flexible_satellite.toml"
WING = ROOT / "fem_modes" / "solar_array.modeset.h5"

TIP_OFFSET_A = np.array([0.15, 0.10, -0.20])  # m, the tip mass's centre of mass from the tip grid
MID_OFFSET_A = np.array([-0.08, 0.0, 0.12])


def _inertia_at_grid(mass: float, inertia_c: np.ndarray, c: np.ndarray) -> np.ndarray:
    return inertia_c + mass * (c @ c * np.eye(3) - np.outer(c, c))


def offset_mass_beam():
    """A 2 m aluminium tube (70 x 2 mm, 10 elements along y_A) clamped at grid 1, with a 6 kg tip mass and a
    2 kg mid-span mass mounted off their grids (inertias about their own centres of mass given, brought to the
    grid by parallel axes); the FE model and its first 8 lumped-mass modes."""
    model = cantilever_beam(10, 2.0, Section.circular_tube(0.07, 0.002), ALUMINIUM_7075)
    tip, mid = model.n_grids - 1, 5
    first = np.zeros((model.n_grids, 3))
    tip_inertia_c = np.array([[0.05, 0.01, 0.0], [0.01, 0.08, -0.005], [0.0, -0.005, 0.03]])
    mid_inertia_c = np.diag([0.01, 0.02, 0.015])
    for k, m, c, J_c in ((tip, 6.0, TIP_OFFSET_A, tip_inertia_c), (mid, 2.0, MID_OFFSET_A, mid_inertia_c)):
        model.point_masses[k] = m
        model.point_inertias[k] = _inertia_at_grid(m, J_c, c)
        first[k] = m * c
    model.point_first_moments = first
    return model, solve_modes(model, 8, method="dense")


@pytest.fixture(scope="module")
def beam():
    model, modes = offset_mass_beam()
    return model, modes, to_modeset(model, modes, damping=0.0, name="offset_beam")


def test_modeset_generalized_masses_are_the_fe_model_s(beam):
    """(a) The mode set's 6N mass matrix is the FE model's lumped matrix (coupling blocks included) and
    Phi^T M6 Phi = diag(mu) = I (the FE solver's mass normalisation); the FFRF points give the same
    Psi^T M Psi and the FE model's rigid-body mass (centre of mass at the offset masses). Without the first
    moments the modal masses were off by several per cent."""
    model, _, ms = beam
    M6 = model.mass_lumped()
    assert ms.has_first_moments
    assert np.max(np.abs(ms.mass_matrix_6n() - M6)) <= 1e-14 * np.abs(M6).max()
    phi = ms.shapes.reshape(ms.n_modes, -1)
    np.testing.assert_allclose(phi @ M6 @ phi.T, np.eye(ms.n_modes), rtol=0, atol=1e-12)
    np.testing.assert_allclose(ms.generalized_masses, 1.0, rtol=1e-12)
    pts = point_masses(ms)
    assert np.max(np.abs(pts.modal_mass() - np.diag(ms.generalized_masses))) < 1e-12
    # the rigid-body mass matrix of the points about the root against the FE model's R^T M R
    R6 = rigid_mass_matrix(model, M6)
    D = np.zeros((3 * pts.n_points, 6))
    for k, x in enumerate(pts.positions_A):
        D[3 * k:3 * k + 3, :3] = np.eye(3)
        D[3 * k:3 * k + 3, 3:] = np.array([[0.0, x[2], -x[1]], [-x[2], 0.0, x[0]], [x[1], -x[0], 0.0]])
    R3 = D.T @ (np.repeat(pts.masses, 3)[:, None] * D)
    assert np.max(np.abs(R3 - R6)) < 1e-12 * np.abs(R6).max()
    np.testing.assert_allclose(ms.rigid_body_mass(), R6, rtol=0, atol=1e-12 * np.abs(R6).max())
    # what the old ModeSet (no first moments) made of the same FE model
    dropped = dataclasses.replace(ms, grid_first_moments=None)
    assert np.max(np.abs(np.diag(dropped.modal_mass()) - 1.0)) > 0.03


def test_ffrf_body_clamped_has_the_fe_frequencies(beam):
    """(b) exudyn's FFRF body on a held node vibrates at the FE model's frequencies to 1e-6 (the coupling
    of the offset masses included); without the first moments it is off by more than 1e-3."""
    _, modes, ms = beam
    f = clamped_frequencies(ms)
    assert np.max(np.abs(f / modes.frequencies_hz - 1.0)) < 1e-6
    f_dropped = clamped_frequencies(dataclasses.replace(ms, grid_first_moments=None))
    assert np.max(np.abs(f_dropped / modes.frequencies_hz - 1.0)) > 1e-3


def test_first_moments_survive_the_file_and_old_files_still_load(beam, tmp_path):
    """The first moments are stored in the mode-set file under the checksum; a file written before them (no
    such dataset, its checksum over the other arrays) still loads, as zeros, with its checksum valid; a
    file whose first moments were edited, or removed, is refused."""
    _, _, ms = beam
    path = ms.save(tmp_path / "offset.modeset.h5")
    back = ModeSet.load(path)
    np.testing.assert_array_equal(back.grid_first_moments, ms.grid_first_moments)
    with h5py.File(path, "r+") as f:
        f["grid_first_moments"][-1, 0] += 1e-3
    with pytest.raises(ModeSetError, match="checksum"):
        ModeSet.load(path)
    path = ms.save(tmp_path / "offset.modeset.h5")
    with h5py.File(path, "r+") as f:
        del f["grid_first_moments"]
    with pytest.raises(ModeSetError, match="checksum"):
        ModeSet.load(path)
    # the shipped wing file was written before the first moments (format_version 1): it loads, as zeros
    with h5py.File(WING, "r") as f:
        assert "grid_first_moments" not in f and "checksum_sha256" in f.attrs
    wing = ModeSet.load(WING)
    assert not wing.has_first_moments and wing.grid_first_moments.shape == (wing.n_grids, 3)


def test_modeset_refuses_a_first_moment_without_mass(beam):
    _, _, ms = beam
    masses = ms.grid_masses.copy()
    masses[-1] = 0.0
    with pytest.raises(ModeSetError, match="first moment"):
        dataclasses.replace(ms, grid_masses=masses)


def _satk_with_offset_conm2s(tmp_path: Path) -> tuple[Path, dict[int, tuple[float, np.ndarray]]]:
    """satk_bar's deck with its tip CONM2 mounted off grid 3 (basic offset), a CONM2 in a rotated CORD2R with an
    offset and one at a basic location (CID -1), the rod's density zero (so that the whole mass is in the CONM2s
    whose mass properties pyNastran computes itself: its bars' mass sits at their centroids, the lumping at
    their ends). Returns the deck and {CONM2 id: (mass, offset r from its grid in basic, mm)}."""
    from pyNastran.bdf.bdf import read_bdf

    model = read_bdf(str(SATK_BDF), xref=False, debug=None)
    conm2 = model.masses[7]
    conm2.X = np.array([2.0, 1.5, -1.0])
    conm2.I = np.array([10.0, 0.0, 20.0, 0.0, 0.0, 30.0])  # diagonal: pyNastran and NASTRAN agree on the signs
    model.add_cord2r(50, [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0])  # x_50 = y, y_50 = -x
    model.add_conm2(8, 7, 0.5, cid=50, X=[1.0, 2.0, 0.0])
    model.add_conm2(9, 6, 0.25, cid=-1, X=[60.0, 3.0, 2.0])
    for mat in model.materials.values():
        mat.rho = 0.0
    path = tmp_path / "satk_offset.bdf"
    model.write_bdf(str(path), size=16)
    return path, {7: (5.0, np.array([2.0, 1.5, -1.0])), 8: (0.5, np.array([-2.0, 1.0, 0.0])),
                  9: (0.25, np.array([0.0, 3.0, 2.0]))}


def test_nastran_offset_conm2_first_moment_and_mass_properties(tmp_path):
    """(c) The importer's first moment of an offset CONM2 is m r (basic offset, offset in a rotated CID,
    CID -1 location), and the mode set's mass, centre of mass and inertia about the basic origin equal
    pyNastran's mass_properties of the deck; the satk_bar OP2 modes (of the deck without offsets) are kept,
    the generalized-mass check relaxed for them (what is tested is the mass, not the modes)."""
    from pyNastran.bdf.bdf import read_bdf
    from pyNastran.bdf.mesh_utils.mass_properties import mass_properties

    from ggncs_mb.flexible import nastran as nas

    path, cards = _satk_with_offset_conm2s(tmp_path)
    bdf = nas.read_bdf_model(path)
    ids = np.array(sorted(bdf.nodes))
    lumped = nas.lumped_grid_masses(bdf, ids)
    for eid, (m, r) in cards.items():
        k = int(np.nonzero(ids == bdf.masses[eid].Nid())[0][0])
        np.testing.assert_allclose(lumped.first_moments[k], m * r, rtol=0, atol=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ms = nas.read_nastran_modes(path, SATK_OP2, "mm-kg-s", max_generalized_mass_error=0.5,
                                    max_orthogonality_error=0.5)
    k3 = int(np.nonzero(ms.grid_ids == 3)[0][0])
    np.testing.assert_allclose(ms.grid_first_moments[k3], 5.0 * cards[7][1] * 1e-3, rtol=1e-14)  # kg m
    reference = read_bdf(str(path), debug=None)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        # about the centre of mass (pyNastran 1.4.1's inertia_reference="ref" fails on CONM2: a list times WTMASS)
        mass, cg, inertia = mass_properties(reference)
    ixx, iyy, izz, ixy, ixz, iyz = inertia  # pyNastran: products as +sum m x y
    cg_m = np.asarray(cg) * 1e-3
    J_ref = (np.array([[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]]) * 1e-6  # kg mm^2 -> kg m^2
             + mass * (cg_m @ cg_m * np.eye(3) - np.outer(cg_m, cg_m)))  # parallel axes to the basic origin
    interface_basic = np.asarray(reference.nodes[ms.interface_grid].get_position()) * 1e-3
    R = ms.rigid_body_mass(origin_A=-interface_basic)  # about the basic origin (A axes are basic)
    assert R[0, 0] == pytest.approx(mass, rel=1e-14)
    c = np.array([R[5, 1], R[3, 2], R[4, 0]]) / R[0, 0]  # [[m I, -m [c x]], [m [c x], J]]
    np.testing.assert_allclose(c, cg_m, rtol=0, atol=1e-15)
    np.testing.assert_allclose(R[3:, 3:], J_ref, rtol=0, atol=1e-12 * np.abs(J_ref).max())
    assert json.loads(ms.extra["bdf_cg_A_m"]) == pytest.approx(list(c), abs=1e-15)
    # before: the centre of mass of the tip mass at its grid, off by m r / M
    dropped = dataclasses.replace(ms, grid_first_moments=None).rigid_body_mass(origin_A=-interface_basic)
    assert np.linalg.norm(np.array([dropped[5, 1], dropped[3, 2], dropped[4, 0]]) / mass - c) > 1e-3


def test_reference_and_exudyn_agree_for_a_spacecraft_with_the_offset_mass_beam(beam, tmp_path):
    """(d) The seed spacecraft with the offset-mass beam as both appendages: the G-frame reference's system
    mass matrix (its own 6x6 grid-mass terms) against exudyn's (FFRF points) to 1e-9 of its largest entry,
    the coupled frequencies to 1e-6, both clamped sets against the FE frequencies (validate's row); over 2 s
    of the step torque the kinetic energy, its modal-rate part and the system inertia of the exudyn run
    against the reference's (1e-7: DOPRI5 at 1e-12 in both). Without the first moments in the reference the
    frequencies would be off by more than 1e-4."""
    from ggncs_mb.assembly import build
    from ggncs_mb.scenario import load_scenario
    from tests.helpers import run_in_memory
    from validation import gframe
    from validation.compare import cantilever_frequencies, exudyn_mass_matrix, reference_spacecraft

    _, modes, ms = beam
    path = ms.save(tmp_path / "offset_beam.modeset.h5")
    scenario = load_scenario(SEED)
    for app in scenario.vehicles["flexsat"].appendages:
        app.modes_file = str(path)
        app.mode_count = ms.n_modes
    built = build(scenario)
    model = gframe.GFrameModel(reference_spacecraft(scenario))
    x0 = model.initial_state()
    M_exu = exudyn_mass_matrix(built)
    M_ref = model.mass_matrix(x0)
    assert np.max(np.abs(M_exu - M_ref)) / np.max(np.abs(M_ref)) < 1e-9
    values = np.asarray(built.mbs.ComputeODE2Eigenvalues(useAbsoluteValues=True)[0])
    f_exu = np.sort(np.sqrt(np.abs(values)) / (2 * np.pi))
    f_ref = model.eigenfrequencies(x0)
    elastic = f_ref > 1e-6
    assert elastic.sum() == 2 * ms.n_modes
    assert np.max(np.abs(f_exu[elastic] / f_ref[elastic] - 1.0)) < 1e-6
    row = cantilever_frequencies(built, model, x0)
    assert row is not None and row.passed and row.error < 1e-6
    assert np.allclose(np.sort(np.tile(modes.frequencies_hz, 2)), np.sort(np.tile(ms.frequencies_hz, 2)))
    without = gframe.Spacecraft(model.spacecraft.central, tuple(
        dataclasses.replace(a, modes=dataclasses.replace(a.modes, grid_first_moments=None))
        for a in model.spacecraft.appendages))
    f_without = gframe.GFrameModel(without).eigenfrequencies(x0)
    assert np.max(np.abs(f_without[elastic] / f_ref[elastic] - 1.0)) > 1e-4
    # a short run: energies and inertia from the FFRF points' invariants against the reference
    scenario.simulation.duration_s = 2.0
    _, rec = run_in_memory(scenario)
    x = model.simulate(x0, 2.0, t_eval=rec.t).x[-1]
    assert_last_sample_follows_the_reference(rec, model, x)


def test_modes_command_no_longer_lists_the_static_moment_as_left_out(beam, tmp_path, capsys):
    """``ggncs modes`` on a mode set with offset masses: the FFRF body's frequencies are the FE model's, and
    the static moment is reported as held (number of grids), not as left out."""
    from ggncs_mb.cli import main

    _, _, ms = beam
    path = ms.save(tmp_path / "offset_beam.modeset.h5")
    assert main(["modes", str(path)]) == 0
    out = capsys.readouterr().out
    assert "static moment" not in out and "left out: the static" not in out
    assert "first moments (masses off their grid, e.g. offset CONM2): 2 grids" in out


def test_nastran_conm1_coupling_is_its_first_moment(tmp_path):
    """A CONM1 holding a rigid body's 6x6 mass (NASTRAN QRG: M_TR = -m [c x] below the translations, lower
    triangle on the card) in a rotated CID: the importer's first moment is m C c in basic (C the CID's axes),
    its rotational block turned to basic; a coupling block with a symmetric part cannot be a first moment and
    is noted."""
    from pyNastran.bdf.bdf import read_bdf

    from ggncs_mb.flexible import nastran as nas

    model = read_bdf(str(SATK_BDF), xref=False, debug=None)
    model.add_cord2r(50, [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0])  # x_50 = y, y_50 = -x
    m, c50 = 1.5, np.array([0.5, -1.0, 2.0])
    C = np.array([[0.0, -c50[2], c50[1]], [c50[2], 0.0, -c50[0]], [-c50[1], c50[0], 0.0]])
    J50 = _inertia_at_grid(m, np.array([[3.0, 0.2, 0.0], [0.2, 2.0, 0.1], [0.0, 0.1, 4.0]]), c50)
    M6 = np.block([[m * np.eye(3), -m * C], [m * C, J50]])
    model.add_conm1(10, 4, np.tril(M6), cid=50)
    skewed = np.block([[np.eye(3), np.diag([0.0, 0.0, 0.0])], [np.diag([0.1, 0.0, 0.0]), np.eye(3)]])
    model.add_conm1(11, 5, np.tril(skewed), cid=0)  # M41 alone: a symmetric coupling part
    path = tmp_path / "satk_conm1.bdf"
    model.write_bdf(str(path), size=16)
    bdf = nas.read_bdf_model(path)
    ids = np.array(sorted(bdf.nodes))
    lumped = nas.lumped_grid_masses(bdf, ids)
    R50 = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])  # columns: x_50, y_50, z_50 in basic
    k4 = int(np.nonzero(ids == 4)[0][0])
    np.testing.assert_allclose(lumped.first_moments[k4], m * R50 @ c50, rtol=0, atol=1e-12)
    assert not any("CONM1 10" in note for note in lumped.notes)
    assert any("CONM1 11" in note for note in lumped.notes)


def test_joints_build_with_the_offset_mass_beam_on_a_spring_hinge(beam, tmp_path):
    """The joints build (the beam's FFRF body on its own node, a revolute joint with a 300 N m/rad spring): its
    linearised coupled frequencies against the G-frame reference's (1e-6, validate's row), its clamped
    frequencies against the FE model's (1e-6), and the system inertia the flight software is told against the
    reference's mass properties (1e-9): the offset masses reach this build too."""
    from ggncs_mb.assembly import build, nominal_mass_properties
    from ggncs_mb.scenario import scenario_from_dict
    from tests.helpers import scenario_dict
    from validation import gframe
    from validation.compare import cantilever_frequencies, moving_frequencies, reference_spacecraft

    _, _, ms = beam
    path = ms.save(tmp_path / "offset_beam.modeset.h5")
    tilted = {"euler_sequence": "321", "euler_angles_deg": [0.0, 0.0, 90.0]}
    joint = {"type": "revolute", "state": "spring", "stiffness_N_m_rad": 300.0, "position_G_m": [0.0, 1.0, 0.0],
             "orientation": tilted}
    data = scenario_dict(
        environment={"gravity": {"model": "none"}, "solar_radiation": {"shadow": "none"}},
        vehicles={"v": {"body": {"mass_kg": 1500.0, "inertia_kg_m2": [1200.0, 900.0, 1400.0]},
                        "appendages": [{"name": "beam", "type": "flexible", "modes_file": str(path),
                                        "mode_count": ms.n_modes, "damping_ratio": 0.0, "joint": joint}]}},
        spacecraft=[{"name": "sc", "vehicle": "v",
                     "orbit": {"type": "cartesian", "position_km": [7000.0, 0, 0], "velocity_km_s": [0, 0, 0]}}],
        simulation={"duration_s": 1.0, "solver": "generalized_alpha", "step_s": 0.001, "output_step_s": 0.1})
    scenario = scenario_from_dict(data)
    built = build(scenario)
    assert built.spacecraft[0].build.jointed
    model = gframe.GFrameModel(reference_spacecraft(scenario))
    x0 = model.initial_state()
    row = moving_frequencies(built, model, x0)
    assert row is not None and row.error < 1e-6
    row = cantilever_frequencies(built, model, x0)
    assert row is not None and row.error < 1e-6
    mass, inertia = nominal_mass_properties(built.mbs, built.spacecraft[0])
    props = model.mass_properties(x0)
    assert mass == pytest.approx(props["mass"], rel=1e-14)
    assert np.max(np.abs(inertia - props["inertia_G"])) < 1e-9 * np.abs(props["inertia_G"]).max()


def test_offset_masses_written_as_offset_conm2_read_back_by_the_importer(beam, tmp_path):
    """The FE model's deck (write_bdf: every grid's lumped mass a CONM2, an offset mass with its offset X and its
    inertia about its centre of mass) read by the NASTRAN importer's lumping: the grids' masses, first moments and
    inertias about the grids are the FE model's 6x6 lumped masses (pyNastran parses the cards; the importer
    applies NASTRAN's CONM2 rule), and the deck reads back into the same FE mass matrix."""
    from fem_modes.solar_array import read_bdf_model as read_fe_deck
    from fem_modes.solar_array import write_bdf
    from ggncs_mb.flexible import nastran as nas

    model, _, ms = beam
    path = write_bdf(model, tmp_path / "offset_beam.bdf", n_modes=8)
    bdf = nas.read_bdf_model(path)
    lumped = nas.lumped_grid_masses(bdf, ms.grid_ids)
    scale = np.abs(ms.grid_inertias).max()
    np.testing.assert_allclose(lumped.masses, ms.grid_masses, rtol=1e-12)
    np.testing.assert_allclose(lumped.first_moments, ms.grid_first_moments, rtol=0, atol=1e-12)
    np.testing.assert_allclose(lumped.inertias, ms.grid_inertias, rtol=0, atol=1e-12 * scale)
    back = read_fe_deck(path)
    assert np.max(np.abs(back.mass_lumped() - model.mass_lumped())) < 1e-12 * np.abs(model.mass_lumped()).max()
