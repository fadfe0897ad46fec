"""``[[vehicles.NAME.engines]]`` and ``[[vehicles.NAME.user_loads]]``: forces on the central body that
the GNC does not command (the models: ``ggncs_mb/environment/engine.py``, ``environment/user_load.py``).

An engine has a thrust, a specific impulse, a direction (B's axes, which are G's) and an application
point in G (its moment is taken about the central body's centre of mass), its own propellant and an
``ignition`` table with exactly one of ``at_s`` or ``after``, as a parachute's trigger; ``after``
names an event as a stop's ``after_event`` does (``event``, and ``engine``, ``parachute``, ``link``
or ``mode`` to say which, plus ``delay_s``).

A user load names a Python class (``custom_class = "file.py:Class"`` or ``"module:Class"``) with the
opt-in of a user GNC (``allow_user_code = true`` here, and ``--allow-user-code`` / ``load_scenario(...,
allow_user_code=True)`` by whoever runs it).
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field, model_validator
from pydantic_core import PydanticCustomError

from .schema_base import Position_m, Section, Vector3
from .stop_schema import ENGINE_EVENTS, LINK_EVENTS, PARACHUTE_EVENTS

QUALIFIERS = {"engine": ENGINE_EVENTS, "parachute": PARACHUTE_EVENTS, "link": LINK_EVENTS, "mode": ("mode",)}


class EngineAfterSection(Section):
    """An event (as a stop's after_event names it) plus a delay."""

    event: Literal[(*ENGINE_EVENTS, *PARACHUTE_EVENTS, *LINK_EVENTS, "mode")] = Field(  # type: ignore[valid-type]
        description="engine_ignition, engine_burnout (another engine's), a parachute's event, a docking link's "
                    "event, or mode (the GNC switching into `mode`)")
    engine: str | None = Field(None, description="an engine event: the engine (this vehicle's)")
    parachute: str | None = Field(None, description="a parachute event: the parachute (default: any)")
    link: str | None = Field(None, description="a link event: the link (default: any)")
    mode: str | None = Field(None, description="event = 'mode': the GNC mode switched into")
    delay_s: float = Field(0.0, ge=0.0, description="seconds after the event")

    @model_validator(mode="after")
    def _qualifier_of_its_event(self) -> EngineAfterSection:
        for name, kinds in QUALIFIERS.items():
            if getattr(self, name) is not None and self.event not in kinds:
                raise PydanticCustomError("engine", "{field} goes with event {kinds} only, not '{event}'",
                                          {"field": name, "kinds": " or ".join(repr(k) for k in kinds),
                                           "event": self.event})
        if self.event in ENGINE_EVENTS and self.engine is None:
            raise PydanticCustomError("engine", "event '{event}' needs engine (which engine's)", {"event": self.event})
        if self.event == "mode" and self.mode is None:
            raise PydanticCustomError("engine", "event = 'mode' needs mode (the GNC mode switched into)")
        return self

    def qualifier(self) -> dict[str, str]:
        return {name: getattr(self, name) for name in QUALIFIERS if getattr(self, name) is not None}


class IgnitionSection(Section):
    """When the engine ignites: exactly one of at_s, after."""

    at_s: float | None = Field(None, ge=0.0, description="at this run time")
    after: EngineAfterSection | None = Field(None, description="after an event plus a delay")

    @model_validator(mode="after")
    def _exactly_one(self) -> IgnitionSection:
        if (self.at_s is None) == (self.after is None):
            raise PydanticCustomError("engine_ignition", "expected exactly one of at_s, after")
        return self

    def ignition(self):
        from ..environment.engine import Ignition

        if self.at_s is not None:
            return Ignition(at_s=float(self.at_s))
        return Ignition(event=self.after.event, qualifier=self.after.qualifier(), delay_s=self.after.delay_s)


class EngineSection(Section):
    """A constant-thrust engine that burns its own propellant until it is empty."""

    name: str = Field(min_length=1)
    thrust_N: float = Field(gt=0.0, description="constant thrust while it burns")
    isp_s: float = Field(gt=0.0, description="specific impulse; mass flow F / (g0 Isp), g0 = 9.80665 m/s^2")
    direction_B: Vector3 = Field(description="direction of the thrust on the vehicle, in B (B's axes are G's)")
    position_G_m: Position_m = Field([0.0, 0.0, 0.0], description="where the thrust acts, in G; off the central "
                                                                  "body's centre of mass it gives a moment")
    propellant_kg: float = Field(gt=0.0, description="its own propellant, part of the central body's mass")
    tank_radius_m: float = Field(0.0, ge=0.0, description="propellant inertia: a uniform sphere of this radius at "
                                                          "the centre of mass")
    ignition: IgnitionSection = Field(description="when it ignites")
    update_interval_s: float = Field(0.1, gt=0.0, description="the vehicle's engines update this often (the "
                                                              "smallest of theirs): thrust, mass and events")

    @model_validator(mode="after")
    def _direction(self) -> EngineSection:
        norm = sum(c * c for c in self.direction_B) ** 0.5
        if not norm > 1e-12:
            raise PydanticCustomError("engine", "direction_B must not be zero")
        return self

    def spec(self, com_G):
        """The model's ``EngineSpec``, its point from the central body's centre of mass ``com_G``."""
        from ..environment.engine import EngineSpec

        point = tuple(float(p - c) for p, c in zip(self.position_G_m, com_G, strict=True))
        return EngineSpec(self.name, self.thrust_N, self.isp_s, tuple(map(float, self.direction_B)), point,
                          self.propellant_kg, self.ignition.ignition(), self.tank_radius_m)


def engine_problems(engines: list[EngineSection], parachute_names: list[str]) -> None:
    """Names unique, an engine event naming another engine of the vehicle, a parachute event a
    parachute of it, and no ignitions waiting on each other (raises ``PydanticCustomError``)."""
    names = [e.name for e in engines]
    if len(set(names)) < len(names):
        raise PydanticCustomError("engine", "engine names must be unique; repeated: {names}",
                                  {"names": ", ".join(sorted({n for n in names if names.count(n) > 1}))})
    for k, engine in enumerate(engines):
        after = engine.ignition.after
        if after is None:
            continue
        if after.engine is not None and after.engine not in names:
            raise PydanticCustomError("engine", "engines[{k}].ignition.after.engine: no engine named '{name}' on this "
                                      "vehicle (expected one of {names})",
                                      {"k": k, "name": after.engine, "names": ", ".join(names)})
        if after.engine == engine.name:
            raise PydanticCustomError("engine", "engines[{k}].ignition.after.engine: '{name}' waits on its own event "
                                      "and never ignites", {"k": k, "name": after.engine})
        if after.event in PARACHUTE_EVENTS:
            if not parachute_names:
                raise PydanticCustomError("engine", "engines[{k}].ignition.after.event: a parachute event needs a "
                                          "parachute on this vehicle; it has none", {"k": k})
            if after.parachute is not None and after.parachute not in parachute_names:
                raise PydanticCustomError("engine", "engines[{k}].ignition.after.parachute: no parachute named "
                                          "'{name}' on this vehicle (expected one of {names})",
                                          {"k": k, "name": after.parachute, "names": ", ".join(parachute_names)})
    waits = {e.name: e.ignition.after.engine for e in engines
             if e.ignition.after is not None and e.ignition.after.engine is not None}
    for start in waits:
        seen, name = set(), start
        while name in waits:
            if name in seen:
                raise PydanticCustomError("engine", "engines: the ignitions of {names} wait on each other and never "
                                          "happen", {"names": ", ".join(sorted(seen))})
            seen.add(name)
            name = waits[name]


class UserLoadSection(Section):
    """A force and moment computed by the user's Python class from the time, the true state and the
    flight parameters, held over ``update_interval_s`` (``environment/user_load.py``)."""

    name: str = Field(min_length=1)
    custom_class: str = Field(description="'module:Class' or 'file.py:Class' (relative to the scenario file); "
                                          "needs allow_user_code = true")
    allow_user_code: bool = Field(False, description="explicit opt-in to run the named Python class")
    force_frame: Literal["B", "I"] = Field("B", description="the frame of the force the class returns (the "
                                                            "moment is in B)")
    parameters: dict[str, Any] = Field(
        default_factory=dict, description="handed to the class's constructor as one dict")
    update_interval_s: float = Field(0.1, gt=0.0, description="the class is called this often; its load is held "
                                                              "in between")

    @model_validator(mode="after")
    def _opt_in(self) -> UserLoadSection:
        if not self.allow_user_code:
            raise PydanticCustomError("user_load", "custom_class runs your Python code: set allow_user_code = true "
                                                   "to allow it")
        if ":" not in self.custom_class:
            raise PydanticCustomError("user_load", "custom_class is 'module:Class' or 'file.py:Class'")
        return self


def user_load_problems(loads: list[UserLoadSection]) -> None:
    names = [u.name for u in loads]
    if len(set(names)) < len(names):
        raise PydanticCustomError("user_load", "user load names must be unique; repeated: {names}",
                                  {"names": ", ".join(sorted({n for n in names if names.count(n) > 1}))})
