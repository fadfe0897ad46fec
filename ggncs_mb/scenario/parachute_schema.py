"""``[[vehicles.NAME.parachutes]]``: parachutes as drag loads on the vehicle's central body (the model:
``ggncs_mb/environment/parachute.py``).

Each has a drag area CD S per reefing stage (``drag_area_m2``, one number or a list), the disreef times
of the later stages after the trigger (``disreef_after_s``), an inflation time and law, a ``trigger``
table with exactly one condition and an optional ``release`` table. A vehicle's parachutes are one held
load, evaluated every ``update_interval_s`` (the smallest of its parachutes') and held in between.

An optional ``[vehicles.NAME.parachutes.canopy]`` table makes the parachute's canopy a body of its own
on a riser (the model: ``ggncs_mb/bodies/canopy.py``): its drag then acts on the canopy, not on the
central body.
"""

from __future__ import annotations

from itertools import pairwise
from typing import Annotated, Literal

import numpy as np
from pydantic import Field, field_validator, model_validator
from pydantic_core import PydanticCustomError

from .schema_base import Position_m, Section

Event = Literal["trigger", "inflated", "disreef", "release"]


class AfterEventSection(Section):
    """Another parachute's (or this one's) event plus a delay."""

    parachute: str = Field(description="the parachute whose event it follows (this vehicle's)")
    event: Event = Field("trigger", description="trigger, inflated (fully), disreef (the first), release")
    delay_s: float = Field(0.0, ge=0.0, description="seconds after the event")


class TriggerSection(Section):
    """When the parachute deploys: exactly one condition. The state conditions (mach_below,
    dynamic_pressure_below_pa, altitude_below_m) fire whenever they hold at an update, the start
    included: a run starting below the threshold deploys at once (``ggncs check`` warns)."""

    mach_below: float | None = Field(None, gt=0.0, description="the Mach number falls below this")
    dynamic_pressure_below_pa: float | None = Field(None, gt=0.0, description="q = rho V^2 / 2 falls below this")
    altitude_below_m: float | None = Field(None, description="the altitude (above the atmosphere's height "
                                           "reference: the areoid on Mars, the ellipsoid elsewhere) falls below this")
    at_s: float | None = Field(None, ge=0.0, description="at this run time")
    after: AfterEventSection | None = Field(None, description="after an event of a parachute plus a delay")
    mode: str | None = Field(None, min_length=1, description="the mission manager's deploy command: when the "
                                                             "spacecraft's GNC switches into this mission mode")

    @model_validator(mode="after")
    def _exactly_one(self) -> TriggerSection:
        given = [name for name in type(self).model_fields if getattr(self, name) is not None]
        if len(given) != 1:
            raise PydanticCustomError(
                "parachute_trigger", "expected exactly one of mach_below, dynamic_pressure_below_pa, "
                "altitude_below_m, at_s, after, mode; got {given}", {"given": ", ".join(given) or "none"})
        return self

    def condition(self):
        from ..environment.parachute import Condition

        if self.mode is not None:
            return Condition("mode", 0.0, mode=self.mode)
        if self.after is not None:
            return Condition("after", self.after.delay_s, self.after.parachute, self.after.event)
        for field, kind in (("mach_below", "mach_below"), ("dynamic_pressure_below_pa", "dynamic_pressure_below"),
                            ("altitude_below_m", "altitude_below"), ("at_s", "at_s")):
            if getattr(self, field) is not None:
                return Condition(kind, float(getattr(self, field)))
        raise AssertionError("validated: one condition")


class ReleaseSection(Section):
    """When the parachute is cut away: exactly one of at_s, after."""

    at_s: float | None = Field(None, ge=0.0, description="at this run time")
    after: AfterEventSection | None = Field(None, description="after an event of a parachute plus a delay")

    @model_validator(mode="after")
    def _exactly_one(self) -> ReleaseSection:
        if (self.at_s is None) == (self.after is None):
            raise PydanticCustomError("parachute_release", "expected exactly one of at_s, after")
        return self

    def condition(self):
        from ..environment.parachute import Condition

        if self.after is not None:
            return Condition("after", self.after.delay_s, self.after.parachute, self.after.event)
        return Condition("at_s", float(self.at_s))


