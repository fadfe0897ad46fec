"""The time axis of a history plot: a unit that suits the run's duration."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

# (largest duration in s, unit name, seconds per unit): seconds below 20 min, minutes below 3 h,
# hours below 3 days, days from there, so that an axis reads 0-1200 s, 0-180 min, 0-72 h or days.
TIME_UNITS: tuple[tuple[float, str, float], ...] = (
    (1200.0, "s", 1.0),
    (3 * 3600.0, "min", 60.0),
    (3 * 86400.0, "h", 3600.0),
    (np.inf, "days", 86400.0),
)


def time_unit(duration_s: float) -> tuple[str, float]:
    """(unit name, seconds per unit) for a run of ``duration_s`` seconds."""
    for limit, name, scale in TIME_UNITS:
        if duration_s < limit:
            return name, scale
    return TIME_UNITS[-1][1], TIME_UNITS[-1][2]


def time_axis(t_s: ArrayLike) -> tuple[NDArray[np.float64], str]:
    """The times in the unit that suits their span, and the axis label, e.g. ``"time [min]"``."""
    t = np.asarray(t_s, dtype=float)
    name, scale = time_unit(float(t[-1] - t[0]) if t.size else 0.0)
    return t / scale, f"time [{name}]"
