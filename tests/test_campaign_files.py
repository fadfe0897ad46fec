"""The shipped campaign files (campaigns/*.toml): each passes the campaign check and runs.

Each file is run with 4 runs and a short duration (the file's text with ``runs`` and ``duration_s``
replaced), serially through the campaign's own run function, and the report is made from the table.
What is checked is what each file promises to keep (its columns present and finite where the
physics says they must be) and the dispersed inputs within their distributions' support; the
numbers themselves are checked by the models' own tests, not here.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("ggncs_mb.campaign.execute", reason="the campaign runner (helper 'campaign')")

CAMPAIGNS = Path(__file__).resolve().parents[1] / "campaigns"


def _shortened(name: str, tmp_path: Path, runs: int | None, duration_s: float) -> Path:
    text = (CAMPAIGNS / name).read_text(encoding="utf-8")
    text = text.replace('scenario = "../scenarios/', f'scenario = "{CAMPAIGNS.parent / "scenarios"}/')
    text = re.sub(r"(?m)^duration_s = .*\n", "", text)
    text = text.replace("[campaign]\n", f"[campaign]\nduration_s = {duration_s}\n", 1)
    if runs is not None:
        text = re.sub(r"(?m)^runs = \d+$", f"runs = {runs}", text)
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _run(path: Path, runs: list[int]):
    from ggncs_mb.campaign.check import check_campaign
    from ggncs_mb.campaign.execute import run_one
    from ggncs_mb.campaign.sampling import base_scenario
    from ggncs_mb.campaign.schema import load_campaign
    from ggncs_mb.campaign.store import start_folder, write_record, write_table

    campaign = load_campaign(path)
    check_campaign(campaign, range(max(runs) + 1))
    folder = path.parent / "out"
    start_folder(campaign, folder, resume=False)
    base = base_scenario(campaign)
    for k in runs:
        write_record(folder, run_one(campaign, k, folder, base))
    write_table(campaign, folder)
    table = pd.read_parquet(folder / "runs.parquet")
    return campaign, folder, table


def test_campaign_files_pass_the_check():
    from ggncs_mb.campaign.check import check_campaign
    from ggncs_mb.campaign.schema import load_campaign

    for path in sorted(CAMPAIGNS.glob("*.toml")):
        campaign = load_campaign(path)
        check_campaign(campaign, range(8))  # the first runs' values (all 1000 are checked by the CLI)


@pytest.mark.parametrize("name", ["mars_drogue_delay.toml", "docking_conditions.toml"])
def test_long_campaign_files_run_a_short_horizon(name, tmp_path):
    """The two files whose kept events need a long run (the slow tests below): 4 runs of 2 s, every run
    finished ('ok'), the inputs recorded for each run and the report made (nothing kept is an event yet)."""
    from ggncs_mb.campaign.report import make_report

    runs = [0, 1, 2, 3] if name.startswith("mars") else [18, 19, 21, 26]
    campaign, folder, table = _run(_shortened(name, tmp_path, 4 if name.startswith("mars") else None, 2.0), runs)
    assert (table["status"] == "ok").all(), table["error"].tolist()
    assert sorted(table["run"]) == runs
    for p in campaign.parameters:
        assert table[f"in:{p.path}"].notna().all()
    assert make_report(folder, plots=False).failed == 0


@pytest.mark.slow  # 4 full descents, 4-5 s each: the kept impact and parachute events need the whole run
def test_mars_drogue_delay_runs(tmp_path):
    """4 runs (the ground impact at about 320-330 s ends each; 400 s at most): each ends at the ground
    impact (the stop record's speed kept), the main's inflation time is kept, the delays lie in (0, 5] s."""
    from ggncs_mb.campaign.report import make_report

    _, folder, table = _run(_shortened("mars_drogue_delay.toml", tmp_path, 4, 400.0), [0, 1, 2, 3])
    assert (table["status"] == "ok").all(), table["error"].tolist()
    delay = table["in:vehicles.lander.parachutes[0].disreef_after_s[0]"]
    assert ((delay > 0) & (delay <= 5)).all()
    assert (table["stop:condition"] == "ground_impact").all()
    assert np.isfinite(table["stop:impact_speed_m_s"].to_numpy(dtype=float)).all()
    assert "event:parachute_inflated:main" in table.columns
    report = make_report(folder, plots=False)
    assert report.failed == 0 and len(report.summary)


@pytest.mark.slow  # 4 approaches of 45 s with two flexible arrays, 5 s each: the contact comes at 36-40 s
def test_docking_conditions_runs(tmp_path):
    """4 of the grid's 27 cases over 45 s (contact comes at 36-40 s at 0.07 m/s): the kept peak link loads are
    finite and not negative; the centred, aligned case at 0.07 m/s (run 18) captures."""
    _, _, table = _run(_shortened("docking_conditions.toml", tmp_path, None, 45.0), [18, 19, 21, 26])
    assert (table["status"] == "ok").all(), table["error"].tolist()
    force = "out:chaser/link_chaser_target_force_on_target_P:max"
    moment = "out:chaser/link_chaser_target_moment_on_target_P:max"
    assert (table[force] >= 0).all() and (table[moment] >= 0).all()
    row = table.set_index("run").loc[18]
    assert row["in:spacecraft[1].gnc.modes[0].translation.speed_m_s"] == 0.07
    assert math.isfinite(row["event:capture:chaser_target"])


def test_nadir_pointing_dispersion_runs(tmp_path):
    """4 runs of 60 s: the pointing error's extrema and final values are kept, finite and ordered."""
    _, _, table = _run(_shortened("nadir_pointing_dispersion.toml", tmp_path, 4, 60.0), [0, 1, 2, 3])
    assert (table["status"] == "ok").all(), table["error"].tolist()
    lo, hi = table["out:molniya/pointing_error:min"], table["out:molniya/pointing_error:max"]
    final = table["out:molniya/pointing_error:final"]
    assert (lo <= final).all() and (final <= hi).all() and np.isfinite(hi).all()
