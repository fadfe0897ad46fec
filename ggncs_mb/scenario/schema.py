"""The scenario file's schema: pydantic models that are also the Python API.

Fields not in SI name their unit (``semi_major_axis_km``, ``omega_B_deg_s``); the models convert
to SI in their ``*_si`` helpers, so everything downstream works in SI. Unknown keys are errors.

Layout of a scenario (TOML)::

    [scenario]          name, description
    epoch_utc           ISO date-time (UTC)
    [central_body]      which body, Earth-orientation parameters
    [environment]       gravity model (later: atmosphere, radiation, third bodies, ...)
    [vehicles.NAME]     shared spacecraft definitions (a rigid bus now; appendages, wheels,
                        sensors, actuators and GNC are added to the same table later)
    [[spacecraft]]      instances: a name, a vehicle (or an inline body), orbit and attitude
    [simulation]        duration, solver, step or tolerances, output rate
    [outputs]           channels, plots, CSV export
"""

from __future__ import annotations

import contextlib
import copy
import itertools
import math
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, PrivateAttr, field_validator, model_validator
from pydantic_core import PydanticCustomError

from ..environment.planets import PLANETS, ExponentialAtmosphereConstants, Planet, get_planet
from ..frames.kepler import kepler_to_cartesian, mean_to_true_anomaly
from ..frames.quaternion import matrix_to_quat
from ..frames.rotation import EULER_SEQUENCES, euler_to_matrix
from ..frames.time import TimeScaleError, parse_utc
from .aero_schema import AerodynamicsSection
from .avionics_schema import ActuatorSection, GncSection, SensorSection, relative_problems
from .docking_schema import DockingLinkSection, DockingPortSection
from .engine_schema import EngineSection, UserLoadSection, engine_problems, user_load_problems
from .parachute_schema import ParachuteSection, mode_trigger_problems, parachute_problems
from .schema_base import NAME_PATTERN, OrientationSection, Position_m, Section, Vector3
from .stop_schema import StopSection, event_source_problem, stop_problems

MAX_BODY_RATE_DEG_S = 36_000.0  # 100 revolutions per second; the fastest spin-stabilised craft turn at ~1
MAX_NAME_LENGTH = 100  # the results file names are made from it; a file name has at most 255 bytes


class MetaSection(Section):
    name: str = Field(min_length=1, description="short name, used for the results folder")
    description: str = ""

    @field_validator("name")
    @classmethod
    def _name_is_a_file_name(cls, value: str) -> str:
        if any(c in value for c in '/\\:*?"<>|') or value.strip() != value:
            raise PydanticCustomError("name", "expected a name usable as a folder name (no / \\ : * ? \" < > |)")
        if any(ord(c) < 32 or ord(c) == 127 for c in value) or not value.strip("."):
            raise PydanticCustomError("name", "expected a name usable as a folder name (no control characters, "
                                              "not only dots)")
        if len(value) > MAX_NAME_LENGTH:
            raise PydanticCustomError("name", f"expected at most {MAX_NAME_LENGTH} characters (it names the "
                                              f"results files), got {len(value)}")
        return value


class CustomBodySection(Section):
    """A central body that is not in the library (an asteroid, a moon): its constants, SI or named units."""

    label: str = "custom"
    gm_m3_s2: float = Field(gt=0.0)
    equatorial_radius_km: float = Field(gt=0.0)
    flattening: float = Field(0.0, ge=0.0, lt=1.0)
    rotation_period_h: float = Field(description="sidereal rotation period; negative for retrograde rotation")
    pole_ra_deg: float = 0.0
    pole_dec_deg: float = Field(90.0, ge=-90.0, le=90.0)
    prime_meridian_deg: float = Field(0.0, description="at J2000.0")
    zonal_j: list[float] = Field(default_factory=list, description="[J2, J3, ...], unnormalised")
    atmosphere_rho0_kg_m3: float | None = Field(None, gt=0.0)
    atmosphere_scale_height_km: float | None = Field(None, gt=0.0)
    ephemeris_body: str | None = Field(None, description="DE421 body whose position it shares, for the Sun's")

    @field_validator("rotation_period_h")
    @classmethod
    def _period_not_zero(cls, value: float) -> float:
        if value == 0.0:
            raise PydanticCustomError("period", "expected a non-zero rotation period")
        return value

    def planet(self) -> Planet:
        deg = math.pi / 180.0
        atmosphere = None
        if self.atmosphere_rho0_kg_m3 is not None and self.atmosphere_scale_height_km is not None:
            atmosphere = ExponentialAtmosphereConstants(self.atmosphere_rho0_kg_m3, 0.0,
                                                        self.atmosphere_scale_height_km * 1e3)
        return Planet(
            name=self.label, gm=self.gm_m3_s2, gravity_radius=self.equatorial_radius_km * 1e3,
            equatorial_radius=self.equatorial_radius_km * 1e3, flattening=self.flattening,
            rotation_rate=2 * math.pi / (self.rotation_period_h * 3600.0),
            normalized_zonal_c={n + 2: -j / math.sqrt(2 * (n + 2) + 1) for n, j in enumerate(self.zonal_j)},
            pole_ra=self.pole_ra_deg * deg, pole_dec=self.pole_dec_deg * deg,
            prime_meridian_at_j2000=self.prime_meridian_deg * deg, exponential_atmosphere=atmosphere,
            ephemeris_name=self.ephemeris_body)


class CentralBodySection(Section):
    name: Literal[(*PLANETS, "custom")] = "earth"  # type: ignore[valid-type]
    custom: CustomBodySection | None = Field(None, description="the constants when name = 'custom'")
    rotation_model: Literal["iau2006", "uniform"] | None = Field(
        None, description="planet-fixed frame model; default: the body's own (iau2006 for the Earth)")
    dut1_s: float = Field(0.0, ge=-0.9, le=0.9, description="UT1 - UTC in s (IERS Bulletin A)")
    polar_motion_arcsec: Annotated[list[float], Field(min_length=2, max_length=2)] = [0.0, 0.0]

    @model_validator(mode="after")
    def _consistent(self) -> CentralBodySection:
        if (self.name == "custom") != (self.custom is not None):
            raise PydanticCustomError("custom", "a [central_body.custom] table goes with name = 'custom' only")
        if self.rotation_model == "iau2006" and self.planet().rotation_model != "iau2006":
            raise PydanticCustomError("model", "the iau2006 rotation model exists for the Earth only")
        return self

    def planet(self) -> Planet:
        """The constants of the central body."""
        return self.custom.planet() if self.custom is not None else get_planet(self.name)


class GravitySection(Section):
    model: Literal["none", "point_mass", "zonal", "spherical_harmonics"] = Field(
        "zonal", description="'none': no central gravity (a free-floating system, e.g. the seed's 4.3 test)")
    degree: int = Field(2, ge=2, le=120, description="zonal: highest J_n (2..6); spherical_harmonics: degree")
    order: int | None = Field(None, ge=0, description="spherical_harmonics: order (default: the degree)")
    coefficients_file: str | None = Field(
        None, description="spherical_harmonics: coefficient file (GGM03S format); default: the body's shipped one")
    gravity_gradient_torque: bool = False
    update_interval_s: float = Field(10.0, gt=0.0, description="of the held harmonics and gravity-gradient torque")

    @model_validator(mode="after")
    def _degree_fits(self) -> GravitySection:
        if self.model == "zonal" and self.degree > 6:
            raise PydanticCustomError("degree", "zonal terms go to J6; use model = 'spherical_harmonics' beyond")
        if self.order is not None and self.order > self.degree:
            raise PydanticCustomError("order", "expected order <= degree")
        return self


class ThirdBodySection(Section):
    bodies: list[Literal["sun", "moon", "mercury", "venus", "earth", "mars", "jupiter", "saturn", "uranus",
                         "neptune", "pluto"]] = Field(default_factory=list)
    update_interval_s: float = Field(60.0, gt=0.0)


class AtmosphereSection(Section):
    model: Literal["none", "exponential", "us76", "nrlmsis", "tabulated"] = "none"
    f107_sfu: float = Field(150.0, gt=0.0, description="nrlmsis: daily F10.7 of the previous day")
    f107a_sfu: float = Field(150.0, gt=0.0, description="nrlmsis: 81-day mean F10.7")
    ap: list[float] = Field([4.0], description="nrlmsis: daily Ap, or the model's 7-value Ap history")
    nrlmsis_version: Literal[2.0, 2.1] = 2.1
    rho0_kg_m3: float | None = Field(None, gt=0.0, description="exponential: density at h0 (default: the body's; "
                                     "the Earth's with neither this nor scale_height_km: Vallado's bands, 0-1000 km)")
    h0_km: float = 0.0
    scale_height_km: float | None = Field(None, gt=0.0)
    table: Literal["mars_gram_nominal", "earth_gram_nominal"] | None = Field(
        None, description="tabulated: a shipped column (default: the body's)")
    table_file: str | None = Field(None, description="tabulated: own column file instead")
    table_columns: Annotated[list[str], Field(min_length=3, max_length=3)] | None = Field(
        None, description="altitude [km], density [kg/m^3], temperature [K] column names of table_file")
    height_reference: Literal["ellipsoid", "areoid"] | None = Field(
        None, description="the surface the model's altitudes are heights above: 'ellipsoid' (the body's "
        "reference ellipsoid, geodetic height) or 'areoid' (Mars only: the MOLA areoid, the zero of "
        "Mars-GRAM's HgtMOLA); default 'areoid' about Mars, 'ellipsoid' elsewhere")
    corotating: bool = True
    density_scale: float = Field(1.0, gt=0.0)
    update_interval_s: float = Field(10.0, gt=0.0)

    @field_validator("ap")
    @classmethod
    def _ap_shape(cls, value: list[float]) -> list[float]:
        if len(value) not in (1, 7) or any(v < 0 for v in value):
            raise PydanticCustomError("ap", "expected 1 or 7 non-negative Ap values")
        return value

    @model_validator(mode="after")
    def _table_given(self) -> AtmosphereSection:
        if self.table_file is not None and self.table_columns is None:
            raise PydanticCustomError("table", "table_file needs table_columns = [altitude, density, temperature]")
        return self


