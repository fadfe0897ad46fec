"""Campaigns (issue 14): the campaign file, the per-run seeds and draws, the Dask runner, records and resume.

The references: the draws against scipy's distributions (Kolmogorov-Smirnov), the runs' kept values against
the same scenario built and run by hand here with the values set in its dict (not through the campaign
code), the parachute's inflation event against its documented timing (trigger time + inflation_time_s), and
the cluster runs against serial calls of the same runs (the issue's bit-identity requirement).
"""

from __future__ import annotations

import json
import math
import os
import signal

import numpy as np
import pandas as pd
import pytest
import tomli_w
from scipy import stats

from ggncs_mb.campaign.execute import run_one
from ggncs_mb.campaign.sampling import PathError, draws, get_value, run_count, run_inputs, set_value, split_path
from ggncs_mb.campaign.schema import CampaignError, load_campaign, parse_campaign
from ggncs_mb.campaign.store import output_folder, read_records, start_folder, write_record, write_table
from ggncs_mb.cli import main
from tests.helpers import scenario_dict

R_POLE = 6356752.314245
INFLATION_S = 0.4
STOP_DELAY_S = 3.0


def _base(duration_s: float = 8.0) -> dict:
    """A 50 kg capsule over the pole at 3 km falling at 20 m/s, a main parachute on a timer (test_parachute's)."""
    return scenario_dict(
        environment={"gravity": {"model": "point_mass"},
                     "atmosphere": {"model": "exponential", "rho0_kg_m3": 1.225, "scale_height_km": 7.249,
                                    "corotating": False}},
        vehicles={"capsule": {"body": {"mass_kg": 50.0, "inertia_kg_m2": [10.0, 10.0, 10.0]},
                              "parachutes": [{"name": "main", "drag_area_m2": 20.0, "inflation_time_s": INFLATION_S,
                                              "trigger": {"at_s": 1.0}}]}},
        spacecraft=[{"name": "lander", "vehicle": "capsule",
                     "orbit": {"type": "cartesian", "position_km": [0.0, 0.0, (R_POLE + 3000.0) / 1e3],
                               "velocity_km_s": [0.0, 0.0, -0.02]}}],
        simulation={"duration_s": duration_s, "output_step_s": 0.5,
                    "stop": [{"when": "after_event", "event": "parachute_inflated", "parachute": "main",
                              "delay_s": STOP_DELAY_S}]})


CAMPAIGN = """
[campaign]
name = "capsule dispersion"
scenario = "base.toml"
runs = {runs}
seed = 20261222

[[parameters]]
path = "vehicles.capsule.parachutes[0].trigger.at_s"
distribution = "uniform"
low = 0.5
high = 3.0

[[parameters]]
path = "vehicles.capsule.parachutes[0].drag_area_m2"
distribution = "normal"
mean = 1.0
std = 0.05
scale = true

[[parameters]]
path = "environment.atmosphere.rho0_kg_m3"
distribution = "lognormal"
median = 1.225
sigma = 0.05

[keep]
final = ["lander/velocity_I[2]", "lander/altitude"]
extrema = ["lander/velocity_I"]
at_events = [{{ event = "parachute_inflated", parachute = "main", channels = ["lander/velocity_I[2]"] }}]
"""


def _write(tmp_path, text: str, base: dict | None = None):
    (tmp_path / "base.toml").write_text(tomli_w.dumps(base if base is not None else _base()))
    path = tmp_path / "c.toml"
    path.write_text(text)
    return path


def _without_wall(record: dict) -> dict:
    return {k: v for k, v in record.items() if k != "wall_s"}


def _by_hand(campaign, k: int, seed: int) -> dict:
    """The base scenario dict with run k's drawn values set here by hand (not through the campaign's
    path setting) and its seed."""
    values = draws(campaign, k)
    data = _base()
    chute = data["vehicles"]["capsule"]["parachutes"][0]
    chute["trigger"]["at_s"] = values["vehicles.capsule.parachutes[0].trigger.at_s"]
    chute["drag_area_m2"] = 20.0 * values["vehicles.capsule.parachutes[0].drag_area_m2"]
    data["environment"]["atmosphere"]["rho0_kg_m3"] = values["environment.atmosphere.rho0_kg_m3"]
    data["simulation"]["seed"] = seed
    return data


