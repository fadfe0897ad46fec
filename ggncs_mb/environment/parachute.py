"""Parachutes as drag loads on a vehicle's central body (a held environment load, the ``Perturbation``
protocol of ``perturbations.py``; no exudyn).

Each parachute has reefing stages: drag areas CDS_k (m^2, CD times the reference area) reached in
turn, stage 0 at the trigger and stage k at ``open_after_s[k]`` after it (the disreef times). From the
area before a stage, CDS_prev (0 for stage 0), to its own, the area grows over ``inflation_time_s``
t_f by an inflation law, with s = (t - t_k) / t_f in [0, 1]:
- ``linear``: CDS = CDS_prev + (CDS_k - CDS_prev) s;
- ``n_power``: CDS = CDS_prev + (CDS_k - CDS_prev) s^n, the filling-time law CDS(t) = CDS_0 (t/t_f)^n
  of Knacke, "Parachute Recovery Systems Design Manual", NWC TP 6575 (1992), section 5 (n = 1 for a
  solid canopy at infinite mass, n = 2 to 6 otherwise), applied to each disreef step.
The drag force is F_I = -q CDS v_rel / |v_rel| with q = rho |v_rel|^2 / 2 and v_rel the velocity relative
to the (co-rotating) atmosphere, at the body's centre of mass.

Triggers (each parachute has one): ``mach_below``, ``dynamic_pressure_below`` (Pa), ``altitude_below``
(m, above the surface the atmosphere's heights are given from: the MOLA areoid on Mars, the
ellipsoid elsewhere), ``at_s`` (run time), ``after`` another parachute's event (``trigger``, ``inflated``,
``disreef``, ``release``) plus ``delay_s``, or ``mode``: the mission manager's deploy command, the GNC
of the spacecraft switching into that mission mode (``mission``, the GNC's mission manager, is set
when the run is built; its ``log`` of (t, from, to) switches is read). A release (optional) is ``at_s``
or after an event plus a delay, the parachute's own included.

State triggers are levels, not crossings: mach_below, dynamic_pressure_below and altitude_below fire
at the first update at which their condition holds, t = 0 included, so a run that starts below the
threshold deploys at its first update (``ggncs check`` warns of it:
:func:`ggncs_mb.scenario.parachute_schema.start_trigger_warnings`). They are tested on the true state
at the load's update instants, so one fires within one ``update_interval`` after its crossing (its
event time is that update instant). The timed triggers and releases, the mode trigger (its event
time is the switch instant, the GNC's cycle: the GNC's ``delay_s`` and a pyrotechnic chain's latency
are not added), the end of an inflation and the disreefs happen at their exact times (the events say
so); their areas are applied from the next update on (the loads update before the avionics at an
instant, so a mode switch is seen at the parachute's next update). Events: dicts ``time_s``, ``kind``
(``parachute_trigger``, ``parachute_inflated``, ``parachute_disreef``, ``parachute_release``),
``parachute`` and ``stage``, in ``Results.events``.

A parachute with a canopy body (``canopies``, by name: :class:`CanopyBody`, made by
``ggncs_mb/bodies/canopy.py`` from ``[vehicles.X.parachutes.canopy]``) keeps its trigger, inflation and
events here, but its drag acts on the canopy, set before every solver step (:meth:`step_drag`, called
by exudyn's pre-step function) with the drag area of its law at the step's start, the density at the
canopy's altitude and the canopy's own velocity relative to the air; its ``force_I`` and
``drag_area_m2`` channels are then the canopy's, not part of the load on the central body. The
canopy body follows the payload while stowed, is placed on its riser at the first update at or
after the trigger and is let go at the release.

Left out (without a canopy body): the canopy's moment on the payload (the force acts at the centre of
mass: no riser geometry, no moment), its mass and added mass; in both: the snatch load and the
inflation's force overshoot beyond the law, a drag coefficient that changes with Mach or porosity,
winds other than co-rotation, and a release on a mission mode (the deploy command is a trigger
only). A canopy body's own left-outs: ``ggncs_mb/bodies/canopy.py``.

Why here and not in ``avionics/``: the parachute is a load of the air on the true state, evaluated and
held like the other environment loads (the same update instants, the same accelerometer sum); the
avionics' event machinery acts on estimated quantities and the GNC's modes, which the deploy command
reaches through a trigger kind of its own (``mode``). The hold is a Python callback at each update, about
44 us per evaluation (measured: a geodetic conversion and an atmosphere state). It matters during an
inflation: 1000 kg at 150 m/s at 5 km under a 300 m^2 main (n = 2, t_f = 2 s) reaches 17.1 m/s at the
end of the inflation with a 0.05 s interval and 17.3 m/s with 0.025 s (2.2 % and 0.9 % below a
0.00625 s run), its peak force 3.4 % and 1.4 % above: first order in the interval; take a tenth of
t_f or less for the opening.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from .atmosphere import Atmosphere
from .flight import relative_velocity_I

FloatArray = NDArray[np.float64]

EVENT_KINDS = ("trigger", "inflated", "disreef", "release")
STATE_CODES = {"stowed": 0.0, "inflating": 1.0, "inflated": 2.0, "released": 3.0}


@dataclass(frozen=True)
class Condition:
    """When something happens: ``kind`` one of mach_below, dynamic_pressure_below, altitude_below
    (``value`` the threshold, SI), at_s (``value`` the run time), after (``parachute``'s ``event`` plus
    ``value`` seconds), mode (the GNC switching into mission mode ``mode``; ``value`` 0)."""

    kind: str
    value: float
    parachute: str | None = None
    event: str | None = None
    mode: str | None = None


@dataclass(frozen=True)
class ParachuteSpec:
    """One parachute: ``drag_areas_m2`` per reefing stage, stage k opening ``open_after_s[k]`` after
    the trigger (``open_after_s[0]`` is 0)."""

    name: str
    drag_areas_m2: tuple[float, ...]
    open_after_s: tuple[float, ...]
    trigger: Condition
    inflation_time_s: float
    law: str = "linear"
    exponent: float = 2.0
    release: Condition | None = None

    def drag_area(self, t_since_trigger: float) -> tuple[float, int]:
        """(CDS in m^2, the stage) ``t_since_trigger`` seconds after the trigger (not released)."""
        if t_since_trigger < 0.0:
            return 0.0, -1
        stage = max(k for k, t0 in enumerate(self.open_after_s) if t0 <= t_since_trigger + 1e-12)
        previous = self.drag_areas_m2[stage - 1] if stage > 0 else 0.0
        s = min(1.0, (t_since_trigger - self.open_after_s[stage]) / self.inflation_time_s) \
            if self.inflation_time_s > 0.0 else 1.0
        shape = s if self.law == "linear" else s**self.exponent
        return previous + (self.drag_areas_m2[stage] - previous) * shape, stage


@dataclass
class _Status:
    trigger_time: float | None = None
    release_time: float | None = None
    events: dict[tuple[str, int], float] = field(default_factory=dict)  # (kind, stage) -> time
    drag_area: float = 0.0
    state: str = "stowed"
    stage: int = -1
    force_I: FloatArray = field(default_factory=lambda: np.zeros(3))


class CanopyBody(Protocol):
    """A canopy as a body of its own (``ggncs_mb/bodies/canopy.py``), as the parachute load drives it."""

    deployed: bool
    released: bool

    def state_I(self) -> tuple[FloatArray, FloatArray]:
        """(r_I, v_I) of the canopy's centre of mass now (m, m/s)."""

    def stow(self, payload: Any) -> None:
        """Put the stowed canopy back with the payload (``payload``: its BodyState)."""

    def deploy(self, payload: Any, v_rel_I: FloatArray) -> None:
        """Place the canopy on its riser behind the payload, along -v_rel_I, and connect the riser."""

    def set_force(self, force_I: FloatArray, r_I: FloatArray | None = None) -> None:
        """The drag on the canopy (N, in I, at its centre of mass) from now on (``r_I``: its position now)."""

    def release(self) -> None:
        """Cut the riser: the canopy flies on alone, without drag."""

    def channel_specs(self) -> list[tuple[str, int, str, str, str]]: ...

    def sample(self) -> dict[str, FloatArray]: ...


