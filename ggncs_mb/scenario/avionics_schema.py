"""Scenario schema of the avionics: a vehicle's sensors and actuators, a spacecraft's GNC.

Units follow the data sheets a GNC engineer reads (deg/h, deg/sqrt(h), arcsec, nT) and are named in
each field; ``*_si`` helpers convert. Layout::

    [[vehicles.NAME.sensors]]     type = gyro | star_tracker | sun_sensor | magnetometer | gps | accelerometer
                                         | relative_range_bearing | relative_gps (these name a target spacecraft)
                                         | docking_status | air_data
    [[vehicles.NAME.actuators]]   type = torquer | reaction_wheels | magnetorquers | thrusters
    [spacecraft.gnc]              rate, delay, navigation, modes and events, control, or a user's class

Every sensor and actuator with no error fields given is ideal: it measures or applies exactly.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, model_validator
from pydantic_core import PydanticCustomError

from .schema_base import NAME_PATTERN, OrientationSection, Position_m, Section, Vector3

DEG_PER_HOUR = math.radians(1.0) / 3600.0  # rad/s
ARCSEC = math.radians(1.0 / 3600.0)  # rad


class SensorBase(Section):
    name: str = Field(pattern=NAME_PATTERN)
    rate_hz: float = Field(gt=0.0, description="sampling rate")
    delay_s: float = Field(0.0, ge=0.0, description="from sampling to the GNC computer")

    @property
    def period_s(self) -> float:
        return 1.0 / self.rate_hz


class GyroSection(SensorBase):
    """Three-axis rate gyro (IEEE Std 952 error terms), output in B."""

    type: Literal["gyro"]
    bias_deg_h: Vector3 = [0.0, 0.0, 0.0]
    angle_random_walk_deg_rt_h: float = Field(0.0, ge=0.0)
    bias_instability_deg_h: float = Field(0.0, ge=0.0)
    bias_correlation_time_s: float = Field(100.0, gt=0.0, description="of the bias instability's Gauss-Markov model")
    rate_random_walk_deg_h_rt_h: float = Field(0.0, ge=0.0)
    scale_factor_ppm: Vector3 = [0.0, 0.0, 0.0]
    misalignment_mrad: Annotated[list[float], Field(min_length=6, max_length=6)] = Field(
        [0.0] * 6, description="small angles xy, xz, yx, yz, zx, zy: axis i sensing axis j")
    quantisation_deg_s: float = Field(0.0, ge=0.0)
    saturation_deg_s: float | None = Field(None, gt=0.0)


class StarTrackerSection(SensorBase):
    type: Literal["star_tracker"]
    orientation: OrientationSection = Field(OrientationSection(), description="sensor frame S in B; boresight z_S")
    noise_cross_boresight_arcsec: float = Field(0.0, ge=0.0, description="1 sigma, about x_S and y_S")
    noise_about_boresight_arcsec: float = Field(0.0, ge=0.0, description="1 sigma, about z_S")
    sun_exclusion_deg: float = Field(0.0, ge=0.0, le=180.0)
    earth_exclusion_deg: float = Field(0.0, ge=0.0, le=180.0, description="from the central body's limb")


class SunSensorSection(SensorBase):
    type: Literal["sun_sensor"]
    orientation: OrientationSection = Field(OrientationSection(), description="sensor frame S in B; boresight z_S")
    field_of_view_deg: float = Field(60.0, gt=0.0, lt=90.0, description="half-angle")
    noise_deg: float = Field(0.0, ge=0.0, description="1 sigma per angle")


class MagnetometerSection(SensorBase):
    type: Literal["magnetometer"]
    bias_nT: Vector3 = [0.0, 0.0, 0.0]
    noise_nT: float = Field(0.0, ge=0.0, description="1 sigma per sample and axis")
    scale_factor_ppm: Vector3 = [0.0, 0.0, 0.0]
    misalignment_mrad: Annotated[list[float], Field(min_length=6, max_length=6)] = [0.0] * 6
    quantisation_nT: float = Field(0.0, ge=0.0)
    saturation_nT: float | None = Field(None, gt=0.0)


class GpsSection(SensorBase):
    type: Literal["gps"]
    position_noise_m: float = Field(0.0, ge=0.0, description="1 sigma per axis")
    velocity_noise_m_s: float = Field(0.0, ge=0.0, description="1 sigma per axis")


class AccelerometerSection(SensorBase):
    type: Literal["accelerometer"]
    bias_m_s2: Vector3 = [0.0, 0.0, 0.0]
    velocity_random_walk_m_s_rt_s: float = Field(0.0, ge=0.0)
    scale_factor_ppm: Vector3 = [0.0, 0.0, 0.0]
    quantisation_m_s2: float = Field(0.0, ge=0.0)
    saturation_m_s2: float | None = Field(None, gt=0.0)


class RelativeRangeBearingSection(SensorBase):
    """Range, azimuth, elevation (and optionally range rate) of another spacecraft (the ``target``),
    lidar- or camera-like, in the sensor frame S (boresight z_S); no output outside the field of
    view or the range limits."""

    type: Literal["relative_range_bearing"]
    target: str = Field(description="name of another [[spacecraft]] of the scenario")
    orientation: OrientationSection = Field(OrientationSection(), description="sensor frame S in B; boresight z_S")
    position_G_m: Position_m = Field([0.0, 0.0, 0.0], description="where the sensor sits, in the body frame G")
    target_point_m: Vector3 = Field([0.0, 0.0, 0.0], description="point seen, from the target's centre of mass, "
                                                                 "in the target's body frame")
    range_noise_m: float = Field(0.0, ge=0.0, description="1 sigma, added in quadrature to the proportional part")
    range_noise_fraction: float = Field(0.0, ge=0.0, description="1 sigma, as a fraction of the range")
    angle_noise_deg: float = Field(0.0, ge=0.0, description="1 sigma per angle")
    range_bias_m: float = 0.0
    angle_bias_deg: Annotated[list[float], Field(min_length=2, max_length=2)] = Field(
        [0.0, 0.0], description="azimuth, elevation")
    field_of_view_deg: float = Field(180.0, gt=0.0, le=180.0, description="half-cone about the boresight")
    min_range_m: float = Field(0.0, ge=0.0)
    max_range_m: float | None = Field(None, gt=0.0)
    range_rate: bool = Field(False, description="also measure the range rate")
    range_rate_noise_m_s: float = Field(0.0, ge=0.0, description="1 sigma")
    range_rate_bias_m_s: float = 0.0

    @model_validator(mode="after")
    def _ranges(self) -> RelativeRangeBearingSection:
        if self.max_range_m is not None and self.max_range_m <= self.min_range_m:
            raise PydanticCustomError("range", "max_range_m ({high}) must exceed min_range_m ({low})",
                                      {"high": self.max_range_m, "low": self.min_range_m})
        return self


class RelativeGpsSection(SensorBase):
    """Relative GNSS (differential carrier phase): the ``target``'s position and velocity from the
    chaser's, in I, with the noise and bias of the difference."""

    type: Literal["relative_gps"]
    target: str = Field(description="name of another [[spacecraft]] of the scenario")
    position_noise_m: float = Field(0.0, ge=0.0, description="1 sigma per axis")
    velocity_noise_m_s: float = Field(0.0, ge=0.0, description="1 sigma per axis")
    position_bias_m: Vector3 = [0.0, 0.0, 0.0]
    velocity_bias_m_s: Vector3 = [0.0, 0.0, 0.0]


