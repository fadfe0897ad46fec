"""Stop conditions of a run (``[[simulation.stop]]``, :mod:`ggncs_mb.scenario.stop_schema`): checked
at every output instant, the first that fires ends the run cleanly (status 'stopped') with a stop
record saying which, when and with what value.

Why at the output instants: the state is read there anyway, the results' last sample is then the
instant the stop was seen (the recorded channels show it), and between two instants nothing of
Python runs (:mod:`ggncs_mb.simulation`). The instant a condition is seen is therefore resolved to
the output step; a ground impact is located inside the last interval: the geodetic altitude h and
its rate dh/dt = n . v_F (n the ellipsoid normal, v_F the velocity relative to the rotating planet,
exact for geodetic height) at the two instants around the crossing define a cubic Hermite
polynomial whose root is the impact time (error of fourth order in the output step), and the
ground-relative velocity there is interpolated linearly between the two instants (error at most
|d^2v/dt^2| dt^2 / 8: 0.46 m/s for a fall from 500 km onto the Earth at a 20 s output step),
split into its vertical part (along the normal, up positive) and its horizontal magnitude.
altitude_below and mach_below report the instant they were seen and the value there; after_event
fires at the first output instant at least delay_s after the event (a docking link's event, or a
GNC switching into a mode).

Cost (Python at each output instant, only when the scenario has stops): one geodetic conversion and
planet rotation per checked spacecraft (tens of us); mach_below adds one
:func:`~ggncs_mb.environment.flight.flight_parameters` call of one sample (about 350 us, its
docstring's measurement).

Reference surface (``surface``): the ellipsoid (geodetic height), or about Mars by default the MOLA
areoid (:mod:`ggncs_mb.environment.areoid`: Mars has no sea level and this project no terrain map;
the areoid is the zero of Mars's elevations and of Mars-GRAM's heights, and lies between -0.9 and
+2.3 km of the IAU 2009 ellipsoid). The height above the areoid is h - N(lat, lon) and its rate
dh/dt - dN/dt, with dN/dt = (N(r_F + v_F tau) - N(r_F)) / tau, tau = 1 s, along the ground track
(the forward difference errs by |d^2N/dt^2| tau / 2 with d^2N/dt^2 ~ v^2 N'', N'' up to 3e-8 /m
on the grid: 0.2 mm/s at a 100 m/s ground speed, 0.4 m/s at 5 km/s; it shapes only the cubic
between the two instants, whose end values are exact); this adds
one geodetic conversion and two interpolations per checked spacecraft and output instant (about
0.1 ms), only when a stop is on the areoid.

Left out: a terrain height map (the terrain is the reference surface, or a constant height above
it), stopping between output instants (the solver is not stopped inside an interval), stops on
other channels.
"""

from __future__ import annotations

import math

import erfa
import numpy as np

from .environment.areoid import areoid_of
from .environment.flight import flight_parameters, gas_of, relative_velocity_I

TOLERANCE_S = 1e-9


def hermite_crossing(dt: float, h0: float, hd0: float, h1: float, hd1: float, level: float) -> float:
    """The fraction s in [0, 1] of an interval of length dt at which the cubic Hermite polynomial
    through (h0, hd0) at s = 0 and (h1, hd1) at s = 1 first reaches ``level`` (linear in h when the
    cubic has no root in the interval)."""
    a3 = 2.0 * h0 + dt * hd0 - 2.0 * h1 + dt * hd1
    a2 = -3.0 * h0 - 2.0 * dt * hd0 + 3.0 * h1 - dt * hd1
    roots = np.roots([a3, a2, dt * hd0, h0 - level]) if abs(a3) + abs(a2) > 0 else np.array([])
    real = sorted(r.real for r in np.atleast_1d(roots) if abs(r.imag) < 1e-9 and -1e-9 <= r.real <= 1.0 + 1e-9)
    if real:
        return float(min(max(real[0], 0.0), 1.0))
    return float(min(max((h0 - level) / (h0 - h1), 0.0), 1.0)) if h0 != h1 else 1.0