@dataclass
class ParachuteLoad:
    """A vehicle's parachutes as one held load on its central body; ``events`` collects their events."""

    atmosphere: Atmosphere
    parachutes: list[ParachuteSpec]
    corotating: bool = True
    update_interval: float = 0.05
    name: str = "parachutes"
    events: list[dict[str, object]] = field(default_factory=list)
    # the spacecraft's mission manager (anything with a ``log`` of (t, from_mode, to_mode)), for the
    # mode triggers; None: no GNC, and a mode trigger never fires (``ggncs check`` refuses it)
    mission: Any = None
    canopies: dict[str, CanopyBody] = field(default_factory=dict)  # parachute name -> its canopy body

    def __post_init__(self) -> None:
        self._status = {p.name: _Status() for p in self.parachutes}
        self._specs = {p.name: p for p in self.parachutes}
        self._ctx = None  # the last update's EnvironmentContext (step_drag takes its frames and UTC)

    def _event_time(self, parachute: str, event: str) -> float | None:
        """The first time of ``parachute``'s ``event`` if it is known (the end of an inflation and the
        disreefs follow from the trigger time)."""
        spec = self._specs[parachute]
        status = self._status[parachute]
        if event == "release":
            return status.release_time
        if status.trigger_time is None:
            return None
        if event == "trigger":
            return status.trigger_time
        if event == "disreef":
            return status.trigger_time + spec.open_after_s[1] if len(spec.open_after_s) > 1 else None
        return status.trigger_time + spec.open_after_s[-1] + spec.inflation_time_s  # fully inflated

    def _fires(self, condition: Condition, t: float, flight: dict[str, float]) -> float | None:
        """The time ``condition`` holds from if it holds at t, else None."""
        if condition.kind == "at_s":
            return condition.value if t >= condition.value - 1e-9 else None
        if condition.kind == "mode":
            log = self.mission.log if self.mission is not None else []
            t_switch = next((time for time, _, to in log if to == condition.mode), None)
            return t_switch if t_switch is not None and t >= t_switch - 1e-9 else None
        if condition.kind == "after":
            t_event = self._event_time(condition.parachute, condition.event)
            if t_event is None or t < t_event + condition.value - 1e-9:
                return None
            return t_event + condition.value
        measured = flight[condition.kind.removesuffix("_below")]
        return t if measured < condition.value else None

    def _advance(self, t: float, flight: dict[str, float]) -> None:
        for _ in range(len(self.parachutes) + 1):  # after-chains settle within one pass per parachute
            changed = False
            for spec in self.parachutes:
                status = self._status[spec.name]
                if status.trigger_time is None:
                    fired = self._fires(spec.trigger, t, flight)
                    if fired is not None:
                        status.trigger_time, changed = fired, True
                if status.trigger_time is not None and status.release_time is None and spec.release is not None:
                    fired = self._fires(spec.release, t, flight)
                    if fired is not None:
                        status.release_time, changed = max(fired, status.trigger_time), True
            if not changed:
                break
        for spec in self.parachutes:
            self._record(spec, t)

    def _record(self, spec: ParachuteSpec, t: float) -> None:
        """Set the parachute's area and state at t and log the events up to t."""
        status = self._status[spec.name]
        if status.trigger_time is None:
            return
        released = status.release_time is not None and t >= status.release_time - 1e-9
        end = status.release_time if released else t
        candidates = [("trigger", 0, status.trigger_time)]
        candidates += [("disreef", k, status.trigger_time + t0) for k, t0 in enumerate(spec.open_after_s) if k > 0]
        candidates.append(("inflated", len(spec.open_after_s) - 1,
                           status.trigger_time + spec.open_after_s[-1] + spec.inflation_time_s))
        if released:
            candidates.append(("release", -1, status.release_time))
        for kind, stage, time in candidates:
            if time <= end + 1e-9 and (kind, stage) not in status.events:
                status.events[(kind, stage)] = time
                self.events.append({"time_s": float(time), "kind": f"parachute_{kind}", "parachute": spec.name,
                                    "stage": stage})
        self.events.sort(key=lambda e: e["time_s"])
        if released:
            status.drag_area, status.state, status.stage = 0.0, "released", -1
            return
        status.drag_area, status.stage = spec.drag_area(t - status.trigger_time)
        inflated_at = status.trigger_time + spec.open_after_s[-1] + spec.inflation_time_s
        status.state = "inflated" if t >= inflated_at - 1e-9 else "inflating"

    def evaluate(self, ctx, body) -> tuple[FloatArray, FloatArray]:
        """(force_I in N at the centre of mass, zero torque_B): advances the triggers to ctx.t first
        (and stows, deploys or releases the canopy bodies; their drag is set by :meth:`step_drag`)."""
        lat, lon, alt = ctx.geodetic(body.r_I)
        state = self.atmosphere.state(alt, lat, lon, ctx.utc)
        density = float(state.density)
        v_rel_I = relative_velocity_I(body.r_I, body.v_I, ctx.C_FI, ctx.planet.rotation_rate, self.corotating)
        speed = float(np.linalg.norm(v_rel_I))
        q = 0.5 * density * speed**2
        sound = float(state.speed_of_sound)
        reference = getattr(self.atmosphere, "areoid", None)  # on Mars the heights are above the areoid
        trigger_altitude = float(reference.height(alt, lat, lon)) if reference is not None else alt
        flight = {"mach": speed / sound if sound > 0.0 else math.inf, "dynamic_pressure": q,
                  "altitude": trigger_altitude}
        self._advance(ctx.t, flight)
        self._ctx = ctx
        total = np.zeros(3)
        for spec in self.parachutes:
            status = self._status[spec.name]
            canopy = self.canopies.get(spec.name)
            if canopy is not None:
                status.force_I = self._canopy_drag(ctx, canopy, status, body, v_rel_I)
                continue
            status.force_I = -q * status.drag_area * v_rel_I / speed if speed > 0.0 else np.zeros(3)
            total = total + status.force_I
        return total, np.zeros(3)

    def _canopy_drag(self, ctx, canopy: CanopyBody, status: _Status, payload, v_rel_I: FloatArray) -> FloatArray:
        """Drive a canopy body through its states at an update; the drag it has now (N, in I)."""
        if status.trigger_time is None:
            canopy.stow(payload)
            return np.zeros(3)
        if status.state == "released":
            if not canopy.released:
                canopy.release()
            return np.zeros(3)
        if not canopy.deployed:
            canopy.deploy(payload, v_rel_I)
        return status.force_I

    def step_drag(self, t: float) -> None:
        """Set the drag of every flying canopy body for the solver step that starts at t: the drag
        area of the parachute's law at t, the density at the canopy's altitude and its own velocity
        relative to the air (from exudyn's state now, the step's start). The planet's orientation
        and the UTC are the last update's: the co-rotating air's axis moves by precession only and
        the geodetic altitude does not depend on the longitude, which is off by the planet's turn
        since the update (12 m on Mars's surface in 0.05 s: an areoid height changes by millimetres)."""
        ctx = self._ctx
        for name, canopy in self.canopies.items():
            if not canopy.deployed or canopy.released:
                continue
            spec = self._specs[name]
            status = self._status[name]
            status.drag_area = spec.drag_area(t - status.trigger_time)[0]
            r_I, v_I = canopy.state_I()
            lat, lon, alt = ctx.geodetic(r_I)
            density = float(self.atmosphere.state(alt, lat, lon, ctx.utc).density)
            v_rel = relative_velocity_I(r_I, v_I, ctx.C_FI, ctx.planet.rotation_rate, self.corotating)
            status.force_I = -0.5 * density * status.drag_area * float(np.linalg.norm(v_rel)) * v_rel
            canopy.set_force(status.force_I, r_I)

    def channel_specs(self) -> list[tuple[str, int, str, str, str]]:
        """(name, size, unit, frame, description) of each parachute's channels."""
        out = []
        for spec in self.parachutes:
            out += [(f"parachute_{spec.name}_drag_area_m2", 1, "m^2", "", "drag area CD S, held between updates"),
                    (f"parachute_{spec.name}_state", 1, "", "",
                     "0 stowed, 1 inflating (a stage), 2 fully inflated, 3 released"),
                    (f"parachute_{spec.name}_force_I", 3, "N", "I", "its drag force, held between updates"
                     + (" (on its canopy body)" if spec.name in self.canopies else ""))]
            if spec.name in self.canopies:
                out += self.canopies[spec.name].channel_specs()
        return out

    def sample(self) -> dict[str, FloatArray]:
        out = {}
        for spec in self.parachutes:
            status = self._status[spec.name]
            out[f"parachute_{spec.name}_drag_area_m2"] = np.array([status.drag_area])
            out[f"parachute_{spec.name}_state"] = np.array([STATE_CODES[status.state]])
            out[f"parachute_{spec.name}_force_I"] = status.force_I.copy()
            if spec.name in self.canopies:
                out.update(self.canopies[spec.name].sample())
        return out
