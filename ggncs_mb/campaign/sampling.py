"""Scenario paths, per-run seeds and draws: what run k of a campaign sets, a function of (master seed, k) only.

Run k's generator is ``numpy.random.default_rng(SeedSequence(master, spawn_key=(k,)))``; the parameters
are drawn from it in the file's order (a grid parameter takes its value from k's place in the Cartesian
product, first parameter slowest; a Sobol' design's row k of SALib's Saltelli sample, mapped through each
distribution's inverse CDF). The scenario's own ``simulation.seed`` (its sensors' and actuators' noise) is
``SeedSequence(master, spawn_key=(k,)).generate_state(1)[0]``, the run's ``seed`` in the table. Nothing
depends on the worker, the order the runs finish in, or which runs ran before.
"""

from __future__ import annotations

import copy
import itertools
import math
import re
import tomllib
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from .schema import Campaign, CampaignError, Parameter

_TOKEN = re.compile(r"([^.\[\]]+)((?:\[\d+\])*)")


class PathError(ValueError):
    """A scenario path that does not name a field of the base scenario."""


def split_path(path: str) -> list[str | int]:
    """'vehicles.lander.parachutes[1].drag_area_m2' -> ['vehicles', 'lander', 'parachutes', 1, 'drag_area_m2']."""
    parts: list[str | int] = []
    for token in path.split("."):
        match = _TOKEN.fullmatch(token)
        if match is None:
            raise PathError(f"{path!r}: not a dotted path with [k] indices")
        parts.append(match.group(1))
        parts += [int(i) for i in re.findall(r"\d+", match.group(2))]
    return parts


def _walk(data: Any, parts: list[str | int], path: str) -> Any:
    node = data
    for depth, part in enumerate(parts):
        where = "".join(f"[{p}]" if isinstance(p, int) else ("." if d else "") + p
                        for d, p in enumerate(parts[:depth + 1]))
        if isinstance(part, int):
            if not isinstance(node, list) or not -len(node) <= part < len(node):
                size = f"a list of {len(node)}" if isinstance(node, list) else "not a list"
                raise PathError(f"{where}: no such entry in the base scenario ({size})")
        elif not isinstance(node, dict) or part not in node:
            raise PathError(f"{where}: not in the base scenario")
        node = node[part]
    return node


def get_value(data: dict[str, Any], path: str) -> Any:
    """The value at a scenario path of nested dicts and lists (:class:`PathError` if there is none)."""
    return _walk(data, split_path(path), path)


def set_value(data: dict[str, Any], path: str, value: Any) -> None:
    """Set the value at a scenario path in place; the table (or list) holding it must exist, the key
    itself may be absent (a field left at its default)."""
    parts = split_path(path)
    parent = _walk(data, parts[:-1], path)
    last = parts[-1]
    if isinstance(last, int):
        _walk(data, parts, path)
        parent[last] = value
    elif isinstance(parent, dict):
        parent[last] = value
    else:
        raise PathError(f"{path}: {'.'.join(map(str, parts[:-1]))} is not a table")


@cache
def _read_scenario(path: Path) -> dict[str, Any]:
    return tomllib.loads(path.read_text(encoding="utf-8"))


def base_scenario(campaign: Campaign) -> dict[str, Any]:
    """The base scenario as nested dicts, a fresh copy (the duration replaced by campaign.duration_s)."""
    path = campaign.scenario_path
    try:
        data = copy.deepcopy(_read_scenario(path))
    except FileNotFoundError:
        raise CampaignError(str(campaign.path), [f"campaign.scenario: no such file {str(path)!r}"]) from None
    except (OSError, ValueError) as exc:
        raise CampaignError(str(campaign.path), [f"campaign.scenario: cannot read {str(path)!r} ({exc})"]) from None
    if campaign.campaign.duration_s is not None:
        data.setdefault("simulation", {})["duration_s"] = campaign.campaign.duration_s
    return data


def run_count(campaign: Campaign) -> int:
    c = campaign.campaign
    if c.design == "grid":
        return math.prod(len(p.values) for p in campaign.parameters if p.distribution == "grid")
    if c.design == "sobol":
        d = len(campaign.parameters)
        return c.runs * (2 * d + 2 if c.sobol_second_order else d + 2)
    return c.runs


