"""The whole pipeline of ``ggncs run``: scenario -> results file (:mod:`ggncs_mb.runner`) -> plots
and CSV made from that file alone (:mod:`ggncs_mb.post`)."""

from __future__ import annotations

from pathlib import Path

from .results import Results
from .runner import RunOutcome, run_to_results
from .scenario.schema import Scenario


def run_scenario(scenario: Scenario, out_dir: str | Path, scenario_text: str | None = None,
                 progress: bool | str = False, plots: bool = True, keep_failed: bool = False) -> RunOutcome:
    """Build and run ``scenario``, writing ``out_dir/<name>.h5`` and its plots and CSV (``<name>``:
    :func:`ggncs_mb.runner.file_stem` of the scenario name); see :func:`ggncs_mb.runner.run_to_results`
    for the run, its checks and what a failed or interrupted run leaves."""
    out_dir = Path(out_dir)
    outcome = run_to_results(scenario, out_dir, scenario_text, progress, keep_failed)
    if outcome.summary.samples > 1 and (plots or scenario.outputs.csv_channels):
        results = Results.load(outcome.results_path)
        if plots and scenario.outputs.plots:
            from .post.plots import make_plots

            outcome.plot_paths = make_plots(results, out_dir, list(scenario.outputs.plots),
                                            skipped=outcome.plots_skipped)
        if scenario.outputs.csv_channels:
            outcome.csv_path = results.export_csv(out_dir / f"{outcome.results_path.stem}.csv",
                                                  list(scenario.outputs.csv_channels))
    return outcome
