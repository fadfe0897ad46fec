"""Fuzzing the scenario files: every shipped scenario, mutated one value or key at a time, either
is refused with exit status 2 and a message that names the field, or checks (and runs) cleanly.

A mutation picks one place of a scenario (a value, a table, an array element) and replaces it with a
value of the wrong type, NaN, an infinity, a negative, zero, a huge or a tiny number, an empty string
or array, nests it in an array, or removes it, or adds an unknown key beside it. Most examples go
through ``ggncs check`` in this process (``main(argv)``, its output captured); a few of those that
pass the check are run, the duration cut to three output steps. What may not happen is a traceback: the CLI turns any
exception that is not the user's into exit status 1 and a one-line message, so exit status 1 from
``check``, or from ``run`` for anything but exudyn's or the solver's diagnosis of a state grown
beyond what it can integrate (a huge but finite torque, rate or mass), is a bug found.

The examples are drawn from a fixed seed (``derandomize``) so that the suite is repeatable;
``GGNCS_FUZZ_EXAMPLES=5000 GGNCS_FUZZ_RANDOM=1 pytest tests/test_fuzz_scenarios.py`` searches wider.
"""

from __future__ import annotations

import contextlib
import copy
import io
import math
import os
import re
import tempfile
import tomllib
from pathlib import Path
from typing import Any

import tomli_w
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from ggncs_mb.cli import main
from ggncs_mb.scenario.loader import _path_text

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
EXAMPLES = int(os.environ.get("GGNCS_FUZZ_EXAMPLES", "0"))
RANDOM = bool(os.environ.get("GGNCS_FUZZ_RANDOM"))


