"""``ggncs campaign report``: statistics of a campaign's table ``runs.parquet``.

Reads the table (columns as written by the campaign runner: ``run``, ``seed``, ``status``, ``error``,
``wall_s``, ``in:<path>`` per parameter, outputs ``out:...``, ``stop:...``, ``event:...``) and writes,
into the report folder:

- ``summary.csv`` and ``summary.md``: per output the count of finished runs, mean, standard
  deviation, minimum, maximum and the percentiles (5, 50, 95 and those asked) each with a
  distribution-free confidence interval from order statistics (the binomial interval of Hahn &
  Meeker, *Statistical Intervals*, Wiley 1991, Sec. 5.2; Conover, *Practical Nonparametric
  Statistics*, 3rd ed. 1999, Sec. 3.2): the interval [X_(l), X_(u)] covers the p-quantile with
  probability B(u-1; n, p) - B(l-1; n, p) >= 1 - alpha whatever the (continuous) distribution;
- ``sensitivity.csv``: per output and input the Spearman rank correlation and its two-sided p-value
  (``scipy.stats.spearmanr``, Student-t approximation with n-2 degrees of freedom), ranked by |rho|,
  and, when the campaign's design is ``sobol`` (SALib's Saltelli/Sobol' sampling, N (D+2) or N (2D+2)
  runs in SALib's row order), the first-order and total Sobol' indices (``SALib.analyze.sobol``,
  Saltelli et al., *Global Sensitivity Analysis: The Primer*, Wiley 2008; Saltelli et al. 2010,
  Comput. Phys. Commun. 181, 259) with their bootstrap confidence half-widths;
- ``hist_<output>.png`` (histogram with the percentiles) and ``scatter_<output>.png`` (the output
  against each input).

Failed runs (status other than "ok") are counted, listed in the summary and excluded; under the
Sobol' design a failed run removes its whole base-sample block (the estimator needs complete blocks)
and the report says how many blocks were used.

Left out: kernel density estimates, second-order Sobol' indices in the tables (SALib computes them
when sampled; the report keeps S1 and ST), time-history plots (the table holds no histories),
correlations between outputs, and interval estimates for the mean (the percentiles' intervals are the
distribution-free ones).
"""

from __future__ import annotations

import argparse
import json
import math
import re
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

DEFAULT_PERCENTILES = (5.0, 50.0, 95.0)
OUTPUT_PREFIXES = ("out:", "stop:", "event:")


class ReportError(Exception):
    """A table or folder that cannot be reported on; the text names the file and what is wrong."""


@dataclass(frozen=True)
class QuantileInterval:
    """The sample p-quantile of n values and its order-statistic confidence interval.

    ``lower``/``upper`` are X_(l) and X_(u) (1-based ranks ``rank_lower``/``rank_upper``); a bound
    that no order statistic of n values can give at this confidence is -inf/+inf (rank 0 or n+1).
    ``coverage`` is the interval's exact probability of covering the true quantile,
    B(u-1; n, p) - B(l-1; n, p) (continuous distributions), at least ``confidence``.
    """

    p: float
    estimate: float
    lower: float
    upper: float
    rank_lower: int
    rank_upper: int
    coverage: float


def quantile_interval(values: Sequence[float], p: float, confidence: float = 0.95) -> QuantileInterval:
    """Sample p-quantile (0 < p < 1) with its distribution-free two-sided interval at ``confidence``.

    Ranks l and u are the binomial quantiles with at most (1 - confidence)/2 probability below X_(l)
    and above X_(u) each (Hahn & Meeker 1991, Sec. 5.2): l - 1 = the largest k with B(k) <= alpha/2,
    u - 1 = the smallest k with B(k) >= 1 - alpha/2, B the Binomial(n, p) CDF.
    """
    from scipy.stats import binom

    x = np.sort(np.asarray(values, dtype=float))
    n = x.size
    if n == 0:
        raise ValueError("no values")
    if not 0.0 < p < 1.0:
        raise ValueError(f"p must be in (0, 1), got {p}")
    alpha = 1.0 - confidence
    lo = int(binom.ppf(alpha / 2.0, n, p))  # smallest k with B(k) >= alpha/2
    if binom.cdf(lo, n, p) > alpha / 2.0:
        lo -= 1  # now B(lo) <= alpha/2: l - 1 = lo
    rank_lower = lo + 1
    rank_upper = int(binom.ppf(1.0 - alpha / 2.0, n, p)) + 1
    coverage = float(binom.cdf(rank_upper - 1, n, p) - binom.cdf(rank_lower - 1, n, p))
    lower = float(x[rank_lower - 1]) if rank_lower >= 1 else -math.inf
    upper = float(x[rank_upper - 1]) if rank_upper <= n else math.inf
    return QuantileInterval(p, float(np.quantile(x, p)), lower, upper, max(rank_lower, 0), min(rank_upper, n + 1),
                            coverage)