PositiveArea = Annotated[float, Field(gt=0.0)]
PositiveMoment = Annotated[float, Field(gt=0.0)]


class CanopySection(Section):
    """The canopy as a rigid body of its own, joined to the central body by a riser.

    The canopy frame C has its origin at the canopy's centre of mass, where its drag acts, and its z
    axis along the suspension lines towards the payload; the riser runs from ``riser_attachment_G_m``
    on the central body to the confluence point ``lines_length_m`` along z_C."""

    mass_kg: float = Field(gt=0.0, description="canopy, lines and riser mass")
    inertia_kg_m2: Annotated[list[PositiveMoment], Field(min_length=3, max_length=3)] | None = Field(
        None, description="principal moments [Ixx, Iyy, Izz] about its centre of mass in C (z_C the axis); "
                          "default: a thin hemispherical shell of diameter_m")
    diameter_m: float | None = Field(None, gt=0.0, description="nominal diameter, for the shell's inertia")
    lines_length_m: float = Field(0.0, ge=0.0, description="from the canopy's centre of mass to the "
                                                           "confluence point, along z_C")
    riser_attachment_G_m: Position_m = Field(
        [0.0, 0.0, 0.0], description="where the riser is fixed on the central body, in G (m)")
    riser_length_m: float = Field(gt=0.0, description="unstretched, attachment to confluence point")
    riser_stiffness_N_m: float = Field(gt=0.0, description="axial stiffness EA / L of the riser")
    riser_damping_N_s_m: float = Field(0.0, ge=0.0, description="axial damping")
    riser: Literal["tension_only", "rigid"] = Field(
        "tension_only", description="tension_only: pulls only when stretched; rigid: the same spring pushes "
                                    "too (a stiff bilateral link, not a constraint)")

    @model_validator(mode="after")
    def _inertia_or_shape(self) -> CanopySection:
        if self.inertia_kg_m2 is None and self.diameter_m is None:
            raise PydanticCustomError("canopy", "expected inertia_kg_m2 or diameter_m (for the inertia of a thin "
                                                "hemispherical shell)")
        if self.inertia_kg_m2 is not None:
            a, b, c = sorted(self.inertia_kg_m2)
            if a + b < c * (1.0 - 1e-9):
                raise PydanticCustomError("canopy", "inertia_kg_m2: principal moments {moments} break the "
                                          "triangle inequality", {"moments": ", ".join(f"{m:g}" for m in
                                                                                     self.inertia_kg_m2)})
        return self

    @property
    def inertia_C(self) -> list[float]:
        """Principal moments about the centre of mass in C (kg m^2): given, or those of a thin
        hemispherical shell of radius R = D/2 (2/3 m R^2 about its axis and about any axis through the
        sphere's centre; its centre of mass R/2 from there, so 2/3 - 1/4 = 5/12 m R^2 across)."""
        if self.inertia_kg_m2 is not None:
            return [float(i) for i in self.inertia_kg_m2]
        r = 0.5 * float(self.diameter_m)
        return [5.0 / 12.0 * self.mass_kg * r**2, 5.0 / 12.0 * self.mass_kg * r**2, 2.0 / 3.0 * self.mass_kg * r**2]

    def spec(self):
        """The model's ``CanopySpec`` (:mod:`ggncs_mb.bodies.canopy`)."""
        from ..bodies.canopy import CanopySpec

        return CanopySpec(self.mass_kg, tuple(self.inertia_C), self.lines_length_m,
                          tuple(float(x) for x in self.riser_attachment_G_m), self.riser_length_m,
                          self.riser_stiffness_N_m, self.riser_damping_N_s_m, self.riser)


