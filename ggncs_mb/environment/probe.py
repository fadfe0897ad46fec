"""State-derived environment channels of a body (altitude, density, Mach number, field, Sun, eclipse).

These are evaluated at the output instants from the true state, for plots and as the inputs the
sensors of later blocks read. Which channels exist depends on the models the scenario turns on.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..frames.geodetic import cartesian_to_geodetic
from ..results import ChannelSpec
from .atmosphere import Atmosphere, corotating_wind_I
from .magnetic import IGRF, TiltedDipole
from .perturbations import BodyState, EnvironmentContext
from .radiation import eclipse_factor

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


@dataclass
class EnvironmentProbe:
    atmosphere: Atmosphere | None
    corotating: bool
    magnetic_field: IGRF | TiltedDipole | None
    sun_available: bool
    shadow: str

    def channel_names(self) -> list[str]:
        """The channels :meth:`evaluate` gives (the geodetic ones are :class:`GeodeticOutputs`')."""
        names = []
        if self.atmosphere is not None:
            names += ["density", "mach", "dynamic_pressure"]
        if self.magnetic_field is not None:
            names.append("B_B")
        if self.sun_available:
            names += ["sun_B", "eclipse"]
        return names

    def evaluate(self, ctx: EnvironmentContext, body: BodyState) -> dict[str, FloatArray]:
        """The channels other than the geodetic ones (:class:`GeodeticOutputs` derives those per batch)."""
        out: dict[str, FloatArray] = {}
        if self.atmosphere is not None:
            lat, lon, alt = ctx.geodetic(body.r_I)
            state = self.atmosphere.state(alt, lat, lon, ctx.utc)
            v = body.v_I - (corotating_wind_I(body.r_I, ctx.pole_I, ctx.planet.rotation_rate)
                            if self.corotating else 0.0)
            speed = float(np.linalg.norm(v))
            rho = float(state.density)
            out["density"] = np.array([rho])
            out["mach"] = np.array([speed / float(state.speed_of_sound)])
            out["dynamic_pressure"] = np.array([0.5 * rho * speed**2])
        if self.magnetic_field is not None:
            B_F = self.magnetic_field.field_F(ctx.C_FI @ body.r_I, ctx.decimal_year)
            out["B_B"] = body.C_IB.T @ (ctx.C_FI.T @ B_F)
        if self.sun_available:
            r_sun = ctx.body_position_I("sun")
            to_sun = r_sun - body.r_I
            out["sun_B"] = body.C_IB.T @ (to_sun / np.linalg.norm(to_sun))
            out["eclipse"] = np.array([float(eclipse_factor(self.shadow, body.r_I, r_sun,
                                                            ctx.planet.equatorial_radius))])
        return out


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
