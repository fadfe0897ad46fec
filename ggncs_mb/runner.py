"""Scenario in, results file (and plots, CSV) out: the whole pipeline of ``ggncs run``."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import exudyn as exu

from . import __version__
from .assembly import build
from .results import Results, ResultsWriter
from .scenario.loader import scenario_to_toml
from .scenario.schema import Scenario
from .simulation import RunSummary, Simulation


@dataclass
class RunOutcome:
    summary: RunSummary
    results_path: Path
    plot_paths: list[Path] = field(default_factory=list)
    plots_skipped: dict[str, str] = field(default_factory=dict)  # plot name: why it has no data
    csv_path: Path | None = None


def run_scenario(scenario: Scenario, out_dir: str | Path, scenario_text: str | None = None,
                 progress: bool = True, plots: bool = True) -> RunOutcome:
    """Build and run ``scenario``, writing ``out_dir/<name>.h5`` and its plots and CSV.

    ``scenario_text`` is stored in the results as given (the file's own text, comments kept);
    without it the scenario is written back to TOML.
    """
    out_dir = Path(out_dir)
    built = build(scenario)
    simulation = Simulation(built)
    metadata = {
        "scenario_name": scenario.scenario.name,
        "scenario_toml": scenario_text if scenario_text is not None else scenario_to_toml(scenario),
        "epoch_utc": built.epoch.iso,
        "central_body": built.planet.name,
        "solver": scenario.simulation.solver,
        "ggncs_mb_version": __version__,
        "exudyn_version": exu.__version__,
    }
    sc_attrs = {sc.name: {"mass_kg": sc.mass, "inertia_B_kg_m2": sc.inertia_B} for sc in built.spacecraft}
    writer = ResultsWriter(out_dir / f"{scenario.scenario.name}.h5", metadata, simulation.channels(), sc_attrs)
    try:
        summary = simulation.run(writer, progress=progress)
    except BaseException as exc:
        writer.close(f"failed: {type(exc).__name__}: {exc}")
        raise
    path = writer.close(summary.status)
    outcome = RunOutcome(summary, path)
    if summary.samples > 1 and (plots or scenario.outputs.csv_channels):
        results = Results.load(path)
        if plots and scenario.outputs.plots:
            from .post.plots import make_plots

            outcome.plot_paths = make_plots(results, out_dir, list(scenario.outputs.plots),
                                            skipped=outcome.plots_skipped)
        if scenario.outputs.csv_channels:
            outcome.csv_path = results.export_csv(out_dir / f"{scenario.scenario.name}.csv",
                                                  list(scenario.outputs.csv_channels))
    return outcome