class DockingStatusSection(SensorBase):
    """The capture and latch indicators of a docking mechanism: the state of the docking link
    ``link`` (a ``[[links]]`` name) and whether its latest contact failed to capture."""

    type: Literal["docking_status"]
    link: str = Field(description="name of a [[links]] docking link (its name, or 'CHASER_TARGET')")


class AirDataBiasSection(Section):
    """A constant bias per air-data quantity, in the unit its name gives."""

    altitude_m: float = 0.0
    mach: float = 0.0
    dynamic_pressure_pa: float = 0.0
    airspeed_m_s: float = 0.0
    flight_path_angle_deg: float = 0.0
    angle_of_attack_deg: float = 0.0
    sideslip_deg: float = 0.0
    bank_angle_deg: float = 0.0
    load_factor: float = 0.0

    def si(self) -> np.ndarray:
        """The 9 values in SI, in the sensor's output order (angles in rad)."""
        return np.array([self.altitude_m, self.mach, self.dynamic_pressure_pa, self.airspeed_m_s,
                         math.radians(self.flight_path_angle_deg), math.radians(self.angle_of_attack_deg),
                         math.radians(self.sideslip_deg), math.radians(self.bank_angle_deg), self.load_factor])


_SIGMA = Field(0.0, ge=0.0)


