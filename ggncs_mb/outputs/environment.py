"""Environment channels of a spacecraft: the values of :class:`ggncs_mb.environment.probe.EnvironmentProbe`
at each output instant (with an atmosphere, the flight parameters of :mod:`ggncs_mb.environment.flight`),
the geodetic ones derived per batch (:class:`GeodeticOutputs`) and the heat load integrated over the
output instants (:class:`HeatLoadOutputs`)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..environment.areoid import areoid_of
from ..environment.flight import flight_parameters, gas_of
from ..environment.perturbations import BodyState, EnvironmentContext
from ..environment.probe import EnvironmentProbe
from ..frames.geodetic import cartesian_to_geodetic
from .avionics import non_gravitational_force_I
from .channels import ChannelSpec

FloatArray = NDArray[np.float64]

# name, width, unit, frame, description
CHANNELS = {
    "altitude": (1, "m", "", "geodetic altitude above the reference ellipsoid"),
    "altitude_areoid": (1, "m", "", "height above the MOLA areoid (Mars only; the zero of Mars-GRAM's HgtMOLA): "
                                    "altitude - N(latitude, longitude)"),
    "latitude": (1, "rad", "", "geodetic latitude"),
    "longitude": (1, "rad", "", "east longitude"),
    "density": (1, "kg/m^3", "", "atmospheric density"),
    "mach": (1, "-", "", "Mach number of the air-relative velocity"),
    "dynamic_pressure": (1, "Pa", "", "1/2 rho v^2 of the air-relative velocity"),
    # the flight parameters (ggncs_mb.environment.flight: conventions in its docstring)
    "velocity_air_I": (3, "m/s", "I", "velocity relative to the atmosphere (co-rotating unless turned off)"),
    "velocity_air_B": (3, "m/s", "B", "velocity relative to the atmosphere"),
    "airspeed": (1, "m/s", "", "magnitude of the velocity relative to the atmosphere"),
    "flight_path_angle": (1, "rad", "N (north-east-down)", "of the air-relative velocity, positive climbing"),
    "heading": (1, "rad", "N (north-east-down)", "of the air-relative velocity, from north toward east "
                                                 "(NaN when vertical)"),
    "angle_of_attack": (1, "rad", "B", "atan2(w, u) of the air-relative velocity (u, v, w) in B"),
    "sideslip": (1, "rad", "B", "asin(v / V) of the air-relative velocity in B"),
    "bank_angle": (1, "rad", "W relative to N", "wind-axis bank about the air-relative velocity, from its "
                                                "vertical plane (NaN when vertical)"),
    "temperature": (1, "K", "", "atmospheric temperature"),
    "reynolds": (1, "-", "", "rho V L / mu on the vehicle's reference length (Sutherland viscosity)"),
    "knudsen": (1, "-", "", "hard-sphere mean free path over the vehicle's reference length"),
    "heat_flux": (1, "W/m^2", "", "Sutton-Graves stagnation-point convective heat flux on the nose radius"),
    "heat_load": (1, "J/m^2", "", "time integral of heat_flux over the output instants (trapezoidal)"),
    "load_factor": (1, "-", "", "|non-gravitational specific force| / 9.80665 m/s^2 (held loads and actuators)"),
    "B_B": (3, "T", "B", "magnetic field of the central body"),
    "sun_B": (3, "-", "B", "unit vector from the spacecraft to the Sun"),
    "eclipse": (1, "-", "", "illumination factor: 1 sunlit, 0 umbra"),
}

# channel -> FlightParameters field (ggncs_mb.environment.flight)
FLIGHT_CHANNELS = {
    "altitude": "altitude", "latitude": "latitude", "longitude": "longitude", "density": "density",
    "mach": "mach", "dynamic_pressure": "dynamic_pressure", "velocity_air_I": "v_rel_I", "velocity_air_B": "v_rel_B",
    "airspeed": "airspeed", "flight_path_angle": "flight_path_angle", "heading": "heading",
    "angle_of_attack": "angle_of_attack", "sideslip": "sideslip", "bank_angle": "bank_angle",
    "temperature": "temperature", "reynolds": "reynolds", "knudsen": "knudsen", "heat_flux": "heat_flux",
    "load_factor": "load_factor",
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
        self.areoid = areoid_of(planet)  # about Mars, also the height above the areoid

    def channels(self) -> list[ChannelSpec]:
        names = self.NAMES + (("altitude_areoid",) if self.areoid is not None else ())
        return [ChannelSpec(name, *CHANNELS[name]) for name in names]

    def capture(self, mbs, state: BodyState) -> tuple[float, FloatArray]:
        return mbs.systemData.GetTime(), state.r_I

    def derive(self, captures: list[tuple[float, FloatArray]]) -> dict[str, FloatArray]:
        t = np.array([c[0] for c in captures])
        r_I = np.array([c[1] for c in captures])
        r_F = np.einsum("kij,kj->ki", self.rotation.C_FI(t).reshape(-1, 3, 3), r_I)
        geo = cartesian_to_geodetic(r_F, self.planet.equatorial_radius, self.planet.flattening)
        out = {"altitude": geo.height[:, None], "latitude": geo.latitude[:, None],
               "longitude": geo.longitude[:, None]}
        return _with_areoid_height(out, self.areoid)


def _with_areoid_height(out: dict[str, FloatArray], areoid) -> dict[str, FloatArray]:
    """``out`` with the ``altitude_areoid`` channel added from its altitude, latitude and longitude
    (when the central body has an areoid)."""
    if areoid is not None:
        out["altitude_areoid"] = areoid.height(out["altitude"], out["latitude"], out["longitude"])
    return out



class FlightOutputs:
    """The geodetic and flight-parameter channels of a spacecraft where the run has an atmosphere
    (:func:`ggncs_mb.environment.flight.flight_parameters`, the one place they are computed: its
    docstring states the conventions), derived for a batch of output instants at once. Captured at
    each instant: the state and the specific non-gravitational force (held drag and radiation
    pressure, the actuators: :func:`ggncs_mb.outputs.avionics.non_gravitational_force_I`). The
    atmosphere is asked once per batch, or once per instant for one depending on it (NRLMSIS).
    Measured on 2026-12-22 (the machine shared): 0.66 ms for a batch of 256 instants with an
    exponential atmosphere, 2.6 us per instant, against 350 us for one instant alone; NRLMSIS adds
    its own ~100-250 us per instant either way."""

    def __init__(self, rotation, planet, atmosphere, corotating: bool, epoch, sc,
                 reference_length: float = 1.0, nose_radius: float = 1.0):
        self.rotation, self.planet, self.atmosphere, self.corotating = rotation, planet, atmosphere, corotating
        self.epoch, self.sc = epoch, sc
        self.reference_length, self.nose_radius = reference_length, nose_radius
        self.areoid = areoid_of(planet)

    @classmethod
    def of(cls, built, sc) -> FlightOutputs:
        """The group of spacecraft ``sc`` in the run ``built``: its vehicle's reference length and nose radius."""
        instance = next(i for i in built.scenario.spacecraft if i.name == sc.name)
        body = built.scenario.vehicle_of(instance).body
        return cls(built.rotation, built.planet, built.probe.atmosphere, built.probe.corotating, built.epoch, sc,
                   body.reference_length_m, body.nose_radius_m)

    def channels(self) -> list[ChannelSpec]:
        names = list(FLIGHT_CHANNELS) + (["altitude_areoid"] if self.areoid is not None else [])
        return [ChannelSpec(name, *CHANNELS[name]) for name in names]

    def capture(self, mbs, state: BodyState) -> tuple:
        force_B = state.C_IB.T @ non_gravitational_force_I(self.sc)
        return mbs.systemData.GetTime(), state.r_I, state.v_I, state.C_IB, force_B / self.sc.total_mass

    def derive(self, captures: list[tuple]) -> dict[str, FloatArray]:
        t = np.array([c[0] for c in captures])
        if getattr(self.atmosphere, "time_dependent", False):
            utc = np.array([EnvironmentContext(tk, self.epoch, self.planet, self.rotation, None).utc for tk in t])
        else:
            utc = None
        planet = self.planet
        flight = flight_parameters(np.array([c[1] for c in captures]), np.array([c[2] for c in captures]),
                                   np.array([c[3] for c in captures]), self.rotation.C_FI(t).reshape(-1, 3, 3),
                                   rotation_rate=planet.rotation_rate, equatorial_radius=planet.equatorial_radius,
                                   flattening=planet.flattening, atmosphere=self.atmosphere, utc=utc,
                                   gas=gas_of(planet.name), corotating=self.corotating,
                                   reference_length=self.reference_length, nose_radius=self.nose_radius,
                                   specific_force_B=np.array([c[4] for c in captures]))
        out = {}
        for name, attribute in FLIGHT_CHANNELS.items():
            values = np.asarray(getattr(flight, attribute), dtype=float)
            out[name] = values if values.ndim == 2 else values[:, None]
        return _with_areoid_height(out, self.areoid)