class StopMonitor:
    """The stop conditions of one run; :meth:`check` at each output instant returns the stop record
    of the first that fires, or None."""

    def __init__(self, built) -> None:
        self.built = built
        self.stops = list(built.scenario.simulation.stop)
        names = [sc.name for sc in built.spacecraft]
        self.checked = [[sc for sc in built.spacecraft if stop.spacecraft in (None, sc.name)] for stop in self.stops]
        self.previous: dict[str, tuple] = {}  # spacecraft: (t, h, dh/dt, v_ground_I, n_I, N, dN/dt) last instant
        self.names = names
        self.areoid = areoid_of(built.planet)
        # the default surface as stop_schema.stop_surface resolves it: the areoid about Mars
        self.surfaces = [(stop.surface or ("areoid" if self.areoid is not None else "ellipsoid"))
                         if stop.when in ("ground_impact", "altitude_below") else None for stop in self.stops]
        self.on_areoid = [surface == "areoid" for surface in self.surfaces]

    def __bool__(self) -> bool:
        return bool(self.stops)

    def _ground(self, t: float, state) -> tuple[float, float, np.ndarray, np.ndarray, float, float]:
        """(h, dh/dt, v_ground_I, n_I, N, dN/dt): geodetic height and its rate, the ground-relative
        velocity and the ellipsoid normal in I, the areoid's undulation and its rate (0 without one)."""
        planet = self.built.planet
        C_FI = np.asarray(self.built.rotation.C_FI(t), dtype=float).reshape(3, 3)
        r_F = C_FI @ state.r_I
        lon, lat, h = erfa.gc2gde(planet.equatorial_radius, planet.flattening, r_F)
        n_F = np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)])
        n_I = C_FI.T @ n_F
        v_ground_I = relative_velocity_I(state.r_I, state.v_I, C_FI, planet.rotation_rate, corotating=True)
        N = N_rate = 0.0
        if self.areoid is not None and any(self.on_areoid):
            tau = 1.0
            lon1, lat1, _ = erfa.gc2gde(planet.equatorial_radius, planet.flattening, r_F + tau * (C_FI @ v_ground_I))
            N = float(self.areoid.undulation(lat, lon))
            N_rate = (float(self.areoid.undulation(lat1, lon1)) - N) / tau
        return float(h), float(n_I @ v_ground_I), v_ground_I, n_I, N, N_rate

    def _mach(self, ctx, state) -> float:
        b, planet = self.built, self.built.planet
        utc = np.array([ctx.utc]) if getattr(b.probe.atmosphere, "time_dependent", False) else None
        flight = flight_parameters(state.r_I[None], state.v_I[None], state.C_IB[None],
                                   np.asarray(b.rotation.C_FI(ctx.t), dtype=float).reshape(1, 3, 3),
                                   rotation_rate=planet.rotation_rate, equatorial_radius=planet.equatorial_radius,
                                   flattening=planet.flattening, atmosphere=b.probe.atmosphere, utc=utc,
                                   gas=gas_of(planet.name), corotating=b.probe.corotating)
        return float(np.asarray(flight.mach).ravel()[0])

    def _event_time(self, stop) -> float | None:
        times = []
        if stop.event == "mode":
            sc = next(s for s in self.built.spacecraft if s.name == stop.spacecraft)
            mission = getattr(getattr(sc.avionics, "gnc", None), "mission", None)
            times = [t for t, _, to in (mission.log if mission is not None else []) if to == stop.mode]
        elif stop.event.startswith("parachute_"):
            for sc in self.built.spacecraft:
                if stop.spacecraft not in (None, sc.name):
                    continue
                times += [e["time_s"] for load in sc.held_loads for e in getattr(load.perturbation, "events", [])
                          if e["kind"] == stop.event and stop.parachute in (None, e["parachute"])]
        else:
            for built_link in self.built.links:
                times += [e["time_s"] for e in getattr(built_link.link, "events", [])
                          if e["kind"] == stop.event and stop.link in (None, e["link"])]
        return min(times) if times else None

    def check(self, t: float, states: dict, ctx) -> dict[str, object] | None:
        """The stop record of the first condition that fires at output instant t (``states``: each
        spacecraft's BodyState by name, ``ctx``: the instant's EnvironmentContext), or None."""
        ground = {}
        if any(stop.when in ("ground_impact", "altitude_below") for stop in self.stops):
            ground = {sc.name: self._ground(t, states[sc.name]) for sc in self.built.spacecraft}
        fired = None
        for k, stop in enumerate(self.stops):
            fired = self._fires(k, stop, t, states, ctx, ground)
            if fired is not None:
                break
        self.previous.update({name: (t, *values) for name, values in ground.items()})
        return fired

    def _fires(self, k: int, stop, t: float, states: dict, ctx, ground: dict) -> dict[str, object] | None:
        record = {"index": k, "condition": stop.when, "detected_at_s": float(t)}
        if stop.when == "after_event":
            t_event = self._event_time(stop)
            if t_event is None or t < t_event + stop.delay_s - TOLERANCE_S:
                return None
            return {**record, "spacecraft": stop.spacecraft, "event": stop.event, "link": stop.link,
                    "mode": stop.mode, "event_time_s": float(t_event), "time_s": float(t),
                    "value": float(t - t_event)}
        for sc in self.checked[k]:
            if stop.when == "mach_below":
                mach = self._mach(ctx, states[sc.name])
                if mach <= stop.value:
                    return {**record, "spacecraft": sc.name, "time_s": float(t), "value": mach}
                continue
            h, hdot, v_I, n_I, N, N_rate = ground[sc.name]
            if self.on_areoid[k]:
                h, hdot = h - N, hdot - N_rate
            if stop.when == "altitude_below":
                if h <= stop.value_m:
                    return {**record, "spacecraft": sc.name, "time_s": float(t), "value": h,
                            "surface": self.surfaces[k]}
                continue
            if h > stop.terrain_height_m:
                continue
            before = self.previous.get(sc.name)
            if before is None:
                s, t0, dt, v, n = 1.0, t, 0.0, v_I, n_I
            else:
                t0, h0, hd0, v0, n0, N0, N_rate0 = before
                if self.on_areoid[k]:
                    h0, hd0 = h0 - N0, hd0 - N_rate0
                dt = t - t0
                s = hermite_crossing(dt, h0, hd0, h, hdot, stop.terrain_height_m)
                v, n = v0 + s * (v_I - v0), n0 + s * (n_I - n0)
                n = n / np.linalg.norm(n)
            vertical = float(n @ v)
            return {**record, "spacecraft": sc.name, "time_s": float(t0 + s * dt), "value": stop.terrain_height_m,
                    "surface": self.surfaces[k],
                    "impact_velocity_I_m_s": [float(x) for x in v], "impact_speed_m_s": float(np.linalg.norm(v)),
                    "vertical_velocity_m_s": vertical,
                    "horizontal_speed_m_s": float(np.linalg.norm(v - vertical * n))}
        return None