def spearman(x: Sequence[float], y: Sequence[float]) -> tuple[float, float]:
    """Spearman's rank correlation of x and y and its two-sided p-value (scipy; nan when either is constant)."""
    from scipy.stats import spearmanr

    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.size < 3 or np.ptp(x) == 0.0 or np.ptp(y) == 0.0:
        return math.nan, math.nan
    result = spearmanr(x, y)
    return float(result.statistic), float(result.pvalue)


def sobol_indices(y_in_run_order: np.ndarray, names: Sequence[str], second_order: bool,
                  ok: np.ndarray | None = None, seed: int = 0) -> tuple[dict, int, int]:
    """First-order and total Sobol' indices of one output from a Saltelli/Sobol' design (SALib).

    ``y_in_run_order``: the output of every run in SALib's sample order (blocks of D+2, or 2D+2 with
    second order, rows per base sample); ``ok``: which runs finished (a block with a failed run or a
    non-finite value is dropped). Returns ({name: (S1, S1_conf, ST, ST_conf)}, blocks used, blocks).
    """
    from SALib.analyze import sobol

    d = len(names)
    block = 2 * d + 2 if second_order else d + 2
    y = np.asarray(y_in_run_order, dtype=float)
    if y.size % block:
        raise ReportError(f"{y.size} runs is not a multiple of {block} (design 'sobol' with {d} parameters)")
    good = np.isfinite(y) if ok is None else (np.asarray(ok, dtype=bool) & np.isfinite(y))
    keep = good.reshape(-1, block).all(axis=1)
    blocks = keep.size
    if keep.sum() < 2:
        return {}, int(keep.sum()), blocks
    problem = {"num_vars": d, "names": list(names), "bounds": [[0.0, 1.0]] * d}
    res = sobol.analyze(problem, y.reshape(-1, block)[keep].ravel(), calc_second_order=second_order,
                        print_to_console=False, seed=seed)
    out = {name: (float(res["S1"][i]), float(res["S1_conf"][i]), float(res["ST"][i]), float(res["ST_conf"][i]))
           for i, name in enumerate(names)}
    return out, int(keep.sum()), blocks


@dataclass
class Campaign:
    """What the report needs from ``campaign.json``: the design and the parameters' order."""

    design: str | None = None
    parameters: list[str] = field(default_factory=list)
    second_order: bool = False
    percentiles: list[float] = field(default_factory=list)
    name: str | None = None


def _campaign_toml(value: object) -> dict | None:
    """The first string inside ``value`` (nested) that parses as TOML with a [campaign] table."""
    if isinstance(value, str) and "[campaign]" in value:
        try:
            data = tomllib.loads(value)
        except tomllib.TOMLDecodeError:
            return None
        return data if isinstance(data.get("campaign"), dict) else None
    if isinstance(value, dict):
        value = list(value.values())
    if isinstance(value, list):
        for item in value:
            found = _campaign_toml(item)
            if found is not None:
                return found
    return None


