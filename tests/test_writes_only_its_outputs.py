"""A run and a validation write only into their output folder: nothing in the working directory.

exudyn's solvers write ``solution/coordinatesSolution.txt`` into the working directory unless told
not to (``SimulationSettings().solution.file.write`` is True by default; such a file was once
committed by mistake). The reference here is the file system itself: after each command the working
directory holds exactly the output folder named on the command line.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import tomli_w

from ggncs_mb.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_run_and_validate_write_nothing_into_the_working_directory(tmp_path, monkeypatch, capsys):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    text = (ROOT / "scenarios" / "flexible_satellite.toml").read_text()
    data = tomllib.loads(text.replace('modes_file = "../fem_modes/', f'modes_file = "{ROOT}/fem_modes/'))
    data["simulation"].update({"duration_s": 0.2, "output_step_s": 0.05})
    data["outputs"] = {"plots": []}
    scenario = tmp_path / "seed43.toml"
    scenario.write_text(tomli_w.dumps(data))
    assert main(["run", str(scenario), "-o", "out"]) == 0
    assert sorted(p.name for p in work.iterdir()) == ["out"]
    assert main(["validate", str(scenario), "-o", "val", "--duration", "0.2"]) in (0, 1)
    assert sorted(p.name for p in work.iterdir()) == ["out", "val"]
    capsys.readouterr()