class MagneticFieldSection(Section):
    model: Literal["none", "dipole", "igrf"] = "none"
    degree: int = Field(13, ge=1, le=13, description="igrf")
    dipole_moment_wb_m: float = Field(7.96e15, gt=0.0, description="dipole (seed Test 2 default)")
    dipole_pole_lat_deg: float = Field(78.60, ge=-90.0, le=90.0)
    dipole_pole_lon_deg: float = 289.55
    dipole_reference_year: float = 1975.0
    dipole_westward_drift_deg_per_year: float = 0.014
    update_interval_s: float = Field(10.0, gt=0.0)


class SolarRadiationSection(Section):
    pressure: bool = Field(False, description="solar radiation pressure on the spacecraft surfaces")
    shadow: Literal["none", "cylindrical", "conical"] = "conical"
    flux_1au_w_m2: float = Field(1361.0, gt=0.0)
    update_interval_s: float = Field(10.0, gt=0.0)


class EnvironmentSection(Section):
    gravity: GravitySection = GravitySection()
    ephemeris: Literal["low_order", "de421"] | None = Field(
        None, description="Sun, Moon and planets; default low_order about the Earth, de421 elsewhere")
    third_body: ThirdBodySection = ThirdBodySection()
    atmosphere: AtmosphereSection = AtmosphereSection()
    magnetic_field: MagneticFieldSection = MagneticFieldSection()
    solar_radiation: SolarRadiationSection = SolarRadiationSection()


class FacetSection(Section):
    area_m2: float = Field(gt=0.0)
    normal_B: Vector3 = Field(description="outward normal in B (need not be unit length)")
    center_B_m: Position_m = Field(description="from the centre of mass, in B")
    absorbed: float = Field(1.0, ge=0.0, le=1.0)
    specular: float = Field(0.0, ge=0.0, le=1.0)
    diffuse: float = Field(0.0, ge=0.0, le=1.0)

    @model_validator(mode="after")
    def _physical(self) -> FacetSection:
        if not any(self.normal_B):
            raise PydanticCustomError("normal", "expected a non-zero normal_B")
        if abs(self.absorbed + self.specular + self.diffuse - 1.0) > 1e-9:
            raise PydanticCustomError("optics", "expected absorbed + specular + diffuse = 1")
        return self


class SurfaceSection(Section):
    """The outer surface for drag and radiation pressure."""

    model: Literal["cannonball", "facets", "mesh"]
    area_m2: float | None = Field(None, gt=0.0, description="cannonball cross-section")
    drag_coefficient: float = Field(2.2, gt=0.0)
    reflectivity_coefficient: float = Field(1.3, ge=0.0, le=2.0, description="cannonball Cr")
    facets: list[FacetSection] = Field(default_factory=list)
    mesh_file: str | None = Field(None, description="STL/OBJ/PLY read by trimesh, relative to the scenario file")
    mesh_scale: float = Field(1.0, gt=0.0, description="mesh length unit in metres (0.001 for millimetres)")
    absorbed: float = Field(1.0, ge=0.0, le=1.0, description="mesh facets' optical fractions")
    specular: float = Field(0.0, ge=0.0, le=1.0)
    diffuse: float = Field(0.0, ge=0.0, le=1.0)

    @model_validator(mode="after")
    def _complete(self) -> SurfaceSection:
        needs = {"cannonball": self.area_m2 is not None, "facets": bool(self.facets),
                 "mesh": self.mesh_file is not None}
        what = {"cannonball": "area_m2", "facets": "at least one [[facets]] entry", "mesh": "mesh_file"}
        if not needs[self.model]:
            raise PydanticCustomError("surface", "model = '{model}' needs {what}",
                                      {"model": self.model, "what": what[self.model]})
        if self.model == "mesh" and abs(self.absorbed + self.specular + self.diffuse - 1.0) > 1e-9:
            raise PydanticCustomError("optics", "expected absorbed + specular + diffuse = 1")
        return self


class MeshMassSection(Section):
    """Mass properties from a closed triangle mesh (STL, OBJ, PLY through trimesh), coordinates in G."""

    file: str = Field(description="relative to the scenario file")
    scale: float = Field(1.0, gt=0.0, description="mesh length unit in metres (0.001 for millimetres)")
    density_kg_m3: float | None = Field(None, gt=0.0)
    mass_kg: float | None = Field(None, gt=0.0, description="instead of the density: the total mass")

    @model_validator(mode="after")
    def _one(self) -> MeshMassSection:
        if (self.density_kg_m3 is None) == (self.mass_kg is None):
            raise PydanticCustomError("mesh", "give density_kg_m3 or mass_kg, one of them")
        return self


class RigidBodySection(Section):
    """A rigid body whose body frame B has its origin at the centre of mass (axes those of G)."""

    mass_kg: float | None = Field(None, gt=0.0)
    inertia_kg_m2: list[list[float]] | list[float] | None = Field(
        None, description="about the centre of mass in B: 3x3 tensor, [Ixx, Iyy, Izz] or "
                          "[Ixx, Iyy, Izz, Ixy, Ixz, Iyz] with tensor entries (Ixy = -integral of x y dm)")
    mesh: MeshMassSection | None = Field(None, description="mass properties from a mesh, instead of the above")

    center_of_mass_G_m: Position_m = Field([0.0, 0.0, 0.0], description="of the central body, in its geometric "
                                        "frame G (whose axes are the body axes B)")
    surface: SurfaceSection | None = Field(None, description="for drag and radiation pressure")
    reference_length_m: float = Field(1.0, gt=0.0, description="for the reynolds and knudsen output channels")
    nose_radius_m: float = Field(1.0, gt=0.0, description="for the Sutton-Graves heat_flux output channel")
    magnetic_dipole_A_m2: Vector3 = Field([0.0, 0.0, 0.0], description="residual dipole, in B")

    @field_validator("inertia_kg_m2")
    @classmethod
    def _inertia_is_physical(cls, value: list) -> list:
        matrix = inertia_matrix(value)
        if not np.all(np.isfinite(matrix)):
            raise PydanticCustomError("inertia", "expected finite numbers")
        if not np.allclose(matrix, matrix.T, rtol=1e-9, atol=0.0):
            raise PydanticCustomError("inertia", "expected a symmetric inertia tensor")
        moments = np.linalg.eigvalsh(matrix)
        if moments[0] <= 0.0:
            raise PydanticCustomError(
                "inertia", "expected a positive definite inertia tensor; principal moments are {moments}",
                {"moments": ", ".join(f"{m:.6g}" for m in moments)})
        slack = 1e-9 * moments[2]
        if moments[0] + moments[1] < moments[2] - slack:
            raise PydanticCustomError(
                "inertia", "principal moments {moments} break the triangle inequality "
                "(I1 + I2 >= I3 holds for every real body)",
                {"moments": ", ".join(f"{m:.6g}" for m in moments)})
        return value

    @model_validator(mode="after")
    def _mass_properties_given(self) -> RigidBodySection:
        if self.mesh is None:
            if self.mass_kg is None or self.inertia_kg_m2 is None:
                raise PydanticCustomError("body", "expected mass_kg and inertia_kg_m2, or a [mesh] table")
        elif self.mass_kg is not None or self.inertia_kg_m2 is not None or any(self.center_of_mass_G_m):
            raise PydanticCustomError("body", "a [mesh] table gives the mass, inertia and centre of mass: "
                                              "leave mass_kg, inertia_kg_m2 and center_of_mass_G_m out")
        return self

    @property
    def inertia_si(self) -> np.ndarray:
        return inertia_matrix(self.inertia_kg_m2)

    def mass_properties(self, base_dir: Path | None = None) -> tuple[float, np.ndarray, np.ndarray]:
        """(mass kg, inertia about the centre of mass in B kg m^2, centre of mass in G m)."""
        if self.mesh is None:
            return float(self.mass_kg), self.inertia_si, np.asarray(self.center_of_mass_G_m, dtype=float)
        from ..bodies.mesh_mass import mesh_mass_properties

        path = Path(self.mesh.file)
        if not path.is_absolute() and base_dir is not None:
            path = base_dir / path
        return mesh_mass_properties(path, self.mesh.scale, self.mesh.density_kg_m3, self.mesh.mass_kg)