def _absolute_files(value: Any) -> Any:
    """File names of the shipped scenarios made absolute, so that a mutated copy elsewhere finds them."""
    if isinstance(value, dict):
        return {k: _absolute_files(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_absolute_files(v) for v in value]
    if isinstance(value, str) and "/" in value and (SCENARIOS / value).exists():
        return str((SCENARIOS / value).resolve())
    return value


SHIPPED = {p.stem: _absolute_files(tomllib.loads(p.read_text(encoding="utf-8")))
           for p in sorted(SCENARIOS.glob("*.toml"))}


def _places(value: Any, path: tuple = ()) -> list[tuple]:
    """Every path into a scenario: tables, arrays and their elements, values."""
    places = [path] if path else []
    if isinstance(value, dict):
        for key, item in value.items():
            places += _places(item, (*path, key))
    elif isinstance(value, list):
        for k, item in enumerate(value):
            places += _places(item, (*path, k))
    return places


MUTATIONS = ("string", "empty_string", "bool", "list", "table", "nan", "inf", "-inf", "negative", "zero",
             "huge", "tiny", "big_int", "empty_list", "nest", "remove", "unknown_key")


def _mutate(value: Any, kind: str) -> Any:
    number = value if isinstance(value, int | float) and not isinstance(value, bool) else 1.0
    return {"string": "x", "empty_string": "", "bool": True, "list": [1, "a"], "table": {"x": 1.0},
            "nan": math.nan, "inf": math.inf, "-inf": -math.inf, "negative": -abs(number) or -1.0, "zero": 0,
            "huge": 1e300, "tiny": 1e-300, "big_int": 2**62, "empty_list": [], "nest": [value]}[kind]


@st.composite
def mutated_scenarios(draw) -> tuple[str, tuple, str, dict]:
    name = draw(st.sampled_from(sorted(SHIPPED)))
    data = copy.deepcopy(SHIPPED[name])
    path = draw(st.sampled_from(_places(data)))
    kind = draw(st.sampled_from(MUTATIONS))
    parent = data
    for key in path[:-1]:
        parent = parent[key]
    leaf = path[-1]
    if kind == "remove":
        del parent[leaf]
    elif kind == "unknown_key":
        target = parent[leaf] if isinstance(parent[leaf], dict) else parent
        if not isinstance(target, dict):
            kind, parent[leaf] = "nest", [parent[leaf]]
        else:
            target["zz_unknown"] = 1.0
    else:
        parent[leaf] = _mutate(parent[leaf], kind)
    return name, path, kind, data


def _cli(argv: list[str]) -> tuple[int, str]:
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            status = main(argv)
        except SystemExit as exc:  # argparse
            status = exc.code
    return status, err.getvalue()


def _names_the_field(err: str, path: tuple, kind: str) -> bool:
    """The message names the mutated field: its path, its key, or (an array element, a table
    checked as a whole) the key of the table or array it is in."""
    if kind == "unknown_key":
        return "zz_unknown" in err
    keys = [str(k) for k in path if isinstance(k, str)]
    return _path_text(path) in err or any(key in err or key.removesuffix("s") in err for key in keys[-2:])


def _write(data: dict, folder: str) -> Path | None:
    try:
        text = tomli_w.dumps(data)
    except (TypeError, ValueError):  # a mutation TOML cannot hold (none so far)
        return None
    path = Path(folder) / "mutated.toml"
    path.write_text(text, encoding="utf-8")
    return path


def _check_examples() -> int:
    return EXAMPLES or 180


@settings(max_examples=_check_examples(), deadline=None, derandomize=not RANDOM, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(mutated_scenarios())
def test_a_mutated_scenario_is_refused_with_its_field_named_or_checks(case):
    name, path, kind, data = case
    with tempfile.TemporaryDirectory() as folder:
        scenario = _write(data, folder)
        if scenario is None:
            return
        status, err = _cli(["check", str(scenario)])
    where = f"{name}: {kind} at {_path_text(path)}"
    assert "Traceback" not in err, where
    assert status in (0, 2), f"{where}: exit {status}: {err}"
    if status == 2:
        assert err.startswith(f"ggncs: error: {scenario}"), f"{where}: {err}"
        assert _names_the_field(err, path, kind), f"{where}: the message does not name the field: {err}"


# the run cases skip the flexible scenarios' 3 s first build of 273 grids and the year-long ones
RUN_SCENARIOS = ("hinged_panels", "molniya", "nadir_pointing", "nadir_pointing_realistic", "leo_perturbed")


@settings(max_examples=max(EXAMPLES // 20, 8), deadline=None, derandomize=not RANDOM, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much])
@given(mutated_scenarios().filter(lambda case: case[0] in RUN_SCENARIOS))
def test_a_mutated_scenario_runs_cleanly_or_is_refused(case):
    name, path, kind, data = case
    simulation = data.get("simulation")
    if isinstance(simulation, dict) and path[:2] != ("simulation", "duration_s"):
        step = simulation.get("output_step_s", 60.0)  # the schema's default when the mutation removed it
        if isinstance(step, int | float) and not isinstance(step, bool) and 0 < step < 1e6:
            simulation["duration_s"] = 3 * step
    with tempfile.TemporaryDirectory() as folder:
        scenario = _write(data, folder)
        assume(scenario is not None and _cli(["check", str(scenario)])[0] == 0)  # run what passes the check
        status, err = _cli(["run", str(scenario), "-o", str(Path(folder) / "out"), "-q", "--no-plots"])
    where = f"{name}: {kind} at {_path_text(path)}"
    assert "Traceback" not in err, where
    assert status in (0, 1, 2), f"{where}: exit {status}: {err}"
    if status == 2:
        assert _names_the_field(err, path, kind), f"{where}: the message does not name the field: {err}"
    if status == 1:  # only a diagnosed end of the integration (a finite value too large for it), no exception
        assert re.match(r"ggncs: the run failed: (exudyn stopped at t = |the state is no longer finite at t = "
                        r"|solver \w+ failed at t = |at t = \S+ s: )", err) and err.count("\n") == 1, f"{where}: {err}"
