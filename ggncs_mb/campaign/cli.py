"""``ggncs campaign run|resume|check|table`` (``report`` is :mod:`.report`'s)."""

from __future__ import annotations

import argparse
import sys

from .schema import CampaignError


def add_parsers(sub: argparse._SubParsersAction) -> argparse._SubParsersAction:
    """Add the ``campaign`` command and its run, resume, check and table subcommands; returns their
    subparsers (``report`` adds itself there)."""
    campaign = sub.add_parser("campaign", help="dispersion campaigns and sweeps of many runs on Dask",
                              description="Run a campaign file (TOML): its base scenario many times with the "
                                          "dispersed or swept parameters, on a local Dask cluster or an existing "
                                          "one; one JSON record per run as it finishes, and runs.parquet.")
    actions = campaign.add_subparsers(dest="campaign_command", required=True, metavar="ACTION")
    for name, helptext in (("run", "run every run of the campaign"),
                           ("resume", "run only the runs without a record or whose record is 'failed'")):
        p = actions.add_parser(name, help=helptext, description=helptext)
        p.add_argument("campaign", help="campaign file (TOML)")
        p.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler (tcp://host:8786); "
                                                              "default: a LocalCluster on this machine")
        p.add_argument("--workers", type=int, metavar="N", help="LocalCluster worker processes (one thread each; "
                                                                 "default: the cores)")
        p.add_argument("-o", "--output", metavar="OUT", help="results go to OUT/<campaign name>/ (default: "
                                                               "results/ beside the campaign file)")
        p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
        p.set_defaults(func=cmd_campaign_run, resume=name == "resume")
    check = actions.add_parser("check", help="validate a campaign file, its scenario and every run's values",
                               description="Validate the campaign file, its base scenario, the parameters' paths "
                                           "and the values every run sets; print a summary.")
    check.add_argument("campaign", help="campaign file (TOML)")
    check.set_defaults(func=cmd_campaign_check)
    table = actions.add_parser("table", help="rebuild runs.parquet from the run records",
                               description="Rebuild OUT/<name>/runs.parquet from the per-run records.")
    table.add_argument("campaign", help="campaign file (TOML)")
    table.add_argument("-o", "--output", metavar="OUT", help="as for run")
    table.set_defaults(func=cmd_campaign_table)
    return actions


def _load(path: str):
    from ..cli import UserError
    from .schema import load_campaign

    try:
        return load_campaign(path)
    except CampaignError as exc:
        raise UserError(str(exc)) from None


def cmd_campaign_check(args: argparse.Namespace) -> int:
    from ..cli import UserError
    from .check import check_campaign
    from .sampling import run_count
    from .store import output_folder

    campaign = _load(args.campaign)
    try:
        check_campaign(campaign)
    except CampaignError as exc:
        raise UserError(str(exc)) from None
    c = campaign.campaign
    print(f"{campaign.path}: campaign '{c.name}' of {c.scenario}, {c.design}, {run_count(campaign)} runs, "
          f"master seed {c.seed}")
    for p in campaign.parameters:
        fields = {f: getattr(p, f) for f in ("mean", "std", "low", "high", "median", "sigma", "values", "weights")
                  if getattr(p, f) is not None}
        print(f"  {p.path}: {p.distribution} {fields}{' (x the base value)' if p.scale else ''}")
    print(f"  results: {output_folder(campaign)}")
    return 0


def cmd_campaign_run(args: argparse.Namespace) -> int:
    from ..cli import UserError
    from .check import check_campaign
    from .dask_runner import run_campaign
    from .sampling import run_count
    from .store import CampaignStateError, output_folder, pending_runs, read_records, start_folder

    campaign = _load(args.campaign)
    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers: expected 1 or more (got {args.workers})")
    if args.workers is not None and args.scheduler is not None:
        raise UserError("--workers: not with --scheduler (the cluster has its own workers)")
    try:
        check_campaign(campaign, range(min(1, run_count(campaign))))
    except CampaignError as exc:
        raise UserError(str(exc)) from None
    folder = output_folder(campaign, args.output)
    try:
        start_folder(campaign, folder, resume=args.resume)
    except CampaignStateError as exc:
        raise UserError(str(exc)) from None
    runs = pending_runs(campaign, folder) if args.resume else list(range(run_count(campaign)))
    if not args.resume and read_records(folder):
        raise UserError(f"{folder}: holds records of this campaign already; 'ggncs campaign resume "
                        f"{args.campaign}' runs what is missing or failed")
    try:
        outcome = run_campaign(campaign, folder, runs, scheduler=args.scheduler, workers=args.workers,
                               progress=not args.quiet and sys.stderr.isatty())
    except OSError as exc:  # a scheduler address that does not answer
        raise UserError(f"--scheduler: {exc}") from None
    print(f"{outcome.ran} runs, {outcome.failed} failed: {outcome.table}")
    return 0


def cmd_campaign_table(args: argparse.Namespace) -> int:
    from .store import output_folder, write_table

    campaign = _load(args.campaign)
    print(write_table(campaign, output_folder(campaign, args.output)))
    return 0
