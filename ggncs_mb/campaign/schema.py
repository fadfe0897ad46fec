"""The campaign file (TOML): the base scenario, the dispersed parameters, what each run keeps.

Conventions as the scenarios': unknown keys, NaN and true/false for numbers are refused, every problem
is 'file: field.path: what was expected' (:class:`CampaignError`, the CLI's exit status 2).
"""

from __future__ import annotations

import hashlib
import math
import os
import stat
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field, ValidationError, model_validator
from pydantic_core import PydanticCustomError

from ..scenario.loader import format_validation_error
from ..scenario.schema_base import Section

MAX_CAMPAIGN_BYTES = 2**20
MAX_RUNS = 10_000_000
DISTRIBUTION_FIELDS = {
    "normal": ("mean", "std"),
    "uniform": ("low", "high"),
    "truncated_normal": ("mean", "std", "low", "high"),
    "lognormal": ("median", "sigma"),
    "choice": ("values",),
    "grid": ("values",),
}
OPTIONAL_FIELDS = {"choice": ("weights",)}


class CampaignError(Exception):
    """A campaign that cannot be used; ``messages`` are 'field.path: what was expected'."""

    def __init__(self, source: str, messages: list[str]):
        self.source = source
        self.messages = messages
        super().__init__("\n".join(f"{source}: {m}" for m in messages))


class CampaignSection(Section):
    name: str = Field(min_length=1)
    scenario: str = Field(min_length=1, description="the base scenario, relative to the campaign file")
    runs: int | None = Field(None, ge=1, le=MAX_RUNS, description="monte_carlo: the run count; sobol: the base "
                                                                   "sample count N (a power of 2)")
    seed: int = Field(0, ge=0, description="master seed: run k's generator is SeedSequence(seed, spawn_key=(k,))")
    design: Literal["monte_carlo", "grid", "sobol"] = "monte_carlo"
    sobol_second_order: bool = False
    save_results: bool = False
    duration_s: float | None = Field(None, gt=0.0, description="replaces the scenario's simulation.duration_s")

    @model_validator(mode="after")
    def _runs_for_the_design(self) -> CampaignSection:
        if self.design in ("monte_carlo", "sobol") and self.runs is None:
            raise PydanticCustomError("scenario", "campaign.runs: required with design = '{design}'",
                                      {"design": self.design})
        if self.design == "grid" and self.runs is not None:
            raise PydanticCustomError("scenario", "campaign.runs: not with design = 'grid' (the runs are the Cartesian "
                                      "product of the grid parameters' values)", {})
        if self.design == "sobol" and self.runs & (self.runs - 1):
            raise PydanticCustomError("scenario", "campaign.runs: expected a power of 2 with design = 'sobol' "
                                      "(got {runs})", {"runs": self.runs})
        if self.sobol_second_order and self.design != "sobol":
            raise PydanticCustomError("scenario", "campaign.sobol_second_order: only with design = 'sobol'", {})
        return self


Number = float | int


class Parameter(Section):
    """One dispersed parameter: its scenario path and its distribution (the fields it needs, no others)."""

    path: str = Field(min_length=1, description="dotted scenario path with [k] list indices")
    distribution: Literal["normal", "uniform", "truncated_normal", "lognormal", "choice", "grid"]
    scale: bool = Field(False, description="the draw multiplies the base scenario's value")
    mean: float | None = None
    std: float | None = Field(None, gt=0.0)
    low: float | None = None
    high: float | None = None
    median: float | None = Field(None, gt=0.0)
    sigma: float | None = Field(None, gt=0.0)
    values: Annotated[list[Any], Field(min_length=1)] | None = None
    weights: list[float] | None = None

    @model_validator(mode="after")
    def _fields_of_the_distribution(self) -> Parameter:
        needed = DISTRIBUTION_FIELDS[self.distribution]
        allowed = set(needed) | set(OPTIONAL_FIELDS.get(self.distribution, ()))
        missing = [f for f in needed if getattr(self, f) is None]
        if missing:
            raise PydanticCustomError("campaign", "{fields}: required with distribution = '{d}'",
                                      {"fields": ", ".join(missing), "d": self.distribution})
        extra = [f for f in ("mean", "std", "low", "high", "median", "sigma", "values", "weights")
                 if f not in allowed and getattr(self, f) is not None]
        if extra:
            raise PydanticCustomError("campaign", "{fields}: not a field of distribution = '{d}' (it takes {needed})",
                                      {"fields": ", ".join(extra), "d": self.distribution,
                                       "needed": ", ".join(sorted(allowed))})
        if self.low is not None and self.high is not None and not self.low < self.high:
            raise PydanticCustomError("campaign", "high: expected above low ({low})", {"low": self.low})
        if self.distribution == "truncated_normal" and not self.low <= self.mean <= self.high:
            raise PydanticCustomError("campaign", "mean: expected within [low, high]", {})
        if self.weights is not None:
            if len(self.weights) != len(self.values):
                raise PydanticCustomError("campaign", "weights: expected one per value ({n})", {"n": len(self.values)})
            if any(w < 0 for w in self.weights) or not math.fsum(self.weights) > 0:
                raise PydanticCustomError("campaign", "weights: expected non-negative numbers, not all 0", {})
        if self.scale and self.distribution in ("choice", "grid") and not all(
                isinstance(v, int | float) and not isinstance(v, bool) for v in self.values):
            raise PydanticCustomError("campaign", "values: expected numbers with scale = true", {})
        return self