def run_seed(master: int, k: int) -> int:
    """Run k's ``simulation.seed`` (uint32): a function of the master seed and k only."""
    return int(np.random.SeedSequence(master, spawn_key=(k,)).generate_state(1)[0])


def _inverse_cdf(p: Parameter, u: float) -> Any:
    from scipy import stats

    if p.distribution == "uniform":
        return p.low + u * (p.high - p.low)
    if p.distribution == "normal":
        return float(stats.norm.ppf(u, p.mean, p.std))
    if p.distribution == "truncated_normal":
        a, b = (p.low - p.mean) / p.std, (p.high - p.mean) / p.std
        return float(stats.truncnorm.ppf(u, a, b, p.mean, p.std))
    if p.distribution == "lognormal":
        return float(p.median * math.exp(p.sigma * stats.norm.ppf(u)))
    weights = np.asarray(p.weights if p.weights is not None else [1.0] * len(p.values), dtype=float)
    index = int(np.searchsorted(np.cumsum(weights) / weights.sum(), u, side="right"))
    return p.values[min(index, len(p.values) - 1)]


def _draw(p: Parameter, rng: np.random.Generator) -> Any:
    if p.distribution == "uniform":
        return float(rng.uniform(p.low, p.high))
    if p.distribution == "normal":
        return float(rng.normal(p.mean, p.std))
    if p.distribution == "truncated_normal":  # rejection: the same draws in every process, exact tails
        for _ in range(100_000):
            x = float(rng.normal(p.mean, p.std))
            if p.low <= x <= p.high:
                return x
        return _inverse_cdf(p, float(rng.uniform()))
    if p.distribution == "lognormal":
        return float(p.median * math.exp(rng.normal(0.0, p.sigma)))
    weights = np.asarray(p.weights, dtype=float) if p.weights is not None else None
    return p.values[int(rng.choice(len(p.values), p=None if weights is None else weights / weights.sum()))]


@cache
def _sobol_rows(d: int, n: int, second_order: bool, seed: int) -> np.ndarray:
    from SALib.sample import sobol

    problem = {"num_vars": d, "names": [f"x{i}" for i in range(d)], "bounds": [[0.0, 1.0]] * d}
    return sobol.sample(problem, n, calc_second_order=second_order, scramble=True, seed=seed)


def draws(campaign: Campaign, k: int) -> dict[str, Any]:
    """Run k's value of every parameter, by path, in the file's order (before ``scale`` is applied)."""
    c = campaign.campaign
    rng = np.random.default_rng(np.random.SeedSequence(c.seed, spawn_key=(k,)))
    grid = [p for p in campaign.parameters if p.distribution == "grid"]
    place = {}
    if grid:
        combo = next(itertools.islice(itertools.product(*(range(len(p.values)) for p in grid)), k, None))
        place = {p.path: p.values[i] for p, i in zip(grid, combo, strict=True)}
    row = None
    if c.design == "sobol":
        row = _sobol_rows(len(campaign.parameters), c.runs, c.sobol_second_order, c.seed)[k]
    values = {}
    for i, p in enumerate(campaign.parameters):
        if p.path in place:
            values[p.path] = place[p.path]
        elif row is not None:
            values[p.path] = _inverse_cdf(p, float(row[i]))
        else:
            values[p.path] = _draw(p, rng)
    return values


def run_inputs(campaign: Campaign, k: int, base: dict[str, Any] | None = None) -> tuple[dict[str, Any], dict]:
    """(the values run k sets, by path, ``scale`` applied; run k's scenario as nested dicts)."""
    data = base_scenario(campaign) if base is None else copy.deepcopy(base)
    inputs = {}
    scales = {p.path: p.scale for p in campaign.parameters}
    for path, value in draws(campaign, k).items():
        if scales[path]:
            value = base_value(campaign, path, data) * value
        set_value(data, path, value)
        inputs[path] = value
    data.setdefault("simulation", {})["seed"] = run_seed(campaign.campaign.seed, k)
    return inputs, data


def base_value(campaign: Campaign, path: str, data: dict[str, Any]) -> float:
    """The base scenario's value at ``path``: the file's, or the field's default (a ``scale`` multiplies it)."""
    try:
        value = get_value(data, path)
    except PathError:
        from ..scenario.loader import scenario_from_dict

        value = get_value(scenario_from_dict(data, str(campaign.scenario_path)).model_dump(), path)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise PathError(f"{path}: scale = true needs a number there (the base scenario has {value!r})")
    return value
