"""Mission manager: modes, and the events that switch between them.

A mode names a guidance law and whether momentum dumping runs. An event switches to a mode at a
time (``at_s``), or when a quantity the GNC computes has stayed below (or above) a threshold for
``hold_s`` seconds, optionally only from a given mode. Quantities: ``time_s``,
``attitude_error_deg`` (estimated attitude against the reference), ``rate_deg_s`` (estimated
body rate magnitude), ``wheel_momentum_N_m_s`` (magnitude of the wheels' momentum),
``mode_time_s`` (time in the current mode) and, for a chaser with relative navigation,
``range_m`` (estimated distance to the target), ``range_rate_m_s``, ``relative_speed_m_s``
(magnitude of the estimated relative velocity in the target's LVLH frame), ``position_error_m`` and
``velocity_error_m_s`` (estimated relative state against the translational reference) and
``phase_complete`` (1 once the mode's translational guidance has finished, else 0: an event on it
gives ``above = 0.5``), with a docking_status sensor, ``docking_state`` (0 free, 1 captured,
2 latched) and ``docking_failed`` (1 after a contact outside the capture envelope) and, with an
air_data sensor, its newest valid measurement of ``mach``, ``altitude_m`` (geodetic) and
``dynamic_pressure_pa`` (with its errors: an event on them switches on what the GNC measures).
A quantity the GNC has no value of yet (no valid measurement so far) never fires an event.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

QUANTITIES = ("time_s", "mode_time_s", "attitude_error_deg", "rate_deg_s", "wheel_momentum_N_m_s",
              "range_m", "range_rate_m_s", "relative_speed_m_s", "position_error_m", "velocity_error_m_s",
              "phase_complete", "docking_state", "docking_failed", "mach", "altitude_m", "dynamic_pressure_pa")


@dataclass
class Event:
    to_mode: str
    at_s: float | None = None
    quantity: str | None = None
    below: float | None = None
    above: float | None = None
    hold_s: float = 0.0
    from_mode: str | None = None
    _since: float | None = field(default=None, repr=False)
    fired: bool = False

    def __post_init__(self) -> None:
        if (self.at_s is None) == (self.quantity is None):
            raise ValueError("an event is either at a time (at_s) or on a condition (quantity)")
        if self.quantity is not None:
            if self.quantity not in QUANTITIES:
                raise ValueError(f"unknown quantity {self.quantity!r}; known: {', '.join(QUANTITIES)}")
            if (self.below is None) == (self.above is None):
                raise ValueError("a condition gives one of below or above")

    def due(self, t: float, mode: str, quantities: dict[str, float]) -> bool:
        """Whether the event fires at t (each event fires once)."""
        if self.fired or (self.from_mode is not None and mode != self.from_mode):
            self._since = None if not self.fired else self._since
            return False
        if self.at_s is not None:
            return t >= self.at_s - 1e-9
        value = quantities.get(self.quantity, math.nan)
        holds = value < self.below if self.below is not None else value > self.above
        if not holds:
            self._since = None
            return False
        if self._since is None:
            self._since = t
        return t - self._since >= self.hold_s - 1e-9


@dataclass
class MissionManager:
    """Current mode and its switching; ``log`` records (t, from, to) of each switch."""

    modes: list[str]
    mode: str
    events: list[Event] = field(default_factory=list)
    mode_start: float = 0.0
    log: list[tuple[float, str, str]] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.mode not in self.modes:
            raise ValueError(f"initial mode {self.mode!r} is not one of {self.modes}")
        for event in self.events:
            for name in (event.to_mode, event.from_mode):
                if name is not None and name not in self.modes:
                    raise ValueError(f"an event names mode {name!r}, not one of {self.modes}")

    @property
    def index(self) -> int:
        return self.modes.index(self.mode)

    def update(self, t: float, quantities: dict[str, float]) -> bool:
        """Fire the due events in their order; True when the mode changed."""
        changed = False
        quantities = {**quantities, "time_s": t, "mode_time_s": t - self.mode_start}
        for event in self.events:
            if event.due(t, self.mode, quantities):
                event.fired = True
                if event.to_mode != self.mode:
                    self.log.append((t, self.mode, event.to_mode))
                    self.mode = event.to_mode
                    self.mode_start = t
                    quantities["mode_time_s"] = 0.0
                    changed = True
        return changed