def read_campaign(folder: Path) -> Campaign:
    """The campaign's design from ``campaign.json`` in ``folder`` (its recorded campaign-file text); empty if absent."""
    path = folder / "campaign.json"
    if not path.is_file():
        return Campaign()
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise ReportError(f"{path}: not a campaign record ({exc})") from None
    data = _campaign_toml(meta)
    if data is None:
        design = meta.get("design") if isinstance(meta, dict) else None
        return Campaign(design=design if isinstance(design, str) else None)
    c = data["campaign"]
    report = data.get("report", {}) if isinstance(data.get("report"), dict) else {}
    return Campaign(design=c.get("design", "monte_carlo"),
                    parameters=[p.get("path") for p in data.get("parameters", []) if isinstance(p, dict)],
                    second_order=bool(c.get("sobol_second_order", False)),
                    percentiles=[float(v) for v in report.get("percentiles", [])],
                    name=c.get("name"))


def load_table(target: str | Path):
    """The runs table and its folder from a campaign output folder (``runs.parquet`` in it) or a table file.

    A ``.csv`` with the same columns is read too (tables made by hand or by other tools).
    """
    import pandas as pd

    target = Path(target)
    path = target / "runs.parquet" if target.is_dir() else target
    if not path.is_file():
        raise ReportError(f"{path}: no such file (give a campaign's output folder or its runs.parquet)")
    try:
        table = pd.read_csv(path) if path.suffix == ".csv" else pd.read_parquet(path)
    except Exception as exc:  # pyarrow's and pandas' errors: the file is not a table
        raise ReportError(f"{path}: cannot be read as a table ({type(exc).__name__}: {exc})") from None
    missing = [c for c in ("run", "status") if c not in table.columns]
    if missing:
        raise ReportError(f"{path}: columns {missing} missing (a campaign table has run, seed, status, error, ...)")
    return table.sort_values("run").reset_index(drop=True), path.parent


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_")


def _numeric(series) -> np.ndarray | None:
    import pandas as pd

    values = pd.to_numeric(series, errors="coerce")
    if values.notna().sum() == 0 and series.notna().any():
        return None  # a text column (an outcome name, a stop reason): not a number to take statistics of
    return values.to_numpy(dtype=float)


@dataclass
class Report:
    """The report's tables (pandas DataFrames) and the files written."""

    summary: object
    sensitivity: object
    failed: int
    total: int
    notes: list[str]
    files: list[Path]


