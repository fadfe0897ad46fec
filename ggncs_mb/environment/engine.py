"""Constant-thrust engines that burn until empty, as a held load on a vehicle's central body (the
``Perturbation`` protocol of ``perturbations.py``; no exudyn). Forces the GNC does not command.

Each engine gives a thrust F (N) along a fixed unit direction d_B at a point r_B of the central body
(from its centre of mass, B), so its force is F d_B and its moment about the centre of mass
r_B x (F d_B); several engines of a vehicle are one held load (``force_engines_I``,
``torque_engines_B``). Its mass flow is mdot = F / (g0 Isp) with the standard gravity g0 =
9.80665 m/s^2 (the conventional value defining the specific impulse in seconds: CGPM 1901, the value
``STANDARD_GRAVITY`` of ``flight.py``; Sutton & Biblarz, "Rocket Propulsion Elements", 9th ed., eq.
2-5), so it burns for m_p / mdot. The propellant is the engine's own: a tank beside the thrusters'
(a main engine or a solid motor is not fed from the attitude thrusters' tank), taken off the central
body's mass through the same path as the thrusters' (``builds/node.py`` ``PropellantTank``,
``set_propellant``) at each update: the mass is piecewise constant over ``update_interval``, the
propellant exact at the update instants (the error of the delta-v is then first order in the
interval, relative (mdot dt) / (2 m); ``tests/test_engine.py`` shows it halve with the interval).

Ignition: ``at_s`` (a run time), or ``after`` an event plus ``delay_s``: a parachute's
(``parachute_trigger``, ...), another engine's (``engine_ignition``, ``engine_burnout``), a docking
link's (``capture``, ...) or the GNC's switching into a ``mode``, the shape of the stops'
``after_event``. A time known before the run (``at_s``, or a chain of ``after`` on engines with such
times) is an update instant, so the thrust starts and ends there exactly. An ignition waiting on an
event known only when it happens (a parachute's state trigger, a mode switch, a capture) starts at the
first update at or after the event plus the delay (within one interval; its ``engine_ignition`` event
has that time and ``requested_s`` the event's); its burnout then falls inside an interval, over which
the engine gives the thrust averaged over the interval (F times the burning fraction), so that the
impulse and the propellant are exact and the propellant is zero at the burnout's exact time, the
time of its ``engine_burnout`` event. Within one instant the held loads update before the avionics,
so a GNC mode switch is seen at the engine's next update. Events: dicts ``time_s``, ``kind``,
``engine`` in ``Results.events``.

Left out: throttling and thrust profiles (the thrust is constant), start-up and shut-down transients,
thrust misalignment and its noise, a nozzle gimbal or thrust vector control, the plume (its
impingement and its drag), the nozzle's back-pressure loss (the thrust and Isp are those of the
altitude the user gives), the propellant's slosh and the centre-of-mass shift of its tank (the tank
is a uniform sphere at the centre of mass), and engines on a kinematic tree (refused: the tree's mass
update is not supported). Cost: about 11 us of Python per update (measured on 2026-12-22, the
machine shared), no atmosphere call.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .flight import STANDARD_GRAVITY

FloatArray = NDArray[np.float64]

EVENT_KINDS = ("engine_ignition", "engine_burnout")
STATE_CODES = {"waiting": 0.0, "burning": 1.0, "burnt_out": 2.0}
TOLERANCE_S = 1e-9


@dataclass(frozen=True)
class Ignition:
    """When an engine ignites: ``at_s`` (a run time) or ``event`` (a kind of ``Results.events`` or
    'mode') with its qualifier (``engine``, ``parachute``, ``link`` or ``mode``: which one; None any)
    plus ``delay_s``."""

    at_s: float | None = None
    event: str | None = None
    qualifier: dict[str, str] = field(default_factory=dict)
    delay_s: float = 0.0


@dataclass(frozen=True)
class EngineSpec:
    """One engine: ``thrust_N`` along ``direction_B`` (unit) at ``point_B_m`` (from the central body's
    centre of mass, B), ``isp_s``, ``propellant_kg``, ``ignition``, ``tank_radius_m`` (its propellant
    a uniform sphere at the centre of mass)."""

    name: str
    thrust_N: float
    isp_s: float
    direction_B: tuple[float, float, float]
    point_B_m: tuple[float, float, float]
    propellant_kg: float
    ignition: Ignition
    tank_radius_m: float = 0.0

    @property
    def mass_flow_kg_s(self) -> float:
        """mdot = F / (g0 Isp)."""
        return self.thrust_N / (STANDARD_GRAVITY * self.isp_s)

    @property
    def burn_time_s(self) -> float:
        return self.propellant_kg / self.mass_flow_kg_s

    @property
    def force_B(self) -> FloatArray:
        d = np.asarray(self.direction_B, dtype=float)
        return self.thrust_N * d / np.linalg.norm(d)

    @property
    def torque_B(self) -> FloatArray:
        return np.cross(np.asarray(self.point_B_m, dtype=float), self.force_B)


@dataclass
class _Status:
    ignition_s: float | None = None
    requested_s: float | None = None
    burnout_recorded: bool = False
    propellant_kg: float = 0.0
    thrust_N: float = 0.0
    state: str = "waiting"


EventTime = Callable[[str, dict[str, str]], float | None]


@dataclass
class EngineLoad:
    """A vehicle's engines as one held load on its central body; ``events`` collects their events.

    ``event_time(kind, qualifier)``: the first time (s) of an event of another block of the same
    spacecraft (its parachutes, its GNC's modes, the docking links), or None while it has not
    happened; the run sets it (:mod:`ggncs_mb.simulation`)."""

    engines: list[EngineSpec]
    update_interval: float = 0.1
    name: str = "engines"
    events: list[dict[str, object]] = field(default_factory=list)
    event_time: EventTime | None = None

    def __post_init__(self) -> None:
        self._status = {e.name: _Status(propellant_kg=e.propellant_kg) for e in self.engines}
        self._times: FloatArray | None = None
        self._loads_B = {e.name: (e.force_B, e.torque_B) for e in self.engines}  # once: np.cross costs 30 us

    # --- the schedule --------------------------------------------------------------------------------
    def known_ignition_s(self, engine: EngineSpec, depth: int = 0) -> float | None:
        """The ignition time if it is known before the run (``at_s``, or after another engine's event
        whose time is), else None."""
        ignition = engine.ignition
        if ignition.at_s is not None:
            return ignition.at_s
        if ignition.event not in EVENT_KINDS or "engine" not in ignition.qualifier or depth > len(self.engines):
            return None
        other = next(e for e in self.engines if e.name == ignition.qualifier["engine"])
        start = self.known_ignition_s(other, depth + 1)
        if start is None:
            return None
        return start + ignition.delay_s + (other.burn_time_s if ignition.event == "engine_burnout" else 0.0)

    def update_times(self, duration: float) -> FloatArray:
        """Every ``update_interval``, and the ignitions and burnouts known before the run."""
        n = int(np.floor(duration / self.update_interval + 1e-9))
        times = list(np.arange(n + 1) * self.update_interval)
        for engine in self.engines:
            start = self.known_ignition_s(engine)
            if start is not None:
                times += [start, start + engine.burn_time_s]
        times = np.unique(np.round(np.array([t for t in times if t <= duration + TOLERANCE_S]), 9))
        self._times = times
        return times

    def _next_update(self, t: float) -> float:
        if self._times is not None:
            later = self._times[self._times > t + TOLERANCE_S]
            if len(later):
                return float(later[0])
        return t + self.update_interval

    # --- events --------------------------------------------------------------------------------------
    def own_event_time(self, kind: str, qualifier: dict[str, str]) -> float | None:
        """The first time of an engine event of this vehicle (``qualifier['engine']``: that engine)."""
        times = [e["time_s"] for e in self.events
                 if e["kind"] == kind and qualifier.get("engine") in (None, e["engine"])]
        return min(times) if times else None

    def _requested(self, engine: EngineSpec) -> float | None:
        ignition = engine.ignition
        if ignition.at_s is not None:
            return ignition.at_s
        if ignition.event in EVENT_KINDS:
            t_event = self.own_event_time(ignition.event, ignition.qualifier)
        else:
            t_event = self.event_time(ignition.event, ignition.qualifier) if self.event_time is not None else None
        return None if t_event is None else t_event + ignition.delay_s

    def _event(self, time_s: float, kind: str, engine: EngineSpec, **extra: float) -> None:
        self.events.append({"time_s": float(time_s), "kind": kind, "engine": engine.name, **extra})
        self.events.sort(key=lambda e: e["time_s"])

    def _advance(self, t: float) -> None:
        """Record the burnouts up to t, then the ignitions due at t (chains settle in one pass each)."""
        for _ in range(len(self.engines) + 1):
            changed = False
            for engine in self.engines:
                status = self._status[engine.name]
                if status.ignition_s is None:
                    requested = self._requested(engine)
                    if requested is not None and requested <= t + TOLERANCE_S:
                        status.ignition_s, status.requested_s = max(t, requested), requested
                        extra = {} if abs(t - requested) <= TOLERANCE_S else {"requested_s": float(requested)}
                        self._event(status.ignition_s, "engine_ignition", engine, **extra)
                        changed = True
                if status.ignition_s is not None and not status.burnout_recorded:
                    burnout = status.ignition_s + engine.burn_time_s
                    if burnout <= t + TOLERANCE_S:
                        status.burnout_recorded = True
                        self._event(burnout, "engine_burnout", engine)
                        changed = True
            if not changed:
                break

    # --- the load ------------------------------------------------------------------------------------
    def evaluate(self, ctx, body) -> tuple[FloatArray, FloatArray]:
        """(force_I in N at the centre of mass, torque_B in N m about it) held from ctx.t to the next
        update; the propellant left at ctx.t (``propellant_kg``)."""
        t = float(ctx.t)
        self._advance(t)
        t_next = self._next_update(t)
        force_B, torque_B = np.zeros(3), np.zeros(3)
        for engine in self.engines:
            status = self._status[engine.name]
            if status.ignition_s is None:
                status.thrust_N, status.state = 0.0, "waiting"
                continue
            burnout = status.ignition_s + engine.burn_time_s
            burnt = min(max(t - status.ignition_s, 0.0), engine.burn_time_s)
            status.propellant_kg = max(0.0, engine.propellant_kg - engine.mass_flow_kg_s * burnt)
            if t >= burnout - TOLERANCE_S:
                status.propellant_kg, status.thrust_N, status.state = 0.0, 0.0, "burnt_out"
                continue
            fraction = min(1.0, (burnout - t) / (t_next - t)) if t_next > t else 1.0
            status.thrust_N, status.state = engine.thrust_N * fraction, "burning"
            engine_force_B, engine_torque_B = self._loads_B[engine.name]
            force_B = force_B + fraction * engine_force_B
            torque_B = torque_B + fraction * engine_torque_B
        return body.C_IB @ force_B, torque_B

    def propellant_kg(self) -> list[float]:
        """Each engine's propellant left at the last update (kg), in the order of ``engines``."""
        return [self._status[e.name].propellant_kg for e in self.engines]

    def channel_specs(self) -> list[tuple[str, int, str, str, str]]:
        """(name, size, unit, frame, description) of each engine's channels."""
        out = []
        for engine in self.engines:
            out += [(f"engine_{engine.name}_thrust_N", 1, "N", "",
                     "thrust held since the last update (averaged over the interval of the burnout)"),
                    (f"engine_{engine.name}_propellant_kg", 1, "kg", "", "propellant left at the last update"),
                    (f"engine_{engine.name}_state", 1, "", "", "0 waiting, 1 burning, 2 burnt out")]
        return out

    def sample(self) -> dict[str, FloatArray]:
        out = {}
        for engine in self.engines:
            status = self._status[engine.name]
            out[f"engine_{engine.name}_thrust_N"] = np.array([status.thrust_N])
            out[f"engine_{engine.name}_propellant_kg"] = np.array([status.propellant_kg])
            out[f"engine_{engine.name}_state"] = np.array([STATE_CODES[status.state]])
        return out