class AirDataNoiseSection(AirDataBiasSection):
    """White noise per air-data quantity: 1 sigma, in the unit its name gives."""

    altitude_m: float = _SIGMA
    mach: float = _SIGMA
    dynamic_pressure_pa: float = _SIGMA
    airspeed_m_s: float = _SIGMA
    flight_path_angle_deg: float = _SIGMA
    angle_of_attack_deg: float = _SIGMA
    sideslip_deg: float = _SIGMA
    bank_angle_deg: float = _SIGMA
    load_factor: float = _SIGMA


class AirDataSection(SensorBase):
    """Air data (a flush air-data system with its navigation): altitude, Mach, dynamic pressure,
    airspeed, flight-path angle, angle of attack, sideslip, bank angle, load factor, from the run's
    flight parameters (needs an atmosphere), with a bias and white noise per quantity."""

    type: Literal["air_data"]
    noise: AirDataNoiseSection = Field(AirDataNoiseSection(), description="1 sigma per quantity, white")
    bias: AirDataBiasSection = Field(AirDataBiasSection(), description="constant, per quantity")
    mach_noise_fraction: float = Field(0.0, ge=0.0, description="1 sigma as a fraction of the Mach number, "
                                                                "added in quadrature to noise.mach")
    dynamic_pressure_noise_fraction: float = Field(0.0, ge=0.0, description="1 sigma as a fraction of q, added in "
                                                                            "quadrature to noise.dynamic_pressure_pa")
    min_dynamic_pressure_pa: float = Field(0.0, ge=0.0, description="no output below this dynamic pressure")


RELATIVE_SENSOR_TYPES = ("relative_range_bearing", "relative_gps")

SensorSection = Annotated[GyroSection | StarTrackerSection | SunSensorSection | MagnetometerSection | GpsSection
                          | AccelerometerSection | RelativeRangeBearingSection | RelativeGpsSection
                          | DockingStatusSection | AirDataSection, Field(discriminator="type")]


class ActuatorBase(Section):
    name: str = Field(pattern=NAME_PATTERN)
    rate_hz: float = Field(gt=0.0, description="update rate; what it applies is held in between")
    delay_s: float = Field(0.0, ge=0.0, description="from command to action, at the actuator's instants")


class CommandErrors(Section):
    """Errors of a vector command: bias, scale factor, white noise, quantisation, saturation."""

    bias: Vector3 = [0.0, 0.0, 0.0]
    scale_factor: Vector3 = [0.0, 0.0, 0.0]
    noise: float = Field(0.0, ge=0.0, description="1 sigma per axis and update")
    quantisation: float = Field(0.0, ge=0.0)


class TorquerSection(ActuatorBase):
    """A generic three-axis torque actuator (ideal by default), in N m."""

    type: Literal["torquer"]
    errors: CommandErrors = CommandErrors()
    max_torque_N_m: float | None = Field(None, gt=0.0, description="per axis")


