"""The ggncs command: exit status 2 and a named field for bad input, nothing written; run, plot, export;
Ctrl-C keeps what was computed."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
import tomli_w

from ggncs_mb.cli import main
from ggncs_mb.results import Results
from tests.helpers import scenario_dict

ROOT = Path(__file__).resolve().parents[1]


def write_scenario(tmp_path, data, name="case.toml"):
    path = tmp_path / name
    path.write_text(tomli_w.dumps(data))
    return path


def bad_cases():
    misspelt = scenario_dict()
    misspelt["spacecraft"][0]["orbit"]["eccentricty"] = misspelt["spacecraft"][0]["orbit"].pop("eccentricity")
    missing = scenario_dict()
    del missing["simulation"]["duration_s"]
    return {
        "misspelt key": (misspelt, "spacecraft[0].orbit.eccentricty"),
        "negative mass": (scenario_dict(vehicles={"bus": {"body": {"mass_kg": -1.0, "inertia_kg_m2": [1, 1, 1]}}}),
                          "vehicles.bus.body.mass_kg"),
        "missing field": (missing, "simulation.duration_s"),
        "triangle inequality": (scenario_dict(vehicles={"bus": {"body": {"mass_kg": 1.0,
                                                                         "inertia_kg_m2": [1, 1, 5]}}}),
                                "vehicles.bus.body.inertia_kg_m2"),
    }


@pytest.mark.parametrize("case", list(bad_cases()))
def test_check_and_run_refuse_bad_input(case, tmp_path, capsys):
    data, field = bad_cases()[case]
    path = write_scenario(tmp_path, data)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: {field}" in err and "Traceback" not in err
    out_dir = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out_dir)]) == 2
    assert not out_dir.exists()


def test_cli_process_exit_status_and_no_traceback(tmp_path):
    data, field = bad_cases()["negative mass"]
    path = write_scenario(tmp_path, data)
    proc = subprocess.run([sys.executable, "-m", "ggncs_mb.cli", "run", str(path), "-o", str(tmp_path / "o")],
                          capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 2
    assert field in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists() and not (tmp_path / "results").exists()


def test_missing_file(tmp_path, capsys):
    assert main(["check", str(tmp_path / "nope.toml")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_check_prints_a_summary(capsys):
    assert main(["check", str(ROOT / "scenarios" / "molniya.toml")]) == 0
    out = capsys.readouterr().out
    assert "a 26555.000 km, e 0.722200, i 63.4000 deg" in out and "period 11.9627 h" in out


@pytest.mark.parametrize("name, kind, why", [
    ("flexible_satellite", "node", "share the central body's node"),
    ("hinged_panels", "tree", "one kinematic tree"),
    ("flexible_array_drive", "joints", "bodies on revolute joints"),
])
def test_check_prints_the_build_and_why(name, kind, why, capsys):
    """`ggncs check` names the build each spacecraft gets and the reason. Reference: the README's
    scenario table and DESIGN's Multi-body section, which state these facts (flexible arrays on locked
    joints on the central body's node; the hinged panels as a kinematic tree; flexible arrays on
    driven hinges in the joints build), not the code that chooses."""
    assert main(["check", str(ROOT / "scenarios" / f"{name}.toml")]) == 0
    lines = [line.strip() for line in capsys.readouterr().out.splitlines() if line.strip().startswith("build ")]
    assert len(lines) == 1 and lines[0].startswith(f"build {kind}: ") and why in lines[0], lines


def test_run_plot_export(tmp_path, capsys):
    data = scenario_dict(outputs={"plots": ["ground_track", "orbital_elements", "energy", "attitude"],
                                  "csv_channels": ["sat/position_I"]})
    path = write_scenario(tmp_path, data)
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out)]) == 0
    results = Results.load(out / "test.h5")
    assert results.complete and results.metadata["status"] == "completed"
    assert results.metadata["scenario_toml"] == path.read_text()
    for name in ("ground_track", "orbital_elements", "energy", "attitude"):
        assert (out / f"{name}.png").stat().st_size > 10_000
    header = (out / "test.csv").read_text().splitlines()[0]
    assert header == "time [s],sat/position_I[0] [m],sat/position_I[1] [m],sat/position_I[2] [m]"
    assert not list(out.glob("*.part*"))

    assert main(["plot", str(out / "test.h5"), "-o", str(tmp_path / "p"), "--only", "ground_track"]) == 0
    assert (tmp_path / "p" / "ground_track.png").exists()
    assert main(["export", str(out / "test.h5"), "sat/q_IB", "-o", str(tmp_path / "q.csv")]) == 0
    assert len((tmp_path / "q.csv").read_text().splitlines()) == len(results.time) + 1
    capsys.readouterr()
    assert main(["export", str(out / "test.h5"), "sat/nothing"]) == 2
    assert "no channel 'sat/nothing'" in capsys.readouterr().err
    assert main(["plot", str(path)]) == 2  # a TOML file is not a results file


def test_ctrl_c_keeps_what_was_computed(tmp_path):
    # A run of 200 days (about a minute of wall time) interrupted after a few seconds.
    data = scenario_dict(simulation={"duration_s": 200 * 86400.0, "output_step_s": 60.0})
    path = write_scenario(tmp_path, data)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "ggncs_mb.cli", "run", str(path), "-o", str(out), "-q"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    part = out / "test.h5.part"
    while not part.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and stdout.startswith("interrupted")
    with h5py.File(out / "test.h5", "r") as f:
        assert f.attrs["status"] == "interrupted" and not f.attrs["complete"]
    results = Results.load(out / "test.h5")
    assert 10 < len(results.time) < 200 * 1440
    assert results.time[-1] == pytest.approx(60.0 * (len(results.time) - 1))
    assert os.path.getsize(out / "test.h5") > 0 and not part.exists()


def test_every_scenario_checks(capsys):
    for path in sorted((ROOT / "scenarios").glob("*.toml")):
        assert main(["check", str(path)]) == 0, path
    assert "spherical_harmonics 20x20" in capsys.readouterr().out


def test_perturbed_scenario_runs_with_its_plots(tmp_path):
    # the shipped leo_perturbed scenario, shortened to 2 h: every channel and plot it asks for
    from ggncs_mb.pipeline import run_scenario
    from ggncs_mb.scenario import load_scenario

    scenario = load_scenario(ROOT / "scenarios" / "leo_perturbed.toml")
    scenario.simulation.duration_s = 7200.0
    outcome = run_scenario(scenario, tmp_path, progress=False)
    results = Results.load(outcome.results_path)
    channels = set(results.channels["sat"])
    assert {"altitude", "density", "mach", "dynamic_pressure", "B_B", "sun_B", "eclipse"} <= channels
    assert {"force_drag_I", "force_srp_I", "force_third_body_I", "force_gravity_harmonics_I",
            "torque_gravity_gradient_B", "torque_magnetic_torque_B"} <= channels
    eclipse = results["sat/eclipse"][:, 0]
    assert eclipse.min() == 0.0 and eclipse.max() == 1.0  # a sun-synchronous 500 km orbit in March: eclipses
    for name in scenario.outputs.plots:
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000


def test_env_figures(tmp_path, capsys):
    assert main(["env", "sun", "--year", "2001", "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "March equinox      2001-03-20 13:" in out
    assert main(["env", "magnetic", "--year", "1995", "-o", str(tmp_path)]) == 0
    assert main(["env", "atmosphere", "-o", str(tmp_path)]) == 0
    for name in ("sun_2001.png", "magnetic_1995.png", "us76_profile.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    assert main(["env", "magnetic", "--year", "1850", "-o", str(tmp_path)]) == 2


def _tree(root):
    return sorted(str(p.relative_to(root)) for p in Path(root).rglob("*"))


def _output_cases(tmp_path):
    (tmp_path / "a_file.txt").write_text("mine")
    (tmp_path / "taken" / "test.h5").mkdir(parents=True)
    cases = {"-o names a file": (tmp_path / "a_file.txt", "is a file"),
             "-o under a file": (tmp_path / "a_file.txt" / "out", "is a file"),
             "<name>.h5 is a folder": (tmp_path / "taken", "is a folder, where the results file goes"),
             # mkdir in /proc fails for every user, root too (a pseudo file system)
             "unwritable folder": (Path("/proc/ggncs-out"), "cannot write there")}
    if os.geteuid() != 0:  # root writes into a folder whatever its mode
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        cases["read-only folder"] = (locked / "out", "cannot write there")
    return cases


@pytest.mark.parametrize("case", ["-o names a file", "-o under a file", "<name>.h5 is a folder", "unwritable folder"]
                         + (["read-only folder"] if os.geteuid() != 0 else []))
def test_output_paths_are_refused_before_the_run(case, tmp_path, capsys):
    out, what = _output_cases(tmp_path)[case]
    path = write_scenario(tmp_path, scenario_dict())
    before = _tree(tmp_path)
    assert main(["run", str(path), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"ggncs: error: -o: {out}") and what in err and "Traceback" not in err
    assert _tree(tmp_path) == before and (tmp_path / "a_file.txt").read_text() == "mine"


@pytest.mark.parametrize("name,what", [("..", "not only dots"), ("x" * 300, "at most 100 characters"),
                                       ("a\x00b", "no control characters")])
def test_scenario_names_that_cannot_name_a_file(name, what, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = write_scenario(tmp_path, scenario_dict(scenario={"name": name}))
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: scenario.name: expected" in err and what in err
    assert _tree(tmp_path) == ["case.toml"]


def test_results_file_names_are_safe(tmp_path, monkeypatch, capsys):
    """A scenario name with spaces (the shipped 'Basilisk hinged-panel case') names its default
    results folder and files with '_' for every run of other characters than letters, digits,
    '.', '-' and '_'."""
    from ggncs_mb.runner import file_stem

    assert file_stem("Basilisk hinged-panel case") == "Basilisk_hinged-panel_case"
    assert file_stem("é  (v2)") == "v2" and file_stem("...") == "scenario"
    monkeypatch.chdir(tmp_path)
    data = scenario_dict(scenario={"name": "my first run"}, simulation={"duration_s": 20.0, "output_step_s": 10.0},
                         outputs={"plots": [], "csv_channels": ["sat/position_I"]})
    assert main(["run", str(write_scenario(tmp_path, data))]) == 0
    assert _tree(tmp_path / "results") == ["my_first_run", "my_first_run/my_first_run.csv",
                                           "my_first_run/my_first_run.h5"]
    assert Results.load(tmp_path / "results/my_first_run/my_first_run.h5").metadata["scenario_name"] == "my first run"


class _FailingSolver:
    """exudyn's solver, raising exudyn's own InternalError at the third call of SolveSteps (the
    interval from 20 to 30 s at a 10 s output step)."""

    def __init__(self, solver):
        self._solver, self._calls = solver, 0

    def __getattr__(self, name):
        return getattr(self._solver, name)

    def SolveSteps(self, mbs, settings):
        import exudyn as exu

        self._calls += 1
        if self._calls == 3:
            raise exu.InternalError("CSolverExplicit: an internal error\nwith a second line")
        return self._solver.SolveSteps(mbs, settings)


@pytest.fixture
def failing_solver(monkeypatch):
    import ggncs_mb.simulation as simulation

    make = simulation._make_solver
    monkeypatch.setattr(simulation, "_make_solver", lambda name: _FailingSolver(make(name)))


def test_an_exudyn_error_is_one_line_and_leaves_no_results(tmp_path, capsys, failing_solver):
    path = write_scenario(tmp_path, scenario_dict())
    out = tmp_path / "out" / "deeper"
    assert main(["run", str(path), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("ggncs: the run failed: exudyn stopped at t = 20 s with InternalError: CSolverExplicit: "
                          "an internal error; no results were written (--keep-failed keeps what was computed)")
    assert _tree(tmp_path) == ["case.toml"]


def test_keep_failed_keeps_the_samples_with_status_failed(tmp_path, capsys, failing_solver):
    path = write_scenario(tmp_path, scenario_dict())
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out), "--keep-failed"]) == 1
    assert "what was computed is in" in capsys.readouterr().err
    with h5py.File(out / "test.h5", "r") as f:
        assert f.attrs["status"] == "failed" and not f.attrs["complete"]
        assert f.attrs["error"].startswith("SimulationError: exudyn stopped at t = 20 s with InternalError")
        np.testing.assert_array_equal(f["time"][()], [0.0, 10.0, 20.0])  # the samples before the failing step


def test_any_failure_is_one_line_and_debug_shows_the_traceback(tmp_path, capsys, monkeypatch):
    import ggncs_mb.simulation as simulation

    def broken(self, t, due, ctx):
        raise ValueError("a bug somewhere\nmore text")

    monkeypatch.setattr(simulation.Simulation, "update_loads", broken)
    path = write_scenario(tmp_path, scenario_dict())
    assert main(["run", str(path), "-o", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    assert err == ("ggncs: the run failed: ValueError: a bug somewhere; no results were written (--keep-failed "
                   "keeps what was computed)\n")
    with pytest.raises(ValueError, match="a bug somewhere"):
        main(["run", str(path), "-o", str(tmp_path / "o"), "--debug"])
    monkeypatch.setattr("ggncs_mb.cli.describe", lambda scenario: 1 / 0)
    assert main(["check", str(path)]) == 1
    expected = "ggncs: failed: ZeroDivisionError: division by zero (--debug shows the traceback)\n"
    assert capsys.readouterr().err == expected


def test_sigterm_keeps_what_was_computed(tmp_path):
    """SIGTERM (what a batch system or `kill` sends) is handled like Ctrl-C: every sample computed
    is in the results, status 'interrupted', the sampled times are the schedule's."""
    data = scenario_dict(simulation={"duration_s": 200 * 86400.0, "output_step_s": 60.0})
    path = write_scenario(tmp_path, data)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "ggncs_mb.cli", "run", str(path), "-o", str(out), "-q"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    part = out / "test.h5.part"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:  # until the writer has flushed samples to the file
        if part.exists():
            try:
                with h5py.File(part, "r", locking=False) as f:
                    if len(f["time"]) > 0:
                        break
            except (OSError, KeyError):
                pass
        time.sleep(0.1)
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and stdout.startswith("interrupted")
    results = Results.load(out / "test.h5")
    assert results.metadata["status"] == "interrupted" and not results.complete
    n = len(results.time)
    assert 256 <= n < 200 * 1440  # at least the first flushed batch
    np.testing.assert_array_equal(results.time, 60.0 * np.arange(n))
    assert stdout.startswith(f"interrupted: {60.0 * (n - 1):.6g} s simulated") and f"{n} samples" in stdout