def describe_stop(stop: dict[str, object]) -> str:
    """One line of a stop record, for the CLI."""
    who = f" of {stop['spacecraft']}" if stop.get("spacecraft") else ""
    when = stop["condition"]
    if when == "ground_impact":
        above = f" (above the {stop['surface']})" if stop.get("surface") == "areoid" else ""
        return (f"ground impact{who}{above} at t = {stop['time_s']:.6g} s (seen at {stop['detected_at_s']:.6g} s): "
                f"{stop['impact_speed_m_s']:.4g} m/s relative to the ground, vertical "
                f"{stop['vertical_velocity_m_s']:.4g} m/s, horizontal {stop['horizontal_speed_m_s']:.4g} m/s")
    if when == "altitude_below":
        above = " above the areoid" if stop.get("surface") == "areoid" else ""
        return f"altitude{who} {stop['value']:.6g} m{above} at t = {stop['time_s']:.6g} s"
    if when == "mach_below":
        return f"Mach{who} {stop['value']:.4g} at t = {stop['time_s']:.6g} s"
    event = f"mode {stop['mode']!r}" if stop.get("event") == "mode" else f"{stop['event']}"
    return (f"{stop['value']:.6g} s after the {event} event (at {stop['event_time_s']:.6g} s), "
            f"t = {stop['time_s']:.6g} s")