class ReactionWheelsSection(ActuatorBase):
    """Drive electronics of some of the vehicle's wheels (three orthogonal, a pyramid, ...): the body
    torque command is distributed by the pseudo-inverse of their axes."""

    type: Literal["reaction_wheels"]
    wheels: list[str] = Field(min_length=3, description="names of [[vehicles.NAME.wheels]] entries")
    errors: CommandErrors = CommandErrors()


class MagnetorquersSection(ActuatorBase):
    """Three torque rods along B's axes, in A m^2."""

    type: Literal["magnetorquers"]
    max_dipole_A_m2: float = Field(gt=0.0, description="per rod")
    errors: CommandErrors = CommandErrors()


class ThrusterSection(Section):
    position_G_m: Position_m
    direction_G: Vector3 = Field(description="of the force on the spacecraft (need not be unit length)")

    @model_validator(mode="after")
    def _direction(self) -> ThrusterSection:
        if float(np.linalg.norm(self.direction_G)) < 1e-9:
            raise PydanticCustomError("thruster", "expected a non-zero direction_G")
        return self


class ThrustersSection(ActuatorBase):
    """On/off thrusters with pulse-width modulation; the rate is the PWM period."""

    type: Literal["thrusters"]
    thrust_N: float = Field(gt=0.0)
    specific_impulse_s: float = Field(gt=0.0)
    minimum_impulse_bit_N_s: float = Field(0.0, ge=0.0)
    pwm_resolution_s: float = Field(0.01, gt=0.0)
    command: Literal["force", "torque", "force_and_torque"] = "force_and_torque"
    modulation: Literal["pwm", "proportional"] = Field(
        "pwm", description="pwm: on/off pulses (PWM resolution, minimum impulse bit); proportional: ideal "
                           "throttled thrusters holding their allocated force over the period")
    thrusters: list[ThrusterSection] = Field(min_length=1)
    propellant_kg: float = Field(0.0, ge=0.0, description="burnt from the spacecraft's mass (0: not tracked)")
    tank_radius_m: float = Field(0.0, ge=0.0, description="propellant inertia: a uniform sphere of this radius "
                                                          "at the centre of mass")


ActuatorSection = Annotated[TorquerSection | ReactionWheelsSection | MagnetorquersSection | ThrustersSection,
                            Field(discriminator="type")]


class AttitudeFilterSection(Section):
    """Tuning of the attitude filter (MEKF); by default it takes its noise terms from the sensors."""

    initial_attitude_error_deg: Vector3 = Field(
        [0.0, 0.0, 0.0], description="rotation (B axes) added to the first star-tracker fix, to show convergence")
    initial_attitude_sigma_deg: float = Field(1.0, gt=0.0)
    initial_bias_sigma_deg_h: float = Field(10.0, gt=0.0)


class OrbitFilterSection(Section):
    """Tuning of the position/velocity EKF."""

    # Default 1e-6 m^2/s^3: the filter models the point mass and J2; what it leaves out is mostly the
    # rest of the central field, 9e-5 m/s^2 rms per axis at 7000 km for the Earth (GGM03S beyond J2,
    # evaluated from the shipped coefficients), correlated over ~2 min along the orbit: q ~ sigma^2 tau
    # = 1e-6. Measured (tests/test_orbit_filter_in_the_loop.py): against a degree-20 GGM03S truth the
    # averaged NEES is inside its 99 % chi-square interval; at 1e-8 it was ~750, at 1e-10 (the old
    # default) ~3e7. Raise it for drag or thrust the accelerometer does not measure.
    unmodelled_acceleration_psd: float = Field(
        1e-6, ge=0.0, description="(m/s^2)^2/Hz: white acceleration the filter does not model (see the comment)")
    initial_position_sigma_m: float = Field(100.0, gt=0.0)
    initial_velocity_sigma_m_s: float = Field(1.0, gt=0.0)