def test_a_run_keeps_what_the_same_scenario_run_by_hand_gives(tmp_path):
    """Run 3's record against the base scenario with run 3's values set by hand in its dict and run here;
    its inflation event at the drawn trigger time + inflation_time_s (the parachute's documented timing,
    exact: the trigger is a timer on the held loads' update instants, 0.05 s apart, and the draw is
    rounded to them: the tolerance)."""
    campaign = load_campaign(_write(tmp_path, CAMPAIGN.format(runs=4)))
    record = run_one(campaign, 3)
    assert record["status"] == "ok", record["error"]
    data = _by_hand(campaign, 3, record["seed"])
    chute = data["vehicles"]["capsule"]["parachutes"][0]
    from ggncs_mb.assembly import build
    from ggncs_mb.results import MemoryRecorder
    from ggncs_mb.scenario import scenario_from_dict
    from ggncs_mb.simulation import Simulation

    rec = MemoryRecorder()
    assert Simulation(build(scenario_from_dict(data))).run(rec).status == "stopped"
    out = record["outputs"]
    assert record["inputs"]["vehicles.capsule.parachutes[0].drag_area_m2"] == chute["drag_area_m2"]
    assert out["out:lander/velocity_I[2]:final"] == rec["lander/velocity_I"][-1, 2]
    assert out["out:lander/altitude:final"] == rec["lander/altitude"][-1, 0]
    speed = np.linalg.norm(rec["lander/velocity_I"], axis=1)
    assert (out["out:lander/velocity_I:min"], out["out:lander/velocity_I:max"]) == (speed.min(), speed.max())
    t_inflated = out["event:parachute_inflated:main"]
    assert t_inflated == pytest.approx(chute["trigger"]["at_s"] + INFLATION_S, abs=0.05 + 1e-9)
    assert out["out:parachute_inflated:main:lander/velocity_I[2]"] == pytest.approx(
        np.interp(t_inflated, rec.t, rec["lander/velocity_I"][:, 2]), rel=1e-12)
    assert out["stop:condition"] == "after_event" and rec.t[-1] < 8.0  # the stop ended it, its record kept
    assert out["stop:time_s"] == pytest.approx(t_inflated + STOP_DELAY_S, abs=0.5)  # at an output instant


def test_the_draws_follow_their_distributions_and_depend_on_master_seed_and_run_only(tmp_path):
    """2000 runs' draws (no simulation) against scipy's CDFs by Kolmogorov-Smirnov, each at p > 1e-3 (the
    seed is fixed, so this is one deterministic sample: a 1-in-1000 level that a wrong law, e.g. a std
    read as a variance, fails with p ~ 0); a truncated normal stays within its bounds; run k's draws are
    the same computed alone, in reverse order, or after other runs; choice weights give their shares."""
    text = """
[campaign]
name = "draws"
scenario = "base.toml"
runs = 2000
seed = 7
[[parameters]]
path = "simulation.duration_s"
distribution = "normal"
mean = 10.0
std = 2.0
[[parameters]]
path = "simulation.output_step_s"
distribution = "truncated_normal"
mean = 1.0
std = 0.5
low = 0.5
high = 2.0
[[parameters]]
path = "vehicles.capsule.body.mass_kg"
distribution = "lognormal"
median = 50.0
sigma = 0.1
[[parameters]]
path = "spacecraft[0].name"
distribution = "choice"
values = ["a", "b", "c"]
weights = [0.5, 0.3, 0.2]
"""
    campaign = load_campaign(_write(tmp_path, text))
    rows = [draws(campaign, k) for k in range(2000)]
    normal = [r["simulation.duration_s"] for r in rows]
    trunc = [r["simulation.output_step_s"] for r in rows]
    logn = [r["vehicles.capsule.body.mass_kg"] for r in rows]
    assert stats.kstest(normal, stats.norm(10.0, 2.0).cdf).pvalue > 1e-3
    assert stats.kstest(trunc, stats.truncnorm(-1.0, 2.0, 1.0, 0.5).cdf).pvalue > 1e-3
    assert stats.kstest(logn, stats.lognorm(0.1, scale=50.0).cdf).pvalue > 1e-3
    assert min(trunc) >= 0.5 and max(trunc) <= 2.0
    shares = [sum(r["spacecraft[0].name"] == v for r in rows) / 2000 for v in "abc"]
    for share, p in zip(shares, (0.5, 0.3, 0.2), strict=True):  # 4 binomial standard deviations
        assert abs(share - p) < 4 * math.sqrt(p * (1 - p) / 2000)
    assert [draws(campaign, k) for k in (1999, 5, 0)] == [rows[1999], rows[5], rows[0]]
    other = load_campaign(_write(tmp_path, text.replace("seed = 7", "seed = 8")))
    assert draws(other, 5) != rows[5]


