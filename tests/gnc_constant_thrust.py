"""A user GNC for the tests: asks for one constant force in B (N) every cycle, nothing else."""

from __future__ import annotations

import numpy as np

from ggncs_mb.avionics.gnc import GncConfig, TelemetryChannel
from ggncs_mb.avionics.ports import Commands


class ConstantThrust:
    def __init__(self, config: GncConfig):
        self.telemetry_channels = [TelemetryChannel("force_command_B", 3, "N", "the constant force asked for")]
        self.force_B = np.asarray(config.parameters["force_B_N"], dtype=float)

    def step(self, t, measurements):
        return Commands(force_B=self.force_B)

    def telemetry(self):
        return {"force_command_B": self.force_B}
