"""``[[simulation.stop]]``: conditions that end a run before ``duration_s`` (checked by
:mod:`ggncs_mb.stops` at every output instant; the first that fires ends the run cleanly).

    when = "ground_impact"    altitude at or below terrain_height_m (default 0: the reference
                              surface itself; a constant height above it, no height map)
    when = "altitude_below"   altitude at or below value_m

``surface`` (ground_impact and altitude_below): the reference surface the altitudes are heights
above, 'ellipsoid' (the central body's reference ellipsoid: geodetic height) or 'areoid' (Mars
only: the MOLA areoid, :mod:`ggncs_mb.environment.areoid`, the zero of MOLA's and Mars-GRAM's
heights); by default the areoid about Mars (there is no terrain map: the areoid is the surface
Mars's elevations are quoted from), the ellipsoid elsewhere.
    when = "mach_below"       Mach number at or below value (needs an atmosphere)
    when = "after_event"      delay_s after an event: a docking link's 'capture', 'failed_capture',
                              'latch' or 'separation' (``link``: that link only, default any), or
                              'mode' (``mode``: the GNC of ``spacecraft`` switching into that mode),
                              or a parachute's 'parachute_trigger', 'parachute_inflated',
                              'parachute_disreef' or 'parachute_release' (``parachute``: that one only)

``spacecraft`` names whose state is checked; it may be left out when the scenario has one
spacecraft (ground_impact, altitude_below and mach_below with several spacecraft and no name check
each of them). The rules that refuse a condition that can never fire are in
:func:`stop_problems`.
"""

from __future__ import annotations

import math
from typing import Literal

import erfa
import numpy as np
from pydantic import Field, model_validator
from pydantic_core import PydanticCustomError

from ..environment.areoid import areoid_of
from .schema_base import Section

LINK_EVENTS = ("capture", "failed_capture", "latch", "separation")
PARACHUTE_EVENTS = ("parachute_trigger", "parachute_inflated", "parachute_disreef", "parachute_release")


class StopSection(Section):
    when: Literal["ground_impact", "altitude_below", "mach_below", "after_event"]
    spacecraft: str | None = Field(None, description="whose state is checked (default: each spacecraft)")
    value_m: float | None = Field(None, description="altitude_below: the altitude above the surface (m)")
    value: float | None = Field(None, gt=0.0, description="mach_below: the Mach number")
    terrain_height_m: float = Field(0.0, description="ground_impact: the terrain above the surface (m)")
    surface: Literal["ellipsoid", "areoid"] | None = Field(
        None, description="ground_impact, altitude_below: the reference surface of the altitude, 'ellipsoid' "
        "(geodetic) or 'areoid' (Mars only); default the areoid about Mars, the ellipsoid elsewhere")
    event: Literal[(*LINK_EVENTS, *PARACHUTE_EVENTS, "mode")] | None = Field(  # type: ignore[valid-type]
        None, description="after_event: the event")
    link: str | None = Field(None, description="after_event on a link event: the link (default: any)")
    parachute: str | None = Field(None, description="after_event on a parachute event: the parachute (default: any)")
    mode: str | None = Field(None, description="after_event = 'mode': the GNC mode switched into")
    delay_s: float = Field(0.0, ge=0.0, description="after_event: from the event to the stop")

    @model_validator(mode="after")
    def _fields_of_its_kind(self) -> StopSection:
        needs = {"altitude_below": "value_m", "mach_below": "value", "after_event": "event"}
        if self.when in needs and getattr(self, needs[self.when]) is None:
            raise PydanticCustomError("stop", "when = '{when}' needs {field}",
                                      {"when": self.when, "field": needs[self.when]})
        for name, kinds in (("value_m", ("altitude_below",)), ("value", ("mach_below",)),
                            ("event", ("after_event",)), ("link", ("after_event",)), ("mode", ("after_event",)),
                            ("parachute", ("after_event",)), ("surface", ("ground_impact", "altitude_below"))):
            if getattr(self, name) is not None and self.when not in kinds:
                raise PydanticCustomError("stop", "{field} goes with when = '{kinds}' only, not '{when}'",
                                          {"field": name, "kinds": "', '".join(kinds), "when": self.when})
        if self.event == "mode" and (self.mode is None or self.spacecraft is None):
            raise PydanticCustomError("stop", "event = 'mode' needs mode and spacecraft (whose GNC switches)")
        if self.event in LINK_EVENTS and self.mode is not None:
            raise PydanticCustomError("stop", "mode goes with event = 'mode' only")
        if self.event == "mode" and self.link is not None:
            raise PydanticCustomError("stop", "link goes with a link event, not event = 'mode'")
        if self.parachute is not None and self.event not in PARACHUTE_EVENTS:
            raise PydanticCustomError("stop", "parachute goes with a parachute event ({kinds}) only",
                                      {"kinds": ", ".join(PARACHUTE_EVENTS)})
        return self


def start_altitude_m(r_I: np.ndarray, equatorial_radius: float, flattening: float,
                     C_FI: np.ndarray | None = None, areoid=None) -> float:
    """Altitude (m) of r_I at the start: geodetic, in the planet-fixed frame of C_FI (default: the
    inertial z axis taken as the pole, which on the Earth differs from the true pole by the precession
    since J2000, a few hundred metres of height at most; about Mars, whose pole is 37 deg from the
    ICRF's, C_FI is needed), above the areoid when ``areoid`` is given."""
    r_F = np.asarray(r_I, dtype=float) if C_FI is None else np.asarray(C_FI, dtype=float) @ np.asarray(r_I, float)
    lon, lat, height = erfa.gc2gde(equatorial_radius, flattening, r_F)
    if areoid is not None:
        height = height - areoid.undulation(lat, lon)
    return float(height)


