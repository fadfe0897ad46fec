"""A user's force and moment on a vehicle's central body, from a Python class named in the scenario
(``[[vehicles.NAME.user_loads]]``, the seed's ``User_FM_body``), held over its update interval like
the other environment loads (the ``Perturbation`` protocol of ``perturbations.py``; no exudyn).

The class is built once per spacecraft with the table's ``parameters`` (one dict) and has a method

    load(t, state, flight) -> (force, moment_B)

with ``t`` the run time (s), ``state`` a :class:`UserLoadState` (the true state of the central body:
``r_I`` m, ``v_I`` m/s in I, ``q_IB`` scalar first, ``omega_B`` rad/s, ``mass`` kg of the whole
spacecraft) and ``flight`` the flight parameters of that instant as a dict of the ``FlightOutputs``
channels (``altitude``, ``velocity_air_I``, ``airspeed``, ``mach``, ``dynamic_pressure``,
``angle_of_attack``, ...: :mod:`ggncs_mb.environment.flight` computes them, the run's one computation
of them; floats, 3-vectors as arrays), or None when the run has no atmosphere. It returns the force (N)
in the frame the table's ``force_frame`` names (B, default, or I), acting at the central body's centre
of mass, and the moment about it (N m, B). A return that is not two finite 3-vectors is a scenario
error (:class:`UserLoadError`, naming the field) and ends the run; an exception inside the class ends
it as a failed run, naming the class. The load is non-gravitational: an accelerometer feels it and
it enters the load factor.

Cost, measured on 2026-12-22 on this 2-core machine with other sessions on it (load average 4-5; the
facet-free drag load took 110 us per evaluation there): 16 us per call of a class returning constant
vectors without an atmosphere, 1.4 ms with the flight parameters (one instant of ``FlightOutputs``:
``flight_parameters`` and the atmosphere's state, the exponential model with its US76 temperature;
FlightOutputs' docstring measured 350 us for one instant on a quieter machine): held over 0.1 s, up to
14 ms of Python per simulated second.

Left out: a point of application off the centre of mass (give the moment), loads on appendages, a
call at every solver stage (it is Python: held over ``update_interval``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from ..frames.quaternion import matrix_to_quat

FloatArray = NDArray[np.float64]


class UserLoadError(ValueError):
    """The user's class returned something that is not a force and a moment (a scenario error)."""


@dataclass(frozen=True)
class UserLoadState:
    """The true state a user load sees (SI): the central body's centre of mass in I, its attitude and
    rate, the spacecraft's mass."""

    r_I: FloatArray
    v_I: FloatArray
    q_IB: FloatArray
    omega_B: FloatArray
    mass: float


@dataclass
class UserLoad:
    """``instance`` (the user's object with ``load``) as a held load; ``field`` names its table for
    the messages, ``flight`` (set by the run) gives the flight parameters of a body state."""

    instance: Any
    field: str
    force_frame: str = "B"
    update_interval: float = 0.1
    name: str = "user"
    flight: Callable[[Any], dict[str, Any]] | None = None
    non_gravitational: ClassVar[bool] = True
    user_code: ClassVar[bool] = True
    calls: int = field(default=0, init=False)

    def evaluate(self, ctx, body) -> tuple[FloatArray, FloatArray]:
        """(force_I in N at the centre of mass, torque_B in N m about it) from the user's class."""
        state = UserLoadState(np.array(body.r_I, dtype=float), np.array(body.v_I, dtype=float),
                              matrix_to_quat(body.C_IB), np.array(body.omega_B, dtype=float), float(body.mass))
        flight = self.flight(body) if self.flight is not None else None
        returned = self.instance.load(float(ctx.t), state, flight)
        self.calls += 1
        force, moment_B = self._checked(returned, ctx.t)
        force_I = body.C_IB @ force if self.force_frame == "B" else force
        return force_I, moment_B

    def _checked(self, returned: Any, t: float) -> tuple[FloatArray, FloatArray]:
        try:
            force, moment = returned
            force, moment = np.asarray(force, dtype=float), np.asarray(moment, dtype=float)
            good = (force.shape == (3,) and moment.shape == (3,) and bool(np.isfinite(force).all())
                    and bool(np.isfinite(moment).all()))
        except (TypeError, ValueError):
            good = False
        if not good:
            raise UserLoadError(f"{self.field}: load() returned {_short(returned)} at t = {t:.6g} s; expected "
                                f"(force, moment_B): two finite 3-vectors (N in {self.force_frame}, N m in B)")
        return force, moment


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."