class ParachuteSection(Section):
    """One parachute (drogue, main, ...) as a drag load at the central body's centre of mass."""

    name: str = Field(min_length=1)
    drag_area_m2: list[PositiveArea] = Field(
        min_length=1, description="CD S (m^2) fully inflated, or a list: one per reefing stage in the order they open")
    disreef_after_s: list[Annotated[float, Field(gt=0.0)]] = Field(
        default_factory=list, description="when each stage after the first opens, seconds after the trigger")
    inflation_time_s: float = Field(0.5, ge=0.0, description="filling time of each stage")
    inflation_law: Literal["linear", "n_power"] = Field(
        "linear", description="linear, or CDS_0 (t/t_f)^n (Knacke 1992)")
    inflation_exponent: float = Field(2.0, gt=0.0, description="n of the n_power law")
    trigger: TriggerSection = Field(description="when it deploys")
    release: ReleaseSection | None = Field(None, description="when it is cut away (default: never)")
    update_interval_s: float = Field(0.05, gt=0.0, description="the vehicle's parachutes update this often "
                                                              "(the smallest of theirs)")
    canopy: CanopySection | None = Field(None, description="the canopy as a body of its own on a riser "
                                                           "(default: the drag acts at the centre of mass)")

    @field_validator("drag_area_m2", mode="before")
    @classmethod
    def _one_area_is_one_stage(cls, value: object) -> object:
        return [value] if isinstance(value, int | float) and not isinstance(value, bool) else value

    @model_validator(mode="after")
    def _stages(self) -> ParachuteSection:
        areas = self.drag_areas
        if len(self.disreef_after_s) != len(areas) - 1:
            raise PydanticCustomError(
                "parachute_stages", "expected one disreef_after_s per stage after the first: {n} areas need {m} "
                "times, got {k}", {"n": len(areas), "m": len(areas) - 1, "k": len(self.disreef_after_s)})
        opens = [0.0, *self.disreef_after_s]
        if any(b <= a for a, b in pairwise(opens)):
            raise PydanticCustomError("parachute_stages", "expected disreef_after_s increasing")
        return self

    @property
    def drag_areas(self) -> list[float]:
        return list(self.drag_area_m2)

    def spec(self):
        """The model's ``ParachuteSpec``."""
        from ..environment.parachute import ParachuteSpec

        return ParachuteSpec(self.name, tuple(self.drag_areas), (0.0, *self.disreef_after_s), self.trigger.condition(),
                             self.inflation_time_s, self.inflation_law, self.inflation_exponent,
                             self.release.condition() if self.release is not None else None)


def parachute_problems(parachutes: list[ParachuteSection]) -> None:
    """Names unique, every ``after`` naming one of them, and no trigger waiting on itself in a loop
    (raises ``PydanticCustomError``)."""
    names = [p.name for p in parachutes]
    if len(set(names)) < len(names):
        raise PydanticCustomError("parachute", "parachute names must be unique; repeated: {names}",
                                  {"names": ", ".join(sorted({n for n in names if names.count(n) > 1}))})
    for k, p in enumerate(parachutes):
        for where, section in (("trigger", p.trigger), ("release", p.release)):
            after = getattr(section, "after", None)
            if after is not None and after.parachute not in names:
                raise PydanticCustomError(
                    "parachute", "parachutes.{k}.{where}.after.parachute: no parachute named '{name}' on this "
                    "vehicle (expected one of {names})",
                    {"k": k, "where": where, "name": after.parachute, "names": ", ".join(names)})
    waits = {p.name: p.trigger.after.parachute for p in parachutes if p.trigger.after is not None}
    for start in waits:
        seen, name = set(), start
        while name in waits:
            if name in seen:
                raise PydanticCustomError("parachute", "parachutes: the triggers of {names} wait on each other and "
                                          "never fire", {"names": ", ".join(sorted(seen))})
            seen.add(name)
            name = waits[name]


STATE_TRIGGERS = (("mach_below", "mach", ""), ("dynamic_pressure_below_pa", "dynamic_pressure", " Pa"),
                  ("altitude_below_m", "altitude", " m"))