def inertia_matrix(value: list) -> np.ndarray:
    """3x3 inertia tensor from the three accepted forms; raises a schema error for others."""
    arr = np.asarray(value, dtype=float)
    if arr.shape == (3, 3):
        return arr
    if arr.shape == (3,):
        return np.diag(arr)
    if arr.shape == (6,):
        ixx, iyy, izz, ixy, ixz, iyz = arr
        return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    raise PydanticCustomError(
        "inertia", "expected a 3x3 matrix, 3 principal moments or 6 components; got shape {shape}",
        {"shape": str(arr.shape)})


class DriveSection(Section):
    """A solar-array drive: a servo that makes the joint angle follow a commanded profile.

    The motor torque is ``stiffness * (angle_ref - angle) + damping * (rate_ref - rate)``; the
    reference is re-evaluated every ``update_interval_s`` and held in between, as a drive
    electronics' command would be. ``mode = 'rate'`` turns the reference at a constant rate from
    the joint's initial angle; ``mode = 'angle'`` follows piecewise-linear (time, angle) points,
    holding the last one.
    """

    mode: Literal["rate", "angle"]
    rate_deg_s: float = 0.0
    profile_s_deg: list[Annotated[list[float], Field(min_length=2, max_length=2)]] = Field(
        default_factory=list, description="angle mode: [[t_s, angle_deg], ...], times increasing")
    stiffness_N_m_rad: float = Field(gt=0.0, description="servo stiffness")
    damping_N_m_s_rad: float = Field(0.0, ge=0.0, description="servo damping")
    update_interval_s: float = Field(0.01, gt=0.0)

    @model_validator(mode="after")
    def _profile(self) -> DriveSection:
        if self.mode == "angle":
            if not self.profile_s_deg:
                raise PydanticCustomError("drive", "an angle-mode drive needs profile_s_deg = [[t_s, angle_deg], ...]")
            times = [point[0] for point in self.profile_s_deg]
            if any(b <= a for a, b in itertools.pairwise(times)) or times[0] < 0.0:
                raise PydanticCustomError("drive", "profile_s_deg times must start at or after 0 and increase")
        elif self.profile_s_deg:
            raise PydanticCustomError("drive", "profile_s_deg belongs to mode = 'angle'")
        return self


class JointSection(Section):
    """Where and how an appendage is attached: the joint frame J in the central body's G frame.

    ``fixed`` (0 DOF) or ``revolute`` about the joint's z axis. A revolute joint is ``locked`` at
    ``angle_deg`` (the seed's example), ``free``, ``spring`` (a torsional spring and damper about
    the rest angle) or ``driven`` (a [drive] table). ``angle_deg`` and ``rate_deg_s`` are its initial
    angle and rate. The appendage frame A is the joint frame turned by the joint angle about z.
    """

    type: Literal["fixed", "revolute"] = "fixed"
    position_G_m: Position_m = [0.0, 0.0, 0.0]
    orientation: OrientationSection = OrientationSection()
    state: Literal["locked", "free", "spring", "driven"] = "locked"
    angle_deg: float = 0.0
    rate_deg_s: float = 0.0
    stiffness_N_m_rad: float = Field(0.0, ge=0.0, description="spring joints")
    damping_N_m_s_rad: float = Field(0.0, ge=0.0, description="spring joints")
    rest_angle_deg: float = Field(0.0, description="spring joints: angle of zero spring torque")
    drive: DriveSection | None = None

    @model_validator(mode="after")
    def _consistent(self) -> JointSection:
        if self.type == "fixed" and (self.state != "locked" or self.rate_deg_s != 0.0 or self.angle_deg != 0.0):
            raise PydanticCustomError("joint", "a fixed joint has no angle, rate or state; use type = 'revolute'")
        if self.state == "spring" and self.stiffness_N_m_rad == 0.0 and self.damping_N_m_s_rad == 0.0:
            raise PydanticCustomError("joint", "a spring joint needs stiffness_N_m_rad or damping_N_m_s_rad > 0")
        if self.state != "spring" and (self.stiffness_N_m_rad or self.damping_N_m_s_rad or self.rest_angle_deg):
            raise PydanticCustomError("joint", "stiffness, damping and rest angle belong to state = 'spring'")
        if (self.state == "driven") != (self.drive is not None):
            raise PydanticCustomError("joint", "a [drive] table goes with state = 'driven', and only with it")
        if self.state == "locked" and self.rate_deg_s != 0.0:
            raise PydanticCustomError("joint", "a locked joint has no rate")
        return self

    @property
    def moves(self) -> bool:
        """A degree of freedom of its own (free, spring or driven)."""
        return self.type == "revolute" and self.state != "locked"


class WheelSection(Section):
    """A momentum or reaction wheel: an axisymmetric rotor spinning on its axis relative to the body.

    Its motor torque (commanded by the GNC, issue 5, or by a ``wheel_torque`` load) acts on the
    rotor and, opposite, on the body; viscous friction opposes the speed relative to the body.
    """

    name: str = Field(pattern=NAME_PATTERN)
    position_G_m: Position_m = [0.0, 0.0, 0.0]
    axis_G: Vector3
    mass_kg: float = Field(gt=0.0)
    spin_inertia_kg_m2: float = Field(gt=0.0, description="about the spin axis")
    transverse_inertia_kg_m2: float = Field(gt=0.0, description="about any axis across the spin axis, "
                                                                "through the rotor's centre of mass")
    speed_rpm: float = Field(0.0, description="initial speed relative to the body")
    viscous_friction_N_m_s_rad: float = Field(0.0, ge=0.0)
    max_torque_N_m: float | None = Field(None, gt=0.0)
    max_speed_rpm: float | None = Field(None, gt=0.0)

    @field_validator("axis_G")
    @classmethod
    def _axis(cls, value: list[float]) -> list[float]:
        if float(np.linalg.norm(value)) < 1e-9:
            raise PydanticCustomError("axis", "expected a non-zero spin axis")
        return value

    @model_validator(mode="after")
    def _rotor(self) -> WheelSection:
        if self.spin_inertia_kg_m2 > 2.0 * self.transverse_inertia_kg_m2 * (1 + 1e-12):
            raise PydanticCustomError("wheel", "an axisymmetric rotor has spin inertia at most twice its transverse "
                                               "inertia (triangle inequality)")
        return self

    @property
    def axis_unit_G(self) -> np.ndarray:
        axis = np.asarray(self.axis_G, dtype=float)
        return axis / np.linalg.norm(axis)


class AppendageSection(Section):
    """A rigid or flexible appendage of the central body."""

    name: str = Field(pattern=NAME_PATTERN)
    type: Literal["rigid", "flexible"]
    joint: JointSection = JointSection()
    # rigid
    mass_kg: float | None = Field(None, gt=0.0)
    inertia_kg_m2: list[list[float]] | list[float] | None = Field(None, description="about its centre of mass, in A")
    center_of_mass_A_m: Position_m = [0.0, 0.0, 0.0]
    orientation_in_joint: OrientationSection = Field(
        OrientationSection(), description="the appendage's own axes (of its inertia, centre of mass or mode set) "
                                          "relative to its joint frame; default: the same")
    # flexible: a mode-set file, or NASTRAN normal-modes results
    modes_file: str | None = Field(None, description="mode set (ggncs HDF5), relative to the scenario file")
    nastran_bdf: str | None = Field(None, description="NASTRAN input deck of a SOL 103 run")
    nastran_op2: str | None = Field(None, description="its OP2 results")
    nastran_units: Literal["m-kg-s", "mm-kg-s", "mm-t-s", "in-lbf-s", "ft-slug-s"] | None = Field(
        None, description="the deck's unit system (default: its PARAM,UNITSYS; both and different is an error)")
    interface_grid: int | None = Field(None, description="NASTRAN grid where the appendage attaches "
                                                         "(default: the one clamped grid)")
    mode_count: int | None = Field(None, ge=1)
    modes_band_hz: Annotated[list[float], Field(min_length=2, max_length=2)] | None = None
    damping_ratio: float | list[float] | None = Field(None, description="one for all modes or one per mode")
    output_grids: list[int] = Field(default_factory=list, description="grids whose elastic displacement, "
                                    "velocity and acceleration are output channels (in the joint frame's axes "
                                    "when orientation_in_joint turns the appendage)")

    @model_validator(mode="after")
    def _complete(self) -> AppendageSection:
        if self.type == "rigid":
            if self.mass_kg is None or self.inertia_kg_m2 is None:
                raise PydanticCustomError("appendage", "a rigid appendage needs mass_kg and inertia_kg_m2")
            RigidBodySection._inertia_is_physical(self.inertia_kg_m2)
        else:
            nastran = (self.nastran_bdf, self.nastran_op2)
            if (self.modes_file is None) == all(v is None for v in nastran):
                raise PydanticCustomError("appendage", "a flexible appendage needs modes_file, or nastran_bdf and "
                                                       "nastran_op2 (with nastran_units unless the deck has "
                                                       "PARAM,UNITSYS), one of the two")
            if self.modes_file is None and any(v is None for v in nastran):
                raise PydanticCustomError("appendage", "nastran_bdf and nastran_op2 go together")
        damping = self.damping_ratio
        if damping is not None and any(d < 0 for d in np.atleast_1d(damping)):
            raise PydanticCustomError("appendage", "damping ratios must not be negative")
        return self


    @property
    def C_JA(self) -> np.ndarray:
        """Its own axes A to its joint frame J (the frame the joint turns)."""
        return self.orientation_in_joint.matrix()

    @property
    def center_of_mass_J_m(self) -> np.ndarray:
        """A rigid appendage's centre of mass from the joint point, in the joint frame."""
        return self.C_JA @ np.asarray(self.center_of_mass_A_m, dtype=float)

    @property
    def inertia_J(self) -> np.ndarray:
        """A rigid appendage's inertia about its centre of mass, in the joint frame."""
        C = self.C_JA
        return C @ inertia_matrix(self.inertia_kg_m2) @ C.T


