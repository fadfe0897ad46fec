"""Relative-motion channels: each deputy's motion about its chief (scenario ``[outputs] relative_to``).

Derived per output batch from the chief's and the deputy's ``position_I`` and ``velocity_I``
channels of the same samples (no exudyn, no extra state read); the maths is
:mod:`ggncs_mb.frames.relative`. The channels go to the deputy's group of the results; their frame
text names the chief ("L of master": the chief's LVLH frame).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .frames.relative import (
    ROE_NAMES,
    curvilinear_state_L,
    range_and_rate,
    relative_orbital_elements,
    relative_state_L,
)
from .results import ChannelSpec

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

    def add_channels(self, channels: dict[str, list[ChannelSpec]]) -> None:
        """Append each deputy's relative channels to its list in ``channels`` (spacecraft: specs)."""
        for chief, deputy in self.pairs:
            channels[deputy] += self.specs(chief)

    def derive(self, rows: list[dict[tuple[str, str], FloatArray]]) -> None:
        """Add the relative channels to whole output samples (their position_I and velocity_I set)."""
        if not self.pairs or not rows:
            return
        for chief, deputy in self.pairs:
            r_c, v_c, r_d, v_d = (np.array([row[(name, channel)] for row in rows])
                                  for name, channel in ((chief, "position_I"), (chief, "velocity_I"),
                                                        (deputy, "position_I"), (deputy, "velocity_I")))
            rho, rho_dot = relative_state_L(r_c, v_c, r_d, v_d)
            q, q_dot = curvilinear_state_L(r_c, v_c, r_d, v_d)
            distance, rate = range_and_rate(r_c, v_c, r_d, v_d)
            roe = relative_orbital_elements(r_c, v_c, r_d, v_d, self.mu)
            values = (rho, rho_dot, q, q_dot, distance[:, None], rate[:, None], roe)
            for name, series in zip(RELATIVE_CHANNELS, values, strict=True):
                for row, value in zip(rows, series, strict=True):
                    row[(deputy, name)] = value