def _start_C_FI(scenario) -> np.ndarray | None:
    """The central body's C_FI at the epoch, or None where the scenario's epoch or body cannot give it
    (reported by their own checks)."""
    from .instantiate import make_planet_rotation

    try:
        return np.asarray(make_planet_rotation(scenario).C_FI(0.0), dtype=float).reshape(3, 3)
    except Exception:
        return None


def stop_surface(stop: StopSection, planet) -> str:
    """The reference surface of a ground_impact or altitude_below stop: its ``surface``, or by default
    the areoid about the library's Mars and the ellipsoid elsewhere."""
    if stop.surface is not None:
        return stop.surface
    return "areoid" if areoid_of(planet) is not None else "ellipsoid"


def stop_problems(scenario) -> list[str]:
    """Stop conditions that name what does not exist or can never fire, as 'field: why' lines.

    Rules: the spacecraft exists (and is given when the condition is a GNC mode's); mach_below needs
    an atmosphere; a link event needs a docking link (the named one); a 'mode' stop needs a library
    GNC on the spacecraft with that mode, and an event switching into it (the initial mode is never
    switched into); altitude_below's value_m must lie above the terrain of every ground_impact of
    the same spacecraft (the impact would end the run first) and below the start altitude (it would
    end the run at t = 0); a ground_impact's terrain must lie below the start."""
    problems: list[str] = []
    by_name = {sc.name: sc for sc in scenario.spacecraft}
    planet = scenario.central_body.planet()
    stops = scenario.simulation.stop
    link_names = [link.link_name for link in scenario.links]
    for k, stop in enumerate(stops):
        where = f"simulation.stop[{k}]"
        if stop.spacecraft is not None and stop.spacecraft not in by_name:
            problems.append(f"{where}.spacecraft: no spacecraft {stop.spacecraft!r} (spacecraft: "
                            f"{', '.join(by_name)})")
            continue
        checked = [by_name[stop.spacecraft]] if stop.spacecraft is not None else list(by_name.values())
        if stop.when == "mach_below" and scenario.environment.atmosphere.model == "none":
            problems.append(f"{where}.value: mach_below needs an atmosphere (environment.atmosphere.model is "
                            "'none'), so it can never fire")
        if stop.when == "after_event" and stop.event in ("capture", "failed_capture", "latch", "separation"):
            if not link_names:
                problems.append(f"{where}.event: a link event ({stop.event!r}) needs a [[links]] docking link; "
                                "the scenario has none")
            elif stop.link is not None and stop.link not in link_names:
                problems.append(f"{where}.link: no docking link {stop.link!r} (links: {', '.join(link_names)})")
        if stop.when == "after_event" and stop.event in PARACHUTE_EVENTS:
            names = {p.name for sc in checked for p in scenario.vehicle_of(sc).parachutes}
            if not names:
                problems.append(f"{where}.event: a parachute event ({stop.event!r}) needs a parachute on "
                                f"{'the spacecraft' if stop.spacecraft else 'a spacecraft'}; there is none")
            elif stop.parachute is not None and stop.parachute not in names:
                problems.append(f"{where}.parachute: no parachute {stop.parachute!r} (parachutes: "
                                f"{', '.join(sorted(names))})")
        if stop.when == "after_event" and stop.event == "mode":
            gnc = by_name[stop.spacecraft].gnc
            if gnc is None or gnc.custom_class is not None:
                problems.append(f"{where}.mode: spacecraft {stop.spacecraft!r} has no library GNC whose modes "
                                "switch")
            elif stop.mode not in [m.name for m in gnc.modes]:
                problems.append(f"{where}.mode: {stop.mode!r} is not one of the GNC modes of {stop.spacecraft!r} "
                                f"({', '.join(m.name for m in gnc.modes)})")
            elif not any(e.to_mode == stop.mode for e in gnc.events):
                problems.append(f"{where}.mode: no event of {stop.spacecraft!r} switches to {stop.mode!r}, so it "
                                "can never fire")
        if stop.surface == "areoid" and scenario.central_body.name != "mars":
            problems.append(f"{where}.surface: 'areoid' is the Mars (MOLA) areoid; the central body is "
                            f"{planet.name!r}, use 'ellipsoid'")
            continue
        if stop.when in ("ground_impact", "altitude_below"):
            level = stop.terrain_height_m if stop.when == "ground_impact" else stop.value_m
            field = "terrain_height_m" if stop.when == "ground_impact" else "value_m"
            for sc in checked:
                try:
                    r_I, _ = scenario.initial_orbit(sc)
                except Exception:  # a bad orbit is reported by its own check
                    continue
                h0 = start_altitude_m(r_I, planet.equatorial_radius, planet.flattening, _start_C_FI(scenario),
                                      areoid_of(planet) if stop_surface(stop, planet) == "areoid" else None)
                if math.isfinite(h0) and level >= h0:
                    problems.append(f"{where}.{field}: {level:g} m is not below the start altitude of {sc.name!r} "
                                    f"({h0:.6g} m), so the run would stop at once")
            if stop.when == "altitude_below":
                for j, other in enumerate(stops):
                    same = other.spacecraft is None or stop.spacecraft is None or other.spacecraft == stop.spacecraft
                    same = same and stop_surface(other, planet) == stop_surface(stop, planet)
                    if other.when == "ground_impact" and same and stop.value_m <= other.terrain_height_m:
                        problems.append(f"{where}.value_m: {stop.value_m:g} m is not above the terrain of "
                                        f"simulation.stop[{j}] ({other.terrain_height_m:g} m): the ground impact "
                                        "ends the run first, so it can never fire")
    return problems
