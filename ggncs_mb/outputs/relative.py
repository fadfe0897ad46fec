"""Relative-motion channels: each deputy's motion about its chief (scenario ``[outputs] relative_to``).

A system-level channel group (the ``SystemGroup`` protocol of the refactored outputs package:
``channels()`` by spacecraft name, ``derive(times, rows)`` from whole rows of every spacecraft).

Derived per output batch from the chief's and the deputy's ``position_I`` and ``velocity_I``
channels of the same samples (no exudyn, no extra state read); the maths is
:mod:`ggncs_mb.frames.relative`. The channels go to the deputy's group of the results; their frame
text names the chief ("L of master": the chief's LVLH frame).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..frames.relative import (
    ROE_NAMES,
    curvilinear_state_L,
    range_and_rate,
    relative_orbital_elements,
    relative_state_L,
)
from .channels import ChannelSpec

FloatArray = NDArray[np.float64]

RELATIVE_CHANNELS = ("relative_position_L", "relative_velocity_L", "relative_curvilinear_L",
                     "relative_curvilinear_rate_L", "range", "range_rate", "relative_orbital_elements")


class RelativeOutputs:
    """The relative channels of every (chief, deputy) pair of a run."""

    def __init__(self, pairs: list[tuple[str, str]], mu: float) -> None:
        self.pairs = list(pairs)
        self.mu = float(mu)

    @classmethod
    def of(cls, built) -> RelativeOutputs:
        """Those a built system's scenario asks for (none: an object that adds nothing)."""
        return cls(built.scenario.relative_pairs(), built.planet.gm)

    @staticmethod
    def specs(chief: str) -> list[ChannelSpec]:
        frame = f"L of {chief}"
        return [
            ChannelSpec("relative_position_L", 3, "m", frame, f"position relative to {chief} in its LVLH frame"),
            ChannelSpec("relative_velocity_L", 3, "m/s", frame, f"rate of relative_position_L seen in {chief}'s "
                        "rotating LVLH frame"),
            ChannelSpec("relative_curvilinear_L", 3, "m", frame, f"curvilinear position about {chief}: along-track "
                        "arc, -cross-track arc, -radial difference (L's axes and senses)"),
            ChannelSpec("relative_curvilinear_rate_L", 3, "m/s", frame, "time derivative of relative_curvilinear_L"),
            ChannelSpec("range", 1, "m", "", f"distance to {chief}"),
            ChannelSpec("range_rate", 1, "m/s", "", f"rate of the distance to {chief}"),
            ChannelSpec("relative_orbital_elements", 6, "-, rad", "I", "quasi-nonsingular ROE about "
                        f"{chief} (osculating): {', '.join(ROE_NAMES)}"),
        ]

    def channels(self) -> dict[str, list[ChannelSpec]]:
        """Each deputy's relative channels, by the deputy's name (stored beside its own channels)."""
        out: dict[str, list[ChannelSpec]] = {}
        for chief, deputy in self.pairs:
            out.setdefault(deputy, []).extend(self.specs(chief))
        return out

    def derive(self, times: FloatArray, rows: list[dict[tuple[str, str], FloatArray]]
               ) -> dict[tuple[str, str], FloatArray]:
        """The relative channels of a batch of whole output samples (their position_I and velocity_I
        set), per (deputy, channel), each (K, width). ``times`` is not needed: the states are."""
        out: dict[tuple[str, str], FloatArray] = {}
        if not rows:
            return out
        for chief, deputy in self.pairs:
            r_c, v_c, r_d, v_d = (np.array([row[(name, channel)] for row in rows])
                                  for name, channel in ((chief, "position_I"), (chief, "velocity_I"),
                                                        (deputy, "position_I"), (deputy, "velocity_I")))
            rho, rho_dot = relative_state_L(r_c, v_c, r_d, v_d)
            q, q_dot = curvilinear_state_L(r_c, v_c, r_d, v_d)
            distance, rate = range_and_rate(r_c, v_c, r_d, v_d)
            roe = relative_orbital_elements(r_c, v_c, r_d, v_d, self.mu)
            values = (rho, rho_dot, q, q_dot, distance[:, None], rate[:, None], roe)
            out.update({(deputy, name): series for name, series in zip(RELATIVE_CHANNELS, values, strict=True)})
        return out