class RelativeFilterSection(Section):
    """Tuning of the relative-navigation EKF."""

    # Default 1e-9 m^2/s^3 (a white relative acceleration of 3e-5 m/s/sqrt(s)): the filter models the
    # point mass and J2 of both orbits; what it leaves out at ~1 km is the differential field beyond
    # J2 (its gradient, ~2e-9 1/s^2 for GGM03S at 7000 km, times 1 km: 2e-6 m/s^2, correlated over
    # minutes: q ~ sigma^2 tau ~ 1e-9) and differential drag (1e-7 m/s^2 for like spacecraft at 500 km).
    # Raise it for thrust the filter takes from commands (no accelerometer): the PWM and minimum-bit
    # errors of the thrusters are not in its model.
    acceleration_psd: float = Field(1e-9, ge=0.0, description="m^2/s^3: white relative acceleration "
                                                              "the filter does not model (see the comment)")
    initial_position_sigma_m: float = Field(10.0, gt=0.0)
    initial_velocity_sigma_m_s: float = Field(0.1, gt=0.0)
    stale_after_s: float = Field(60.0, gt=0.0, description="the estimate is flagged invalid after this long "
                                                           "without a relative measurement")


class NavigationSection(Section):
    attitude: Literal["ideal", "filter"] = Field("ideal", description="ideal: the measurements as they are")
    orbit: Literal["none", "ideal", "filter"] = "none"
    star_tracker: str | None = None
    gyro: str | None = None
    gps: str | None = None
    accelerometer: str | None = None
    magnetometer: str | None = None
    attitude_filter: AttitudeFilterSection = AttitudeFilterSection()
    orbit_filter: OrbitFilterSection = OrbitFilterSection()
    relative_gps: str | None = Field(None, description="relative navigation: a relative_gps sensor's name")
    range_bearing: str | None = Field(None, description="relative navigation (filter): a relative_range_bearing "
                                                        "sensor's name")
    relative_filter: RelativeFilterSection = RelativeFilterSection()
    docking_status: str | None = Field(None, description="a docking_status sensor's name: its indicators are the "
                                                          "events' docking_state and docking_failed")
    air_data: str | None = Field(None, description="an air_data sensor's name: its newest measurement gives the "
                                                   "events' mach, altitude_m and dynamic_pressure_pa")


class TranslationModeSection(Section):
    """A mode's translational guidance, relative to the GNC's target in the target's LVLH frame L
    (x_L V-bar, y_L -orbit normal, z_L R-bar: toward the Earth)."""

    type: Literal["hold", "approach", "cw_transfer", "waypoints"] = Field(
        description="hold a point; straight-line approach to a point; CW two-impulse transfer to a point; "
                    "CW transfers through waypoints")
    point_L_m: Vector3 | None = Field(None, description="hold: the point; approach, cw_transfer: where it ends")
    speed_m_s: float | None = Field(None, gt=0.0, description="approach: the cruise speed")
    acceleration_m_s2: float = Field(0.005, gt=0.0, description="approach: to reach and leave the cruise speed")
    duration_s: float | None = Field(None, gt=0.0, description="cw_transfer: the transfer time; hold: complete "
                                                               "after it (none: never)")
    waypoints_L_m: list[Vector3] = Field(default_factory=list, description="waypoints: the points in turn")
    durations_s: list[float] = Field(default_factory=list, description="waypoints: each transfer's time")
    hold_s: float = Field(0.0, ge=0.0, description="waypoints: time held at each before the next transfer")
    burn_acceleration_m_s2: float | None = Field(
        None, gt=0.0, description="cw_transfer, waypoints: the impulses' burn acceleration (default: "
                                  "translation_control.max_force_N over the mass)")

    @model_validator(mode="after")
    def _complete(self) -> TranslationModeSection:
        needs = {"hold": ["point_L_m"], "approach": ["point_L_m", "speed_m_s"],
                 "cw_transfer": ["point_L_m", "duration_s"], "waypoints": []}[self.type]
        missing = [name for name in needs if getattr(self, name) is None]
        if missing:
            raise PydanticCustomError("translation", "translation type '{kind}' needs {missing}",
                                      {"kind": self.type, "missing": ", ".join(missing)})
        if self.type == "waypoints" and (not self.waypoints_L_m
                                         or len(self.waypoints_L_m) != len(self.durations_s)):
            raise PydanticCustomError("translation", "waypoints need waypoints_L_m and one durations_s entry "
                                                     "per waypoint")
        if any(d <= 0.0 for d in self.durations_s):
            raise PydanticCustomError("translation", "durations_s must be positive")
        return self


