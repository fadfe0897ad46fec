"""``ggncs campaign report`` against references it does not compute itself.

The tables are synthetic, written with the runner's documented columns (``run``, ``seed``, ``status``,
``error``, ``wall_s``, ``in:<path>``, ``out:...``, ``stop:...``, ``event:...``), so that the
statistics' true values are known in closed form.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from scipy.stats import binom, norm

from ggncs_mb.campaign.report import ReportError, make_report, quantile_interval, sobol_indices, spearman


def test_quantile_intervals_cover_a_known_distributions_quantiles_at_their_confidence():
    """Frequentist coverage: 2000 samples of n = 50 from N(0, 1), the 5/50/95 % quantiles norm.ppf(p).

    Reference: the normal's quantiles (scipy.stats.norm.ppf, closed form of the distribution, not of
    the interval). The order-statistic interval's exact coverage is at least 95 % whatever the
    distribution (Hahn & Meeker 1991, Sec. 5.2); the empirical coverage of M = 2000 trials has a
    binomial standard deviation sqrt(c (1 - c) / M) <= 0.5 %: it must lie within 4 sigma of the
    interval's stated exact coverage, and that coverage at or above 95 %. (For p = 5 % and n = 50 the
    lower bound is X_(1) or -inf, as few order statistics lie below it.)
    """
    rng = np.random.default_rng(20261222)
    m, n = 2000, 50
    for p in (0.05, 0.5, 0.95):
        truth = norm.ppf(p)
        hits, stated = 0, None
        for _ in range(m):
            q = quantile_interval(rng.standard_normal(n), p, 0.95)
            hits += q.lower <= truth <= q.upper
            stated = q.coverage
        assert stated >= 0.95
        sigma = math.sqrt(stated * (1 - stated) / m)
        assert abs(hits / m - stated) < 4 * sigma + 1e-12, (p, hits / m, stated)


def test_quantile_interval_ranks_are_the_binomial_ones():
    """Hand case n = 100, p = 0.5, 95 %: Conover (1999) Table A3 / the binomial CDF gives ranks 40 and 61.

    B(39; 100, 0.5) = 0.0176 <= 0.025 < B(40) = 0.0284 and B(60) = 0.9824 >= 0.975, so the interval is
    [X_(40), X_(61)] with coverage B(60) - B(39) = 0.9648 (the textbook values for the median).
    """
    q = quantile_interval(np.arange(1.0, 101.0), 0.5, 0.95)
    assert (q.rank_lower, q.rank_upper) == (40, 61)
    assert (q.lower, q.upper) == (40.0, 61.0)
    assert q.coverage == pytest.approx(binom.cdf(60, 100, 0.5) - binom.cdf(39, 100, 0.5))
    assert q.coverage == pytest.approx(0.9648, abs=1e-4)


def test_spearman_hand_case():
    """x = 1..5, y = 2, 1, 4, 3, 5: rank differences -1, 1, -1, 1, 0, sum d^2 = 4, rho = 1 - 6*4/(5*24) = 0.8.

    The p-value is the Student-t approximation t = rho sqrt((n-2)/(1-rho^2)) with n-2 = 3 degrees of
    freedom (the textbook test statistic; two-sided): t = 2.3094, p = 0.1041 (t tables).
    """
    rho, p = spearman([1, 2, 3, 4, 5], [2, 1, 4, 3, 5])
    assert rho == pytest.approx(0.8, abs=1e-12)
    assert p == pytest.approx(0.1041, abs=5e-4)
    assert math.isnan(spearman([1, 2, 3], [4, 4, 4])[0])


def _ishigami(x: np.ndarray, a: float = 7.0, b: float = 0.1) -> np.ndarray:
    return np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2 + b * x[:, 2] ** 4 * np.sin(x[:, 0])


def _ishigami_exact(a: float = 7.0, b: float = 0.1) -> tuple[list[float], list[float]]:
    """Closed-form Sobol' indices of the Ishigami function (Saltelli et al., Global Sensitivity Analysis:
    The Primer, 2008, Sec. 4.8; Ishigami & Homma 1990), x_i uniform on [-pi, pi]."""
    v = a ** 2 / 8 + b * math.pi ** 4 / 5 + b ** 2 * math.pi ** 8 / 18 + 0.5
    v1 = 0.5 * (1 + b * math.pi ** 4 / 5) ** 2
    v2 = a ** 2 / 8
    v13 = 8 * b ** 2 * math.pi ** 8 / 225
    return [v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v]


def _sobol_table(tmp_path, n_base: int = 2048, fail: tuple[int, ...] = ()):
    from SALib.sample import sobol as sobol_sample

    names = ["a.x1", "a.x2", "a.x3"]
    u = sobol_sample.sample({"num_vars": 3, "names": names, "bounds": [[0, 1]] * 3}, n_base,
                            calc_second_order=False, seed=7)
    x = -math.pi + 2 * math.pi * u
    y = _ishigami(x)
    table = pd.DataFrame({"run": np.arange(len(y)), "seed": [str(k) for k in range(len(y))],
                          "status": "ok", "error": "", "wall_s": 0.1})
    for i, name in enumerate(names):
        table[f"in:{name}"] = x[:, i]
    table["out:f:final"] = y
    table.loc[list(fail), ["status", "error"]] = ["failed", "diverged"]
    table.loc[list(fail), "out:f:final"] = np.nan
    text = ("[campaign]\nname = 'ishigami'\nscenario = 'x.toml'\ndesign = 'sobol'\n"
            f"runs = {n_base}\nseed = 7\n"
            + "".join(f"[[parameters]]\npath = '{n}'\ndistribution = 'uniform'\nlow = -3.14159\nhigh = 3.14159\n"
                      for n in names))
    folder = tmp_path / "ishigami"
    folder.mkdir()
    table.to_parquet(folder / "runs.parquet")
    (folder / "campaign.json").write_text(json.dumps({"campaign_text": text, "seed": 7}))
    return folder, y, names


def test_sobol_indices_of_the_ishigami_function_match_the_closed_form(tmp_path):
    """SALib's own test case: Ishigami a = 7, b = 0.1; S1 = 0.3139, 0.4424, 0; ST = 0.5576, 0.4424, 0.2437.

    N = 2048 base samples (10240 runs, D + 2 = 5 per block), scrambled Sobol' points (SALib's sampler):
    SALib's bootstrap 95 % half-widths at this N are 0.02-0.07 (checked under 0.08), but they assume
    random sampling and overstate a quasi-random design's error (Saltelli et al. 2010, Sec. 3: QMC
    errors fall about as 1/N): tolerance 0.03 on each index, still a tenth of the indices' spread
    (ST3 = 0.24 against S3 = 0).
    The same through the report with two failed runs: their two blocks are dropped and the indices
    still agree.
    """
    s1, st = _ishigami_exact()
    folder, y, names = _sobol_table(tmp_path, fail=(3, 777))
    ok = np.ones(y.size, dtype=bool)
    indices, used, blocks = sobol_indices(y, [f"in:{n}" for n in names], second_order=False, ok=ok)
    assert (used, blocks) == (2048, 2048)
    for i, n in enumerate(names):
        S1, S1c, ST, STc = indices[f"in:{n}"]
        assert pytest.approx(s1[i], abs=0.03) == S1
        assert pytest.approx(st[i], abs=0.03) == ST
        assert S1c < 0.08 and STc < 0.08
    report = make_report(folder, tmp_path / "rep", plots=False)
    assert report.failed == 2 and report.total == 10240
    sens = report.sensitivity.set_index("input")
    for i, n in enumerate(names):
        assert sens.loc[f"in:{n}", "S1"] == pytest.approx(s1[i], abs=0.03)
        assert sens.loc[f"in:{n}", "ST"] == pytest.approx(st[i], abs=0.03)
    assert list(report.sensitivity["input"]) == ["in:a.x1", "in:a.x2", "in:a.x3"]  # ranked by ST
    assert any("2046 of 2048" in n for n in report.notes)


def test_report_of_a_monte_carlo_table_counts_failures_and_ranks_by_spearman(tmp_path):
    """y = 3 x1 + 0.1 x2 (+ noise) over uniform inputs: x1 ranks first; the percentiles of x1 known.

    Reference: x1 is uniform on [0, 1], so its p-quantile is p; the output's 50 % interval must cover
    the sample median, and the failed runs are excluded and counted. A monotone y in x1 gives a
    Spearman rho near 1 (the noise is small against 3 x1: rho > 0.95).
    """
    rng = np.random.default_rng(3)
    n = 400
    x1, x2 = rng.uniform(0, 1, n), rng.uniform(0, 1, n)
    y = 3 * x1 + 0.1 * x2 + 0.01 * rng.standard_normal(n)
    table = pd.DataFrame({"run": np.arange(n), "seed": [str(k) for k in range(n)], "status": "ok", "error": "",
                          "wall_s": 0.2, "in:a.x1": x1, "in:a.x2": x2, "out:sc/v:max": y,
                          "stop:impact_speed_m_s": y, "event:parachute_inflated:main": x1,
                          "out:outcome": np.where(y > 1.5, "capture", "miss")})
    table.loc[[5, 6, 7], ["status", "error"]] = ["failed", "boom"]
    folder = tmp_path / "mc"
    folder.mkdir()
    table.to_parquet(folder / "runs.parquet")
    rep = make_report(folder, percentiles=[1, 99])
    assert rep.failed == 3 and rep.total == n
    assert "3 failed" in rep.notes[0]
    assert any("Sobol' indices not computed" in s for s in rep.notes)
    summary = rep.summary.set_index("output")
    assert summary.loc["out:sc/v:max", "n"] == n - 3
    assert summary.loc["event:parachute_inflated:main", "p50_lo"] <= 0.5 <= summary.loc[
        "event:parachute_inflated:main", "p50_hi"]
    assert "p1" in summary.columns and "p99_hi" in summary.columns
    top = rep.sensitivity[rep.sensitivity["output"] == "out:sc/v:max"].iloc[0]
    assert top["input"] == "in:a.x1" and top["spearman_rho"] > 0.95
    names = {p.name for p in rep.files}
    assert {"summary.csv", "summary.md", "sensitivity.csv", "hist_out_sc_v_max.png",
            "scatter_out_sc_v_max.png"} <= names
    assert "3 failed" in (folder / "report" / "summary.md").read_text()


def test_report_refuses_a_folder_without_a_table(tmp_path):
    with pytest.raises(ReportError, match=r"runs\.parquet"):
        make_report(tmp_path)


def test_cli_campaign_report_writes_the_report_and_refuses_bad_options(tmp_path, capsys):
    """``ggncs campaign report FOLDER -o DIR``: exit 0 and the files; a bad option or folder: exit 2, named."""
    pytest.importorskip("ggncs_mb.campaign.cli", reason="the 'campaign' command (helper 'campaign') holds 'report'")
    from ggncs_mb.cli import main

    folder = tmp_path / "c"
    folder.mkdir()
    n = 20
    pd.DataFrame({"run": np.arange(n), "seed": np.arange(n), "status": ["ok"] * (n - 1) + ["failed"],
                  "error": [""] * (n - 1) + ["x"], "wall_s": 1.0, "in:p": np.arange(n, dtype=float),
                  "stop:speed_m_s": np.arange(n, dtype=float) ** 2}).to_parquet(folder / "runs.parquet")
    assert main(["campaign", "report", str(folder), "-o", str(tmp_path / "r"), "--no-plots"]) == 0
    assert "1 failed" in capsys.readouterr().out
    assert (tmp_path / "r" / "summary.md").is_file()
    assert main(["campaign", "report", str(folder / "runs.parquet"), "--confidence", "1.5"]) == 2
    assert "--confidence" in capsys.readouterr().err
    assert main(["campaign", "report", str(tmp_path / "nothing")]) == 2
    assert "nothing" in capsys.readouterr().err
