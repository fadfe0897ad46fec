"""`ggncs validate` refuses what its reference cannot model and reports every row it does not compare
(issue 10, item 5).

The reference is validation/gframe.py: a free-floating spacecraft (central body, rigid and modal
appendages on fixed, locked, free and spring joints, wheels with motor torques, step torques),
started at rest. What it leaves out (gravity, environment loads, the closed loop, drives, wheel
friction and limits, a second spacecraft) is listed in its module docstring; a scenario holding
one of them must end with exit status 2 and a message naming the scenario file and the field, not
with FAIL rows and NaN. A history that does not move in either formulation has no range to be
relative to: it must say "no motion", not pass with an error of 0 / 1.
"""

from __future__ import annotations

import copy
import re
import tomllib
from pathlib import Path

import pytest
import tomli_w

from ggncs_mb.cli import main

ROOT = Path(__file__).resolve().parents[1]
SEED = ROOT / "scenarios" / "flexible_satellite.toml"  # seed 4.3: hub, two flexible arrays, 1 N m from 1 s


def seed_data() -> dict:
    data = tomllib.loads(SEED.read_text(encoding="utf-8"))
    for app in data["vehicles"]["flexsat"]["appendages"]:
        app["modes_file"] = str((SEED.parent / app["modes_file"]).resolve())
    return data


def wheel(**changes) -> dict:
    return {"name": "rw", "axis_G": [0.0, 0.0, 1.0], "mass_kg": 5.0, "spin_inertia_kg_m2": 0.05,
            "transverse_inertia_kg_m2": 0.03, **changes}


def _set(data: dict, path: str, value) -> None:
    keys = path.split(".")
    for key in keys[:-1]:
        data = data.setdefault(key, {})
    data[keys[-1]] = value


def validate_passing(data: dict, scenario: Path, capsys) -> str:
    """``ggncs validate`` on ``data`` written to ``scenario``: exit status 0; what it printed."""
    scenario.write_text(tomli_w.dumps(data), encoding="utf-8")
    assert main(["validate", str(scenario), "-o", str(scenario.parent)]) == 0
    return capsys.readouterr().out


MUTATIONS = {  # what the reference cannot model: the field the message must name
    "gravity": ("environment.gravity.model", "point_mass", "environment.gravity.model"),
    "atmosphere": ("environment.atmosphere.model", "exponential", "environment.atmosphere.model"),
    "magnetic": ("environment.magnetic_field.model", "dipole", "environment.magnetic_field.model"),
    "radiation": ("environment.solar_radiation.pressure", True, "environment.solar_radiation.pressure"),
    "third_body": ("environment.third_body.bodies", ["moon"], "environment.third_body.bodies"),
    "friction": ("vehicles.flexsat.wheels", [wheel(viscous_friction_N_m_s_rad=1e-4)],
                 "vehicles.flexsat.wheels[0].viscous_friction_N_m_s_rad"),
    "wheel_limit": ("vehicles.flexsat.wheels", [wheel(max_torque_N_m=0.1)],
                    "vehicles.flexsat.wheels[0].max_torque_N_m"),
    "rotating": ("spacecraft.0.attitude", {"omega_B_deg_s": [0.0, 0.0, 1.0]}, "spacecraft[0].attitude"),
    "engine": ("vehicles.flexsat.engines", [{"name": "kick", "thrust_N": 10.0, "isp_s": 300.0, "direction_B": [1, 0, 0],
                                             "propellant_kg": 1.0, "ignition": {"at_s": 0.1}}],
               "vehicles.flexsat.engines"),
}


