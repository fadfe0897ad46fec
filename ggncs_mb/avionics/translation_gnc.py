"""The translational part of the library GNC: from the relative-navigation estimate to a force command.

Each GNC cycle, with the chaser's state relative to the target in the target's LVLH frame L
(:class:`ggncs_mb.avionics.relative_navigation.RelativeNavigationState`): the quantities the mission
manager's events read (range, speeds, control error, phase completion); on a mode change the new
mode's translational guidance starts from the estimate; its reference and the controller give the
force, turned from L to B with the estimated attitude. A mode without translational guidance asks
for no force. Without a relative estimate yet, nothing is asked.

Telemetry: the reference (rho_ref_L, rhodot_ref_L), the control error (estimate minus reference,
L), the force command (B) and the delta-v the GNC has asked for (the integral of |F_cmd| / m over
its cycles, with the nominal mass; what the thrusters really gave is the run's ``delta_v_thrusters``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .translation_control import TranslationController
from .translation_guidance import TranslationReference

FloatArray = NDArray[np.float64]

TRANSLATION_CHANNELS = (
    ("gnc_rho_ref_L", 3, "m", "translational reference: the chaser's position relative to the target, target LVLH"),
    ("gnc_rhodot_ref_L", 3, "m/s", "translational reference: its velocity seen in the target's LVLH frame"),
    ("gnc_position_error_L", 3, "m", "estimated relative position minus the reference, L (the control error)"),
    ("gnc_velocity_error_L", 3, "m/s", "estimated relative velocity minus the reference, L"),
    ("gnc_force_command_B", 3, "N", "force asked of the thrusters, B"),
    ("gnc_delta_v_commanded", 1, "m/s", "integral of |force command| / nominal mass over the GNC cycles"),
)


def mean_motion(state: Any) -> float:
    """The target's orbital rate (rad/s) from the relative navigation's L: |omega_L| about -y_L."""
    return float(-state.omega_L[1])


@dataclass
class TranslationGnc:
    """Guidance per mode name (absent or None: no translational control in that mode) and the
    relative-position controller. ``period_s``: the GNC's cycle (for the commanded delta-v)."""

    controller: TranslationController
    guidance: dict[str, Any]
    period_s: float
    reference: TranslationReference | None = None
    force_B: FloatArray | None = None
    delta_v_commanded: float = 0.0
    _mode: str | None = field(default=None, repr=False)
    _state: Any = field(default=None, repr=False)

    def quantities(self, state: Any, t: float) -> dict[str, float]:
        """The mission manager's translational quantities from the estimate (none without one)."""
        if state is None:
            return {}
        rho, rhodot = np.asarray(state.rho_L, float), np.asarray(state.rhodot_L, float)
        distance = float(np.linalg.norm(rho))
        out = {"range_m": distance, "relative_speed_m_s": float(np.linalg.norm(rhodot)),
               "range_rate_m_s": float(rho @ rhodot) / distance if distance > 0.0 else 0.0}
        guidance = self.guidance.get(self._mode) if self._mode is not None else None
        if self.reference is not None and guidance is not None:
            out["position_error_m"] = float(np.linalg.norm(rho - self.reference.rho_L))
            out["velocity_error_m_s"] = float(np.linalg.norm(rhodot - self.reference.rhodot_L))
            out["phase_complete"] = 1.0 if guidance.complete(t) else 0.0
        return out

    def force(self, t: float, mode: str, state: Any, C_BI: FloatArray) -> FloatArray | None:
        """The force command (N, B) in ``mode`` from the relative estimate ``state`` (None: none)."""
        self._state = state
        if state is None:
            self.force_B = None
            return None
        guidance = self.guidance.get(mode)
        n = mean_motion(state)
        if mode != self._mode:
            if guidance is not None:
                guidance.start(t, state.rho_L, state.rhodot_L, n, self.reference)
            self._mode = mode
        if guidance is None:
            self.reference, self.force_B = None, None
            return None
        if hasattr(guidance, "observe"):
            guidance.observe(state.rho_L, state.rhodot_L)
        self.reference = guidance.reference(t, n)
        C_BL = C_BI @ np.asarray(state.C_LI, float).T
        self.force_B = self.controller.force_B(n, state.rho_L, state.rhodot_L, self.reference, C_BL)
        self.delta_v_commanded += float(np.linalg.norm(self.force_B)) / self.controller.mass * self.period_s
        return self.force_B

    def telemetry(self) -> dict[str, FloatArray]:
        nan3 = np.full(3, math.nan)
        ref, state = self.reference, self._state
        have = ref is not None and state is not None
        return {
            "gnc_rho_ref_L": ref.rho_L if ref is not None else nan3,
            "gnc_rhodot_ref_L": ref.rhodot_L if ref is not None else nan3,
            "gnc_position_error_L": np.asarray(state.rho_L, float) - ref.rho_L if have else nan3,
            "gnc_velocity_error_L": np.asarray(state.rhodot_L, float) - ref.rhodot_L if have else nan3,
            "gnc_force_command_B": self.force_B if self.force_B is not None else nan3,
            "gnc_delta_v_commanded": np.array([self.delta_v_commanded]),
        }