def test_a_grid_design_runs_the_cartesian_product_first_parameter_slowest(tmp_path):
    """Two grid parameters of 3 and 2 values: 6 runs, in itertools.product's order; a Monte Carlo
    parameter beside them is drawn per run."""
    text = """
[campaign]
name = "grid"
scenario = "base.toml"
design = "grid"
[[parameters]]
path = "vehicles.capsule.parachutes[0].drag_area_m2"
distribution = "grid"
values = [10.0, 20.0, 30.0]
[[parameters]]
path = "vehicles.capsule.parachutes[0].trigger.at_s"
distribution = "grid"
values = [1.0, 2.0]
[[parameters]]
path = "vehicles.capsule.body.mass_kg"
distribution = "uniform"
low = 40.0
high = 60.0
"""
    campaign = load_campaign(_write(tmp_path, text))
    assert run_count(campaign) == 6
    got = [tuple(draws(campaign, k).values())[:2] for k in range(6)]
    assert got == [(10.0, 1.0), (10.0, 2.0), (20.0, 1.0), (20.0, 2.0), (30.0, 1.0), (30.0, 2.0)]
    masses = {draws(campaign, k)["vehicles.capsule.body.mass_kg"] for k in range(6)}
    assert len(masses) == 6 and all(40.0 <= m <= 60.0 for m in masses)


def test_a_sobol_design_maps_salibs_saltelli_rows_through_each_inverse_cdf(tmp_path):
    """design = 'sobol', N = 8, D = 2: N (D + 2) = 32 runs, run k being row k of SALib's Saltelli sample
    (sobol.sample, scrambled, seeded with the master seed, called here directly) mapped by each parameter's
    inverse CDF (scipy's ppf: uniform, and a normal)."""
    from SALib.sample import sobol

    text = """
[campaign]
name = "sobol"
scenario = "base.toml"
design = "sobol"
runs = 8
seed = 11
[[parameters]]
path = "vehicles.capsule.parachutes[0].trigger.at_s"
distribution = "uniform"
low = 0.5
high = 3.0
[[parameters]]
path = "vehicles.capsule.body.mass_kg"
distribution = "normal"
mean = 50.0
std = 2.0
"""
    campaign = load_campaign(_write(tmp_path, text))
    assert run_count(campaign) == 32
    rows = sobol.sample({"num_vars": 2, "names": ["a", "b"], "bounds": [[0.0, 1.0]] * 2}, 8,
                        calc_second_order=False, scramble=True, seed=11)
    for k in (0, 5, 31):
        got = list(draws(campaign, k).values())
        assert got[0] == pytest.approx(0.5 + 2.5 * rows[k, 0], rel=1e-15)
        assert got[1] == pytest.approx(stats.norm.ppf(rows[k, 1], 50.0, 2.0), rel=1e-15)
    assert main(["campaign", "check", str(tmp_path / "c.toml")]) == 0
    with pytest.raises(CampaignError, match=r"campaign\.runs: expected a power of 2"):
        parse_campaign(text.replace("runs = 8", "runs = 10"))


def test_scenario_paths_read_and_set_dotted_keys_and_list_indices():
    """The issue's example path on a hand-written dict; a missing key or index names the path up to it."""
    data = {"vehicles": {"lander": {"parachutes": [{"drag_area_m2": 1.0}, {"drag_area_m2": 2.0}]}}}
    path = "vehicles.lander.parachutes[1].drag_area_m2"
    assert split_path(path) == ["vehicles", "lander", "parachutes", 1, "drag_area_m2"]
    assert get_value(data, path) == 2.0
    set_value(data, path, 5.0)
    assert data["vehicles"]["lander"]["parachutes"][1]["drag_area_m2"] == 5.0
    set_value(data, "vehicles.lander.parachutes[0].inflation_time_s", 0.3)  # a field left at its default
    assert data["vehicles"]["lander"]["parachutes"][0]["inflation_time_s"] == 0.3
    with pytest.raises(PathError, match=r"vehicles\.lander\.parachutes\[2\]: no such entry"):
        set_value(data, "vehicles.lander.parachutes[2].drag_area_m2", 1.0)
    with pytest.raises(PathError, match=r"vehicles\.rover: not in the base scenario"):
        set_value(data, "vehicles.rover.body.mass_kg", 1.0)