def _parachutes_table(sc, k: int) -> str:
    """Where spacecraft k's parachutes are given: its vehicle's table, or its overrides when they
    replace the parachutes."""
    if "parachutes" in (sc.vehicle_overrides or {}):
        return f"spacecraft[{k}].vehicle_overrides"
    return f"vehicles.{sc.vehicle}" if sc.vehicle is not None else f"spacecraft[{k}]"


def mode_trigger_problems(scenario) -> list[str]:
    """Every parachute trigger on a mission mode against each spacecraft built from its vehicle: it
    needs a library GNC with that mode and an event switching into it (the initial mode is never
    switched into, so it would never fire)."""
    from .stop_schema import event_source_problem

    problems = []
    for k, sc in enumerate(scenario.spacecraft):
        try:
            vehicle = scenario.vehicle_of(sc)
        except Exception:  # an unknown vehicle or a bad override: reported by their own checks
            continue
        table = _parachutes_table(sc, k)
        for j, chute in enumerate(vehicle.parachutes):
            mode = chute.trigger.mode
            if mode is None:
                continue
            problem = event_source_problem(f"{table}.parachutes[{j}].trigger", "mode", None, mode, [], sc.name,
                                           sc.gnc)
            if problem is not None:
                problems.append(problem)
    return problems


def start_trigger_warnings(scenario) -> list[str]:
    """A note for each state trigger the start of a spacecraft already satisfies (it deploys at the
    first update, t = 0): 'field: why'. The start's Mach number, dynamic pressure and altitude are
    the flight parameters of the initial state at the epoch (the planet's rotation, the scenario's
    atmosphere)."""
    from ..environment.flight import flight_parameters, gas_of
    from ..environment.perturbations import EnvironmentContext
    from ..frames.quaternion import quat_to_matrix
    from .instantiate import make_atmosphere, make_epoch, make_planet, make_planet_rotation

    if scenario.environment.atmosphere.model == "none":
        return []
    notes = []
    atmosphere = planet = rotation = None
    for k, sc in enumerate(scenario.spacecraft):
        vehicle = scenario.vehicle_of(sc)
        triggers = [(j, p, field, attribute, unit) for j, p in enumerate(vehicle.parachutes)
                    for field, attribute, unit in STATE_TRIGGERS if getattr(p.trigger, field) is not None]
        if not triggers:
            continue
        if atmosphere is None:
            atmosphere, planet = make_atmosphere(scenario, scenario.base_dir), make_planet(scenario)
            epoch = make_epoch(scenario)
            rotation = make_planet_rotation(scenario, epoch)
        r_I, v_I, q_IB, _ = scenario.initial_state(sc, planet.gm)
        utc = (np.array([EnvironmentContext(0.0, epoch, planet, rotation, None).utc])
               if getattr(atmosphere, "time_dependent", False) else None)
        flight = flight_parameters(r_I, v_I, quat_to_matrix(q_IB), np.asarray(rotation.C_FI(0.0)).reshape(3, 3),
                                   rotation_rate=planet.rotation_rate, equatorial_radius=planet.equatorial_radius,
                                   flattening=planet.flattening, atmosphere=atmosphere, utc=utc,
                                   gas=gas_of(planet.name), corotating=scenario.environment.atmosphere.corotating)
        table = _parachutes_table(sc, k)
        for j, chute, field, attribute, unit in triggers:
            value = float(np.asarray(getattr(flight, attribute)).ravel()[0])
            if attribute == "altitude" and getattr(atmosphere, "areoid", None) is not None:
                value = float(atmosphere.areoid.height(value, float(np.ravel(flight.latitude)[0]),
                                                       float(np.ravel(flight.longitude)[0])))
            threshold = getattr(chute.trigger, field)
            if value < threshold:
                notes.append(f"{table}.parachutes[{j}].trigger.{field}: spacecraft {sc.name!r} starts at "
                             f"{attribute.replace('_', ' ')} {value:.6g}{unit}, already below {threshold:g}{unit}: "
                             f"'{chute.name}' deploys at the first update (t = 0)")
    return notes