class AtEvent(Section):
    event: str = Field(min_length=1, description="an event kind: 'parachute_inflated', 'capture', ...")
    parachute: str | None = None
    engine: str | None = None
    link: str | None = None
    spacecraft: str | None = None
    channels: Annotated[list[str], Field(min_length=1)]

    @property
    def qualifiers(self) -> dict[str, str]:
        return {k: v for k in ("parachute", "engine", "link", "spacecraft") if (v := getattr(self, k)) is not None}

    @property
    def label(self) -> str:
        """'kind' or 'kind:qualifier' (the table's column prefix)."""
        return ":".join([self.event, *self.qualifiers.values()])


class Keep(Section):
    """What each run keeps: 'SPACECRAFT/CHANNEL' (a vector channel: its magnitude; 'SC/CH[i]' a component)."""

    final: list[str] = []
    extrema: list[str] = []
    at_events: list[AtEvent] = []
    stop: bool = True
    events: bool = True
    histories: list[str] = Field([], description="channels kept whole, at every output sample, in "
                                 "runs/run_<k>.histories.npz beside the run's record ('SC/CH' or 'SC/CH[i]')")

    @model_validator(mode="after")
    def _channel_names(self) -> Keep:
        names = [*self.final, *self.extrema, *(c for a in self.at_events for c in a.channels), *self.histories]
        bad = [n for n in names if "/" not in n.split("[")[0]]
        if bad:
            raise PydanticCustomError("campaign", "{names}: expected 'SPACECRAFT/CHANNEL'", {"names": ", ".join(bad)})
        return self


class Campaign(Section):
    campaign: CampaignSection
    parameters: list[Parameter] = []
    keep: Keep = Keep()

    @model_validator(mode="after")
    def _design_and_parameters(self) -> Campaign:
        paths = [p.path for p in self.parameters]
        twice = sorted({p for p in paths if paths.count(p) > 1})
        if twice:
            raise PydanticCustomError("campaign", "parameters: path {paths} given twice", {"paths": ", ".join(twice)})
        for k, p in enumerate(self.parameters):
            if p.distribution == "grid" and self.campaign.design != "grid":
                raise PydanticCustomError("campaign", "parameters[{k}].distribution: 'grid' needs campaign.design = "
                                          "'grid' (got '{d}')", {"k": k, "d": self.campaign.design})
        if self.campaign.design == "grid" and not any(p.distribution == "grid" for p in self.parameters):
            raise PydanticCustomError("campaign", "parameters: design = 'grid' needs a parameter with "
                                      "distribution = 'grid'", {})
        if self.campaign.design == "sobol" and not self.parameters:
            raise PydanticCustomError("campaign", "parameters: design = 'sobol' needs at least one parameter", {})
        return self

    # set by load_campaign
    _path: Path | None = None
    _text: str = ""

    @property
    def path(self) -> Path:
        return self._path if self._path is not None else Path("campaign.toml")

    @property
    def text(self) -> str:
        return self._text

    @property
    def digest(self) -> str:
        """SHA-256 of the campaign file's text (a resume refuses a changed file)."""
        return hashlib.sha256(self._text.encode()).hexdigest()

    @property
    def scenario_path(self) -> Path:
        return (self.path.resolve().parent / self.campaign.scenario).resolve()


def parse_campaign(text: str, source: str = "<campaign>") -> Campaign:
    """Validate campaign TOML text (``source`` names it in the messages)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CampaignError(source, [f"TOML syntax error: {exc}"]) from None
    try:
        campaign = Campaign.model_validate(data)
    except ValidationError as exc:
        raise CampaignError(source, format_validation_error(exc, data, root=Campaign)) from None
    campaign._text = text
    return campaign


def load_campaign(path: str | Path) -> Campaign:
    """Read and validate a campaign file (its scenario is read by :func:`..sampling.base_scenario`)."""
    path = Path(path)
    try:
        mode = os.stat(path).st_mode
        if not stat.S_ISREG(mode):
            raise CampaignError(str(path), ["not a regular file; expected a TOML campaign file"])
        if os.stat(path).st_size > MAX_CAMPAIGN_BYTES:
            raise CampaignError(str(path), [f"larger than {MAX_CAMPAIGN_BYTES // 2**20} MiB; expected a campaign"])
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CampaignError(str(path), ["no such file"]) from None
    except (OSError, ValueError) as exc:
        raise CampaignError(str(path), [f"cannot read the file ({exc})"]) from None
    campaign = parse_campaign(text, str(path))
    campaign._path = path
    return campaign