class VehicleDefinition(Section):
    """A spacecraft type that instances refer to by name: the rigid central body and its appendages."""

    body: RigidBodySection
    appendages: list[AppendageSection] = Field(default_factory=list)
    wheels: list[WheelSection] = Field(default_factory=list)
    sensors: list[SensorSection] = Field(default_factory=list)
    actuators: list[ActuatorSection] = Field(default_factory=list)
    docking_ports: list[DockingPortSection] = Field(default_factory=list)
    aerodynamics: AerodynamicsSection | None = None
    parachutes: list[ParachuteSection] = Field(default_factory=list)
    engines: list[EngineSection] = Field(default_factory=list)
    user_loads: list[UserLoadSection] = Field(default_factory=list)

    @model_validator(mode="after")
    def _unique_names(self) -> VehicleDefinition:
        parachute_problems(self.parachutes)
        engine_problems(self.engines, [p.name for p in self.parachutes])
        user_load_problems(self.user_loads)
        if self.engines and self.is_tree:
            raise PydanticCustomError(
                "engine", "engines {names} burn propellant on a spacecraft with moving joints or wheels: the mass "
                "update of a kinematic tree is not supported yet", {"names": ", ".join(e.name for e in self.engines)})
        ports = [p.name for p in self.docking_ports]
        if len(set(ports)) < len(ports):
            raise PydanticCustomError("port", "docking port names must be unique; repeated: {names}",
                                      {"names": ", ".join(sorted({n for n in ports if ports.count(n) > 1}))})
        appendages = {a.name: a for a in self.appendages}
        for port in self.docking_ports:
            if port.appendage is not None and port.appendage not in appendages:
                raise PydanticCustomError("port", "docking port {port}: no appendage {name} (appendages: {known})",
                                          {"port": repr(port.name), "name": repr(port.appendage),
                                           "known": ", ".join(appendages) or "none"})
            if port.appendage is not None and appendages[port.appendage].type != "rigid":
                raise PydanticCustomError(
                    "port", "docking port {port}: appendage {name} is flexible; ports go on the central body or "
                    "a rigid appendage (an FFRF body's points carry no frame; a port at a flexible appendage's "
                    "interface is on the central body)", {"port": repr(port.name), "name": repr(port.appendage)})
        names = [a.name for a in self.appendages] + [w.name for w in self.wheels]
        duplicated = sorted({n for n in names if names.count(n) > 1})
        if duplicated:
            raise PydanticCustomError("appendage", "appendage and wheel names must be unique; repeated: {names}",
                                      {"names": ", ".join(duplicated)})
        names = [s.name for s in self.sensors] + [a.name for a in self.actuators]
        duplicated = sorted({n for n in names if names.count(n) > 1})
        if duplicated:
            raise PydanticCustomError("avionics", "sensor and actuator names must be unique; repeated: {names}",
                                      {"names": ", ".join(duplicated)})
        wheels = {w.name for w in self.wheels}
        for actuator in self.actuators:
            if actuator.type == "reaction_wheels":
                unknown = [name for name in actuator.wheels if name not in wheels]
                if unknown:
                    raise PydanticCustomError(
                        "avionics", "reaction wheels {name} name wheels that the vehicle has not: {unknown} "
                        "(its wheels: {known})", {"name": repr(actuator.name), "unknown": ", ".join(unknown),
                                                  "known": ", ".join(sorted(wheels)) or "none"})
            if actuator.type == "thrusters" and actuator.propellant_kg > 0.0 and self.is_tree:
                raise PydanticCustomError(
                    "avionics", "thrusters {name} burn propellant on a spacecraft with moving joints or wheels: "
                    "the mass update of a kinematic tree is not supported yet (set propellant_kg = 0)",
                    {"name": repr(actuator.name)})
        torque_users = [a.name for a in self.actuators if a.type in ("torquer", "reaction_wheels")]
        if len(torque_users) > 1:
            raise PydanticCustomError("avionics", "more than one actuator follows the torque command: {names}",
                                      {"names": ", ".join(torque_users)})
        return self

    @property
    def build_kind(self) -> str:
        """How exudyn holds it: 'node', 'tree' or 'joints', as :func:`ggncs_mb.builds.choose_build`
        (the one place that decides it) gives it."""
        from ..builds.choice import choose_build

        return choose_build(self).kind

    @property
    def is_tree(self) -> bool:
        """Built as a kinematic tree (minimal coordinates): rigid appendages on moving joints, or wheels."""
        return self.build_kind == "tree"


class KeplerOrbit(Section):
    """Osculating elements in the inertial frame I of the central body (elliptic orbits)."""

    type: Literal["kepler"]
    semi_major_axis_km: float = Field(gt=0.0)
    eccentricity: float = Field(ge=0.0, lt=1.0, description="elliptic orbits: 0 <= e < 1")
    inclination_deg: float = Field(ge=0.0, le=180.0)
    raan_deg: float = 0.0
    arg_periapsis_deg: float = 0.0
    true_anomaly_deg: float | None = None
    mean_anomaly_deg: float | None = None

    @model_validator(mode="after")
    def _one_anomaly(self) -> KeplerOrbit:
        if self.true_anomaly_deg is not None and self.mean_anomaly_deg is not None:
            raise PydanticCustomError("anomaly", "give true_anomaly_deg or mean_anomaly_deg, not both")
        return self

    @property
    def periapsis_radius_m(self) -> float:
        return self.semi_major_axis_km * 1e3 * (1.0 - self.eccentricity)

    def state_si(self, mu: float) -> tuple[np.ndarray, np.ndarray]:
        if self.mean_anomaly_deg is not None:
            nu = float(mean_to_true_anomaly(math.radians(self.mean_anomaly_deg), self.eccentricity))
        else:
            nu = math.radians(self.true_anomaly_deg or 0.0)
        elements = [self.semi_major_axis_km * 1e3, self.eccentricity, math.radians(self.inclination_deg),
                    math.radians(self.raan_deg), math.radians(self.arg_periapsis_deg), nu]
        return kepler_to_cartesian(elements, mu)


class CartesianOrbit(Section):
    """Position and velocity in the inertial frame I of the central body."""

    type: Literal["cartesian"]
    position_km: Vector3
    velocity_km_s: Vector3

    def state_si(self, mu: float) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.position_km) * 1e3, np.asarray(self.velocity_km_s) * 1e3


