"""Scenario sections -> the library GNC's translational part (guidance per mode, the controller)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..avionics.translation_control import TranslationController
from ..avionics.translation_gnc import TranslationGnc
from ..avionics.translation_guidance import CwTransfer, HoldPoint, StraightLineApproach, WaypointTransfers


def _guidance(mode: Any, period_s: float, default_acceleration: float | None) -> Any:
    section = mode.translation
    if section.type == "hold":
        return HoldPoint(np.asarray(section.point_L_m, dtype=float), section.duration_s)
    if section.type == "approach":
        return StraightLineApproach(np.asarray(section.point_L_m, dtype=float), section.speed_m_s,
                                    section.acceleration_m_s2)
    acceleration = section.burn_acceleration_m_s2 or default_acceleration  # one of them: the schema checks
    if section.type == "cw_transfer":
        return CwTransfer(np.asarray(section.point_L_m, dtype=float), section.duration_s, period_s, acceleration)
    return WaypointTransfers([np.asarray(p, dtype=float) for p in section.waypoints_L_m], list(section.durations_s),
                             period_s, acceleration, section.hold_s)


def make_translation(gnc: Any, config: Any) -> TranslationGnc | None:
    """The translational GNC of a library GNC section (None when no mode has translational guidance).
    The controller's mass is the GNC's nominal mass; the burns' default acceleration is
    ``max_force_N`` over it."""
    if not any(m.translation is not None for m in gnc.modes):
        return None
    control = gnc.translation_control
    controller = TranslationController(config.mass, control.controller, control.natural_frequency_hz,
                                       control.damping_ratio, control.max_position_error_m,
                                       control.max_velocity_error_m_s, control.max_acceleration_m_s2,
                                       control.max_force_N)
    default = control.max_force_N / config.mass if control.max_force_N is not None else None
    guidance = {m.name: _guidance(m, config.period_s, default) for m in gnc.modes if m.translation is not None}
    return TranslationGnc(controller, guidance, config.period_s)
