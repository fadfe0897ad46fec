"""Multi-body spacecraft: appendages on the central body's node, checked against conservation laws.

References: the balance of energy and work (the change of kinetic plus elastic energy equals the
work of the applied torque plus that of the damping forces); for rigid appendages on a locked
joint, the rigid-body equivalence (the same motion as one rigid body with the combined inertia,
by the parallel-axis theorem); the flexible appendage's modal frequency on a clamped base.
"""

import re
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import simpson

from ggncs_mb.flexible.modeset import ModeSet
from tests.helpers import make_scenario, run_in_memory

# NASTRAN results written by MSC/Simcenter Nastran (see its README); being moved into tests/data/nastran
DATA = Path(__file__).resolve().parent / "data" / "nastran"


def ritz_cantilever(path, length=5.0, n_grids=11, grid_mass=2.0, frequencies=(0.3, 2.0), zeta=0.0):
    """A modal appendage made by hand: grids along y, two bending shapes in x, mass-orthonormal."""
    y = np.linspace(0.0, length, n_grids)
    masses = np.full(n_grids, grid_mass)
    masses[0] = 0.0
    raw = np.array([(y / length) ** p for p in (2, 3)])  # (2, N)
    M = raw @ np.diag(masses) @ raw.T
    w, V = np.linalg.eigh(M)
    basis = (V / np.sqrt(w)).T @ raw  # mass-orthonormal combinations
    shapes = np.zeros((2, n_grids, 6))
    shapes[:, :, 0] = basis
    ms = ModeSet(np.arange(1, n_grids + 1), np.stack([np.zeros(n_grids), y, np.zeros(n_grids)], axis=1), masses,
                 np.zeros((n_grids, 3, 3)), shapes, np.asarray(frequencies), np.ones(2), np.full(2, zeta), 1,
                 "cantilevered", "test", "ritz")
    return ms.save(path)


def flexible_satellite(tmp_path, zeta=0.0, duration=20.0):
    modes = ritz_cantilever(tmp_path / "array.h5", zeta=zeta)
    appendage = {"type": "flexible", "modes_file": str(modes)}
    return make_scenario(
        environment={"gravity": {"model": "none"}, "solar_radiation": {"shadow": "none"}},
        vehicles={"sat": {"body": {"mass_kg": 800.0, "inertia_kg_m2": [400.0, 300.0, 500.0]},
                          "appendages": [
                              {**appendage, "name": "wing_plus_y", "joint": {"position_G_m": [0.0, 1.0, 0.0]}},
                              {**appendage, "name": "wing_minus_y",
                               "joint": {"type": "revolute", "state": "locked", "position_G_m": [0.0, -1.0, 0.0],
                                         "orientation": {"euler_sequence": "321",
                                                         "euler_angles_deg": [180.0, 0.0, 0.0]}}},
                          ]}},
        spacecraft=[{"name": "sat", "vehicle": "sat",
                     "orbit": {"type": "cartesian", "position_km": [7000.0, 0, 0], "velocity_km_s": [0, 0, 0]},
                     "loads": [{"type": "step_torque", "torque_G_N_m": [0.0, 0.0, 1.0], "start_s": 1.0}]}],
        simulation={"duration_s": duration, "output_step_s": 0.005})


@pytest.mark.parametrize("zeta", [0.0, 0.02])
def test_energy_balance_of_the_flexible_satellite(tmp_path, zeta):
    _built, rec = run_in_memory(flexible_satellite(tmp_path, zeta))
    t = rec.t
    energy = rec["sat/kinetic_energy"][:, 0] + rec["sat/elastic_energy"][:, 0]
    work = simpson(rec["sat/power_external"][:, 0] + rec["sat/power_damping"][:, 0], x=t)
    # The step at 1 s lies on an output instant; Simpson's rule on 5 ms samples of a smooth power errs by
    # ~1e-10 of the work; the integrator (DOPRI5 at 1e-12) adds less.
    assert abs((energy[-1] - energy[0]) - work) / abs(work) < 1e-6
    assert np.max(np.abs(rec["sat/modal_wing_plus_y"])) > 1e-4  # the wings do vibrate

    if zeta == 0.0:
        # symmetric wings, torque about z: both wings bend alike
        np.testing.assert_allclose(rec["sat/modal_wing_plus_y"], rec["sat/modal_wing_minus_y"], atol=1e-9)


def test_locked_rigid_panels_move_as_one_rigid_body():
    # Two 50 kg panels (4 m x 2 m plates, 2 m from the hub centre) on locked hinges: the spacecraft turns
    # exactly as one rigid body with the combined inertia (parallel-axis theorem, done by hand here).
    m, a, b = 50.0, 4.0, 2.0
    panel_inertia = [m * (b**2) / 12, m * (a**2) / 12, m * (a**2 + b**2) / 12]  # thin plate in its x-y plane
    hub = {"mass_kg": 1000.0, "inertia_kg_m2": [800.0, 900.0, 1000.0]}
    panels = [{"name": n, "type": "rigid", "mass_kg": m, "inertia_kg_m2": [panel_inertia[1], panel_inertia[0],
                                                                         panel_inertia[2]],
               "center_of_mass_A_m": [0.0, s * 2.0, 0.0],
               "joint": {"type": "revolute", "position_G_m": [0.0, s * 1.0, 0.0]}} for n, s in (("p1", 1), ("p2", -1))]
    attitude = {"omega_B_deg_s": [3.0, -2.0, 5.0]}
    orbit = {"type": "cartesian", "position_km": [7000.0, 0, 0], "velocity_km_s": [0, 0, 0]}
    common = {"environment": {"gravity": {"model": "none"}, "solar_radiation": {"shadow": "none"}},
              "simulation": {"duration_s": 200.0, "output_step_s": 1.0}}
    multi = make_scenario(vehicles={"v": {"body": hub, "appendages": panels}},
                          spacecraft=[{"name": "sat", "vehicle": "v", "orbit": orbit, "attitude": attitude}], **common)
    # combined: each panel's centre of mass 3 m along +-y
    Jx = 800.0 + 2 * (panel_inertia[1] + m * 3.0**2)
    Jy = 900.0 + 2 * panel_inertia[0]
    Jz = 1000.0 + 2 * (panel_inertia[2] + m * 3.0**2)
    single = make_scenario(vehicles={"v": {"body": {"mass_kg": 1100.0, "inertia_kg_m2": [Jx, Jy, Jz]}}},
                           spacecraft=[{"name": "sat", "vehicle": "v", "orbit": orbit, "attitude": attitude}],
                           **common)
    _, a_rec = run_in_memory(multi)
    _, b_rec = run_in_memory(single)
    np.testing.assert_allclose(a_rec["sat/omega_B"], b_rec["sat/omega_B"], atol=1e-10)
    # rotational kinetic energy is conserved (torque-free)
    energy = a_rec["sat/kinetic_energy"][:, 0]
    assert np.max(np.abs(energy - energy[0])) / energy[0] < 1e-9


