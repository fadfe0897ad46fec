"""The campaign's output folder ``OUT/NAME/``: ``campaign.json``, ``runs/run_<k>.json`` and ``runs.parquet``.

Each run's record is written as it arrives, to a temporary file then ``os.replace``d (atomic on POSIX):
a Ctrl-C or a killed process leaves every finished run's record whole and no partial one. The table is
rebuilt from the records (at the end of a run, by ``ggncs campaign table``). ``campaign.json`` holds the
campaign file's text and SHA-256, the master seed and the package version; a resume refuses a folder
whose campaign file or base scenario file changed (the scenario's own included files are not hashed).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from .sampling import run_count
from .schema import Campaign

RECORD_PREFIX = "run_"


class CampaignStateError(ValueError):
    """An output folder that holds another campaign (or a changed file) than the one given."""


def output_folder(campaign: Campaign, out: str | Path | None = None) -> Path:
    """``OUT/NAME`` (OUT default: the campaign file's folder/results)."""
    from ..runner import file_stem

    root = Path(out) if out is not None else campaign.path.resolve().parent / "results"
    return root / file_stem(campaign.campaign.name)


def _write_atomic(path: Path, text: str) -> None:
    _write_atomic_with(path, lambda f: f.write(text.encode("utf-8")))


def _write_atomic_with(path: Path, write: Any) -> None:
    """``write(binary file)`` into a temporary file beside ``path``, synced, then renamed onto it
    (atomic on POSIX: ``path`` is whole or absent)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def record_path(folder: Path, k: int) -> Path:
    return folder / "runs" / f"{RECORD_PREFIX}{k:06d}.json"


def histories_path(folder: Path, k: int) -> Path:
    return folder / "runs" / f"{RECORD_PREFIX}{k:06d}.histories.npz"


def write_record(folder: Path, record: dict[str, Any]) -> Path:
    """Run k's record as ``runs/run_<k>.json``; its kept time histories (``record["histories"]``, arrays
    by channel name and ``time``) first, as ``runs/run_<k>.histories.npz``, so that a record on disk
    always has its histories (both atomic; a kill between them leaves histories and no record: the
    run is redone)."""
    k = int(record["run"])
    histories = record.get("histories")
    if histories:
        _write_atomic_npz(histories_path(folder, k), histories)
    path = record_path(folder, k)
    _write_atomic(path, json.dumps({key: v for key, v in record.items() if key != "histories"}, sort_keys=True))
    return path


def _write_atomic_npz(path: Path, arrays: dict[str, Any]) -> None:
    _write_atomic_with(path, lambda f: np.savez(f, **{name: np.asarray(v) for name, v in arrays.items()}))


def read_histories(folder: Path, k: int) -> dict[str, np.ndarray]:
    """Run k's kept time histories (``time`` and each channel), as written by :func:`write_record`."""
    with np.load(histories_path(folder, k)) as data:
        return {name: data[name] for name in data.files}


def read_records(folder: Path) -> dict[int, dict[str, Any]]:
    """Every run's record in the folder, by run number (unreadable files are left out: rerun)."""
    records = {}
    for path in sorted((folder / "runs").glob(f"{RECORD_PREFIX}*.json")):
        try:
            record = json.loads(path.read_text(encoding="utf-8"))
            records[int(record["run"])] = record
        except (OSError, ValueError, KeyError, TypeError):
            continue
    return records


def start_folder(campaign: Campaign, folder: Path, resume: bool) -> None:
    """Write ``campaign.json`` (a new campaign), or check it against the file (a resume, or a run into a
    folder that already holds records: refused unless it is the same campaign file)."""
    meta_path = folder / "campaign.json"
    try:
        scenario_digest = hashlib.sha256(campaign.scenario_path.read_bytes()).hexdigest()
    except OSError:
        scenario_digest = None  # refused with its field by the check
    meta = {"name": campaign.campaign.name, "campaign_file": str(campaign.path), "campaign_text": campaign.text,
            "campaign_sha256": campaign.digest, "scenario_sha256": scenario_digest,
            "master_seed": campaign.campaign.seed, "runs": run_count(campaign), "design": campaign.campaign.design,
            "ggncs_mb_version": __version__}
    if meta_path.exists():
        try:
            old = json.loads(meta_path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise CampaignStateError(f"{meta_path}: cannot read it ({exc})") from None
        if old.get("campaign_sha256") != campaign.digest:
            raise CampaignStateError(f"{meta_path}: holds the results of another version of {campaign.path} (its "
                                     "text changed since); run it into a new output folder (-o) or restore the file")
        if old.get("scenario_sha256", scenario_digest) != scenario_digest:
            raise CampaignStateError(f"{meta_path}: holds the results of another version of the base scenario "
                                     f"{campaign.scenario_path} (it changed since); run into a new output folder (-o)")
        return
    if resume:
        raise CampaignStateError(f"{folder}: no campaign.json; nothing to resume (use 'ggncs campaign run')")
    _write_atomic(meta_path, json.dumps(meta, indent=1))


def pending_runs(campaign: Campaign, folder: Path) -> list[int]:
    """The runs without a record or whose record is 'failed'."""
    records = read_records(folder)
    return [k for k in range(run_count(campaign)) if records.get(k, {}).get("status") != "ok"]


def table_rows(campaign: Campaign, records: dict[int, dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per record: run, seed, status, error, wall_s, in:<path>..., then the outputs' columns."""
    rows = []
    for k in sorted(records):
        r = records[k]
        row = {"run": int(r["run"]), "seed": int(r["seed"]), "status": r["status"], "error": r.get("error", ""),
               "wall_s": float(r.get("wall_s", float("nan")))}
        for p in campaign.parameters:
            row[f"in:{p.path}"] = r.get("inputs", {}).get(p.path)
        row |= r.get("outputs", {})
        rows.append(row)
    return rows


def write_table(campaign: Campaign, folder: Path) -> Path:
    """Rebuild ``runs.parquet`` from the records (atomically)."""
    import pandas as pd

    rows = table_rows(campaign, read_records(folder))
    frame = pd.DataFrame(rows)
    if frame.empty:
        frame = pd.DataFrame(columns=["run", "seed", "status", "error", "wall_s",
                                      *(f"in:{p.path}" for p in campaign.parameters)])
    ordered = ["run", "seed", "status", "error", "wall_s", *(f"in:{p.path}" for p in campaign.parameters)]
    rest = sorted(c for c in frame.columns if c not in ordered)
    frame = frame[ordered + [c for c in rest if c.startswith("out:")] + [c for c in rest if c.startswith("stop:")]
                  + [c for c in rest if not c.startswith(("out:", "stop:"))]]
    for column in frame.columns:  # a choice of texts, a stop record's texts: one type per column for Parquet
        if frame[column].dtype == object and column not in ("status", "error"):
            kinds = {type(v) for v in frame[column] if v is not None}
            if len(kinds) > 1 or kinds - {str, float, int}:
                frame[column] = frame[column].map(lambda v: None if v is None else str(v))
    path = folder / "runs.parquet"
    fd, tmp = tempfile.mkstemp(prefix=".runs.", suffix=".parquet", dir=folder)
    os.close(fd)
    try:
        frame.to_parquet(tmp, index=False)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