@pytest.mark.parametrize("case", sorted(MUTATIONS))
def test_validate_refuses_what_the_reference_cannot_model(case, tmp_path, capsys):
    """Before: gravity was refused without naming the field; the environment loads and wheel
    friction ran and compared against a reference without them."""
    path, value, field = MUTATIONS[case]
    data = seed_data()
    if path.startswith("spacecraft.0."):
        _set(data["spacecraft"][0], path.removeprefix("spacecraft.0."), value)
    else:
        _set(data, path, value)
    if case in ("atmosphere", "radiation"):  # the loads need a surface to act on
        data["vehicles"]["flexsat"]["body"]["surface"] = {"model": "cannonball", "area_m2": 4.0}
    if case == "gravity":
        data["spacecraft"][0]["orbit"] = {"type": "cartesian", "position_km": [7000.0, 0, 0],
                                          "velocity_km_s": [0.0, 7.5, 0.0]}
    scenario = tmp_path / f"{case}.toml"
    scenario.write_text(tomli_w.dumps(data), encoding="utf-8")
    assert main(["validate", str(scenario), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert str(scenario) in err and field in err, err
    assert not (tmp_path / "out").exists()  # refused before anything ran


@pytest.mark.parametrize("stem, field", [("flexible_slew", "[avionics]"),
                                          ("flexible_array_drive", "joint.state = 'driven'"),
                                          ("hinged_panels", "environment.gravity.model")])
def test_validate_refuses_the_shipped_scenarios_it_cannot_compare(stem, field, tmp_path, capsys):
    """The closed loop (flexible_slew: before, it ran and its histories were compared with a
    reference without GNC), drives and gravity."""
    scenario = ROOT / "scenarios" / f"{stem}.toml"
    assert main(["validate", str(scenario), "--duration", "0.5", "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert str(scenario) in err and field in err and "Traceback" not in err


def test_validate_reports_no_motion_instead_of_passing(tmp_path, capsys):
    """The seed example stopped at 0.5 s, before its torque starts at 1 s: nothing moves. The
    histories have no range to be relative to, no work is done: those rows are reported as not
    compared, with the reason, in the printed table and in the report (before: they passed with an
    error of 0 relative to a fallback range of 1, and the energy rows were left out silently).
    The mass matrix and the frequencies, which need no motion, are still compared."""
    assert main(["validate", str(SEED), "--duration", "0.5", "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    report = (tmp_path / "validation_report.md").read_text(encoding="utf-8")
    for row in ("central body angular rate history", "modal coordinate histories"):
        assert re.search(rf"skip\s+{row}.*no motion", out), out
        assert re.search(rf"\| {row} \| — \| — \| not compared \| no motion", report), report
    for row in ("energy balance \\(exudyn\\)", "energy balance \\(reference\\)"):
        assert re.search(rf"skip\s+{row}.*W = 0", out), out
        assert re.search(rf"\| {row} \| — \| — \| not compared \| no work done", report)
    assert re.search(r"pass\s+system mass matrix at rest", out)
    assert re.search(r"pass\s+coupled eigenfrequencies", out)


def test_validate_reports_the_momentum_row_it_skips(tmp_path, capsys, monkeypatch):
    """The seed example's step torque acts from 1 s: the angular momentum is not conserved, and the
    row says so instead of being left out (before: no momentum row and no word about it). The
    report's figures have a legend on every panel and units on every axis (before: the modal
    differences had neither); a '|' in a detail is escaped so the Markdown table keeps its columns."""
    from ggncs_mb.post import figure_files

    saved = []
    original = figure_files.save_figure
    monkeypatch.setattr(figure_files, "save_figure", lambda fig, path, dpi=40: (saved.append(fig), original(
        fig, path, dpi=dpi))[1])
    assert main(["validate", str(SEED), "--duration", "1.2", "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert re.search(r"skip\s+angular momentum.*step_torque", out), out
    assert re.search(r"pass\s+energy balance \(exudyn\)", out)
    report = (tmp_path / "validation_report.md").read_text(encoding="utf-8")
    assert "| angular momentum (exudyn, torque-free) | — | — | not compared |" in report
    for line in report.splitlines():
        if line.startswith("| energy balance (exudyn)"):
            assert len(re.findall(r"(?<!\\)\|", line)) == 6, line  # five cells
    assert len(saved) == 2  # angular rate; modal coordinates
    for fig in saved:
        for ax in fig.axes:
            assert ax.get_legend() is not None, ax.get_title()
            assert re.search(r"\[[^\]]+\]", ax.get_ylabel()), ax.get_ylabel()
        assert re.search(r"\[s\]", fig.axes[-1].get_xlabel())


def test_a_flat_reference_beside_a_moving_run_fails():
    """A history compared with a reference that does not move is relative to exudyn's own range:
    an error of 1 (a failure), never the 0 / 1.0 fallback that passed."""
    import numpy as np

    from validation.compare import history

    t = np.linspace(0.0, 1.0, 11)
    moving = np.column_stack([1e-3 * t, 0 * t, 0 * t])
    row = history("rate", moving, np.zeros_like(moving))
    assert not row.passed and row.error == pytest.approx(1.0)
    flat = history("rate", np.zeros_like(moving), np.zeros_like(moving))
    assert flat.skipped.startswith("no motion") and flat.passed and flat.status == "skipped"
    assert copy.copy(flat).error != flat.error  # NaN: no number is claimed for a row not compared


def test_validate_a_rigid_appendage_reports_the_rows_it_has_no_data_for(tmp_path, capsys):
    """A hub with a rigid panel on a fixed joint (node build), a 1 N m step torque: no elastic
    frequency and no modal coordinate. Before: 'zero-size array to reduction operation' as a
    scenario error (exit 2). Now those rows say why they are not compared; the mass matrix, the rate
    history (against the reference's rigid-body solution, 1e-6 of its range) and the energy balance
    are compared."""
    data = seed_data()
    data["vehicles"]["flexsat"]["appendages"] = [{
        "name": "panel", "type": "rigid", "mass_kg": 50.0, "inertia_kg_m2": [4.0, 70.0, 66.0],
        "center_of_mass_A_m": [2.0, 0.0, 0.0], "joint": {"type": "fixed", "position_G_m": [1.5, 0.0, 0.0]}}]
    data["spacecraft"][0]["loads"] = [{"type": "step_torque", "torque_G_N_m": [0.0, 0.0, 1.0], "start_s": 0.5}]
    data["simulation"].update({"duration_s": 2.0, "output_step_s": 0.05})
    out = validate_passing(data, tmp_path / "rigid.toml", capsys)
    assert re.search(r"skip\s+coupled eigenfrequencies.*rigid-body motion only", out), out
    assert re.search(r"skip\s+modal coordinate histories.*no flexible appendage", out)
    for row in ("system mass matrix at rest", "central body angular rate history", r"energy balance \(exudyn\)"):
        assert re.search(rf"pass\s+{row}", out), (row, out)


def test_validate_a_single_rigid_body_says_what_it_cannot_compare(tmp_path, capsys):
    """The seed hub alone, no appendage (a single rigid body: no energy or momentum channels).
    Before: a KeyError traceback. Now the rate history is compared (Euler's equations in the
    reference, 1e-6 of its range) and the energy and momentum rows say why they are not."""
    data = seed_data()
    data["vehicles"]["flexsat"]["appendages"] = []
    data["simulation"].update({"duration_s": 1.5, "output_step_s": 0.05})
    out = validate_passing(data, tmp_path / "hub.toml", capsys)
    assert re.search(r"pass\s+central body angular rate history", out), out
    for row in (r"energy balance \(exudyn\)", r"angular momentum \(exudyn, torque-free\)"):
        assert re.search(rf"skip\s+{row}.*single rigid body", out), (row, out)


def test_validate_checks_conservation_of_a_torque_free_tree_started_at_rest():
    """Two hinged panels released from spring preloads of 5 and -3 deg, no load (kinematic tree):
    the total angular momentum is zero and must stay so, and the spring energy turns into kinetic
    energy with no work from outside. Before, both rows were left out without a word (zero momentum
    at the start, no external work). Conservation laws, with the issue's bounds: momentum 1e-9 of
    the largest |I omega| (measured 1e-14), energy 1e-6 of the largest T (measured 2e-8, Simpson's
    rule on the 0.05 s samples of the joint power)."""
    from ggncs_mb.scenario import scenario_from_dict
    from tests.test_joints import free_floating, hinged_panels
    from validation.compare import compare

    data = free_floating(hinged_panels("spring", angle1=5.0, angle2=-3.0), loads=[], duration=3.0, step=0.005,
                         output=0.05)
    rows = {r.name: r for r in compare(scenario_from_dict(data))[0]}
    momentum, energy = rows["angular momentum (exudyn, torque-free)"], rows["energy balance (exudyn)"]
    assert not momentum.skipped and momentum.passed and "exchanged" in momentum.detail
    assert not energy.skipped and energy.passed and "max T" in energy.detail
    assert all(r.passed for r in rows.values()), [r for r in rows.values() if not r.passed]


def _seed_with_torque_window(start_s: float, end_s: float, duration_s: float = 3.0):
    from ggncs_mb.scenario import scenario_from_dict

    data = seed_data()
    data["spacecraft"][0]["loads"] = [{"type": "step_torque", "torque_G_N_m": [0.0, 0.0, 1.0],
                                       "start_s": start_s, "end_s": end_s}]
    data["simulation"]["duration_s"] = duration_s
    return scenario_from_dict(data)


def test_energy_balance_holds_across_a_torque_switched_on_and_off():
    """The seed example with its 1 N m on from 0.5 s to 2 s: the energy balance is a conservation law
    (Delta(T + V) = W) and must hold to the issue's 1e-6 in both formulations. Simpson's rule straight
    across the switch-off, where the power jumps by tau . omega, was 1.9e-3 off; integrated stretch by
    stretch with the power just before the switch it is limited by DOPRI5's 1e-12 tolerance and
    Simpson's h^4 error on the 10 ms samples (measured 9.5e-9)."""
    from validation.compare import compare

    rows = {r.name: r for r in compare(_seed_with_torque_window(0.5, 2.0))[0]}
    for name in ("energy balance (exudyn)", "energy balance (reference)"):
        assert not rows[name].skipped and rows[name].passed, rows[name]


def test_energy_balance_says_why_when_a_switch_falls_between_samples():
    """A switch at 2.005 s, between the 10 ms samples, cannot be integrated across to 1e-6: the row says
    so instead of failing or passing."""
    from validation.compare import compare

    rows = {r.name: r for r in compare(_seed_with_torque_window(0.5, 2.005))[0]}
    assert "between output samples" in rows["energy balance (exudyn)"].skipped