class RelativeOrbit(Section):
    """Position and velocity relative to another spacecraft (``to``), in that spacecraft's LVLH frame
    L at the epoch (:func:`ggncs_mb.frames.orbital.lvlh_frame`: z_L to nadir, y_L opposite the orbit
    normal, x_L along the velocity of a circular orbit). ``velocity_L_m_s`` is the rate of
    ``position_L_m`` seen in the turning frame L (the Clohessy-Wiltshire convention: zero holds the
    offset in L), so v_I = v_target + C_IL (velocity_L + omega_L x position_L). The other
    spacecraft's own orbit must not be relative."""

    type: Literal["relative"]
    to: str = Field(pattern=NAME_PATTERN, description="the spacecraft whose LVLH frame the state is given in")
    position_L_m: Vector3
    velocity_L_m_s: Vector3 = [0.0, 0.0, 0.0]

    def state_si_about(self, r_target_I: np.ndarray, v_target_I: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(r_I, v_I) in m, m/s from the other spacecraft's state r_target_I, v_target_I (I)."""
        from ..frames.orbital import lvlh_frame

        C_LI, omega_L = lvlh_frame(r_target_I, v_target_I)
        rho_L = np.asarray(self.position_L_m, dtype=float)
        rhodot_L = np.asarray(self.velocity_L_m_s, dtype=float)
        return (np.asarray(r_target_I, dtype=float) + C_LI.T @ rho_L,
                np.asarray(v_target_I, dtype=float) + C_LI.T @ (rhodot_L + np.cross(omega_L, rho_L)))


Orbit = Annotated[KeplerOrbit | CartesianOrbit | RelativeOrbit, Field(discriminator="type")]


class AttitudeSection(Section):
    """Initial attitude of B (q scalar first, or Euler angles) and body rate, relative to ``frame``:
    the inertial frame I, the spacecraft's initial LVLH frame L (then the rate is relative to L,
    so zero means turning with the local horizontal), or ``"spacecraft"``: the central-body frame T
    of the spacecraft named in ``to`` (q_TB; the rate is relative to T, in B: zero turns with it).
    That spacecraft's own attitude must not be given relative to a spacecraft."""

    frame: Literal["inertial", "lvlh", "spacecraft"] = "inertial"
    to: str | None = Field(None, pattern=NAME_PATTERN, description="frame = 'spacecraft': whose frame")
    q_IB: Annotated[list[float], Field(min_length=4, max_length=4)] | None = Field(
        None, description="q of B relative to the frame (q_LB when frame = 'lvlh')")
    euler_sequence: str | None = Field(None, description="e.g. '321': I turned about 3, then 2, then 1")
    euler_angles_deg: Vector3 | None = None
    omega_B_deg_s: Vector3 = [0.0, 0.0, 0.0]

    @field_validator("omega_B_deg_s")
    @classmethod
    def _rate_of_a_spacecraft(cls, value: list[float]) -> list[float]:
        if float(np.linalg.norm(value)) > MAX_BODY_RATE_DEG_S:  # an adaptive step follows the spin: no end
            raise PydanticCustomError("rate", f"expected a body rate up to {MAX_BODY_RATE_DEG_S:g} deg/s "
                                              "(a spacecraft, not a wheel: 100 revolutions a second)")
        return value

    @model_validator(mode="after")
    def _one_parameterisation(self) -> AttitudeSection:
        if (self.frame == "spacecraft") != (self.to is not None):
            raise PydanticCustomError("attitude", "frame = 'spacecraft' and to = 'NAME' go together (to: the "
                                                  "spacecraft whose central-body frame the attitude is given in)")
        if self.q_IB is not None:
            if self.euler_sequence is not None or self.euler_angles_deg is not None:
                raise PydanticCustomError("attitude", "give q_IB or Euler angles, not both")
            norm = math.sqrt(sum(c * c for c in self.q_IB))
            if abs(norm - 1.0) > 1e-6:
                raise PydanticCustomError("attitude", "expected q_IB to be a unit quaternion; its norm is {norm}",
                                          {"norm": f"{norm:.9g}"})
        elif (self.euler_sequence is None) != (self.euler_angles_deg is None):
            raise PydanticCustomError("attitude", "euler_sequence and euler_angles_deg go together")
        if self.euler_sequence is not None and self.euler_sequence not in EULER_SEQUENCES:
            raise PydanticCustomError("attitude", "euler_sequence must be one of {seqs}",
                                      {"seqs": ", ".join(EULER_SEQUENCES)})
        return self

    @property
    def q_IB_si(self) -> np.ndarray:
        if self.q_IB is not None:
            q = np.asarray(self.q_IB, dtype=float)
            return q / np.linalg.norm(q)
        if self.euler_sequence is not None:
            C_BI = euler_to_matrix(self.euler_sequence, np.radians(self.euler_angles_deg))
            return matrix_to_quat(C_BI.T)
        return np.array([1.0, 0.0, 0.0, 0.0])

    @property
    def omega_B_si(self) -> np.ndarray:
        return np.radians(self.omega_B_deg_s)

    def initial_state(self, r_I: np.ndarray, v_I: np.ndarray,
                      reference: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(q_IB, omega_B relative to I in B, rad/s) at the start, the orbit state r_I, v_I given;
        ``reference`` = (q_IT, omega_T in T, rad/s) of the spacecraft ``to`` names (frame = 'spacecraft')."""
        if self.frame == "inertial":
            return self.q_IB_si, self.omega_B_si
        from ..frames.orbital import lvlh_angular_velocity, lvlh_matrix
        from ..frames.quaternion import quat_multiply, quat_to_matrix

        if self.frame == "spacecraft":
            if reference is None:
                raise ValueError(f"attitude relative to spacecraft {self.to!r}: its attitude is needed")
            q_IT, omega_T = (np.asarray(x, dtype=float) for x in reference)
            C_TB = quat_to_matrix(self.q_IB_si)
            return quat_multiply(q_IT, self.q_IB_si), self.omega_B_si + C_TB.T @ omega_T
        C_LI = lvlh_matrix(r_I, v_I)
        q_IB = quat_multiply(matrix_to_quat(C_LI.T), self.q_IB_si)
        C_LB = quat_to_matrix(self.q_IB_si)
        return q_IB, self.omega_B_si + C_LB.T @ lvlh_angular_velocity(r_I, v_I)


class StepTorqueSection(Section):
    """A torque on the central body, constant in its axes between two instants (the seed's 4.3 test)."""

    type: Literal["step_torque"]
    torque_G_N_m: Vector3
    start_s: float = Field(0.0, ge=0.0)
    end_s: float | None = Field(None, gt=0.0)


class WheelTorqueSection(Section):
    """A motor torque on a wheel (on its rotor, and opposite on the body) between two instants."""

    type: Literal["wheel_torque"]
    wheel: str
    torque_N_m: float
    start_s: float = Field(0.0, ge=0.0)
    end_s: float | None = Field(None, gt=0.0)


AppliedLoad = Annotated[StepTorqueSection | WheelTorqueSection, Field(discriminator="type")]


class SpacecraftInstance(Section):
    name: str = Field(pattern=NAME_PATTERN, description="unique; letters, digits, _ and -")
    vehicle: str | None = Field(None, description="name of a [vehicles] definition")
    vehicle_overrides: dict[str, Any] | None = Field(
        None, description="this instance's changes to its vehicle's definition, deep-merged into "
        "a copy of it (see :func:`merge_vehicle_overrides`)")
    body: RigidBodySection | None = Field(None, description="inline body, instead of a vehicle")
    orbit: Orbit
    attitude: AttitudeSection = AttitudeSection()
    loads: list[AppliedLoad] = Field(default_factory=list, description="applied loads")
    gnc: GncSection | None = Field(None, description="the GNC computer (needs the vehicle's sensors and actuators)")

    @model_validator(mode="after")
    def _vehicle_or_body(self) -> SpacecraftInstance:
        if (self.vehicle is None) == (self.body is None):
            raise PydanticCustomError("vehicle", "expected either vehicle = \"NAME\" or an inline [body] table")
        if self.vehicle_overrides and self.vehicle is None:
            raise PydanticCustomError("vehicle", "vehicle_overrides change a [vehicles] definition; an inline "
                                                 "[body] is this instance's own: change it there")
        return self


class VehicleOverrideError(ValueError):
    """Overrides that do not fit their vehicle; ``messages`` are 'field.path: what was expected'
    with paths inside the overrides table."""

    def __init__(self, messages: list[str]):
        self.messages = messages
        super().__init__("; ".join(messages))


def merge_vehicle_overrides(base: dict[str, Any], overrides: dict[str, Any], where: str = "") -> dict[str, Any]:
    """A copy of ``base`` (a vehicle definition as TOML-like dicts) with ``overrides`` deep-merged:
    a table merges into a table key by key; a table given for a list of named tables (appendages,
    wheels, sensors, actuators) merges into the entries it names (``sensors.gyro.bias_deg_h``); any
    other value replaces the one there (a list as a whole). Raises :class:`VehicleOverrideError`
    for a name that no entry has; an unknown field is left to the schema (whose error names it)."""
    merged = copy.deepcopy(base)
    problems: list[str] = []
    for key, value in overrides.items():
        path = f"{where}.{key}" if where else str(key)
        current = merged.get(key)
        if isinstance(value, dict) and isinstance(current, dict):
            try:
                merged[key] = merge_vehicle_overrides(current, value, path)
            except VehicleOverrideError as exc:
                problems += exc.messages
        elif isinstance(value, dict) and isinstance(current, list) and current \
                and all(isinstance(item, dict) and "name" in item for item in current):
            names = [item["name"] for item in current]
            for name, change in value.items():
                if name not in names:
                    problems.append(f"{path}.{name}: no entry named {name!r} (entries: {', '.join(names)})")
                elif not isinstance(change, dict):
                    problems.append(f"{path}.{name}: expected a table of the fields to change")
                else:
                    index = names.index(name)
                    try:
                        current[index] = merge_vehicle_overrides(current[index], change, f"{path}.{name}")
                    except VehicleOverrideError as exc:
                        problems += exc.messages
        else:
            merged[key] = copy.deepcopy(value)
    if problems:
        raise VehicleOverrideError(problems)
    return merged


def _named_entries(base: dict[str, Any], overrides: dict[str, Any]) -> list[tuple[str, int, str]]:
    """(list field, index, name) of the entries that overrides change by name (for error paths)."""
    out = []
    for key, value in overrides.items():
        entries = base.get(key)
        if isinstance(value, dict) and isinstance(entries, list):
            names = [item.get("name") for item in entries if isinstance(item, dict)]
            out += [(key, names.index(name), name) for name in value if name in names]
    return out


SolverName = Literal["dopri5", "rk67", "rk44", "generalized_alpha"]
ADAPTIVE_SOLVERS = ("dopri5",)
MAX_OUTPUT_SAMPLES = 10_000_000  # duration_s / output_step_s: 80 MB per float channel component in the results
MAX_UPDATE_INSTANTS = 10_000_000  # per update interval or rate: the run's schedule is held in memory
MAX_SOLVER_STEPS = 1_000_000_000  # duration_s / step_s: hours of wall time already


class SimulationSection(Section):
    duration_s: float = Field(gt=0.0)
    solver: SolverName = "dopri5"
    step_s: float | None = Field(None, gt=0.0, description="fixed step (rk44, rk67, generalized_alpha); "
                                                           "for dopri5 the largest step")
    relative_tolerance: float = Field(1e-12, gt=0.0, lt=1.0)
    absolute_tolerance: float = Field(1e-12, gt=0.0)
    output_step_s: float = Field(60.0, gt=0.0)
    spectral_radius: float = Field(0.9, ge=0.0, le=1.0, description="generalized_alpha only")
    newton_tolerance: float | None = Field(
        None, gt=0.0, lt=1.0, description="generalized_alpha only: Newton's absolute and relative residual "
        "tolerance (default: absolute 1e-6, relative exudyn's 1e-8); its angular momentum error falls at second "
        "order in step_s only below about 1e-12 (tests/test_docking_parties.py)")
    seed: int = Field(0, ge=0, description="of the sensors' and actuators' random streams (one per block)")
    stop: list[StopSection] = Field(default_factory=list, description="conditions that end the run early "
                                    "(ggncs_mb.scenario.stop_schema)")

    @model_validator(mode="after")
    def _fixed_step_given(self) -> SimulationSection:
        if self.solver not in ADAPTIVE_SOLVERS and self.step_s is None:
            raise PydanticCustomError("step", "solver {solver} has a fixed step: give step_s",
                                      {"solver": self.solver})
        if self.step_s is not None and self.step_s > self.output_step_s:
            raise PydanticCustomError("step", "step_s ({step}) must not exceed output_step_s ({out})",
                                      {"step": self.step_s, "out": self.output_step_s})
        if self.step_s is not None and self.duration_s / self.step_s > MAX_SOLVER_STEPS:
            raise PydanticCustomError(
                "steps", f"duration_s / step_s = {self.duration_s / self.step_s:.3g} solver steps; at most "
                f"{MAX_SOLVER_STEPS:,} are allowed (lengthen step_s or shorten duration_s)")
        if self.duration_s / self.output_step_s > MAX_OUTPUT_SAMPLES:
            raise PydanticCustomError(
                "samples", f"duration_s / output_step_s = {self.duration_s / self.output_step_s:.3g} output samples; "
                f"at most {MAX_OUTPUT_SAMPLES:,} are allowed (lengthen output_step_s or shorten duration_s)")
        return self


PLOT_NAMES = ("ground_track", "orbital_elements", "energy", "attitude", "altitude", "eclipse", "perturbations",
              "power_balance", "elastic", "joints", "pointing", "relative", "rendezvous", "docking", "riser",
              "entry", "descent")


class OutputsSection(Section):
    plots: list[Literal[PLOT_NAMES]] = list(PLOT_NAMES)  # type: ignore[valid-type]
    csv_channels: list[str] = Field(default_factory=list, description="channels also written to CSV, "
                                    "as 'spacecraft/channel'")
    relative_to: str | list[Annotated[list[str], Field(min_length=2, max_length=2)]] | None = Field(
        None, description="relative-motion channels: the chief's name (every other spacecraft is a deputy), "
                          "or [[chief, deputy], ...] pairs (a deputy in one pair at most)")


class Scenario(Section):
    scenario: MetaSection
    epoch_utc: str
    central_body: CentralBodySection = CentralBodySection()
    environment: EnvironmentSection = EnvironmentSection()
    vehicles: dict[str, VehicleDefinition] = Field(default_factory=dict)
    spacecraft: list[SpacecraftInstance] = Field(min_length=1)
    simulation: SimulationSection
    outputs: OutputsSection = OutputsSection()
    links: list[DockingLinkSection] = Field(default_factory=list)
    _base_dir: Path | None = PrivateAttr(None)
    _allow_user_code: bool = PrivateAttr(False)

    @property
    def base_dir(self) -> Path | None:
        """Folder that relative file names in the scenario are taken from (the scenario file's)."""
        return self._base_dir

    @property
    def user_code_allowed(self) -> bool:
        """Whoever loaded the scenario allowed its gnc.custom_class to run (``allow_user_code=True``
        of the loader, ``--allow-user-code`` of the CLI); the file's own flag is not enough."""
        return self._allow_user_code

    @field_validator("epoch_utc")
    @classmethod
    def _epoch_parses(cls, value: str) -> str:
        try:
            date = parse_utc(value)
        except TimeScaleError as exc:
            raise PydanticCustomError("epoch", str(exc)) from None
        if not 1960 <= date.year <= 2100:
            raise PydanticCustomError("epoch", "expected a UTC date between 1960 and 2100, got {value}",
                                      {"value": value})
        return value

    @model_validator(mode="after")
    def _cross_checks(self) -> Scenario:
        problems: list[str] = []
        names = [sc.name for sc in self.spacecraft]
        for k, sc in enumerate(self.spacecraft):
            where = f"spacecraft[{k}]"
            if names.count(sc.name) > 1:
                problems.append(f"{where}.name: {sc.name!r} is used by more than one spacecraft")
            if sc.vehicle is not None and sc.vehicle not in self.vehicles:
                known = ", ".join(sorted(self.vehicles)) or "none defined"
                problems.append(f"{where}.vehicle: no [vehicles.{sc.vehicle}] table (known: {known})")
            problems += _orbit_problems(f"{where}.orbit", sc.orbit, self.central_body.planet())
            resolved = sc.vehicle is None or sc.vehicle in self.vehicles
            if resolved and sc.vehicle_overrides:
                try:
                    self.vehicle_of(sc)
                except VehicleOverrideError as exc:
                    problems += [f"{where}.vehicle_overrides.{m}" for m in exc.messages]
                    resolved = False
            if resolved:
                if self.vehicle_of(sc).is_tree and self.simulation.solver == "generalized_alpha":
                    problems.append(f"{where}: its moving joints and wheels are built as a kinematic tree (no "
                                    "constraints); simulation.solver must be an explicit one (rk44, rk67, dopri5)")
                if self.vehicle_of(sc).build_kind == "joints" and self.simulation.solver != "generalized_alpha":
                    why = ("a docking party with moving joints" if self.vehicle_of(sc).docking_ports
                           and not any(a.type == "flexible" for a in self.vehicle_of(sc).appendages)
                           else "a flexible appendage with a moving joint")
                    problems.append(f"{where}: {why} is built with revolute joints "
                                    "(maximal coordinates); simulation.solver must be generalized_alpha")
                wheels = [w.name for w in self.vehicle_of(sc).wheels]
                for j, load in enumerate(sc.loads):
                    if load.type == "wheel_torque" and load.wheel not in wheels:
                        problems.append(f"{where}.loads[{j}].wheel: no wheel {load.wheel!r} on this spacecraft "
                                        f"(wheels: {', '.join(wheels) or 'none'})")
            body = self.vehicle_of(sc).body if resolved else None
            if body is not None and body.surface is None:
                env = self.environment
                # its table or its parachutes take the air's loads (the body's own drag then left out)
                aero = self.vehicle_of(sc).aerodynamics is not None or bool(self.vehicle_of(sc).parachutes)
                needs = [what for what, on in (("the atmosphere", env.atmosphere.model != "none" and not aero),
                                               ("solar radiation pressure", env.solar_radiation.pressure)) if on]
                if needs:
                    problems.append(f"{where}: {' and '.join(needs)} act on surfaces, but its body has no "
                                    "[surface] table (cannonball, facets or mesh)")
        problems += _relative_start_problems(self)
        problems += _environment_problems(self)
        problems += _relative_to_problems(self)
        problems += _update_instant_problems(self, self.simulation.duration_s)
        problems += _link_problems(self)
        problems += stop_problems(self)
        problems += _engine_event_problems(self)
        problems += mode_trigger_problems(self)
        for table, vehicle in self.vehicle_tables():
            for k, sensor in enumerate(vehicle.sensors):
                if sensor.type == "magnetometer" and self.environment.magnetic_field.model == "none":
                    problems.append(f"{table}.sensors[{k}]: a magnetometer needs "
                                    "environment.magnetic_field (dipole or igrf)")
                if sensor.type == "air_data" and self.environment.atmosphere.model == "none":
                    problems.append(f"{table}.sensors[{k}]: an air_data sensor needs environment.atmosphere "
                                    "(its flight parameters are relative to the air)")
        for k, sc in enumerate(self.spacecraft):
            if sc.gnc is not None and (sc.vehicle is None or sc.vehicle in self.vehicles) \
                    and not _overrides_fail(self, sc):
                problems += _gnc_problems(f"spacecraft[{k}].gnc", sc.gnc, self.vehicle_of(sc), self.environment)
            if (sc.vehicle is None or sc.vehicle in self.vehicles) and not _overrides_fail(self, sc):
                # targets of relative sensors and navigation
                problems += relative_problems(f"spacecraft[{k}]", self.vehicle_of(sc).sensors, sc.vehicle, sc.name,
                                              sc.gnc, names)
        if problems:
            raise PydanticCustomError("scenario", "{problems}", {"problems": "\n".join(problems)})
        return self

    def initial_state(self, sc: SpacecraftInstance, gm: float | None = None
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(r_I m, v_I m/s, q_IB, omega_B rad/s relative to I in B) of ``sc`` at the epoch, a relative
        orbit or attitude resolved through the spacecraft it names; ``gm`` (m^3/s^2) defaults to the
        central body's."""
        r_I, v_I = self.initial_orbit(sc, gm)
        reference = None
        if sc.attitude.frame == "spacecraft":
            other = next(o for o in self.spacecraft if o.name == sc.attitude.to)
            reference = other.attitude.initial_state(*self.initial_orbit(other, gm))
        q_IB, omega_B = sc.attitude.initial_state(r_I, v_I, reference)
        return r_I, v_I, q_IB, omega_B

    def initial_orbit(self, sc: SpacecraftInstance, gm: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(r_I m, v_I m/s) of ``sc`` at the epoch (a relative orbit resolved through the spacecraft it names)."""
        if gm is None:
            gm = self.central_body.planet().gm
        if isinstance(sc.orbit, RelativeOrbit):
            other = next(o for o in self.spacecraft if o.name == sc.orbit.to)
            return sc.orbit.state_si_about(*other.orbit.state_si(gm))
        return sc.orbit.state_si(gm)

    def relative_pairs(self) -> list[tuple[str, str]]:
        """(chief, deputy) name pairs of the relative-motion outputs (``outputs.relative_to``)."""
        given = self.outputs.relative_to
        if given is None:
            return []
        if isinstance(given, str):
            return [(given, sc.name) for sc in self.spacecraft if sc.name != given]
        return [(chief, deputy) for chief, deputy in given]

    def vehicle_of(self, sc: SpacecraftInstance) -> VehicleDefinition:
        """The definition a spacecraft instance is built from: its inline body, its vehicle, or a
        copy of its vehicle with its ``vehicle_overrides`` merged in and validated (raises
        :class:`VehicleOverrideError` with paths inside the overrides when they do not fit)."""
        if sc.body is not None:
            return VehicleDefinition(body=sc.body)
        vehicle = self.vehicles[sc.vehicle]
        if not sc.vehicle_overrides:
            return vehicle
        from pydantic import ValidationError

        from .loader import format_validation_error

        base = vehicle.model_dump(exclude_unset=True)
        data = merge_vehicle_overrides(base, sc.vehicle_overrides)
        try:
            return VehicleDefinition.model_validate(data)
        except ValidationError as exc:
            messages = format_validation_error(exc, data, root=VehicleDefinition)
            for field, index, name in _named_entries(base, sc.vehicle_overrides):
                messages = [m.replace(f"{field}[{index}]", f"{field}.{name}", 1) if m.startswith(f"{field}[{index}]")
                            else m for m in messages]
            raise VehicleOverrideError(messages) from None

    def vehicle_tables(self) -> list[tuple[str, VehicleDefinition]]:
        """(field path, definition) of every vehicle a check must see: each [vehicles] table, and
        the overridden copy of each instance with vehicle_overrides (those that validate)."""
        tables = [(f"vehicles.{name}", vehicle) for name, vehicle in self.vehicles.items()]
        for k, sc in enumerate(self.spacecraft):
            if sc.vehicle_overrides and sc.vehicle in self.vehicles:
                with contextlib.suppress(VehicleOverrideError):  # reported by the scenario's own checks
                    tables.append((f"spacecraft[{k}].vehicle_overrides", self.vehicle_of(sc)))
        return tables


def _overrides_fail(scenario: Scenario, sc: SpacecraftInstance) -> bool:
    try:
        scenario.vehicle_of(sc)
    except VehicleOverrideError:
        return True
    return False


def _relative_to_problems(scenario: Scenario) -> list[str]:
    """outputs.relative_to names spacecraft of the scenario, each deputy once, no spacecraft its own chief."""
    given = scenario.outputs.relative_to
    if given is None:
        return []
    names = [sc.name for sc in scenario.spacecraft]
    known = ", ".join(names)
    pairs = [(given, None)] if isinstance(given, str) else [tuple(pair) for pair in given]
    problems = []
    for k, pair in enumerate(pairs):
        where = "outputs.relative_to" + ("" if isinstance(given, str) else f"[{k}]")
        for name in pair:
            if name is not None and name not in names:
                problems.append(f"{where}: no spacecraft {name!r} (spacecraft: {known})")
        if pair[0] == pair[1]:
            problems.append(f"{where}: {pair[0]!r} cannot be its own chief")
    deputies = [pair[1] for pair in pairs if pair[1] is not None]
    repeated = sorted({d for d in deputies if deputies.count(d) > 1})
    if repeated:
        problems.append(f"outputs.relative_to: a deputy has one chief; named as a deputy more than once: "
                        f"{', '.join(repeated)}")
    if isinstance(given, str) and len(names) < 2:
        problems.append("outputs.relative_to: relative motion needs a second spacecraft")
    return problems


def _gnc_problems(where: str, gnc: GncSection, vehicle: VehicleDefinition, env: EnvironmentSection) -> list[str]:
    """The GNC's sensor names against the vehicle's sensors and their types."""
    if gnc.custom_class is not None:
        return []
    sensors = {s.name: s.type for s in vehicle.sensors}
    problems = []
    nav = gnc.navigation
    wanted = [("star_tracker", nav.star_tracker), ("gyro", nav.gyro), ("gps", nav.gps),
              ("accelerometer", nav.accelerometer), ("magnetometer", nav.magnetometer),
              ("docking_status", nav.docking_status), ("air_data", nav.air_data)]
    for kind, name in wanted:
        if name is None:
            continue
        if name not in sensors:
            problems.append(f"{where}.navigation.{kind}: the vehicle has no sensor {name!r} "
                            f"(its sensors: {', '.join(sensors) or 'none'})")
        elif sensors[name] != kind:
            problems.append(f"{where}.navigation.{kind}: sensor {name!r} is a {sensors[name]}, not a {kind}")
    docking_events = sorted({e.quantity for e in gnc.events if e.quantity in ("docking_state", "docking_failed")})
    if docking_events and nav.docking_status is None:
        problems.append(f"{where}.navigation.docking_status: events on {', '.join(docking_events)} need a "
                        "docking_status sensor named here")
    air_events = sorted({e.quantity for e in gnc.events if e.quantity in ("mach", "altitude_m", "dynamic_pressure_pa")})
    if air_events and nav.air_data is None:
        problems.append(f"{where}.navigation.air_data: events on {', '.join(air_events)} need an air_data sensor "
                        "named here")
    actuators = {a.type for a in vehicle.actuators}
    if not actuators & {"torquer", "reaction_wheels", "thrusters"}:
        problems.append(f"{where}: the vehicle has no actuator that gives a torque (torquer, reaction_wheels or "
                        "thrusters)")
    dumping = [m.name for m in gnc.modes if m.momentum_dumping]
    if dumping:
        if "magnetorquers" not in actuators or "reaction_wheels" not in actuators:
            problems.append(f"{where}.modes: momentum dumping ({', '.join(dumping)}) needs magnetorquers and "
                            "reaction_wheels actuators")
        if nav.magnetometer is None:
            problems.append(f"{where}.navigation.magnetometer: momentum dumping needs a magnetometer")
        if gnc.control is not None and gnc.control.momentum_dumping_gain_1_s == 0.0:
            problems.append(f"{where}.control.momentum_dumping_gain_1_s: momentum dumping needs a positive gain")
    if "magnetorquers" in actuators and env.magnetic_field.model == "none":
        problems.append(f"{where}: magnetorquers need environment.magnetic_field (they act on its field)")
    return problems


def _engine_event_problems(scenario: Scenario) -> list[str]:
    """An engine ignition after a GNC mode needs a library GNC with that mode and an event switching into
    it on every spacecraft of the vehicle; after a link event, a docking link (the named one)."""
    problems = []
    link_names = [link.link_name for link in scenario.links]
    for k, sc in enumerate(scenario.spacecraft):
        if not (sc.vehicle is None or sc.vehicle in scenario.vehicles) or _overrides_fail(scenario, sc):
            continue
        for j, engine in enumerate(scenario.vehicle_of(sc).engines):
            after = engine.ignition.after
            table = f"vehicles.{sc.vehicle}" if sc.vehicle is not None else f"spacecraft[{k}]"
            where = f"{table}.engines[{j}].ignition.after"
            if after is None:
                continue
            problem = event_source_problem(where, after.event, after.link, after.mode, link_names, sc.name, sc.gnc)
            if problem is not None:
                problems.append(problem)
    return problems


def _update_instant_problems(section: Section, duration_s: float, where: str = "") -> list[str]:
    """Every update interval and rate of a run (held loads, drives, sensors, actuators, GNC) gives
    at most MAX_UPDATE_INSTANTS instants over the duration (all of them are scheduled up front)."""
    problems = []
    for name in type(section).model_fields:
        value = getattr(section, name)
        path = f"{where}.{name}" if where else name
        items = (value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list)
                 else [(None, value)])
        for key, item in items:
            if isinstance(item, Section):
                inner = path if key is None else f"{path}[{key}]" if isinstance(key, int) else f"{path}.{key}"
                problems += _update_instant_problems(item, duration_s, inner)
        if name in ("update_interval_s", "pwm_resolution_s", "rate_hz") and isinstance(value, float) and value > 0:
            count = duration_s * value if name == "rate_hz" else duration_s / value
            if count > MAX_UPDATE_INSTANTS:
                problems.append(f"{path}: {count:.3g} updates over simulation.duration_s; at most "
                                f"{MAX_UPDATE_INSTANTS:,} are allowed")
    return problems


def _environment_problems(scenario: Scenario) -> list[str]:
    env = scenario.environment
    planet = scenario.central_body.planet()
    problems = []
    ephemeris = env.ephemeris or ("low_order" if planet.name == "earth" else "de421")
    needs_sun = env.solar_radiation.pressure or "sun" in env.third_body.bodies
    # a Sun sensor or Sun pointing about a body with no place for the Sun would never see it
    needs_sun = needs_sun or any(sensor.type == "sun_sensor" for _, vehicle in scenario.vehicle_tables()
                                 for sensor in vehicle.sensors) or any(
        mode.guidance == "sun" for sc in scenario.spacecraft if sc.gnc is not None for mode in sc.gnc.modes)
    if ephemeris == "low_order":
        if planet.name != "earth" and (needs_sun or env.third_body.bodies):
            problems.append("environment.ephemeris: the low-order Sun and Moon are geocentric; use 'de421' about "
                            f"{planet.name}")
        others = [b for b in env.third_body.bodies if b not in ("sun", "moon")]
        if others:
            problems.append(f"environment.third_body.bodies: the low-order ephemeris has the Sun and the Moon only, "
                            f"not {', '.join(others)}; use ephemeris = 'de421'")
    elif needs_sun and planet.ephemeris_name is None:
        problems.append("central_body.custom.ephemeris_body: needed to place the Sun (for radiation pressure, "
                        "third bodies, Sun sensors and Sun pointing) relative to a custom body")
    orbit_plots = [p for p in scenario.outputs.plots if p in ("ground_track", "orbital_elements", "energy", "altitude")]
    every_plot = list(scenario.outputs.plots) == list(PLOT_NAMES)  # the default: those with data, the rest named
    if env.gravity.model == "none" and orbit_plots and not every_plot:
        problems.append(f"outputs.plots: {', '.join(orbit_plots)} describe an orbit, and the central gravity is "
                        "'none'")
    if env.atmosphere.height_reference == "areoid" and scenario.central_body.name != "mars":
        problems.append(f"environment.atmosphere.height_reference: 'areoid' is the Mars (MOLA) areoid; the central "
                        f"body is {planet.name!r}, use 'ellipsoid'")
    if planet.name in env.third_body.bodies:
        problems.append(f"environment.third_body.bodies: {planet.name} is the central body")
    if env.gravity.model == "zonal" and env.gravity.degree > max(planet.max_zonal_degree, 1):
        problems.append(f"environment.gravity.degree: {planet.name} has zonal terms to J{planet.max_zonal_degree} "
                        "in the library")
    if env.gravity.model == "spherical_harmonics" and env.gravity.coefficients_file is None \
            and planet.gravity_field_file is None:
        problems.append(f"environment.gravity.coefficients_file: no spherical-harmonic field is shipped for "
                        f"{planet.name}; give a coefficient file")
    if env.atmosphere.model == "exponential" and planet.name == "earth" \
            and (env.atmosphere.rho0_kg_m3 is None) != (env.atmosphere.scale_height_km is None):
        problems.append("environment.atmosphere: for the Earth give both rho0_kg_m3 and scale_height_km (one "
                        "band), or neither (Vallado's table of bands, 0 to 1000 km)")
    if env.atmosphere.model == "exponential" and env.atmosphere.rho0_kg_m3 is None \
            and planet.exponential_atmosphere is None:
        problems.append(f"environment.atmosphere: {planet.name} has no default exponential atmosphere; "
                        "give rho0_kg_m3 and scale_height_km")
    if env.atmosphere.model in ("us76", "nrlmsis") and planet.name != "earth":
        problems.append(f"environment.atmosphere.model: {env.atmosphere.model} is an Earth atmosphere; "
                        f"the central body is {planet.name}")
    if env.magnetic_field.model == "igrf":
        if planet.name != "earth":
            problems.append("environment.magnetic_field.model: the IGRF is the Earth's field")
        start = parse_utc(scenario.epoch_utc).year
        end = start + scenario.simulation.duration_s / 3.15576e7
        if start < 1900 or end >= 2030:
            problems.append(f"environment.magnetic_field: IGRF-14 covers 1900-2030; the run spans {start}-{end:.1f}")
    return problems


def _relative_start_problems(scenario: Scenario) -> list[str]:
    """A relative orbit or attitude names another spacecraft of the scenario whose own orbit (or
    attitude) is not relative; the resolved position is above the surface."""
    problems = []
    by_name = {sc.name: sc for sc in scenario.spacecraft}
    known = ", ".join(by_name)
    for k, sc in enumerate(scenario.spacecraft):
        for where, other_name, nested in (
                (f"spacecraft[{k}].orbit.to", getattr(sc.orbit, "to", None),
                 lambda o: isinstance(o.orbit, RelativeOrbit)),
                (f"spacecraft[{k}].attitude.to", sc.attitude.to, lambda o: o.attitude.frame == "spacecraft")):
            if other_name is None:
                continue
            other = by_name.get(other_name)
            if other is None:
                problems.append(f"{where}: no spacecraft {other_name!r} (spacecraft: {known})")
            elif other_name == sc.name:
                problems.append(f"{where}: a spacecraft cannot be given relative to itself")
            elif nested(other):
                field = "orbit" if where.endswith("orbit.to") else "attitude"
                kinds = "kepler or cartesian" if field == "orbit" else "inertial or lvlh"
                problems.append(f"{where}: spacecraft {other_name!r} has its own {field} given relative to "
                                f"spacecraft {getattr(other, field).to!r}; expected {other_name!r} to have an "
                                f"absolute {field} ({kinds})")
        if isinstance(sc.orbit, RelativeOrbit) and not any(p.startswith(f"spacecraft[{k}].orbit") for p in problems):
            planet = scenario.central_body.planet()
            radius = float(np.linalg.norm(scenario.initial_orbit(sc, planet.gm)[0]))
            if radius <= planet.polar_radius:
                problems.append(f"spacecraft[{k}].orbit.position_L_m: the start is {radius / 1e3:.3f} km from the "
                                f"centre of {planet.name}, inside it (polar radius {planet.polar_radius / 1e3:.3f} km)")
    return problems


def _orbit_problems(where: str, orbit: KeplerOrbit | CartesianOrbit | RelativeOrbit, planet: Planet) -> list[str]:
    surface = planet.polar_radius
    if isinstance(orbit, RelativeOrbit):
        return []  # checked once its reference is known (_relative_start_problems)
    if isinstance(orbit, KeplerOrbit):
        rp = orbit.periapsis_radius_m
        if rp <= planet.equatorial_radius:
            return [f"{where}: periapsis radius {rp / 1e3:.3f} km is below the surface of {planet.name} "
                    f"(equatorial radius {planet.equatorial_radius / 1e3:.3f} km); expected "
                    "semi_major_axis_km * (1 - eccentricity) above it"]
        return []
    radius = float(np.linalg.norm(orbit.position_km)) * 1e3
    if radius <= surface:
        return [f"{where}.position_km: |r| = {radius / 1e3:.3f} km is inside {planet.name} "
                f"(polar radius {surface / 1e3:.3f} km)"]
    return []


def _link_problems(scenario: Scenario) -> list[str]:
    """Each [[links]] entry names ports that exist (every build can carry a port:
    :func:`ggncs_mb.builds.choose_build` gives a docking party one that can)."""
    problems = []
    by_name = {sc.name: sc for sc in scenario.spacecraft}
    names = [link.link_name for link in scenario.links]
    for table, vehicle in scenario.vehicle_tables():
        for k, sensor in enumerate(vehicle.sensors):
            if sensor.type == "docking_status" and sensor.link not in names:
                problems.append(f"{table}.sensors[{k}].link: no docking link {sensor.link!r} (links: "
                                f"{', '.join(names) or 'none'})")
    for k, link in enumerate(scenario.links):
        if names.count(link.link_name) > 1:
            problems.append(f"links[{k}].name: {link.link_name!r} is used by more than one link")
        if link.latch is not None and link.latch.rigid and scenario.simulation.solver != "generalized_alpha":
            problems.append(f"links[{k}].latch.rigid: a rigid latch is a joint (exudyn ObjectJointGeneric), which "
                            f"the explicit solvers ignore; simulation.solver must be generalized_alpha, not "
                            f"{scenario.simulation.solver}")
        for key in ("chaser_port", "target_port"):
            sc_name, port = getattr(link, key).split(".")
            where = f"links[{k}].{key}"
            if sc_name not in by_name:
                problems.append(f"{where}: no spacecraft {sc_name!r} (spacecraft: {', '.join(by_name)})")
                continue
            sc = by_name[sc_name]
            if (sc.vehicle is not None and sc.vehicle not in scenario.vehicles) or _overrides_fail(scenario, sc):
                continue
            vehicle = scenario.vehicle_of(sc)
            ports = [p.name for p in vehicle.docking_ports]
            if port not in ports:
                problems.append(f"{where}: spacecraft {sc_name!r} has no docking port {port!r} "
                                f"(its ports: {', '.join(ports) or 'none'})")
    return problems