GNC_WITH_A_TRACE = """
from pathlib import Path
Path(__file__).with_name("imported.txt").write_text("the user's code ran")
from ggncs_mb.avionics.ports import Commands


class Hold:
    def __init__(self, config):
        self.telemetry_channels = []

    def step(self, t, measurements):
        return Commands()

    def telemetry(self):
        return {}
"""


def _user_code_scenario(folder, custom_class):
    from tests.test_closed_loop import PYRAMID, free_flyer, wheeled

    data = free_flyer(wheeled(PYRAMID), {"custom_class": custom_class, "allow_user_code": True},
                      duration=2.0, output=1.0)
    return write_scenario(folder, data)


def test_user_code_runs_only_when_the_command_line_says_so(tmp_path, capsys):
    (tmp_path / "my_gnc.py").write_text(GNC_WITH_A_TRACE)
    path = _user_code_scenario(tmp_path, "my_gnc.py:Hold")
    marker = tmp_path / "imported.txt"
    assert main(["check", str(path)]) == 0  # the file's allow_user_code = true alone imports nothing
    assert "user class my_gnc.py:Hold at 10 Hz (not imported: --allow-user-code" in capsys.readouterr().out
    assert not marker.exists()
    assert main(["run", str(path), "-o", str(tmp_path / "out")]) == 2
    assert "runs Python code; allow it with --allow-user-code" in capsys.readouterr().err
    assert not marker.exists() and not (tmp_path / "out").exists()
    assert main(["check", str(path), "--allow-user-code"]) == 0 and marker.exists()
    marker.unlink()
    assert main(["run", str(path), "-o", str(tmp_path / "out"), "--allow-user-code", "--no-plots"]) == 0
    assert marker.exists()

    from ggncs_mb.assembly import build
    from ggncs_mb.scenario import load_scenario
    from ggncs_mb.scenario.instantiate_avionics import AvionicsBuildError

    marker.unlink()
    with pytest.raises(AvionicsBuildError, match="allow_user_code=True"):
        build(load_scenario(path))  # the Python API: off unless asked for
    assert not marker.exists()
    build(load_scenario(path, allow_user_code=True))
    assert marker.exists()


