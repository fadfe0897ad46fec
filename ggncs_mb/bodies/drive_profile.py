"""What a joint drive commands: its angle and rate against time (pure: no exudyn; the builds set it
into their joints, post-processing draws it beside the joint angle)."""

from __future__ import annotations

import numpy as np

from ..scenario.schema import DriveSection


def drive_reference(drive: DriveSection, initial_angle: float, t: float) -> tuple[float, float]:
    """(angle rad, rate rad/s) a drive commands at t, starting from the joint's ``initial_angle``."""
    if drive.mode == "rate":
        rate = np.radians(drive.rate_deg_s)
        return initial_angle + rate * t, float(rate)
    times, angles = np.array(drive.profile_s_deg, dtype=float).T
    angles = np.radians(angles)
    if t <= times[0] or len(times) == 1:
        return float(angles[0] if t >= times[0] else initial_angle), 0.0
    if t >= times[-1]:
        return float(angles[-1]), 0.0
    k = int(np.searchsorted(times, t, side="right")) - 1
    rate = (angles[k + 1] - angles[k]) / (times[k + 1] - times[k])
    return float(angles[k] + rate * (t - times[k])), float(rate)
