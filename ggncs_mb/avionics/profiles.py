"""Rest-to-rest motion profiles shared by the attitude and the translational guidance."""

from __future__ import annotations

import math


def trapezoid_duration(distance: float, max_rate: float, acceleration: float) -> float:
    """Duration (s) of :func:`trapezoid_profile` over ``distance`` (m or rad)."""
    peak = min(max_rate, math.sqrt(distance * acceleration))
    if peak <= 0.0:
        return 0.0
    return 2.0 * peak / acceleration + max(0.0, distance - peak * peak / acceleration) / peak


def trapezoid_profile(distance: float, max_rate: float, acceleration: float, tau: float
                      ) -> tuple[float, float, float]:
    """Position, rate and acceleration ``tau`` seconds into a rest-to-rest move over ``distance``
    (m or rad, >= 0): constant ``acceleration`` up to ``max_rate`` (or the triangle's peak when the
    distance is too short to reach it), a coast, the mirror-image braking, then rest at the end."""
    a = acceleration
    peak = min(max_rate, math.sqrt(distance * a))
    ramp = peak / a
    coast = max(0.0, (distance - peak * ramp) / peak) if peak > 0.0 else 0.0
    total = 2.0 * ramp + coast
    if tau <= 0.0:
        return 0.0, 0.0, 0.0
    if tau < ramp:
        return 0.5 * a * tau**2, a * tau, a
    if tau < ramp + coast:
        return 0.5 * a * ramp**2 + peak * (tau - ramp), peak, 0.0
    if tau < total:
        left = total - tau
        return distance - 0.5 * a * left**2, a * left, -a
    return distance, 0.0, 0.0
