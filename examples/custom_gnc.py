"""A worked example of a user's own GNC: rate damping, then holding the attitude reached.

The class implements ggncs-mb's GNC interface (see ``ggncs_mb.avionics.gnc``):

- ``__init__(self, config)``: ``config`` is a ``GncConfig`` with the cycle period, the spacecraft's
  nominal mass and inertia, its sensor and actuator names and the scenario's ``[gnc.parameters]``;
- ``telemetry_channels``: the channels this GNC adds to the results (name, width, unit, text);
- ``step(self, t, measurements) -> Commands``: called every ``config.period_s``; ``measurements``
  maps each sensor name to the measurements that arrived since the previous call;
- ``telemetry(self)``: one value per telemetry channel, read at the output instants.

It sees only measurements, never the true state. Run it with ``examples/custom_gnc.toml``:
``ggncs run examples/custom_gnc.toml --allow-user-code`` (the command line's flag is the explicit
opt-in to run this code; ``allow_user_code = true`` in the ``[spacecraft.gnc]`` table says the
scenario means to use it).
"""

from __future__ import annotations

import numpy as np

from ggncs_mb.avionics.gnc import GncConfig, TelemetryChannel
from ggncs_mb.avionics.ports import Commands, Measurement


class DetumbleThenHold:
    """Damp the body rate with the gyro until it is below ``hold_below_deg_s``, then hold the star
    tracker's attitude of that moment with a PD law of ``bandwidth_hz``."""

    def __init__(self, config: GncConfig):
        self.telemetry_channels = [
            TelemetryChannel("user_phase", 1, "-", "0 while damping the rate, 1 while holding"),
            TelemetryChannel("user_torque_B", 3, "N m", "torque asked of the actuators"),
        ]
        parameters = config.parameters
        self.gyro = parameters["gyro"]
        self.star_tracker = parameters["star_tracker"]
        self.hold_below = np.radians(parameters.get("hold_below_deg_s", 0.05))
        wn = 2.0 * np.pi * parameters.get("bandwidth_hz", 0.05)
        self.kp = config.inertia_B * wn**2
        self.kd = config.inertia_B * 2.0 * 0.8 * wn
        self.omega_B = np.zeros(3)
        self.q_IB = None
        self.q_hold = None
        self.torque_B = np.zeros(3)

    def step(self, t: float, measurements: dict[str, list[Measurement]]) -> Commands:
        for m in measurements.get(self.gyro, []):
            self.omega_B = m.value
        for m in measurements.get(self.star_tracker, []):
            if m.valid:
                self.q_IB = m.value
        if self.q_hold is None and self.q_IB is not None and np.linalg.norm(self.omega_B) < self.hold_below:
            self.q_hold = self.q_IB.copy()
        if self.q_hold is None:
            self.torque_B = -self.kd @ self.omega_B
        else:
            # error quaternion q_hold^-1 q_IB, its vector part doubled: the small rotation from hold to body
            q0, qv = self.q_hold[0], -self.q_hold[1:]
            p0, pv = self.q_IB[0], self.q_IB[1:]
            error = q0 * pv + p0 * qv + np.cross(qv, pv)
            sign = 1.0 if q0 * p0 - qv @ pv >= 0.0 else -1.0
            self.torque_B = -self.kp @ (2.0 * sign * error) - self.kd @ self.omega_B
        return Commands(torque_B=self.torque_B)

    def telemetry(self) -> dict[str, np.ndarray]:
        return {"user_phase": np.array([0.0 if self.q_hold is None else 1.0]), "user_torque_B": self.torque_B}
