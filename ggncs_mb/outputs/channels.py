"""What an output channel is, and the groups of channels a run reads (no exudyn import here)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ChannelSpec:
    """What one output channel is: its name, width, unit and frame."""

    name: str
    width: int
    unit: str
    frame: str
    description: str


@runtime_checkable
class BatchedGroup(Protocol):
    """Channels of one spacecraft derived per batch of output instants: at each instant the run
    calls :meth:`capture` (only what exudyn and the Python-side state hold then, cheap), and every
    :data:`ggncs_mb.simulation.OUTPUT_BATCH` instants :meth:`derive` once on all the captures (numpy
    costs the same for one instant as for hundreds)."""

    def channels(self) -> list[ChannelSpec]: ...

    def capture(self, mbs: Any, state: Any) -> tuple: ...

    def derive(self, captures: list[tuple]) -> dict[str, FloatArray]: ...


@runtime_checkable
class SystemGroup(Protocol):
    """Channels made from several spacecraft at once (a deputy's motion relative to its chief, say).

    :meth:`channels` gives them per spacecraft name (the channels are stored under that spacecraft,
    beside its own); :meth:`derive` gets the rows of a batch once every spacecraft's own channels
    are in them (``rows[k][(spacecraft, channel)]``, the state, environment, build and avionics
    channels alike) and returns the new values per (spacecraft, channel), each (K, width)."""

    def channels(self) -> dict[str, list[ChannelSpec]]: ...

    def derive(self, times: FloatArray, rows: list[dict[tuple[str, str], FloatArray]]
               ) -> dict[tuple[str, str], FloatArray]: ...
