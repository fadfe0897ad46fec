"""One run of a campaign, from its number to its record: what a Dask worker (or a serial loop) calls.

Each call builds its own exudyn system from run k's scenario (:func:`..sampling.run_inputs`), runs it in
memory (or to ``runs/run_<k>/<name>.h5`` with ``save_results``) and summarizes what ``[keep]`` asks:

- ``out:SC/CH:final|min|max``: the last output sample, the smallest and largest over the output samples
  (a vector channel: its magnitude; ``SC/CH[i]``: component i). Extrema between samples are missed.
- ``out:<event>[:qualifier]:SC/CH``: the channel at the first such event, linearly interpolated between
  the output samples around it (NaN when the event did not happen).
- ``stop:<key>``: the numbers and texts of the stop record (a list: ``stop:<key>[i]``).
- ``event:<kind>[:<qualifier>]``: the time (s) of the first event of that kind (and parachute, engine or
  link).

A run that raises (a value the scenario refuses, a solver failure) or whose kept final values are not
finite (a diverged run) gives a record of status 'failed' with the error; the campaign goes on.
``[keep] histories``: the chosen channels at every output sample and their times, carried in the
record's ``histories`` (arrays) to the client, which writes them beside the record
(:func:`..store.write_record`). Left out: extrema between output samples.
"""

from __future__ import annotations

import math
import time
import traceback
from pathlib import Path
from typing import Any

import numpy as np

from .sampling import run_inputs, run_seed
from .schema import Campaign


def channel_values(source: Any, name: str) -> np.ndarray:
    """Samples of 'SC/CH' (magnitude of a vector) or 'SC/CH[i]' (component) as a 1-D array."""
    key, _, index = name.partition("[")
    values = np.asarray(source[key], dtype=float)
    values = values.reshape(len(values), -1)
    if index:
        return values[:, int(index.rstrip("]"))]
    return values[:, 0] if values.shape[1] == 1 else np.linalg.norm(values, axis=1)


def _qualifier(event: dict[str, Any]) -> str | None:
    return next((str(event[k]) for k in ("parachute", "engine", "link") if event.get(k) is not None), None)


def summarize(campaign: Campaign, t: np.ndarray, source: Any, events: list[dict[str, Any]],
              stop: dict[str, Any] | None) -> dict[str, Any]:
    """The kept numbers of one run, by table column."""
    keep = campaign.keep
    out: dict[str, Any] = {}
    for name in keep.final:
        out[f"out:{name}:final"] = float(channel_values(source, name)[-1])
    for name in keep.extrema:
        values = channel_values(source, name)
        out[f"out:{name}:min"], out[f"out:{name}:max"] = float(np.min(values)), float(np.max(values))
    for at in keep.at_events:
        hit = next((e for e in events if e.get("kind") == at.event
                    and all(str(e.get(k)) == v for k, v in at.qualifiers.items())), None)
        for name in at.channels:
            value = math.nan
            if hit is not None and len(t):
                value = float(np.interp(float(hit["time_s"]), t, channel_values(source, name)))
            out[f"out:{at.label}:{name}"] = value
    if keep.stop and stop is not None:
        for key, value in stop.items():
            if isinstance(value, list | tuple):
                out |= {f"stop:{key}[{i}]": v for i, v in enumerate(value) if isinstance(v, int | float)}
            elif isinstance(value, int | float | str):  # bool is an int
                out[f"stop:{key}"] = value
    if keep.events:
        for event in events:
            label = ":".join(x for x in ("event", str(event.get("kind")), _qualifier(event)) if x)
            out.setdefault(label, float(event["time_s"]))
    return out


def run_one(campaign: Campaign, k: int, out_dir: str | Path | None = None,
            base: dict[str, Any] | None = None) -> dict[str, Any]:
    """Run k of the campaign: its record (run, seed, status, error, wall_s, inputs, outputs).

    ``out_dir``: the campaign's output folder, where ``save_results`` writes ``runs/run_<k>/``."""
    from ..scenario.loader import scenario_from_dict

    start = time.perf_counter()
    record: dict[str, Any] = {"run": k, "seed": run_seed(campaign.campaign.seed, k), "status": "ok", "error": "",
                              "inputs": {}, "outputs": {}}
    try:
        inputs, data = run_inputs(campaign, k, base)
        record["inputs"] = inputs
        scenario = scenario_from_dict(data, f"{campaign.campaign.scenario} (run {k})")
        scenario._base_dir = campaign.scenario_path.parent
        if campaign.campaign.save_results and out_dir is not None:
            from ..results import Results
            from ..runner import run_to_results

            outcome = run_to_results(scenario, Path(out_dir) / "runs" / f"run_{k:06d}", keep_failed=True)
            if outcome.summary.status == "interrupted":
                raise KeyboardInterrupt
            results = Results.load(outcome.results_path)
            t, source, events, stop = results.time, results, results.events, results.stop
        else:
            from ..assembly import build
            from ..results import MemoryRecorder
            from ..runner import run_events
            from ..simulation import Simulation

            built = build(scenario)
            source = MemoryRecorder()
            summary = Simulation(built).run(source, progress=False)
            if summary.status == "interrupted":  # Ctrl-C in a serial run: no record, the campaign stops
                raise KeyboardInterrupt
            t, events, stop = source.t, run_events(built), summary.stop
        record["outputs"] = summarize(campaign, t, source, events, stop)
        if campaign.keep.histories:
            record["histories"] = {"time": np.asarray(t, dtype=float)} | {
                name: channel_values(source, name) if "[" in name else np.asarray(source[name], dtype=float)
                for name in campaign.keep.histories}
        diverged = [name for name, v in record["outputs"].items()
                    if name.endswith(":final") and not math.isfinite(v)]
        if diverged:
            record["status"], record["error"] = "failed", f"diverged: {', '.join(diverged)} not finite"
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # recorded: one run that fails does not stop the campaign
        text = str(exc).strip() or traceback.format_exc(limit=1).strip()
        record["status"], record["error"] = "failed", f"{type(exc).__name__}: {text}"
    record["wall_s"] = time.perf_counter() - start
    return record
