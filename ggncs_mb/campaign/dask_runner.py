"""A campaign's runs on a ``dask.distributed`` cluster: a LocalCluster (N worker processes, one thread each)
or an existing cluster given by its scheduler's address, the same code path for both.

Each run is one task (:func:`.execute.run_one`, which builds its own exudyn system); the client writes
each finished run's record at once (:func:`.store.write_record`), so Ctrl-C, a killed client or a killed
worker loses no finished run. A task lost with its worker is rescheduled by Dask; one that kills its
workers repeatedly (``KilledWorker``) is recorded as failed. The table is rebuilt at the end.
With ``save_results`` the workers write the HDF5 files themselves: on a cluster, the output folder must
be on a file system every worker sees.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .execute import run_one
from .sampling import base_scenario
from .schema import Campaign
from .store import write_record, write_table


@dataclass
class CampaignOutcome:
    folder: Path
    table: Path
    ran: int
    failed: int


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)


def make_client(stack: ExitStack, scheduler: str | None = None, workers: int | None = None):
    """A Client on the scheduler at ``scheduler``, or on a new LocalCluster of ``workers`` processes."""
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        return stack.enter_context(Client(scheduler, timeout="20s"))
    cluster = stack.enter_context(LocalCluster(n_workers=workers or default_workers(), threads_per_worker=1,
                                               processes=True, dashboard_address=None))
    return stack.enter_context(Client(cluster))


def run_campaign(campaign: Campaign, folder: Path, runs: Sequence[int], client: Any = None,
                 scheduler: str | None = None, workers: int | None = None, progress: bool = True,
                 on_record: Callable[[dict[str, Any]], None] | None = None) -> CampaignOutcome:
    """Run ``runs`` of the campaign into ``folder`` on ``client`` (or on a client made from ``scheduler`` /
    ``workers``), writing each record as it arrives; ``on_record`` is called after each is written."""
    from dask.distributed import as_completed
    from tqdm import tqdm

    if not runs:
        return CampaignOutcome(folder, write_table(campaign, folder), 0, 0)
    base = base_scenario(campaign)
    failed = 0
    with ExitStack() as stack:
        if client is None:
            client = make_client(stack, scheduler, workers)
        futures = {client.submit(run_one, campaign, k, str(folder), base, pure=False, key=f"run-{k:06d}-"
                                 f"{campaign.digest[:12]}-{os.getpid()}-{id(stack)}"): k for k in runs}
        bar = stack.enter_context(tqdm(total=len(runs), unit="run", disable=not progress, dynamic_ncols=True))
        try:
            for future in as_completed(futures):
                k = futures[future]
                try:
                    record = future.result()
                except Exception as exc:  # the task, not the run, failed: e.g. its workers were killed
                    record = {"run": k, "seed": None, "status": "failed", "error": f"{type(exc).__name__}: {exc}",
                              "inputs": {}, "outputs": {}, "wall_s": float("nan")}
                    from .sampling import run_seed

                    record["seed"] = run_seed(campaign.campaign.seed, k)
                write_record(folder, record)
                future.release()
                failed += record["status"] != "ok"
                bar.set_postfix(failed=failed, refresh=False)
                bar.update()
                if on_record is not None:
                    on_record(record)
        except BaseException:
            for future in futures:
                future.cancel()
            write_table(campaign, folder)
            raise
    return CampaignOutcome(folder, write_table(campaign, folder), len(runs), failed)