def make_report(target: str | Path, out_dir: str | Path | None = None, percentiles: Sequence[float] = (),
                confidence: float = 0.95, plots: bool = True) -> Report:
    """Write the report of a campaign table into ``out_dir`` (default: ``report/`` beside the table)."""
    import pandas as pd

    table, folder = load_table(target)
    if not 0.0 < confidence < 1.0:
        raise ReportError(f"--confidence: expected a value in (0, 1), got {confidence}")
    campaign = read_campaign(folder)
    out = Path(out_dir) if out_dir is not None else folder / "report"
    out.mkdir(parents=True, exist_ok=True)
    ps = sorted(set(DEFAULT_PERCENTILES) | {float(p) for p in campaign.percentiles} | {float(p) for p in percentiles})
    bad = [p for p in ps if not 0.0 < p < 100.0]
    if bad:
        raise ReportError(f"--percentiles: expected values in (0, 100), got {bad}")
    ok = (table["status"] == "ok").to_numpy()
    n_total, n_failed = len(table), int((~ok).sum())
    notes = [f"{n_total} runs, {n_failed} failed (excluded)" + (
        f": runs {', '.join(str(r) for r in table.loc[~ok, 'run'].tolist()[:20])}"
        + (" ..." if n_failed > 20 else "") if n_failed else "")]
    inputs = [c for c in table.columns if c.startswith("in:")]
    in_values = {c: _numeric(table[c]) for c in inputs}
    in_values = {c: v for c, v in in_values.items() if v is not None}
    outputs = {}
    for c in table.columns:
        if c.startswith(OUTPUT_PREFIXES):
            v = _numeric(table[c])
            if v is not None:
                outputs[c] = v
            else:
                notes.append(f"{c}: text, counted only: " + ", ".join(
                    f"{k} {v}" for k, v in table.loc[ok, c].value_counts().items()))
    sobol_ok = campaign.design == "sobol" and campaign.parameters
    if not sobol_ok:
        why = ("no campaign.json beside the table" if campaign.design is None else f"design '{campaign.design}'")
        notes.append(f"Sobol' indices not computed ({why}; they need design = 'sobol', SALib's Saltelli "
                     "sampling); the ranking is Spearman's")
    rows, sens = [], []
    for name, y_all in outputs.items():
        use = ok & np.isfinite(y_all)
        y = y_all[use]
        row = {"output": name, "n": int(use.sum())}
        if y.size:
            row.update(mean=float(np.mean(y)), std=float(np.std(y, ddof=1)) if y.size > 1 else math.nan,
                       min=float(np.min(y)), max=float(np.max(y)))
            for p in ps:
                q = quantile_interval(y, p / 100.0, confidence)
                row[f"p{p:g}"], row[f"p{p:g}_lo"], row[f"p{p:g}_hi"] = q.estimate, q.lower, q.upper
        rows.append(row)
        indices, used, blocks = ({}, 0, 0)
        if sobol_ok:
            names = [f"in:{p}" for p in campaign.parameters]
            indices, used, blocks = sobol_indices(y_all, names, campaign.second_order, ok)
            if used < blocks:
                notes.append(f"{name}: Sobol' from {used} of {blocks} base-sample blocks (blocks with a failed run "
                             "dropped)")
        for c, x_all in in_values.items():
            both = use & np.isfinite(x_all)
            rho, pval = spearman(x_all[both], y_all[both])
            entry = {"output": name, "input": c, "spearman_rho": rho, "p_value": pval}
            if sobol_ok:
                s1, s1c, st, stc = indices.get(c, (math.nan,) * 4)
                entry.update(S1=s1, S1_conf=s1c, ST=st, ST_conf=stc)
            sens.append(entry)
    summary = pd.DataFrame(rows)
    sensitivity = pd.DataFrame(sens)
    if len(sensitivity):
        key = "ST" if sobol_ok else "spearman_rho"
        sensitivity = (sensitivity.assign(_k=sensitivity[key].abs()).sort_values(["output", "_k"],
                                                                                 ascending=[True, False])
                       .drop(columns="_k").reset_index(drop=True))
        sensitivity["rank"] = sensitivity.groupby("output").cumcount() + 1
    files = [out / "summary.csv", out / "sensitivity.csv", out / "summary.md"]
    summary.to_csv(files[0], index=False)
    sensitivity.to_csv(files[1], index=False)
    files[2].write_text(_markdown(campaign, summary, sensitivity, notes, ps, confidence, sobol_ok), encoding="utf-8")
    if plots:
        files += _plots(out, outputs, in_values, ok, ps)
    return Report(summary, sensitivity, n_failed, n_total, notes, files)


def _fmt(v: object) -> str:
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.6g}"
    return str(v)


def _markdown(campaign: Campaign, summary, sensitivity, notes: list[str], ps: list[float], confidence: float,
              sobol_ok: bool) -> str:
    lines = [f"# Campaign report{': ' + campaign.name if campaign.name else ''}", ""]
    lines += [f"- {n}" for n in notes] + [""]
    lines += [f"## Percentiles ({confidence:.0%} distribution-free order-statistic intervals, Hahn & Meeker 1991)",
              "", "| output | n | mean | std | " + " | ".join(f"p{p:g} [lo, hi]" for p in ps) + " |",
              "|---|---|---|---|" + "---|" * len(ps)]
    for _, r in summary.iterrows():
        cells = [f"{_fmt(r.get(f'p{p:g}'))} [{_fmt(r.get(f'p{p:g}_lo'))}, {_fmt(r.get(f'p{p:g}_hi'))}]" for p in ps]
        lines.append(f"| {r['output']} | {r['n']} | {_fmt(r.get('mean'))} | {_fmt(r.get('std'))} | "
                     + " | ".join(cells) + " |")
    lines += ["", "## Sensitivity ranking" + (" (by total Sobol' index)" if sobol_ok else " (by |Spearman rho|)"), ""]
    head = "| output | rank | input | Spearman rho | p-value |" + (" S1 +- | ST +- |" if sobol_ok else "")
    lines += [head, "|---" * (head.count("|") - 1) + "|"]
    for _, r in sensitivity.iterrows():
        line = f"| {r['output']} | {r['rank']} | {r['input']} | {_fmt(r['spearman_rho'])} | {_fmt(r['p_value'])} |"
        if sobol_ok:
            line += f" {_fmt(r['S1'])} +- {_fmt(r['S1_conf'])} | {_fmt(r['ST'])} +- {_fmt(r['ST_conf'])} |"
        lines.append(line)
    return "\n".join(lines) + "\n"


