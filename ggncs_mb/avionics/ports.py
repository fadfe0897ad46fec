"""What flows between the dynamics and the avionics blocks.

The simulation samples the true state into a :class:`Truth` at each avionics instant. Sensors see
only a ``Truth`` and return :class:`Measurement` objects; the GNC sees only measurements (and the
time) and returns :class:`Commands`; actuators turn commands into the force and torque they really
apply (:class:`ActuatorOutput`). All vectors are SI and carry their frame in their name.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class TargetTruth:
    """The true state of another spacecraft of the scenario that a sensor looks at (a target).

    ``r_I``, ``v_I``: its centre of mass in I (m, m/s); ``q_IB``: its attitude (scalar first, its own
    body frame B to I), ``C_IB`` the matrix; ``omega_B``: its angular velocity relative to I in its B (rad/s).
    """

    r_I: FloatArray
    v_I: FloatArray
    q_IB: FloatArray
    C_IB: FloatArray
    omega_B: FloatArray


@dataclass(frozen=True)
class Truth:
    """The true state of one spacecraft and its surroundings at time ``t`` (s from the epoch).

    - ``r_I``, ``v_I``: position and velocity of the centre of mass in the inertial frame I (m, m/s).
    - ``q_IB``: attitude of the body frame B (scalar first), ``C_IB`` its matrix (B to I components).
    - ``omega_B``: angular velocity of B relative to I, in B (rad/s).
    - ``specific_force_B``: non-gravitational acceleration of the centre of mass, in B (m/s^2): what
      an ideal accelerometer there reads.
    - ``sun_I``: position of the Sun relative to the spacecraft, I (m); None without an ephemeris.
    - ``illumination``: 1 sunlit, 0 in umbra (the scenario's shadow model); 1 without an ephemeris.
    - ``magnetic_field_I``: the central body's field at the spacecraft, I (T); None without a model.
    - ``planet_radius``: the central body's equatorial radius (m), for Earth-limb exclusion.
    - ``wheel_speeds``: each wheel's spin rate relative to the body (rad/s), by wheel name.
    - ``mass``: current total mass (kg).
    - ``targets``: the true states of the other spacecraft this one's sensors name as their
      ``target`` (by spacecraft name), filled only at the instants a block needs them.
    - ``docking``: each docking link's indicators by link name, (state: 0 free, 1 captured, 2
      latched; failed: 1.0 when the link's latest event is a failed capture and it is still free, else 0.0).
    - ``flight``: the flight parameters of this instant (a one-sample
      :class:`ggncs_mb.environment.flight.FlightParameters`, from the same function and settings as
      the flight output channels), filled only where the run has an atmosphere and a block due now
      reads them (an air-data sensor); else None.
    """

    t: float
    r_I: FloatArray
    v_I: FloatArray
    q_IB: FloatArray
    C_IB: FloatArray
    omega_B: FloatArray
    specific_force_B: FloatArray = field(default_factory=lambda: np.zeros(3))
    sun_I: FloatArray | None = None
    illumination: float = 1.0
    magnetic_field_I: FloatArray | None = None
    planet_radius: float = 6378137.0
    wheel_speeds: dict[str, float] = field(default_factory=dict)
    mass: float = 0.0
    targets: dict[str, TargetTruth] = field(default_factory=dict)
    docking: dict[str, tuple[float, float]] = field(default_factory=dict)
    flight: Any = None


@dataclass(frozen=True)
class Measurement:
    """One output of a sensor: the time it was taken (s), its value (meaning documented by the
    sensor), and whether it is valid (False: the sensor gave no output, e.g. a blinded star tracker)."""

    t: float
    value: FloatArray
    valid: bool = True


def newest_valid(items: list[Measurement]) -> Measurement | None:
    """The newest valid measurement of a sensor's list (oldest first), None when none is valid."""
    for item in reversed(items):
        if item.valid:
            return item
    return None


@dataclass
class Commands:
    """What a GNC asks of the actuators in one cycle (absent fields: nothing asked).

    - ``torque_B``: torque on the spacecraft, B (N m), for the torquers and the wheel assembly.
    - ``force_B``: force on the spacecraft, B (N), for thrusters.
    - ``dipole_B``: magnetic dipole of the magnetorquers, B (A m^2).
    - ``wheel_torques``: motor torque per wheel name (N m, on the rotor about its axis) when the
      GNC distributes them itself; otherwise the wheel assembly distributes ``torque_B``.
    """

    torque_B: FloatArray | None = None
    force_B: FloatArray | None = None
    dipole_B: FloatArray | None = None
    wheel_torques: dict[str, float] | None = None


@dataclass(frozen=True)
class ActuatorOutput:
    """What an actuator applies until its next update: force and torque on the spacecraft about its
    centre of mass, both in B (N, N m); motor torque per wheel name (N m); propellant flow (kg/s)."""

    force_B: FloatArray = field(default_factory=lambda: np.zeros(3))
    torque_B: FloatArray = field(default_factory=lambda: np.zeros(3))
    wheel_torques: dict[str, float] = field(default_factory=dict)
    mass_flow: float = 0.0