class TranslationControlSection(Section):
    """The relative-position controller: PD (gains from a natural frequency and damping ratio, the
    CW coupling cancelled) or LQR on the CW model (Bryson's rule: largest acceptable errors and
    acceleration)."""

    controller: Literal["pd", "lqr"] = "pd"
    natural_frequency_hz: float = Field(0.01, gt=0.0, description="pd")
    damping_ratio: float = Field(0.9, gt=0.0, description="pd")
    max_position_error_m: float = Field(1.0, gt=0.0, description="lqr")
    max_velocity_error_m_s: float = Field(0.01, gt=0.0, description="lqr")
    max_acceleration_m_s2: float = Field(1e-3, gt=0.0, description="lqr")
    max_force_N: float | None = Field(None, gt=0.0, description="per body axis (what the thrusters give along it)")


class ModeSection(Section):
    name: str = Field(pattern=NAME_PATTERN)
    guidance: Literal["inertial", "nadir", "sun", "slew"]
    target: OrientationSection = Field(OrientationSection(), description="inertial, slew: R in I; nadir: R in LVLH")
    sun_axis_B: Vector3 = [0.0, 0.0, 1.0]
    max_rate_deg_s: float = Field(1.0, gt=0.0, description="slew")
    max_acceleration_deg_s2: float = Field(0.1, gt=0.0, description="slew")
    momentum_dumping: bool = False
    translation: TranslationModeSection | None = Field(None, description="translational guidance (none: no "
                                                                         "force asked in this mode)")


class EventSection(Section):
    to_mode: str
    at_s: float | None = Field(None, ge=0.0)
    quantity: Literal["mode_time_s", "attitude_error_deg", "rate_deg_s", "wheel_momentum_N_m_s", "range_m",
                      "range_rate_m_s", "relative_speed_m_s", "position_error_m", "velocity_error_m_s",
                      "phase_complete", "docking_state", "docking_failed", "mach", "altitude_m",
                      "dynamic_pressure_pa"] | None = None
    below: float | None = None
    above: float | None = None
    hold_s: float = Field(0.0, ge=0.0)
    from_mode: str | None = None

    @model_validator(mode="after")
    def _one_trigger(self) -> EventSection:
        if (self.at_s is None) == (self.quantity is None):
            raise PydanticCustomError("event", "an event has either at_s or a quantity with below/above")
        if self.quantity is not None and (self.below is None) == (self.above is None):
            raise PydanticCustomError("event", "a condition gives one of below or above")
        return self


class ControlSection(Section):
    """PD or PID on the quaternion error: gains given directly, or from a bandwidth and damping."""

    natural_frequency_hz: float | None = Field(None, gt=0.0)
    damping_ratio: float = Field(0.7, gt=0.0)
    kp_N_m_rad: float | Vector3 | None = None
    kd_N_m_s_rad: float | Vector3 | None = None
    ki_N_m_rad_s: float | Vector3 = 0.0
    max_torque_N_m: float | None = Field(None, gt=0.0)
    gyroscopic_feedforward: bool = True
    momentum_dumping_gain_1_s: float = Field(0.0, ge=0.0)

    @model_validator(mode="after")
    def _gains(self) -> ControlSection:
        direct = self.kp_N_m_rad is not None or self.kd_N_m_s_rad is not None
        if direct == (self.natural_frequency_hz is not None):
            raise PydanticCustomError("control", "give natural_frequency_hz, or kp_N_m_rad and kd_N_m_s_rad")
        if direct and (self.kp_N_m_rad is None or self.kd_N_m_s_rad is None):
            raise PydanticCustomError("control", "kp_N_m_rad and kd_N_m_s_rad go together")
        for gain in (self.kp_N_m_rad, self.kd_N_m_s_rad, self.ki_N_m_rad_s):
            if gain is not None and np.any(np.asarray(gain) < 0.0):
                raise PydanticCustomError("control", "gains must not be negative")
        return self


