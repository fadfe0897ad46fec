"""Environment channels of a spacecraft: the values of :class:`ggncs_mb.environment.probe.EnvironmentProbe`
at each output instant, and the geodetic ones derived per batch (:class:`GeodeticOutputs`)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..environment.perturbations import BodyState
from ..environment.probe import EnvironmentProbe
from ..frames.geodetic import cartesian_to_geodetic
from .channels import ChannelSpec

FloatArray = NDArray[np.float64]

# name, width, unit, frame, description
CHANNELS = {
    "altitude": (1, "m", "", "geodetic altitude above the reference ellipsoid"),
    "latitude": (1, "rad", "", "geodetic latitude"),
    "longitude": (1, "rad", "", "east longitude"),
    "density": (1, "kg/m^3", "", "atmospheric density"),
    "mach": (1, "-", "", "Mach number of the air-relative velocity"),
    "dynamic_pressure": (1, "Pa", "", "1/2 rho v^2 of the air-relative velocity"),
    "B_B": (3, "T", "B", "magnetic field of the central body"),
    "sun_B": (3, "-", "B", "unit vector from the spacecraft to the Sun"),
    "eclipse": (1, "-", "", "illumination factor: 1 sunlit, 0 umbra"),
}



def environment_channels(probe: EnvironmentProbe | None) -> list[ChannelSpec]:
    """The channels of ``probe.evaluate`` (none without a probe)."""
    return [ChannelSpec(name, *CHANNELS[name]) for name in probe.channel_names()] if probe is not None else []


class GeodeticOutputs:
    """Altitude, latitude and longitude of a spacecraft, derived for a batch of output instants at
    once: the planet's rotation and erfa's geodetic conversion take arrays, and one call for 256
    instants costs about what one instant did (measured 110 us per instant one at a time, the
    costliest channel of a run without an environment)."""

    NAMES = ("altitude", "latitude", "longitude")

    def __init__(self, rotation, planet):
        self.rotation = rotation
        self.planet = planet

    def channels(self) -> list[ChannelSpec]:
        return [ChannelSpec(name, *CHANNELS[name]) for name in self.NAMES]

    def capture(self, mbs, state: BodyState) -> tuple[float, FloatArray]:
        return mbs.systemData.GetTime(), state.r_I

    def derive(self, captures: list[tuple[float, FloatArray]]) -> dict[str, FloatArray]:
        t = np.array([c[0] for c in captures])
        r_I = np.array([c[1] for c in captures])
        r_F = np.einsum("kij,kj->ki", self.rotation.C_FI(t).reshape(-1, 3, 3), r_I)
        geo = cartesian_to_geodetic(r_F, self.planet.equatorial_radius, self.planet.flattening)
        return {"altitude": geo.height[:, None], "latitude": geo.latitude[:, None],
                "longitude": geo.longitude[:, None]}