def _plots(out: Path, outputs: dict, in_values: dict, ok: np.ndarray, ps: list[float]) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    for name, y_all in outputs.items():
        use = ok & np.isfinite(y_all)
        y = y_all[use]
        if not y.size:
            continue
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.hist(y, bins=min(50, max(5, int(np.sqrt(y.size)))), color="C0", alpha=0.8)
        for p in ps:
            ax.axvline(np.percentile(y, p), color="k", ls="--", lw=0.8)
            ax.annotate(f"p{p:g}", (np.percentile(y, p), 1), xycoords=("data", "axes fraction"), fontsize=7,
                        ha="left", va="top", rotation=90)
        ax.set_xlabel(name)
        ax.set_ylabel("runs")
        ax.set_title(f"{name} ({y.size} runs)")
        path = out / f"hist_{_slug(name)}.png"
        fig.tight_layout()
        fig.savefig(path, dpi=100)
        plt.close(fig)
        files.append(path)
        if in_values:
            k = len(in_values)
            fig, axes = plt.subplots(1, k, figsize=(3.2 * k, 3.2), squeeze=False, sharey=True)
            for ax, (c, x_all) in zip(axes[0], in_values.items(), strict=True):
                both = use & np.isfinite(x_all)
                ax.plot(x_all[both], y_all[both], ".", ms=3, alpha=0.6)
                ax.set_xlabel(c[3:], fontsize=8)
            axes[0][0].set_ylabel(name, fontsize=8)
            path = out / f"scatter_{_slug(name)}.png"
            fig.tight_layout()
            fig.savefig(path, dpi=100)
            plt.close(fig)
            files.append(path)
    return files


def cmd_campaign_report(args: argparse.Namespace) -> int:
    """``ggncs campaign report``: statistics, sensitivity and figures of a campaign's runs.parquet."""
    from ..cli import UserError

    try:
        report = make_report(args.target, args.output, percentiles=args.percentiles or (),
                             confidence=args.confidence, plots=not args.no_plots)
    except ReportError as exc:
        raise UserError(str(exc)) from None
    for note in report.notes:
        print(note)
    print(f"report: {report.files[2].parent} ({len(report.files)} files: summary.md, summary.csv, "
          "sensitivity.csv and the figures)")
    return 0


def add_report_parser(actions: argparse._SubParsersAction) -> None:
    """The ``report`` subcommand of ``ggncs campaign`` (its other subcommands: run, resume, check)."""
    report = actions.add_parser(
        "report", help="histograms, scatter plots, percentiles with intervals and sensitivity of a campaign",
        description="Read a campaign's runs.parquet (its output folder, or the table file) and write summary.md "
                    "and summary.csv (per output: mean, std, the 5/50/95 %% percentiles and those asked, each with "
                    "a distribution-free order-statistic confidence interval), sensitivity.csv (Spearman rank "
                    "correlation and p-value per input, ranked; first and total Sobol' indices when the design is "
                    "'sobol'), and hist_*.png / scatter_*.png. Failed runs are counted and left out.")
    report.add_argument("target", metavar="FOLDER_OR_FILE", help="the campaign's output folder or its runs.parquet")
    report.add_argument("-o", "--output", metavar="DIR", help="report folder (default: report/ beside the table)")
    report.add_argument("--percentiles", type=float, nargs="+", metavar="P",
                        help="percentiles besides 5, 50 and 95 (in (0, 100))")
    report.add_argument("--confidence", type=float, default=0.95, help="the intervals' confidence (default 0.95)")
    report.add_argument("--no-plots", action="store_true", help="tables only")
    report.set_defaults(func=cmd_campaign_report)