BAD = [
    ("runs = {runs}\n", "", "campaign.runs: required with design = 'monte_carlo'"),
    ('design = "grid"', "", "campaign.runs: not with design = 'grid'"),
    ('distribution = "uniform"', 'distribution = "uniforme"', "parameters[0].distribution: expected"),
    ("std = 0.05", "sigma_x = 0.05", "parameters[1].sigma_x: unknown key"),
    ("std = 0.05", "std = -1.0", "parameters[1].std: expected greater than 0 (got -1.0)"),
    ("high = 3.0", "high = 0.1", "parameters[0]: high: expected above low"),
    ("sigma = 0.05", "sigma = 0.05\nmean = 1.0", "parameters[2]: mean: not a field of distribution = 'lognormal'"),
    ('final = ["lander/velocity_I[2]", "lander/altitude"]', 'final = ["altitude"]',
     "keep: altitude: expected 'SPACECRAFT/CHANNEL'"),
    ("seed = 20261222", "seed = -3", "campaign.seed: expected greater than or equal to 0"),
    ('scenario = "base.toml"', 'scenario = "nothere.toml"', "campaign.scenario:"),
    ("vehicles.capsule.parachutes[0].trigger.at_s", "vehicles.capsule.parachutes[3].trigger.at_s",
     r"parameters[0].path: vehicles.capsule.parachutes[3]: no such entry"),
    ("vehicles.capsule.parachutes[0].drag_area_m2", "vehicles.capsule.parachutes[0].drag_areaa",
     "parameters[1].path: vehicles.capsule.parachutes[0].drag_areaa: not in the base scenario"),
    ("trigger.at_s", "trigger.at_ss", "parameters[0] (vehicles.capsule.parachutes[0].trigger.at_ss): run 0's value "),
    ("trigger.at_s", "trigger.at_ss", "trigger.at_ss: unknown key; did you mean 'at_s'?"),
    ('"lander/altitude"]', '"lander/altitud"]', "keep.final: no channel 'lander/altitud' in the runs' results; "
                                                "did you mean 'lander/altitude'?"),
    ('"lander/velocity_I[2]"] }', '"lander/velocity_I[3]"] }', "keep.at_events[0].channels: 'lander/velocity_I[3]': "
                                                              "lander/velocity_I has 3 components"),
    ("low = 0.5", "low = -3.0", "parameters[0] (vehicles.capsule.parachutes[0].trigger.at_s): run "),
]