def test_user_code_outside_the_scenario_folder_needs_an_absolute_path(tmp_path, capsys):
    (tmp_path / "my_gnc.py").write_text(GNC_WITH_A_TRACE)
    folder = tmp_path / "scenarios"
    folder.mkdir()
    path = _user_code_scenario(folder, "../my_gnc.py:Hold")
    assert main(["check", str(path), "--allow-user-code"]) == 2
    assert "'../my_gnc.py' is outside the scenario's folder; give its absolute path" in capsys.readouterr().err
    assert not (tmp_path / "imported.txt").exists()
    path = _user_code_scenario(folder, f"{tmp_path / 'my_gnc.py'}:Hold")
    assert main(["check", str(path), "--allow-user-code"]) == 0
    assert (tmp_path / "imported.txt").exists()


def test_messages_do_not_echo_the_files_they_name(tmp_path, capsys):
    """A user class that does not compile, a mesh or table file that is not one: the message
    names the file and what is wrong, never its text."""
    (tmp_path / "secret.py").write_text("password = 's3cr3t' +\n")
    path = _user_code_scenario(tmp_path, "secret.py:X")
    assert main(["check", str(path), "--allow-user-code"]) == 2
    err = capsys.readouterr().err
    assert "could not import 'secret.py'" in err and "s3cr3t" not in err