class GncSection(Section):
    """The spacecraft's GNC computer: the library GNC, or a user's own class."""

    rate_hz: float = Field(10.0, gt=0.0)
    delay_s: float = Field(0.0, ge=0.0, description="from the computer's cycle to the actuators")
    custom_class: str | None = Field(None, description="'module:Class' or 'file.py:Class' (relative to the "
                                                       "scenario file); needs allow_user_code = true")
    allow_user_code: bool = Field(False, description="explicit opt-in to run the named Python class")
    parameters: dict[str, Any] = Field(default_factory=dict, description="passed to the custom class as given")
    navigation: NavigationSection = NavigationSection()
    modes: list[ModeSection] = Field(default_factory=list)
    initial_mode: str | None = None
    events: list[EventSection] = Field(default_factory=list)
    control: ControlSection | None = None
    translation_control: TranslationControlSection | None = Field(
        None, description="the relative-position controller of the modes' translational guidance")
    relative_navigation: Literal["none", "ideal", "filter"] = Field(
        "none", description="the chaser's state relative to `target` in the target's LVLH frame: ideal (relative "
                            "GPS as measured) or filter (EKF on relative GPS and/or range/bearing)")
    target: str | None = Field(None, description="the spacecraft the relative navigation is relative to")

    @model_validator(mode="after")
    def _complete(self) -> GncSection:
        if self.custom_class is not None:
            if not self.allow_user_code:
                raise PydanticCustomError("gnc", "custom_class runs your Python code: set allow_user_code = true "
                                                 "to allow it")
            if ":" not in self.custom_class:
                raise PydanticCustomError("gnc", "custom_class is 'module:Class' or 'file.py:Class'")
            return self
        if not self.modes:
            raise PydanticCustomError("gnc", "the library GNC needs at least one [[spacecraft.gnc.modes]]")
        if self.control is None:
            raise PydanticCustomError("gnc", "the library GNC needs a [spacecraft.gnc.control] table")
        names = [m.name for m in self.modes]
        if self.initial_mode is not None and self.initial_mode not in names:
            raise PydanticCustomError("gnc", "initial_mode {mode!r} is not one of the modes ({names})",
                                      {"mode": self.initial_mode, "names": ", ".join(names)})
        for event in self.events:
            for mode in (event.to_mode, event.from_mode):
                if mode is not None and mode not in names:
                    raise PydanticCustomError("gnc", "an event names mode {mode!r}, not one of the modes ({names})",
                                              {"mode": mode, "names": ", ".join(names)})
        nav = self.navigation
        if nav.star_tracker is None or nav.gyro is None:
            raise PydanticCustomError("gnc", "navigation needs star_tracker and gyro (sensor names)")
        if nav.orbit != "none" and nav.gps is None:
            raise PydanticCustomError("gnc", "orbit navigation needs gps (a sensor name)")
        if any(m.guidance == "nadir" for m in self.modes) and nav.orbit == "none":
            raise PydanticCustomError("gnc", "nadir guidance needs orbit navigation: set navigation.orbit")
        if self.relative_navigation != "none":
            if self.target is None:
                raise PydanticCustomError("gnc", "relative_navigation needs target (a spacecraft's name)")
            if nav.orbit == "none":
                raise PydanticCustomError("gnc", "relative_navigation needs orbit navigation (the target's orbit is "
                                                 "the chaser's minus the relative state): set navigation.orbit")
            if self.relative_navigation == "ideal" and nav.relative_gps is None:
                raise PydanticCustomError("gnc", "relative_navigation = 'ideal' needs navigation.relative_gps "
                                                 "(a sensor name)")
            if nav.relative_gps is None and nav.range_bearing is None:
                raise PydanticCustomError("gnc", "relative_navigation = 'filter' needs navigation.relative_gps "
                                                 "and/or navigation.range_bearing (sensor names)")
        return self

    @model_validator(mode="after")
    def _translation(self) -> GncSection:
        if self.custom_class is not None:
            return self
        translating = [m.name for m in self.modes if m.translation is not None]
        if translating and self.relative_navigation == "none":
            raise PydanticCustomError("gnc", "modes {modes} have translational guidance: it needs "
                                             "relative_navigation and a target", {"modes": ", ".join(translating)})
        if translating and self.translation_control is None:
            raise PydanticCustomError("gnc", "modes with translational guidance need a "
                                             "[spacecraft.gnc.translation_control] table")
        for mode in self.modes:
            section = mode.translation
            if (section is not None and section.type in ("cw_transfer", "waypoints")
                    and section.burn_acceleration_m_s2 is None and self.translation_control.max_force_N is None):
                raise PydanticCustomError("gnc", "mode '{mode}': translation type '{kind}' needs "
                                                 "translation.burn_acceleration_m_s2, or translation_control."
                                                 "max_force_N to take it from",
                                          {"mode": mode.name, "kind": section.type})
        return self