def test_validate_the_seed_example_against_the_g_frame_reference(tmp_path, capsys):
    # The shipped seed 4.3 scenario, 2 s of it: exudyn's build against validation/gframe.py
    from pathlib import Path

    from ggncs_mb.cli import main

    root = Path(__file__).resolve().parents[1]
    assert main(["validate", str(root / "scenarios" / "flexible_satellite.toml"), "--duration", "2",
                 "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert out.count("pass ") == 7 and "FAIL" not in out
    report = (tmp_path / "validation_report.md").read_text()
    assert "| coupled eigenfrequencies |" in report and (tmp_path / "validate_omega.png").exists()
    assert "| coupled frequencies vs the mode set's cantilever frequencies / NASTRAN |" in report


def _mode_lines(text: str) -> dict[int, str]:
    """The per-mode lines of the printed mode table (mode number -> line), before the FFRF table."""
    table = text.split("what the translational FFRF body")[0]
    pattern = re.compile(r"^\s{0,3}(\d+)\s+\d+\.\d{4}")
    return {int(m.group(1)): line for line in table.splitlines() if (m := pattern.match(line))}


def _ffrf_lines(text: str) -> dict[int, str]:
    table = text.split("what the FFRF body in exudyn represents")[1]
    return {int(m.group(1)): line for line in table.splitlines() if (m := re.match(r"^\s+(\d+)\s+\d+\.\d{4}", line))}


def test_modes_command(tmp_path, capsys):
    """``ggncs modes`` on NASTRAN results against NASTRAN's own printed and written numbers.

    beam_modes (Simcenter 2019.2, in-lbf-s, no PARAM,UNITSYS): [F06] REAL EIGENVALUES of beam_modes.f06 parsed
    with tests/test_nastran.py's reader. Printed frequencies (4 decimals) against CYCLES: half a unit of our
    last digit (5e-5 Hz) plus half a unit of the F06's 7 digits plus float32 of the OP2 eigenvalue. Generalized
    masses (printed to 4 significant digits, kg m^2) of the non-degenerate modes 5 (torsion) and 6 (axial)
    against GENERALIZED MASS x (lbf s^2/in) in^2 = 0.11298 kg m^2 (the degenerate pairs' values depend on the
    basis NASTRAN chose, see test_beam_generalized_masses_against_f06): half a unit of the 4 digits + the F06's.
    Its "what the FFRF body leaves out" table: the torsion mode 5 moves the grids' rotations only, so the
    translational FFRF body has no mass for it: said in words, not a number (it printed 0 Hz for the other
    modes and 7e19 Hz before); the axial mode 6 has no rotation, so the FFRF body keeps it exactly and its
    FFRF frequency is NASTRAN's CYCLES at the same print tolerance; no FFRF frequency is printed above twice
    NASTRAN's highest (the dropped rotary inertia raises a mode by 1/sqrt(1 - share), here at most 19 %).

    satk_bar (Simcenter 2022.1, PARAM,UNITSYS,MN-MM, so no --units): the printed effective-mass fractions
    (0.1 %) against NASTRAN's EFMFACS table in the OP2 (float64): half a printed unit, 0.05 %, plus the 4.9e-5
    relative lumping difference of the default (no CBAR rotary inertia; test_satk_default_lumping_effect).
    """
    from ggncs_mb.cli import main
    from tests.test_nastran import f06_real_eigenvalues, half_unit_rel, satk_matrices

    beam = DATA / "beam_modes"
    f06 = f06_real_eigenvalues(beam / "beam_modes.f06")
    assert main(["modes", str(beam / "beam_modes.dat"), str(beam / "beam_modes_m1.op2"), "--units", "in-lbf-s",
                 "--save", str(tmp_path / "beam.h5")]) == 0
    out = capsys.readouterr().out
    rows = _mode_lines(out)
    assert sorted(rows) == list(range(1, 11))
    gm_unit = 175.126835246 * 0.0254**2  # kg m^2 per lbf s^2 in
    for k, ref in enumerate(f06, start=1):
        _, f, gm = rows[k].split("|")[0].split()
        cycles = float(ref["cycles"])
        assert abs(float(f) - cycles) <= 5e-5 + (half_unit_rel(ref["cycles"]) + 2.0**-24) * cycles, k
        if k in (5, 6):
            printed = f"{float(gm):.3e}"
            assert float(gm) == pytest.approx(float(ref["gen_mass"]) * gm_unit,
                                              rel=half_unit_rel(printed) + half_unit_rel(ref["gen_mass"])), k
    # the FFRF body with the grids' rotary inertia (offset points) has NASTRAN's frequencies, the torsion mode 5
    # (no translation at all) included; without the rotary inertia that mode would have no mass, said in words
    ffrf = _ffrf_lines(out)
    assert sorted(ffrf) == list(range(1, 11))
    assert "no translational modal mass" in ffrf[5]
    for k, ref in enumerate(f06, start=1):
        f_ffrf, cycles = float(ffrf[k].split()[2]), float(ref["cycles"])
        assert abs(f_ffrf - cycles) <= 1e-4 + (half_unit_rel(ref["cycles"]) + 2.0**-24) * cycles, ffrf[k]
    assert "as an appendage: cantilevered at grid 1" in out
    # the saved SI mode set prints the same table
    assert main(["modes", str(tmp_path / "beam.h5")]) == 0
    assert capsys.readouterr().out == out.split("saved:")[0]

    satk = DATA / "satk_bar"
    assert main(["modes", str(satk / "pn_mwe_s-solution_1.dat"), str(satk / "pn_mwe_s-solution_1.op2")]) == 0
    out = capsys.readouterr().out
    assert "(mm-kg-s)" in out
    efmfacs = satk_matrices()["EFMFACS"]  # rows T1, T2, T3, R2, R3 (the DOF with rigid-body mass); columns modes
    for k, line in _mode_lines(out).items():
        fractions = [float(x) / 100 for x in line.split("|")[1].split()]
        ours = np.array(fractions)[[0, 1, 2, 4, 5]]
        np.testing.assert_allclose(ours, efmfacs[:, k - 1], rtol=0, atol=5e-4 + 1e-4)
    assert main(["modes", "nothing.h5"]) == 2


def test_modes_command_options(tmp_path, capsys):
    """--bar-rotary-inertia reaches the importer: with it, the saved mode set's effective masses are NASTRAN's
    MEFMASS of satk_bar (Simcenter 2022.1 lumps the CBAR bending rotary inertia) to 1e-6 of each row's largest
    entry (the float32 OP2 shapes; as test_satk_effective_masses_against_nastran_tables), without it they are
    4.9e-5 off. The interface-grid error names the command-line flag; a --units that contradicts the deck's
    PARAM,UNITSYS is an error (exit 2). A Craig-Bampton OP4 prints its fixed-interface frequencies, against
    sqrt(K_ii / M_ii) / 2 pi of the modal partition of NASTRAN's own KAA, MAA (diagonal to the OP4's rounding,
    see test_nastran.py::test_op4_craig_bampton: 1e-6) within half a unit of the 4 printed decimals."""
    from ggncs_mb.cli import main
    from tests.test_nastran import satk_matrices, satk_table_in_nastran_units

    satk = DATA / "satk_bar"
    files = [str(satk / "pn_mwe_s-solution_1.dat"), str(satk / "pn_mwe_s-solution_1.op2")]
    meff = satk_matrices()["MEFMASS"]
    errors = {}
    for flag in ([], ["--bar-rotary-inertia"]):
        path = tmp_path / f"satk{len(flag)}.h5"
        assert main(["modes", *files, *flag, "--save", str(path)]) == 0
        ours = satk_table_in_nastran_units(ModeSet.load(path))["MEFMASS"]
        scale = np.abs(meff).max(axis=1, keepdims=True)
        keep = scale[:, 0] > 0
        errors[bool(flag)] = float(np.max(np.abs(ours - meff)[keep] / scale[keep]))
    assert errors[True] < 1e-6 < 1e-5 < errors[False]
    assert "bending rotary inertia" in ModeSet.load(tmp_path / "satk1.h5").extra["mass_lumping"]
    capsys.readouterr()
    plate = DATA / "plate_py"
    assert main(["modes", str(plate / "plate_py.dat"), str(plate / "plate_py.op2"), "--units", "in-lbf-s"]) == 2
    assert "name the interface grid (--interface-grid on the command line" in capsys.readouterr().err
    assert main(["modes", *files, "--units", "m-kg-s"]) == 2
    assert "PARAM,UNITSYS,MN-MM means mm-kg-s" in capsys.readouterr().err
    # a free-free set is shown, with the reason it cannot be an appendage
    assert main(["modes", str(plate / "plate_py.dat"), str(plate / "plate_py.op2"), "--units", "in-lbf-s",
                 "--interface-grid", "1"]) == 0
    out = capsys.readouterr().out
    assert "as an appendage: refused: a free-free mode set (boundary 'free': 6 rigid-body" in out
    assert out.count("rigid-body mode ") >= 6  # the FFRF table says so in words for modes 1-6
    # a Craig-Bampton OP4: its fixed-interface frequencies, sqrt(K_qq / M_qq) / 2 pi of NASTRAN's KAA and MAA
    # read here with pyNastran directly (M_qq = 1: the OP4 is mass-normalised; 7 printed digits), and the reason
    from pyNastran.op4.op4 import read_op4

    op4 = DATA / "se_test_n11_cb" / "incl" / "se" / "se_test_n11.op4"
    mats = read_op4(str(op4), debug=False)
    K, M = (np.asarray(mats[k].data.toarray() if hasattr(mats[k].data, "toarray") else mats[k].data, dtype=float)
            for k in ("KAA", "MAA"))
    f_ref = np.sort(np.sqrt(np.diag(K)[66:] / np.diag(M)[66:])) / (2 * np.pi)
    assert main(["modes", str(op4)]) == 0
    out = capsys.readouterr().out
    printed = [float(m.group(1)) for m in re.finditer(r"^\s+\d+\s+(\d+\.\d{4}) Hz$", out, re.M)]
    np.testing.assert_allclose(printed, f_ref, rtol=1e-6, atol=5e-5)
    assert "66 boundary DOF (11 grids), 39 fixed-interface modes" in out
    flat = " ".join(out.split())  # the reason is wrapped at 118 columns, where depends on the checkout's path length
    assert "as an appendage: refused:" in flat and "cannot be a flexible" in flat


def test_dropped_rotational_terms_are_reported(tmp_path):
    # A mode set whose grids carry rotational inertia and whose modes rotate them: the FFRF body's
    # frequency rises by sqrt(mu / mu_translational) for a single mode (Rayleigh quotient, by hand).
    from ggncs_mb.flexible.ffrf_checks import dropped_terms

    n = 5
    shapes = np.zeros((1, n, 6))
    shapes[0, :, 0] = np.linspace(0, 1, n)  # translation
    shapes[0, :, 5] = 0.3  # rotation about z
    masses = np.full(n, 2.0)
    inertias = np.tile(np.eye(3) * 0.5, (n, 1, 1))
    mu_t = float(np.sum(masses * shapes[0, :, 0] ** 2))
    mu_r = float(np.sum(0.5 * 0.3**2 * np.ones(n)))
    ms = ModeSet(np.arange(1, n + 1), np.zeros((n, 3)) + np.arange(n)[:, None] * [0, 1, 0], masses, inertias,
                 shapes, np.array([1.0]), np.array([mu_t + mu_r]), np.array([0.0]), 1)
    d = dropped_terms(ms)
    assert d.ffrf_frequencies_hz[0] == pytest.approx(np.sqrt((mu_t + mu_r) / mu_t), rel=1e-12)
    assert d.generalized_mass_share[0] == pytest.approx(mu_r / (mu_t + mu_r), rel=1e-12)


def satk_appendage(**changes):
    """The satk bar (NASTRAN SOL 103, PARAM,UNITSYS,MN-MM) as a flexible appendage, units from the deck."""
    data = DATA / "satk_bar"
    return {"name": "bar", "type": "flexible", "nastran_bdf": str(data / "pn_mwe_s-solution_1.dat"),
            "nastran_op2": str(data / "pn_mwe_s-solution_1.op2"), "mode_count": 3, **changes}


def test_an_appendage_straight_from_nastran_results(tmp_path):
    """The satk bar (5 CBAR, 5 kg tip CONM2, clamped at grid 1) as an appendage of a 100 kg hub, its units taken
    from the deck's PARAM,UNITSYS (no nastran_units), against NASTRAN's own numbers in the OP2:

    - the built appendage's frequencies and generalized masses are NASTRAN's LAMA (read here with pyNastran;
      NORM=MASS: 1.0 kg mm^2 = 1e-6 kg m^2): float32, 4 roundings;
    - the spacecraft's centre of mass and inertia at t = 0 (undeformed), as exudyn's system outputs give them,
      are the hub's plus NASTRAN's rigid-body mass matrix RBMASSS of the bar about grid 1 (mass of the grids
      that move, first moment m x_c, inertia about the interface; kg, kg mm, kg mm^2), with the clamped
      grid's own mass (half the first CBAR, at the interface: pyNastran's mass_properties minus RBMASSS's
      mass) added at the joint. Combined by hand with the parallel-axis theorem. Tolerance: NASTRAN's lumped
      CBAR mass also carries the bending rotary inertia rho I L = 1.92e-6 kg m^2 (test_satk_effective_masses_
      against_nastran_tables) that the scenario's default lumping leaves out: 2e-6 kg m^2 absolute on the
      inertia; the centre of mass does not depend on it (float64 sums: 1e-12 m).
    """
    from pyNastran.bdf.mesh_utils.mass_properties import mass_properties
    from pyNastran.op2.op2 import read_op2

    from ggncs_mb.flexible.nastran import read_bdf_model
    from tests.test_nastran import satk_matrices

    hub_mass, hub_inertia, joint = 100.0, np.array([2.0, 3.0, 4.0]), np.array([0.5, 0.2, -0.1])
    scenario = make_scenario(
        environment={"gravity": {"model": "none"}, "solar_radiation": {"shadow": "none"}},
        vehicles={"v": {"body": {"mass_kg": hub_mass, "inertia_kg_m2": hub_inertia.tolist()},
                        "appendages": [satk_appendage(joint={"position_G_m": joint.tolist()})]}},
        spacecraft=[{"name": "sat", "vehicle": "v",
                     "orbit": {"type": "cartesian", "position_km": [7000.0, 0, 0], "velocity_km_s": [0, 0, 0]},
                     "loads": [{"type": "step_torque", "torque_G_N_m": [0.0, 0.0, 0.1], "start_s": 0.1}]}],
        simulation={"duration_s": 0.5, "output_step_s": 0.01})
    built, rec = run_in_memory(scenario)
    modeset = built.spacecraft[0].build.flexible_appendages()[0].modeset
    assert modeset.extra["nastran_units"] == "mm-kg-s"
    op2 = read_op2(str(DATA / "satk_bar" / "pn_mwe_s-solution_1.op2"), debug=None, build_dataframe=False)
    lama = next(iter(op2.eigenvalues.values()))
    np.testing.assert_allclose(modeset.frequencies_hz, np.asarray(lama.cycles)[:3], rtol=4 * 2.0**-24)
    np.testing.assert_allclose(modeset.generalized_masses, np.asarray(lama.generalized_mass)[:3] * 1e-6,
                               rtol=4 * 2.0**-24)
    assert rec["sat/modal_bar"].shape == (51, 3)

    rb = satk_matrices()["RBMASSS"]  # kg, kg mm, kg mm^2 about grid 1 (basic origin), basic = A = G axes
    m_moving = rb[0, 0]
    # first moment from the translation-rotation coupling of D^T M D (u = t + theta x r): M[1, 5] = sum m x,
    # M[0, 5] = -sum m y, M[0, 4] = sum m z
    first_A = np.array([rb[1, 5], -rb[0, 5], rb[0, 4]]) * 1e-3  # kg m
    inertia_A = rb[3:, 3:] * 1e-6  # kg m^2 about the interface
    model = read_bdf_model(DATA / "satk_bar" / "pn_mwe_s-solution_1.dat")
    m_total = float(mass_properties(model)[0])  # kg (mm-kg-s)
    m_clamped = m_total - m_moving
    assert 0.0 < m_clamped < 0.01 * m_total
    mass = hub_mass + m_total
    com_G = (m_total * joint + first_A) / mass  # the hub's centre of mass is the G origin
    np.testing.assert_allclose(rec["sat/system_com_G"][0], com_G, rtol=0, atol=1e-12)

    def shift(m, r):  # parallel axis: inertia of a point mass m at r
        return m * (float(r @ r) * np.eye(3) - np.outer(r, r))

    # the bar about the system centre of mass: its inertia about the interface moved to the joint, then to com
    d = joint - com_G
    c_A = first_A / m_moving
    bar = inertia_A - shift(m_moving, c_A) + shift(m_moving, d + c_A)
    clamped = shift(m_clamped, d)
    inertia = np.diag(hub_inertia) + shift(hub_mass, -com_G) + bar + clamped
    ours = rec["sat/system_inertia_G"][0]
    reference = inertia[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]
    np.testing.assert_allclose(ours, reference, rtol=0, atol=2e-6)
    # the bar's part is resolved: its inertia about the system centre of mass is ~1e-2 kg m^2
    assert np.abs(bar).max() > 1e3 * 2e-6


def test_nastran_units_must_agree_with_the_deck(tmp_path, capsys):
    """A scenario's nastran_units that contradicts the deck's PARAM,UNITSYS is an error at check (exit 2),
    naming the file and the PARAM (satk_bar says MN-MM, i.e. mm-kg-s)."""
    from ggncs_mb.cli import main

    path = write_toml(tmp_path, [satk_appendage(nastran_units="m-kg-s")])
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "pn_mwe_s-solution_1.dat: PARAM,UNITSYS,MN-MM means mm-kg-s, but units='m-kg-s'" in err
    assert "Traceback" not in err


def write_toml(tmp_path, appendages, name="case.toml"):
    """A scenario file with these appendages on a 100 kg hub (for the command line)."""
    import tomli_w

    from tests.helpers import scenario_dict

    data = scenario_dict(environment={"gravity": {"model": "none"}, "solar_radiation": {"shadow": "none"}},
                         vehicles={"v": {"body": {"mass_kg": 100.0, "inertia_kg_m2": [10.0, 10.0, 10.0]},
                                         "appendages": appendages}},
                         spacecraft=[{"name": "sat", "vehicle": "v",
                                      "orbit": {"type": "cartesian", "position_km": [7000.0, 0, 0],
                                                "velocity_km_s": [0, 0, 0]}}],
                         simulation={"duration_s": 0.1, "output_step_s": 0.01})
    path = tmp_path / name
    path.write_text(tomli_w.dumps(data))
    return path


def test_free_free_and_craig_bampton_appendages_are_refused(tmp_path, capsys):
    """Item 3 of issue 10, at the command line (exit 2, the file named, nothing written by run):
    - plate_py, a free-free plate (README; six rigid-body modes, checked to be rigid motions in
      test_nastran.py::test_free_free_sets_are_refused_as_appendages), as an appendage: it used to build and
      float relative to the hub; also with its rigid-body modes left out by modes_band_hz;
    - a mode-set file that says 'cantilevered' but holds plate_py's modes (boundary checked at load);
    - se_test_n11.op4, Craig-Bampton matrices (66 boundary DOF, 39 modes), named as modes_file or nastran_op2:
      refused with the reason (no grids to build the body from)."""
    import dataclasses

    from ggncs_mb.cli import main
    from ggncs_mb.flexible.nastran import read_nastran_modes

    plate = DATA / "plate_py"
    free = {"name": "plate", "type": "flexible", "nastran_bdf": str(plate / "plate_py.dat"),
            "nastran_op2": str(plate / "plate_py.op2"), "nastran_units": "in-lbf-s", "interface_grid": 1}
    cases = {"free.toml": ([free], ["plate_py.dat", "a free-free mode set (boundary 'free': 6 rigid-body (~0 Hz)",
                                    "1 (0 Hz), 2 (0 Hz)"]),
             "band.toml": ([{**free, "modes_band_hz": [1.0, 1e6]}], ["a free-free mode set",
                                                                       "6 rigid-body (~0 Hz) mode(s)"])}
    relabelled = dataclasses.replace(read_nastran_modes(plate / "plate_py.dat", plate / "plate_py.op2", "in-lbf-s",
                                                        interface_grid=1), boundary="cantilevered")
    h5 = relabelled.save(tmp_path / "plate_cantilevered.h5")
    cases["relabelled.toml"] = ([{"name": "plate", "type": "flexible", "modes_file": str(h5)}],
                                [f"{h5}: boundary 'cantilevered' but the mode set has 6 rigid-body"])
    op4 = DATA / "se_test_n11_cb" / "incl" / "se" / "se_test_n11.op4"
    reason = f"{op4}: a Craig-Bampton OP4 (KAA, MAA: 66 boundary DOF of 11 grid(s) and 39 fixed-interface modes"
    cases["op4.toml"] = ([{"name": "se", "type": "flexible", "modes_file": str(op4)}], [reason])
    cases["op4_op2.toml"] = ([{"name": "se", "type": "flexible", "nastran_bdf": str(plate / "plate_py.dat"),
                               "nastran_op2": str(op4), "nastran_units": "m-kg-s"}], [reason])
    for name, (appendages, expected) in cases.items():
        path = write_toml(tmp_path, appendages, name)
        assert main(["check", str(path)]) == 2, name
        err = capsys.readouterr().err
        for text in expected:
            assert text in err, (name, text, err)
        assert "Traceback" not in err
        out = tmp_path / f"out_{name}"
        assert main(["run", str(path), "-o", str(out)]) == 2, name
        assert not out.exists()
        capsys.readouterr()


def test_ffrf_table_with_a_mode_without_translational_mass():
    """A mode that rotates the grids only (a beam's torsion mode) has no mass in the translational FFRF body: the
    table says so in words (NaN in dropped_terms) instead of solving a singular eigenproblem, and the other
    mode keeps its Rayleigh value sqrt(mu / mu_translational) (by hand, as in the test above); a rigid-body
    (0 Hz) mode is named as such."""
    from ggncs_mb.flexible.ffrf_checks import dropped_terms, format_dropped_terms

    n = 5
    shapes = np.zeros((2, n, 6))
    shapes[0, :, 0] = np.linspace(0, 1, n)  # bending: translation and rotation
    shapes[0, :, 5] = 0.3
    shapes[1, 1:, 4] = np.linspace(0, 1, n)[1:]  # torsion about y: rotations only
    masses = np.full(n, 2.0)
    inertias = np.tile(np.eye(3) * 0.5, (n, 1, 1))
    mu_t = float(np.sum(masses * shapes[0, :, 0] ** 2))
    mu_r = float(np.sum(0.5 * 0.3**2 * np.ones(n)))
    mu_torsion = float(np.sum(0.5 * shapes[1, :, 4] ** 2))
    positions = np.arange(n)[:, None] * np.array([0.0, 1.0, 0.0])
    ms = ModeSet(np.arange(1, n + 1), positions, masses, inertias, shapes, np.array([1.0, 3.0]),
                 np.array([mu_t + mu_r, mu_torsion]), np.zeros(2), 1)
    d = dropped_terms(ms)
    assert d.ffrf_frequencies_hz[0] == pytest.approx(np.sqrt((mu_t + mu_r) / mu_t), rel=1e-12)
    assert np.isnan(d.ffrf_frequencies_hz[1]) and d.generalized_mass_share[1] == 1.0
    text = format_dropped_terms(ms)
    assert "no translational modal mass" in text.splitlines()[-1] and "nan" not in text.lower()
    rigid = ModeSet(ms.grid_ids, positions, masses, inertias, shapes[:1], np.array([0.0]), np.array([mu_t + mu_r]),
                    np.zeros(1), 1, "free")
    assert "rigid-body mode" in format_dropped_terms(rigid).splitlines()[-1]


def test_system_mass_properties_follow_the_deformation(tmp_path):
    # Against the G-frame reference's own mass properties at the final state (validation/gframe.py).
    from validation.compare import reference_spacecraft
    from validation.gframe import GFrameModel

    scenario = flexible_satellite(tmp_path, duration=3.0)
    _built, rec = run_in_memory(scenario)
    model = GFrameModel(reference_spacecraft(scenario))
    ref = model.simulate(model.initial_state(), 3.0, t_eval=rec.t)
    props = model.mass_properties(ref.x[-1])
    np.testing.assert_allclose(rec["sat/system_com_G"][-1], props["com_G"], atol=1e-9)
    inertia = rec["sat/system_inertia_G"][-1]
    np.testing.assert_allclose(inertia[:3], np.diag(props["inertia_G"]), rtol=1e-9)
    np.testing.assert_allclose(inertia[3], props["inertia_G"][0, 1], rtol=1e-9, atol=1e-9)
    # the kinetic energy and its rigid-motion and modal-rate parts, as the reference splits them
    energies = model.energies(ref.x[-1])
    for ours, theirs in (("kinetic_energy", "kinetic"), ("kinetic_energy_rigid", "kinetic_rigid"),
                         ("kinetic_energy_elastic", "kinetic_elastic"), ("elastic_energy", "elastic")):
        assert rec[f"sat/{ours}"][-1, 0] == pytest.approx(energies[theirs], rel=1e-7), ours
    # the wings bend (alike, so the centre of mass stays put): the product of inertia Ixy changes
    assert np.ptp(rec["sat/system_inertia_G"][:, 3]) > 1e-6


def test_grid_outputs_are_the_modal_superposition(tmp_path):
    scenario = flexible_satellite(tmp_path, duration=2.0)
    scenario.vehicles["sat"].appendages[0].output_grids = [11]
    built, rec = run_in_memory(scenario)
    app = built.spacecraft[0].build.flexible_appendages()[0]
    eta = rec["sat/modal_wing_plus_y"]
    # the tip grid of the hand-made Ritz wing: shapes[:, -1, 0] per mode, bending in x only
    np.testing.assert_allclose(rec["sat/grid_wing_plus_y_11_u_A"][:, 0], eta @ app.modeset.shapes[:, -1, 0],
                               rtol=1e-12, atol=1e-15)
    assert np.all(rec["sat/grid_wing_plus_y_11_u_A"][:, 1:] == 0.0)
    bad = flexible_satellite(tmp_path)
    bad.vehicles["sat"].appendages[0].output_grids = [999]
    from ggncs_mb.scenario.loader import missing_files

    bad._base_dir = tmp_path
    assert missing_files(bad) == ["vehicles.sat.appendages[0].output_grids: no grid 999 in the mode set"]


def test_central_body_from_a_mesh(tmp_path):
    # A 2 x 1 x 0.5 m box mesh, its centre at (0.3, 0, 0) in G, 400 kg/m^3: the box formulas
    # m (b^2 + c^2) / 12 ... by hand; the same mesh as the drag/SRP surface, about that centre.
    import trimesh

    from ggncs_mb.scenario import ScenarioError, load_scenario
    from ggncs_mb.scenario.loader import scenario_to_toml

    box = trimesh.creation.box(extents=[2.0, 1.0, 0.5])
    box.apply_translation([0.3, 0.0, 0.0])
    box.export(tmp_path / "box.stl")
    scenario = make_scenario(
        vehicles={"v": {"body": {"mesh": {"file": "box.stl", "density_kg_m3": 400.0},
                                 "surface": {"model": "mesh", "mesh_file": "box.stl"}}}},
        spacecraft=[{"name": "sat", "vehicle": "v",
                     "orbit": {"type": "kepler", "semi_major_axis_km": 7000.0, "eccentricity": 0.0,
                               "inclination_deg": 10.0}}],
        environment={"gravity": {"model": "point_mass"}, "solar_radiation": {"pressure": True, "shadow": "none"},
                     "ephemeris": "de421"})
    path = tmp_path / "s.toml"
    path.write_text(scenario_to_toml(scenario))
    loaded = load_scenario(path)
    mass, inertia, com = loaded.vehicles["v"].body.mass_properties(loaded.base_dir)
    m = 400.0 * 2.0 * 1.0 * 0.5
    # STL stores float32 coordinates (6e-8 relative): 1e-6
    assert mass == pytest.approx(m, rel=1e-6)
    np.testing.assert_allclose(np.diag(inertia), [m * (1 + 0.25) / 12, m * (4 + 0.25) / 12, m * (4 + 1) / 12],
                               rtol=1e-6)
    np.testing.assert_allclose(com, [0.3, 0.0, 0.0], atol=1e-6)
    built, rec = run_in_memory(loaded)
    # a box lit on whole faces about its own centre: no torque (facets measured from the centre of mass)
    assert np.linalg.norm(rec["sat/torque_srp_B"][0]) < 1e-6 * np.linalg.norm(rec["sat/force_srp_I"][0])
    assert built.spacecraft[0].mass == pytest.approx(m, rel=1e-6)
    # an open (non-watertight) mesh is a scenario error naming the field
    trimesh.Trimesh(box.vertices, box.faces[:-2]).export(tmp_path / "open.stl")
    path.write_text(scenario_to_toml(scenario).replace("box.stl", "open.stl"))
    with pytest.raises(ScenarioError, match=r"vehicles\.v\.body\.mesh\.file: .*not a closed solid"):
        load_scenario(path)


def test_an_appendage_turned_in_its_joint_is_the_same_as_the_joint_turned(tmp_path):
    """The wing on -y placed two ways: its joint turned 180 deg about z (as built above), or the joint
    aligned and the wing's own axes turned 180 deg about z by orientation_in_joint. For a locked
    joint both put every grid in the same place, so the runs agree to round-off."""
    turned_joint = flexible_satellite(tmp_path, duration=3.0)
    turned_wing = turned_joint.model_copy(deep=True)
    wing = turned_wing.vehicles["sat"].appendages[1]
    wing.orientation_in_joint = wing.joint.orientation
    wing.joint.orientation = type(wing.joint.orientation)()
    _, a = run_in_memory(turned_joint)
    _, b = run_in_memory(turned_wing)
    np.testing.assert_allclose(b["sat/system_inertia_G"], a["sat/system_inertia_G"], rtol=1e-12, atol=1e-9)
    scale = np.max(np.abs(a["sat/omega_B"]))
    np.testing.assert_allclose(b["sat/omega_B"], a["sat/omega_B"], atol=1e-10 * scale)
    np.testing.assert_allclose(b["sat/modal_wing_minus_y"], a["sat/modal_wing_minus_y"], atol=1e-9)


def test_a_rotated_mode_set_keeps_its_modes():
    """ModeSet.rotated: frequencies and generalized masses are unchanged, vectors turn (a turn and its
    inverse give the original back), and so does the mass matrix's rigid-body inertia."""
    from ggncs_mb.frames.quaternion import quat_from_axis_angle, quat_to_matrix
    from ggncs_mb.scenario import load_scenario
    from ggncs_mb.scenario.instantiate import load_appendage_modes

    scenario = load_scenario(Path(__file__).resolve().parents[1] / "scenarios" / "flexible_satellite.toml")
    modes = load_appendage_modes(scenario.vehicles["flexsat"].appendages[0], scenario.base_dir)
    C = quat_to_matrix(quat_from_axis_angle([1.0, 2.0, -0.5], 0.7))
    turned = modes.rotated(C)
    np.testing.assert_array_equal(turned.frequencies_hz, modes.frequencies_hz)
    np.testing.assert_allclose(turned.positions_A, modes.positions_A @ C.T, atol=1e-15)
    back = turned.rotated(C.T)
    np.testing.assert_allclose(back.shapes, modes.shapes, atol=1e-14)
    np.testing.assert_allclose(back.grid_inertias, modes.grid_inertias, atol=1e-14)

    def inertia(m):
        p = m.positions_A
        return np.einsum("k,kij->ij", m.grid_masses, np.einsum("ki,ki->k", p, p)[:, None, None] * np.eye(3)
                         - np.einsum("ki,kj->kij", p, p))
    np.testing.assert_allclose(inertia(turned), C @ inertia(modes) @ C.T, rtol=1e-12, atol=1e-9)


def test_modal_invariants_reproduce_the_sums_over_the_grids():
    """The energy and mass-property channels expand the sums over the grids in the modal
    coordinates once (ggncs_mb.flexible.energy.ModalInvariants). The definitions are the
    sums themselves: 1/2 sum m |v + w x (x + u) + u'|^2 and sum m (|d|^2 I - d d^T) about the
    centre of mass, evaluated here directly on random grids, modes and states. Tolerance: the
    same quantities in double precision, summed in another order (1e-12 relative)."""
    from ggncs_mb.flexible import energy as fe

    rng = np.random.default_rng(7)
    n_grids, n_modes, count = 40, 5, 6
    part = fe.FlexiblePart(rng.uniform(0.5, 2.0, n_grids), rng.normal(size=(n_grids, 3)) * 3.0,
                           rng.normal(size=(n_modes, n_grids, 3)), np.ones(n_modes), np.ones(n_modes))
    hub = fe.RigidPart(100.0, np.zeros(3), np.diag([30.0, 40.0, 50.0]))
    v, w = rng.normal(size=(count, 3)), rng.normal(size=(count, 3))
    eta, eta_dot = rng.normal(size=(count, n_modes)) * 0.1, rng.normal(size=(count, n_modes))
    total, rigid_motion, modal = fe.kinetic_energy_parts(v, w, [hub], [(part, eta, eta_dot)])
    mass, com, inertia = fe.mass_properties([hub], [(part, eta)])
    for k in range(count):
        u = np.einsum("i,inj->nj", eta[k], part.shapes_B)
        u_dot = np.einsum("i,inj->nj", eta_dot[k], part.shapes_B)
        p = part.positions_B + u
        base = v[k] + np.cross(w[k], p)
        hub_energy = 0.5 * hub.mass * v[k] @ v[k] + 0.5 * w[k] @ hub.inertia_cm_B @ w[k]
        expected = hub_energy + 0.5 * np.sum(part.grid_masses * np.sum((base + u_dot) ** 2, axis=1))
        np.testing.assert_allclose(total[k], expected, rtol=1e-12)
        np.testing.assert_allclose(rigid_motion[k], hub_energy + 0.5 * np.sum(part.grid_masses * np.sum(base**2, 1)),
                                   rtol=1e-12)
        np.testing.assert_allclose(modal[k], 0.5 * np.sum(part.grid_masses * np.sum(u_dot**2, axis=1)), rtol=1e-12)
        masses = np.append(part.grid_masses, hub.mass)
        points = np.vstack([p, np.zeros(3)])
        centre = masses @ points / masses.sum()
        d = points - centre
        expected_inertia = hub.inertia_cm_B + np.einsum("n,nij->ij", masses, np.einsum("ni,ni->n", d, d)[:, None, None]
                                                        * np.eye(3) - np.einsum("ni,nj->nij", d, d))
        np.testing.assert_allclose(com[k], centre, rtol=1e-12)
        np.testing.assert_allclose(inertia[k], expected_inertia, rtol=1e-12, atol=1e-9)
    assert mass == pytest.approx(masses.sum(), rel=1e-14)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the last samples' energies overflow, as they should
def test_a_step_too_long_for_the_modes_stops_the_run_and_keeps_its_samples(tmp_path):
    """RK4 is stable up to omega h = 2.8: at h = 1 s the 2 Hz mode (omega h = 12.6) grows by 1e3
    or more per step and overflows within seconds; the run must then stop with a message instead of
    writing NaN to the end. The samples before the failure are kept, their modal coordinates finite."""
    from ggncs_mb.assembly import build
    from ggncs_mb.results import MemoryRecorder
    from ggncs_mb.simulation import Simulation, SimulationError

    scenario = flexible_satellite(tmp_path, duration=400.0)
    scenario.simulation = scenario.simulation.model_copy(update={"solver": "rk44", "step_s": 1.0,
                                                                 "output_step_s": 1.0})
    recorder = MemoryRecorder()
    with pytest.raises(SimulationError, match="no longer finite"):
        Simulation(build(scenario)).run(recorder, progress=False)
    assert 1 < len(recorder.t) < 400
    assert np.isfinite(recorder["sat/modal_wing_plus_y"]).all()


@pytest.mark.parametrize(("joint", "gradient_torque"), [
    ({"type": "fixed"}, False),
    ({"type": "fixed"}, True),
    ({"type": "revolute", "state": "spring", "stiffness_N_m_rad": 1.0e6}, True),  # the kinematic tree
])
def test_an_asymmetric_spacecraft_in_orbit_feels_only_the_gravity_gradient(joint, gradient_torque):
    """A 50 kg panel 3.5 m out on one side of a 1000 kg hub, inertially at rest in a circular
    7000 km orbit. In the orbit plane I_zz theta'' = 3 n^2 dI sin(nt - theta) cos(nt - theta),
    integrated by scipy as the reference, with dI = I_yy - I_xx about the system's centre of mass:
    - node build, gravity-gradient perturbation off: each part is pulled at its own centre of mass,
      so only the parts' offsets turn it (dI = sum m x^2 = 583 kg m^2);
    - node build with the perturbation on: it adds the parts' own inertias (dI = 750 kg m^2);
    - kinematic tree (a stiff spring hinge) with it on: the tree's pull is on the centre of mass
      alone and the perturbation takes the whole system's inertia (dI = 750 kg m^2).
    The quadrupole formula errs by rho / R ~ 1e-6, DOPRI5 at 1e-12 by less; the perturbation is held
    over its 0.05 s interval. Measured: 9e-7, 2e-5 and 2e-4 of the rate reached (the tree's hinge
    gives a little); bounds 1e-5 without the held perturbation, 1e-3 with it.
    The whole weight pulled at the hub's centre instead made a pendulum of the node build, locked to
    the radial direction (rate n = 1e-3 rad/s within a minute)."""
    from scipy.integrate import solve_ivp

    panel = {"name": "panel", "type": "rigid", "mass_kg": 50.0, "inertia_kg_m2": [4.1667, 70.833, 66.667],
             "center_of_mass_A_m": [2.0, 0, 0], "joint": {**joint, "position_G_m": [1.5, 0, 0]}}
    scenario = make_scenario(
        environment={"gravity": {"model": "point_mass", "gravity_gradient_torque": gradient_torque,
                                 "update_interval_s": 0.05}, "solar_radiation": {"shadow": "none"}},
        vehicles={"v": {"body": {"mass_kg": 1000.0, "inertia_kg_m2": [800.0, 900.0, 1000.0]},
                        "appendages": [panel]}},
        spacecraft=[{"name": "sc", "vehicle": "v", "orbit": {"type": "kepler", "semi_major_axis_km": 7000.0,
                                                              "eccentricity": 0.0, "inclination_deg": 0.0}}],
        simulation={"duration_s": 300.0, "solver": "dopri5", "relative_tolerance": 1e-12,
                    "absolute_tolerance": 1e-12, "output_step_s": 10.0})
    built, rec = run_in_memory(scenario)
    assert (built.spacecraft[0].build.kind == "tree") == (joint["type"] == "revolute")
    n = np.sqrt(built.planet.gm / 7.0e6**3)
    x_com = 50.0 * 3.5 / 1050.0
    offsets = 1000.0 * x_com**2 + 50.0 * (3.5 - x_com) ** 2
    d_inertia = offsets + ((900.0 - 800.0) + (70.833 - 4.1667) if gradient_torque else 0.0)
    i_zz = 1000.0 + 66.667 + offsets
    reference = solve_ivp(lambda t, y: [y[1], 1.5 * n**2 * d_inertia / i_zz * np.sin(2.0 * (n * t - y[0]))],
                          (0.0, 300.0), [0.0, 0.0], t_eval=rec.t, rtol=1e-11, atol=1e-14)
    omega_z = rec["sc/omega_B"][:, 2]
    assert np.max(np.abs(rec["sc/omega_B"][:, :2])) < 1e-12  # the motion stays in the orbit plane
    bound = 1e-3 if gradient_torque else 1e-5
    np.testing.assert_allclose(omega_z, reference.y[1], atol=bound * np.max(np.abs(reference.y[1])))


@pytest.mark.parametrize("joint", [{"type": "fixed"}, {"type": "revolute", "state": "spring",
                                                        "stiffness_N_m_rad": 1000.0}])
def test_third_bodies_pull_the_whole_spacecraft_at_its_centre_of_mass(joint):
    """A field force (the Sun's and Moon's differential pull here) acts on every part alike. So on a
    1000 kg hub with a 50 kg panel 3.5 m out (node build with a fixed joint, kinematic tree with a
    spring hinge) in GEO it must (1) turn nothing: the attitude with the third bodies is the one
    without them, to the third bodies' own tidal torque (1e-13 rad/s over 600 s); and (2) move the
    centre of mass as it moves a single 1050 kg body: the displacements the third bodies cause
    (1.1 m in 600 s) agree to 1e-7 m (measured 8e-8; RK4 at 50 ms on both). Applied with the
    central body's mass at its own centre, as before this test, the displacement was 5 % short
    (1000 of 1050 kg) and the node build felt the force's 0.17 m lever arm."""
    panel = {"name": "panel", "type": "rigid", "mass_kg": 50.0, "inertia_kg_m2": [4.1667, 70.833, 66.667],
             "center_of_mass_A_m": [2.0, 0, 0], "joint": {**joint, "position_G_m": [1.5, 0, 0]}}

    def run(third_bodies: bool, multibody: bool):
        environment = {"gravity": {"model": "point_mass"}, "solar_radiation": {"shadow": "none"}}
        if third_bodies:
            environment["third_body"] = {"bodies": ["sun", "moon"]}
        vehicle = ({"body": {"mass_kg": 1000.0, "inertia_kg_m2": [800.0, 900.0, 1000.0]}, "appendages": [panel]}
                   if multibody else {"body": {"mass_kg": 1050.0, "inertia_kg_m2": [800.0, 900.0, 1000.0]}})
        scenario = make_scenario(
            environment=environment, vehicles={"v": vehicle},
            spacecraft=[{"name": "sc", "vehicle": "v", "orbit": {"type": "kepler", "semi_major_axis_km": 42164.0,
                                                                  "eccentricity": 0.0, "inclination_deg": 0.0}}],
            simulation={"duration_s": 600.0, "solver": "rk44", "step_s": 0.05, "output_step_s": 10.0})
        return run_in_memory(scenario)[1]

    with_bodies, without = run(True, True), run(False, True)
    single_with, single_without = run(True, False), run(False, False)
    assert np.max(np.abs(with_bodies["sc/omega_B"] - without["sc/omega_B"])) < 1e-12
    shift = with_bodies["sc/position_I"] - without["sc/position_I"]
    shift_single = single_with["sc/position_I"] - single_without["sc/position_I"]
    assert np.linalg.norm(shift[-1]) > 1.0  # m: the third bodies did pull
    assert np.max(np.linalg.norm(shift - shift_single, axis=1)) < 1e-7


def test_a_flexible_spacecraft_in_orbit_does_not_sag_under_its_own_weight():
    """In free fall a uniform field deforms nothing: the seed's flexible example run in a circular
    7000 km orbit (point-mass gravity) must vibrate as it does without gravity, but for the
    gravity gradient across the wings (3 n^2 / omega_1^2 ~ 1e-6 of their 5 m span). Measured: the
    modal histories differ by 1.4e-5 of their range; bound 1e-4. Pulled at the central body, as
    before this test, the wings were loaded as by a full 8 m/s^2 (a quasi-static deflection of
    g / omega_1^2, metres for the 0.25 Hz mode)."""
    from ggncs_mb.assembly import build
    from ggncs_mb.results import MemoryRecorder
    from ggncs_mb.scenario import load_scenario
    from ggncs_mb.simulation import Simulation

    base = load_scenario(Path(__file__).resolve().parents[1] / "scenarios" / "flexible_satellite.toml")

    def modal_history(in_orbit: bool):
        scenario = base.model_copy(deep=True)
        scenario.simulation = scenario.simulation.model_copy(update={"solver": "rk44", "step_s": 0.025,
                                                                     "output_step_s": 0.05})
        if in_orbit:
            scenario.environment.gravity.model = "point_mass"
            scenario.spacecraft[0].orbit = scenario.spacecraft[0].orbit.model_copy(
                update={"velocity_km_s": [0.0, 7.546, 0.0]})
        recorder = MemoryRecorder()
        Simulation(build(scenario)).run(recorder, progress=False)
        return recorder["flexsat/modal_array_plus_y"]

    free, orbiting = modal_history(False), modal_history(True)
    assert np.max(np.abs(orbiting - free)) < 1e-4 * np.max(np.ptp(free, axis=0))


def test_a_few_weighted_grids_carry_a_uniform_fields_pull_exactly():
    """ggncs_mb.bodies.appendages.field_force_weights: the chosen grids' weighted position must be
    the deformed centre of mass sum m (x + Psi eta) / M for any eta, and their weighted mode shapes
    the modal participation sum m Psi / M (which makes a force there act as a uniform field's pull).
    Checked on the seed's wing (273 grids, 9 modes) for random deformations, to round-off of the
    least-squares weights (1e-10 m on metres, 1e-10 on shapes of order 0.1)."""
    from ggncs_mb.bodies.appendages import field_force_weights

    modes = ModeSet.load(Path(__file__).resolve().parents[1] / "fem_modes" / "solar_array.modeset.h5")
    masses, x, psi = modes.grid_masses, modes.positions_A, modes.shapes[:, :, :3]
    grids, weights = field_force_weights(masses, x, psi)
    assert len(grids) < len(masses) / 4  # the point: far fewer grids than the wing has
    rng = np.random.default_rng(3)
    for eta in rng.normal(size=(5, modes.n_modes)) * 0.01:
        deformed = x + np.einsum("i,inj->nj", eta, psi)
        np.testing.assert_allclose(weights @ deformed[grids], masses @ deformed / masses.sum(), atol=1e-10)
    np.testing.assert_allclose(np.einsum("n,inj->ij", weights, psi[:, grids]),
                               np.einsum("n,inj->ij", masses, psi) / masses.sum(), atol=1e-10)


def test_a_tumbling_flexible_spacecraft_keeps_its_angular_momentum(tmp_path):
    """Torque-free, the angular momentum about the centre of mass is constant: the node build's
    angular_momentum_I channel (from the modal inertia invariants, wings deforming) must hold it
    while the wings vibrate, to DOPRI5's 1e-12 tolerance over 20 s (bound 1e-9, the issue's)."""
    scenario = flexible_satellite(tmp_path, duration=20.0)
    scenario.spacecraft[0].loads = []
    scenario.spacecraft[0].attitude.omega_B_deg_s = [3.0, -2.0, 5.0]
    _built, rec = run_in_memory(scenario)
    h = rec["sat/angular_momentum_I"]
    assert np.max(np.abs(rec["sat/modal_wing_plus_y"])) > 1e-4  # the wings do vibrate
    assert np.max(np.linalg.norm(h - h[0], axis=1)) / np.linalg.norm(h[0]) < 1e-9


@pytest.mark.parametrize("joint", [{"type": "fixed"}, {"type": "revolute", "state": "spring",
                                                        "stiffness_N_m_rad": 1000.0}])
def test_field_forces_do_work_at_the_point_they_pull(joint):
    """Conservation of energy, Delta T = W, for a spinning spacecraft (5 deg/s, a 50 kg panel moving the
    centre of mass 0.17 m off the hub's) in free flight with the Sun's and Moon's pull, no central gravity:
    T is the whole kinetic energy (4.9e9 J with the 3 km/s of translation), W the work of power_external
    (Simpson on 1 s samples). The pull is held once for the whole run (update_interval_s longer than the
    run), so the power has no jump. The field force acts at the system's centre of mass (node build) or on
    the centre-of-mass point (tree), so it works at that point's velocity; taken at the hub's velocity, as
    before this test, the power missed omega . (r x F): 1.7e-3 J over 600 s. What is left is DOPRI5's 1e-12
    and the round-off of T's 4.9e9 J (1e-6 J a sample): measured 1e-5 J; bound 2e-4 J."""
    from scipy.integrate import simpson

    panel = {"name": "panel", "type": "rigid", "mass_kg": 50.0, "inertia_kg_m2": [4.1667, 70.833, 66.667],
             "center_of_mass_A_m": [2.0, 0, 0], "joint": {**joint, "position_G_m": [1.5, 0, 0]}}
    scenario = make_scenario(
        environment={"gravity": {"model": "none"}, "solar_radiation": {"shadow": "none"},
                     "third_body": {"bodies": ["sun", "moon"], "update_interval_s": 1000.0}},
        vehicles={"v": {"body": {"mass_kg": 1000.0, "inertia_kg_m2": [800.0, 900.0, 1000.0]}, "appendages": [panel]}},
        spacecraft=[{"name": "sc", "vehicle": "v",
                     "orbit": {"type": "cartesian", "position_km": [42164.0, 0, 0], "velocity_km_s": [0, 3.07, 0]},
                     "attitude": {"omega_B_deg_s": [0.0, 0.0, 5.0]}}],
        simulation={"duration_s": 600.0, "solver": "dopri5", "relative_tolerance": 1e-12,
                    "absolute_tolerance": 1e-12, "output_step_s": 1.0})
    built, rec = run_in_memory(scenario)
    assert (built.spacecraft[0].build.kind == "tree") == (joint["type"] == "revolute")
    force_I = rec["sc/force_third_body_I"]
    assert np.all(force_I == force_I[0]) and np.linalg.norm(force_I[0]) > 1e-3  # N: held once, and it pulls
    energy = rec["sc/kinetic_energy"][:, 0]
    work = float(simpson(rec["sc/power_external"][:, 0], x=rec.t))
    assert abs(work) > 1e3  # J: the pull did work
    assert abs((energy[-1] - energy[0]) - work) < 2e-4
