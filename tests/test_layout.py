"""The data flow the README's Layout section states (scenario -> models -> exudyn system ->
simulation -> results -> post), checked on the imports of the source itself: the pure models never
import exudyn or the results, the run never imports post/, and post/ never reaches back into the
scenario's model factories. The reference is the README's table, not the code."""

from __future__ import annotations

import ast
from pathlib import Path

import erfa
import numpy as np
import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "ggncs_mb"


def _imports(path: Path) -> set[str]:
    """Absolute names of every module ``path`` imports (relative imports resolved), at any depth."""
    module = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    package = module.rsplit(".", 1)[0] if path.name != "__init__.py" else module
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[:len(parts) - node.level + 1] + ([base] if base else []))
            names.add(base)
            names |= {f"{base}.{alias.name}" for alias in node.names}
    return names


def _files(*parts: str) -> list[Path]:
    path = PACKAGE.joinpath(*parts)
    return sorted(path.rglob("*.py")) if path.is_dir() else [path]


@pytest.mark.parametrize("package", ["frames", "environment", "avionics"])
def test_pure_models_import_neither_exudyn_nor_results(package):
    for path in _files(package):
        bad = {n for n in _imports(path) if n.split(".")[0] == "exudyn" or n.startswith("ggncs_mb.results")
               or n.startswith("ggncs_mb.outputs")}
        assert not bad, f"{path.relative_to(PACKAGE)} imports {sorted(bad)}"


@pytest.mark.parametrize("module", ["assembly.py", "simulation.py", "runner.py", "builds", "outputs", "links"])
def test_the_run_does_not_import_post(module):
    for path in _files(module):
        bad = {n for n in _imports(path) if n.startswith("ggncs_mb.post")}
        assert not bad, f"{path.relative_to(PACKAGE)} imports {sorted(bad)}"


def test_post_reads_results_not_the_model_factories():
    for path in _files("post"):
        bad = {n for n in _imports(path) if n.startswith("ggncs_mb.scenario.instantiate")
               or n.split(".")[0] == "exudyn" or n.startswith(("ggncs_mb.assembly", "ggncs_mb.simulation"))}
        assert not bad, f"{path.relative_to(PACKAGE)} imports {sorted(bad)}"


def test_a_results_file_holds_the_models_the_run_used(tmp_path):
    """The planet, its rotation and the gravity come back from the file's values: the Earth's GM as
    the scenario states it and its rotation as erfa's IAU 2006/2000A GCRS -> ITRS matrix (c2t06a)
    at the file's epoch; the hourly-grid interpolation of the precession-nutation errs by under
    1e-10 rad (frames/planet_rotation.py), hence the tolerance."""
    from ggncs_mb.pipeline import run_scenario
    from ggncs_mb.results import Results
    from tests.helpers import make_scenario

    scenario = make_scenario(environment={"gravity": {"model": "zonal", "degree": 2}},
                             simulation={"duration_s": 60.0, "output_step_s": 30.0})
    models = Results.load(run_scenario(scenario, tmp_path, plots=False).results_path).models()
    assert models.planet.gm == scenario.central_body.planet().gm
    assert set(models.gravity.zonal_j) == {2} and models.gravity.mu == models.planet.gm
    t = 1800.0
    jd_tt = models.epoch.jd_tt
    jd_ut1 = models.epoch.jd_ut1
    reference = erfa.c2t06a(jd_tt[0], jd_tt[1] + t / 86400.0, jd_ut1[0], jd_ut1[1] + t / 86400.0, 0.0, 0.0)
    assert np.max(np.abs(models.rotation.C_FI(np.array([t]))[0] - reference)) < 1e-9