def relative_problems(where: str, sensors: list[Any], vehicle_name: str | None, spacecraft: str,
                      gnc: GncSection | None, names: list[str]) -> list[str]:
    """A spacecraft's relative sensors and relative navigation against the scenario's spacecraft
    ``names``: each ``target`` names another spacecraft; the GNC's sensors look at its target."""
    problems = []
    known = ", ".join(names)
    for k, sensor in enumerate(sensors):
        if sensor.type not in RELATIVE_SENSOR_TYPES:
            continue
        field_name = f"vehicles.{vehicle_name}.sensors[{k}].target" if vehicle_name else f"{where}.sensors[{k}].target"
        if sensor.target not in names:
            problems.append(f"{field_name}: {sensor.target!r} is not a spacecraft of the scenario (spacecraft: "
                            f"{known})")
        elif sensor.target == spacecraft:
            problems.append(f"{field_name}: spacecraft {spacecraft!r} ({where}) is built from this vehicle and cannot "
                            "be its own target")
    if gnc is None or gnc.custom_class is not None or gnc.relative_navigation == "none":
        return problems
    if gnc.target not in names or gnc.target == spacecraft:
        problems.append(f"{where}.gnc.target: expected another spacecraft of the scenario, got {gnc.target!r} "
                        f"(spacecraft: {known})")
    by_name = {s.name: s for s in sensors}
    for kind, name in (("relative_gps", gnc.navigation.relative_gps),
                       ("relative_range_bearing", gnc.navigation.range_bearing)):
        if name is None:
            continue
        key = "relative_gps" if kind == "relative_gps" else "range_bearing"
        sensor = by_name.get(name)
        if sensor is None:
            problems.append(f"{where}.gnc.navigation.{key}: the vehicle has no sensor {name!r} "
                            f"(its sensors: {', '.join(by_name) or 'none'})")
        elif sensor.type != kind:
            problems.append(f"{where}.gnc.navigation.{key}: sensor {name!r} is a {sensor.type}, not a {kind}")
        elif sensor.target != gnc.target:
            problems.append(f"{where}.gnc.navigation.{key}: sensor {name!r} looks at {sensor.target!r}, not at the "
                            f"GNC's target {gnc.target!r}")
    return problems
