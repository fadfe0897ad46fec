"""``ggncs campaign check``: the campaign file, its base scenario, every parameter's path and the values
the runs set, each problem naming the parameter (``ggncs campaign run`` checks run 0 only, so that a
campaign whose dispersions reach values the scenario refuses still runs, those runs recorded as failed)."""

from __future__ import annotations

import copy
import difflib
from typing import Any

from ..scenario.loader import ScenarioError, load_scenario, missing_files, scenario_from_dict
from .sampling import PathError, base_scenario, base_value, run_count, run_inputs, set_value
from .schema import Campaign, CampaignError


def _refused(campaign: Campaign, data: dict[str, Any]) -> list[str]:
    try:
        scenario = scenario_from_dict(data, str(campaign.scenario_path))
    except ScenarioError as exc:
        return exc.messages
    scenario._base_dir = campaign.scenario_path.parent
    return missing_files(scenario)


def campaign_problems(campaign: Campaign, runs: range | None = None) -> list[str]:
    """'field: what is wrong' for the base scenario, each parameter's path and runs ``runs`` (default all)."""
    try:
        load_scenario(campaign.scenario_path)
    except ScenarioError as exc:
        return [f"campaign.scenario: {m}" for m in str(exc).splitlines()]
    base = base_scenario(campaign)
    problems = [f"campaign.duration_s: {m}" for m in _refused(campaign, base)] if campaign.campaign.duration_s else []
    if problems:
        return problems
    for i, p in enumerate(campaign.parameters):
        try:
            set_value(copy.deepcopy(base), p.path, 0.0)
            if p.scale:
                base_value(campaign, p.path, base)
        except PathError as exc:
            problems.append(f"parameters[{i}].path: {exc}")
    if problems:
        return problems
    for k in runs if runs is not None else range(run_count(campaign)):
        try:
            inputs, data = run_inputs(campaign, k, base)
        except PathError as exc:  # a scale = true on a field that is not a number
            return [f"parameters: {exc}"]
        refused = _refused(campaign, data)
        if not refused:
            continue
        for i, p in enumerate(campaign.parameters):  # which parameters' values alone are refused
            alone = copy.deepcopy(base)
            set_value(alone, p.path, inputs[p.path])
            why = _refused(campaign, alone)
            if why:
                problems.append(f"parameters[{i}] ({p.path}): run {k}'s value {inputs[p.path]!r} is refused by the "
                                f"scenario: {'; '.join(why)}")
        if not problems:
            problems.append(f"parameters: run {k}'s values together are refused by the scenario: {'; '.join(refused)}")
        break  # the first run with a refused value; the others are likely the same story
    if not problems and (runs is None or 0 in runs) and run_count(campaign) > 0:
        problems += channel_problems(campaign, run_inputs(campaign, 0, base)[1])
    return problems


def channel_problems(campaign: Campaign, data: dict[str, Any]) -> list[str]:
    """'keep...: no channel' for every kept 'SC/CH[i]' run k's system does not have (built, not run)."""
    from ..assembly import build
    from ..simulation import Simulation

    scenario = scenario_from_dict(data, str(campaign.scenario_path))
    scenario._base_dir = campaign.scenario_path.parent
    widths = {f"{sc}/{spec.name}": spec.width for sc, specs in Simulation(build(scenario)).channels().items()
              for spec in specs}
    keep = campaign.keep
    named = [("keep.final", n) for n in keep.final] + [("keep.extrema", n) for n in keep.extrema]
    named += [(f"keep.at_events[{i}].channels", n) for i, a in enumerate(keep.at_events) for n in a.channels]
    named += [("keep.histories", n) for n in keep.histories]
    problems = []
    for where, name in named:
        key, _, index = name.partition("[")
        if key not in widths:
            close = difflib.get_close_matches(key, list(widths), n=1)
            problems.append(f"{where}: no channel {key!r} in the runs' results"
                            + (f"; did you mean {close[0]!r}?" if close else ""))
        elif index and not (index.rstrip("]").isdigit() and int(index.rstrip("]")) < widths[key]):
            problems.append(f"{where}: {name!r}: {key} has {widths[key]} components (indices 0 to {widths[key] - 1})")
    return problems


def check_campaign(campaign: Campaign, runs: range | None = None) -> None:
    """Raise :class:`CampaignError` listing :func:`campaign_problems`."""
    problems = campaign_problems(campaign, runs)
    if problems:
        raise CampaignError(str(campaign.path), problems)