@pytest.mark.parametrize(("old", "new", "message"), BAD)
def test_bad_campaign_files_are_refused_naming_the_field(tmp_path, capsys, old, new, message):
    """Each fault alone in the good campaign file: `ggncs campaign check` exits 2, naming the file and the
    field (a refused value: the parameter, found by validating the scenario with that value alone)."""
    good = CAMPAIGN.format(runs=4)
    text = (good.replace("runs = 4\n", "") if old.startswith("runs") else
            good.replace("runs = 4", 'design = "grid"').replace('distribution = "uniform"\nlow = 0.5\nhigh = 3.0',
                                                                'distribution = "grid"\nvalues = [1.0]')
            if old.startswith("design") else good.replace(old, new, 1))
    if old.startswith("design"):
        text = text.replace("[campaign]", "[campaign]\nruns = 3")
    path = _write(tmp_path, text)
    assert main(["campaign", "check", str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and message in err, err


def _serial(campaign, runs):
    return {k: _without_wall(run_one(campaign, k)) for k in runs}


def test_a_failing_run_is_recorded_and_the_campaign_goes_on(tmp_path):
    """A grid whose second drag area is negative (the scenario refuses it): that run's record is 'failed'
    with the scenario's message naming the field, the others 'ok'; the table has one row per run."""
    text = CAMPAIGN.format(runs=1).replace("runs = 1\n", 'design = "grid"\n').replace(
        'distribution = "normal"\nmean = 1.0\nstd = 0.05\nscale = true',
        'distribution = "grid"\nvalues = [20.0, -4.0, 30.0]')
    campaign = load_campaign(_write(tmp_path, text, _base(duration_s=4.0)))
    folder = output_folder(campaign)
    start_folder(campaign, folder, resume=False)
    for k in range(run_count(campaign)):
        write_record(folder, run_one(campaign, k))
    frame = pd.read_parquet(write_table(campaign, folder))
    assert frame["run"].tolist() == [0, 1, 2]
    assert frame["status"].tolist() == ["ok", "failed", "ok"]
    assert "parachutes[0].drag_area_m2" in frame["error"][1]
    assert frame["in:vehicles.capsule.parachutes[0].drag_area_m2"].tolist() == [20.0, -4.0, 30.0]
    assert np.isnan(frame["out:lander/altitude:final"][1]) and frame["out:lander/altitude:final"][2] > 0


def test_a_campaign_on_one_worker_gives_the_serial_runs_bit_for_bit(tmp_path):
    """`ggncs campaign run --workers 1` (a LocalCluster of one process) against run_one called here in this
    process for the same runs: the records (inputs, seeds, kept values) equal to the bit; a run into the
    same folder again is refused (resume is the way); a resume with nothing missing runs nothing; a changed
    base scenario or campaign file is refused at resume."""
    path = _write(tmp_path, CAMPAIGN.format(runs=4))
    campaign = load_campaign(path)
    assert main(["campaign", "run", str(path), "--workers", "1", "-q"]) == 0
    folder = output_folder(campaign)
    got = {k: _without_wall(r) for k, r in read_records(folder).items()}
    assert got == _serial(campaign, range(4))
    assert main(["campaign", "run", str(path), "-q"]) == 2
    assert main(["campaign", "resume", str(path), "-q"]) == 0  # nothing missing: no run, the table again
    (tmp_path / "base.toml").write_text(tomli_w.dumps(_base(duration_s=7.0)))
    assert main(["campaign", "resume", str(path), "-q"]) == 2
    (tmp_path / "base.toml").write_text(tomli_w.dumps(_base()))
    path.write_text(CAMPAIGN.format(runs=5))
    assert main(["campaign", "resume", str(path), "-q"]) == 2


def test_a_killed_worker_and_an_interrupted_campaign_lose_nothing_and_resume_to_the_serial_results(tmp_path):
    """A LocalCluster of 2 worker processes: after the first record one worker process is killed (SIGKILL;
    Dask reruns its task elsewhere), after the fourth the campaign is interrupted (KeyboardInterrupt, as
    Ctrl-C); every record written until then is whole; the resume runs only the missing runs (and the
    ones the first pass recorded stay as they were); at the end every run is there exactly once, in the
    records and in the table, equal to the serial run of the same seeds to the bit."""
    from dask.distributed import Client, LocalCluster

    from ggncs_mb.campaign.dask_runner import run_campaign
    from ggncs_mb.campaign.store import pending_runs

    n = 8
    path = _write(tmp_path, CAMPAIGN.format(runs=n))
    campaign = load_campaign(path)
    folder = output_folder(campaign)
    start_folder(campaign, folder, resume=False)
    seen = []
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        pids = client.run(os.getpid)

        def on_record(record):
            seen.append(record["run"])
            if len(seen) == 1:
                os.kill(next(iter(pids.values())), signal.SIGKILL)
            if len(seen) == 4:
                raise KeyboardInterrupt

        with pytest.raises(KeyboardInterrupt):
            run_campaign(campaign, folder, list(range(n)), client=client, progress=False, on_record=on_record)
        first = read_records(folder)
        assert sorted(first) == sorted(seen)
        missing = pending_runs(campaign, folder)
        assert sorted(missing + list(first)) == list(range(n)) and missing
        mtimes = {k: os.stat(folder / "runs" / f"run_{k:06d}.json").st_mtime_ns for k in first}
        run_campaign(campaign, folder, missing, client=client, progress=False)
    assert {k: os.stat(folder / "runs" / f"run_{k:06d}.json").st_mtime_ns for k in first} == mtimes
    records = read_records(folder)
    assert sorted(records) == list(range(n))
    assert all(r["status"] == "ok" for r in records.values())
    assert {k: _without_wall(r) for k, r in records.items()} == _serial(campaign, range(n))
    frame = pd.read_parquet(folder / "runs.parquet")
    assert frame["run"].tolist() == list(range(n))
    assert not list((folder / "runs").glob(".*tmp"))


def test_records_are_written_whole_and_the_table_has_the_documented_columns(tmp_path):
    """The record file appears only complete (tmp + os.replace); the table's first columns are run, seed,
    status, error, wall_s, then in:<path> per parameter in the file's order, then the outputs."""
    path = _write(tmp_path, CAMPAIGN.format(runs=2))
    campaign = load_campaign(path)
    folder = output_folder(campaign)
    start_folder(campaign, folder, resume=False)
    meta = json.loads((folder / "campaign.json").read_text())
    assert meta["campaign_text"] == path.read_text() and meta["master_seed"] == 20261222
    for k in range(2):
        write_record(folder, run_one(campaign, k))
    frame = pd.read_parquet(write_table(campaign, folder))
    assert list(frame.columns[:8]) == ["run", "seed", "status", "error", "wall_s",
                                       *(f"in:{p.path}" for p in campaign.parameters)]
    assert "out:lander/velocity_I[2]:final" in frame.columns and "event:parachute_inflated:main" in frame.columns
    inputs, _ = run_inputs(campaign, 1)
    assert frame["in:environment.atmosphere.rho0_kg_m3"][1] == inputs["environment.atmosphere.rho0_kg_m3"]


def test_save_results_writes_each_runs_hdf5_and_keeps_the_same_values(tmp_path):
    """save_results = true: run 1 writes runs/run_000001/<name>.h5 (the scenario's own results file, readable
    by Results.load) and its record's values equal those of the same run kept in memory, to the bit (the
    file stores the float64 samples as computed)."""
    from ggncs_mb.results import Results

    path = _write(tmp_path, CAMPAIGN.format(runs=2).replace("seed = 20261222", "seed = 20261222\nsave_results = true"))
    campaign = load_campaign(path)
    folder = output_folder(campaign)
    saved = run_one(campaign, 1, folder)
    h5 = folder / "runs" / "run_000001" / "test.h5"
    assert Results.load(h5).metadata["status"] == "stopped"
    campaign.campaign.save_results = False
    assert _without_wall(saved) == _without_wall(run_one(campaign, 1, folder))


def test_parse_errors_name_the_source():
    with pytest.raises(CampaignError, match=r"^x\.toml: TOML syntax error"):
        parse_campaign("[campaign", "x.toml")


def test_kept_time_histories_are_written_beside_each_record(tmp_path, capsys):
    """`[keep] histories` through `ggncs campaign run --workers 1`: each run's
    runs/run_<k>.histories.npz holds the output times and the chosen channels (a whole channel, and one
    component) equal to the bit to the same run's scenario run here by hand (run 2's values set in its
    dict: the reference shares the simulator, not the campaign machinery); a channel the runs do not
    have is refused at check naming keep.histories."""
    from ggncs_mb.assembly import build
    from ggncs_mb.campaign.store import read_histories
    from ggncs_mb.results import MemoryRecorder
    from ggncs_mb.scenario import scenario_from_dict
    from ggncs_mb.simulation import Simulation

    text = CAMPAIGN.format(runs=3) + 'histories = ["lander/position_I", "lander/velocity_I[2]"]\n'
    path = _write(tmp_path, text)
    campaign = load_campaign(path)
    assert main(["campaign", "run", str(path), "--workers", "1", "-q"]) == 0
    folder = output_folder(campaign)
    assert sorted(read_records(folder)) == [0, 1, 2]
    kept = read_histories(folder, 2)
    record = read_records(folder)[2]
    data = _by_hand(campaign, 2, record["seed"])
    rec = MemoryRecorder()
    Simulation(build(scenario_from_dict(data))).run(rec)
    assert set(kept) == {"time", "lander/position_I", "lander/velocity_I[2]"}
    np.testing.assert_array_equal(kept["time"], rec.t)
    np.testing.assert_array_equal(kept["lander/position_I"], rec["lander/position_I"])
    np.testing.assert_array_equal(kept["lander/velocity_I[2]"], rec["lander/velocity_I"][:, 2])

    bad = _write(tmp_path, CAMPAIGN.format(runs=3) + 'histories = ["lander/no_such_channel"]\n')
    capsys.readouterr()
    assert main(["campaign", "check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "keep.histories" in err and "no_such_channel" in err and "Traceback" not in err, err