class HeatLoadOutputs:
    """The stagnation-point heat load of each spacecraft (J/m^2): the time integral of its
    ``heat_flux`` channel, by the trapezoidal rule over the output instants (an output-side
    integration: its error is that of the rule on the output step, O(dt^2 q''), so take an output
    step that resolves the heat pulse). Zero at the first output instant; it continues across
    batches in one run and starts again when the time goes back (another run of the same system)."""

    def __init__(self, spacecraft: list[str]):
        self.spacecraft = list(spacecraft)
        self._last: dict[str, tuple[float, float, float]] = {}  # name -> (t, heat flux, heat load)

    def channels(self) -> dict[str, list[ChannelSpec]]:
        return {name: [ChannelSpec("heat_load", *CHANNELS["heat_load"])] for name in self.spacecraft}

    def derive(self, times: FloatArray, rows: list[dict[tuple[str, str], FloatArray]]
               ) -> dict[tuple[str, str], FloatArray]:
        out = {}
        for name in self.spacecraft:
            values = np.empty((len(times), 1))
            for k, (t, row) in enumerate(zip(times, rows, strict=True)):
                q = float(row[(name, "heat_flux")][0])
                t0, q0, load = self._last.get(name, (np.inf, 0.0, 0.0))
                # a time before the last one is a new run of the same built system: start again at zero
                load = load + 0.5 * (q + q0) * (float(t) - t0) if t >= t0 else 0.0
                self._last[name] = (float(t), q, load)
                values[k, 0] = load
            out[(name, "heat_load")] = values
        return out