def test_progress_lines_when_stderr_is_not_a_terminal(tmp_path):
    data = scenario_dict(simulation={"duration_s": 600.0, "output_step_s": 10.0})
    path = write_scenario(tmp_path, data)
    proc = subprocess.run([sys.executable, "-m", "ggncs_mb.cli", "run", str(path), "-o", str(tmp_path / "o")],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.splitlines()
    assert [line.split("%")[0].split()[-1] for line in lines] == [str(p) for p in range(10, 101, 10)]
    assert all(" s simulated, " in line and " s wall, about " in line and line.endswith(" s left") for line in lines)
    assert lines[4].startswith("ggncs:  50 %  300 of 600 s simulated")
    quiet = subprocess.run([sys.executable, "-m", "ggncs_mb.cli", "run", str(path), "-o", str(tmp_path / "q"), "-q"],
                           capture_output=True, text=True)
    assert quiet.returncode == 0 and quiet.stderr == ""


def test_the_python_api_prints_no_progress_by_default(tmp_path, capfd):
    from ggncs_mb.pipeline import run_scenario
    from tests.helpers import make_scenario

    run_scenario(make_scenario(simulation={"duration_s": 600.0, "output_step_s": 10.0}), tmp_path, plots=False)
    assert capfd.readouterr().err == ""


def test_a_huge_value_is_refused_at_check(tmp_path, capsys):
    """A circular equatorial orbit of semi_major_axis_km = 1e300 (found by the fuzz test): v^2 is
    lost beside GM / r, the state reads back as parabolic and check failed computing its elements.
    Numbers above 1e50 (the Sun's GM is 1.3e20 m^3/s^2) are refused in every field."""
    data = scenario_dict()
    data["spacecraft"][0]["orbit"] = {"type": "kepler", "semi_major_axis_km": 1e300, "eccentricity": 0.0,
                                      "inclination_deg": 0.0}
    path = write_scenario(tmp_path, data)
    assert main(["check", str(path)]) == 2
    assert capsys.readouterr().err == (f"ggncs: error: {path}: spacecraft[0].orbit.semi_major_axis_km: expected "
                                       "magnitudes up to 1e+50\n")


def test_a_run_whose_results_would_be_too_large_is_refused(tmp_path, capsys, monkeypatch):
    """The size is counted before the run: 61 output samples (600 s every 10 s) of time, the 13
    state values (position 3, velocity 3, q_IB 4, omega_B 3) and 7 of the environment (sun_B 3,
    eclipse, altitude, latitude, longitude), 8 bytes each: 61 x 21 x 8 = 10248 bytes. A limit one
    byte under is refused, nothing written; at the size it runs."""
    import ggncs_mb.runner as runner

    path = write_scenario(tmp_path, scenario_dict())
    monkeypatch.setattr(runner, "MAX_RESULTS_BYTES", 61 * 21 * 8 - 1)
    assert main(["run", str(path), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"{path}: simulation.output_step_s: the results would hold 61 samples of 21 values" in err
    assert not (tmp_path / "out").exists()
    monkeypatch.setattr(runner, "MAX_RESULTS_BYTES", 61 * 21 * 8)
    assert main(["run", str(path), "-o", str(tmp_path / "out")]) == 0


def test_a_real_exudyn_internal_error_is_one_line(tmp_path):
    """A torque of 1e30 N m on a 500 kg bus: its rate overflows in the first step and exudyn's own
    gravity connector raises its InternalError ('length = 0'); the process (not only main())
    prints one line, exit 1."""
    data = scenario_dict()
    data["spacecraft"][0]["loads"] = [{"type": "step_torque", "torque_G_N_m": [1e30, 1e30, 0.0]}]
    path = write_scenario(tmp_path, data)
    proc = subprocess.run([sys.executable, "-m", "ggncs_mb.cli", "run", str(path), "-o", str(tmp_path / "o")],
                          capture_output=True, text=True)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    (line,) = proc.stderr.splitlines()
    assert line.startswith("ggncs: the run failed: exudyn stopped at t = ") and "InternalError" in line
    assert not (tmp_path / "o").exists()


def test_a_reader_that_goes_away_gets_no_traceback():
    """``ggncs modes FILE | head -1``: the pipe closes after one line. Python raises BrokenPipeError on the
    next write and again when it flushes stdout at exit; neither may reach the user as a traceback."""
    proc = subprocess.run(f"{sys.executable} -m ggncs_mb.cli modes {ROOT}/fem_modes/solar_array.modeset.h5 | head -1",
                          shell=True, capture_output=True, text=True, cwd=ROOT)
    assert len(proc.stdout.splitlines()) == 1
    assert "Traceback" not in proc.stderr and "BrokenPipe" not in proc.stderr, proc.stderr
