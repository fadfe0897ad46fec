"""From a validated Scenario to the pure blocks it names (no exudyn here).

Shared by the assembly (which adds the blocks to exudyn) and by post-processing (which evaluates
the same blocks on stored results, e.g. the potential for the orbital energy), so both see one
and the same model of the scenario.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..bodies.surfaces import Facets
from ..environment.aero_load import AerodynamicLoad
from ..environment.areoid import AreoidHeightAtmosphere, areoid_of
from ..environment.atmosphere import (
    EARTH_AIR,
    MARS_CO2,
    NRLMSIS,
    Atmosphere,
    ExponentialAtmosphere,
    PiecewiseExponentialAtmosphere,
    TabulatedAtmosphere,
    shipped_table,
)
from ..environment.drag import CannonballDrag, FacetDrag
from ..environment.ephemerides import make_ephemeris
from ..environment.gravity import PointMassGravity, ZonalGravity
from ..environment.magnetic import IGRF, TiltedDipole
from ..environment.parachute import ParachuteLoad
from ..environment.perturbations import (
    AtmosphericDrag,
    GravityGradientTorque,
    HarmonicGravityPerturbation,
    MagneticDipoleTorque,
    Perturbation,
    SolarRadiationPressure,
    ThirdBodyPerturbation,
)
from ..environment.planets import Planet, get_planet
from ..environment.radiation import CannonballSRP, FacetSRP
from ..environment.spherical_harmonics import SphericalHarmonicGravity, read_gravity_file
from ..frames.planet_rotation import EarthOrientationIAU2006, PlanetRotation, UniformRotation
from ..frames.time import JD_J2000, Epoch
from .aero_schema import AerodynamicsSection
from .schema import RigidBodySection, Scenario, SurfaceSection

DEG = np.pi / 180.0


def make_epoch(scenario: Scenario) -> Epoch:
    return Epoch.from_iso(scenario.epoch_utc, dut1_s=scenario.central_body.dut1_s)


def make_planet(scenario: Scenario) -> Planet:
    return scenario.central_body.planet()


def central_body_models(scenario: Scenario):
    """The epoch, central body, its rotation and central gravity of ``scenario``
    (:class:`ggncs_mb.outputs.models.CentralBodyModels`): what a run records of them in its results."""
    from ..outputs.models import CentralBodyModels

    epoch = make_epoch(scenario)
    rotation = make_planet_rotation(scenario, epoch)
    gravity = make_gravity(scenario, rotation, scenario.base_dir)
    return CentralBodyModels(epoch, make_planet(scenario), rotation, gravity)


def make_planet_rotation(scenario: Scenario, epoch: Epoch | None = None) -> PlanetRotation:
    epoch = epoch or make_epoch(scenario)
    planet = make_planet(scenario)
    model = scenario.central_body.rotation_model or planet.rotation_model
    if model == "iau2006":
        xp, yp = scenario.central_body.polar_motion_arcsec
        return EarthOrientationIAU2006(epoch, xp_arcsec=xp, yp_arcsec=yp, rate=planet.rotation_rate)
    days = (epoch.jd_tdb[0] - JD_J2000) + epoch.jd_tdb[1]
    centuries = days / 36525.0
    return UniformRotation(planet.pole_ra + planet.pole_ra_rate * centuries,
                           planet.pole_dec + planet.pole_dec_rate * centuries,
                           float(np.mod(planet.prime_meridian_at_j2000 + planet.rotation_rate * days * 86400.0,
                                        2 * np.pi)),
                           planet.rotation_rate)


ZONAL_IN_CPP_MAX_DEGREE = 6


def make_gravity(scenario: Scenario, rotation: PlanetRotation | None = None, base_dir: Path | None = None
                 ) -> PointMassGravity | ZonalGravity | None:
    """The central-gravity block evaluated at every solver stage; zonal terms about the pole at the epoch.

    With spherical harmonics, the point mass and the zonal terms to J6 of the coefficient file
    stay here, in exudyn's C++, and only the rest of the field is a held perturbation
    (:func:`make_harmonic_field`): holding J2 over an update interval would pump energy into the
    orbit (measured: 4 km/day of semi-major axis at 500 km with a 10 s hold).
    """
    planet = make_planet(scenario)
    settings = scenario.environment.gravity
    if settings.model == "none":
        return None
    if settings.model == "point_mass":
        return PointMassGravity(planet.gm)
    rotation = rotation or make_planet_rotation(scenario)
    pole = tuple(float(c) for c in rotation.pole_I(0.0))
    if settings.model == "zonal":
        zonal = {n: j for n, j in planet.zonal_j.items() if n <= settings.degree}
        return ZonalGravity(planet.gm, planet.gravity_radius, zonal, pole)
    order = settings.order if settings.order is not None else settings.degree
    coefficients = read_gravity_file(gravity_field_path(scenario, base_dir), settings.degree, order)
    top = min(ZONAL_IN_CPP_MAX_DEGREE, settings.degree)
    zonal = {n: -np.sqrt(2 * n + 1) * float(coefficients.C[n, 0]) for n in range(2, top + 1)}
    return ZonalGravity(coefficients.gm, coefficients.radius, zonal, pole)


def ephemeris_model(scenario: Scenario) -> str:
    planet = make_planet(scenario)
    return scenario.environment.ephemeris or ("low_order" if planet.name == "earth" else "de421")


def make_ephemeris_for(scenario: Scenario, epoch: Epoch):
    planet = make_planet(scenario)
    env = scenario.environment
    sun_sensing = any(sensor.type == "sun_sensor" or (sensor.type == "star_tracker" and sensor.sun_exclusion_deg > 0)
                      for _, vehicle in scenario.vehicle_tables() for sensor in vehicle.sensors)
    if not (env.third_body.bodies or env.solar_radiation.pressure or env.solar_radiation.shadow != "none"
            or sun_sensing):
        return None
    if planet.ephemeris_name is None:
        return None
    return make_ephemeris(ephemeris_model(scenario), epoch, planet.ephemeris_name)


def atmosphere_height_reference(scenario: Scenario) -> str:
    """'areoid' or 'ellipsoid': the surface the scenario's atmosphere model takes its altitudes above
    (``environment.atmosphere.height_reference``; by default the areoid about the library's Mars)."""
    chosen = scenario.environment.atmosphere.height_reference
    if chosen is not None:
        return chosen
    return "areoid" if areoid_of(make_planet(scenario)) is not None else "ellipsoid"


def make_atmosphere(scenario: Scenario, base_dir: Path | None = None) -> Atmosphere | None:
    """The scenario's atmosphere, asked at geodetic altitudes; a model whose heights are above the
    areoid (Mars-GRAM's HgtMOLA, and about Mars by default every model: ``height_reference``) is
    wrapped so that it receives h - N(lat, lon) (:class:`ggncs_mb.environment.areoid.AreoidHeightAtmosphere`)."""
    atmosphere = _atmosphere_model(scenario, base_dir)
    if atmosphere is None or atmosphere_height_reference(scenario) != "areoid":
        return atmosphere
    return AreoidHeightAtmosphere(atmosphere, areoid_of(make_planet(scenario)))


def _atmosphere_model(scenario: Scenario, base_dir: Path | None = None) -> Atmosphere | None:
    settings = scenario.environment.atmosphere
    planet = make_planet(scenario)
    gas = MARS_CO2 if planet.name == "mars" else EARTH_AIR
    if settings.model == "none":
        return None
    if settings.model == "exponential":
        if planet.name == "earth" and settings.rho0_kg_m3 is None and settings.scale_height_km is None:
            return PiecewiseExponentialAtmosphere()  # Vallado's table, 0 to 1000 km and above
        default = planet.exponential_atmosphere
        rho0 = settings.rho0_kg_m3 if settings.rho0_kg_m3 is not None else default.rho0
        scale = settings.scale_height_km * 1e3 if settings.scale_height_km is not None else default.scale_height
        h0 = settings.h0_km * 1e3
        # isothermal at T = g H / R with the central body's own gravity at h0
        return ExponentialAtmosphere(rho0, h0, scale, gas, planet.gm / (planet.equatorial_radius + h0) ** 2)
    if settings.model == "nrlmsis":
        return NRLMSIS(settings.f107_sfu, settings.f107a_sfu, tuple(settings.ap), float(settings.nrlmsis_version))
    if settings.model == "us76":
        from ..environment.us76 import USStandardAtmosphere1976

        return USStandardAtmosphere1976()
    if settings.table_file is not None:
        path = resolve(settings.table_file, base_dir)
        alt, rho, temp = settings.table_columns
        return TabulatedAtmosphere.from_file(path, altitude_column=alt, density_column=rho,
                                             temperature_column=temp, gas=gas)
    name = settings.table or planet.default_atmosphere
    if name not in ("mars_gram_nominal", "earth_gram_nominal"):
        name = "earth_gram_nominal" if planet.name == "earth" else "mars_gram_nominal"
    return shipped_table(name)


def resolve(path: str, base_dir: Path | None) -> Path:
    p = Path(path)
    return p if p.is_absolute() or base_dir is None else base_dir / p


def make_facets(surface: SurfaceSection, base_dir: Path | None = None,
                com_G: np.ndarray | None = None) -> Facets | None:
    """The facets of a surface model, their centres taken from the body's centre of mass (mesh in G)."""
    if surface.model == "facets":
        f = surface.facets
        return Facets(np.array([x.area_m2 for x in f]), np.array([x.normal_B for x in f]),
                      np.array([x.center_B_m for x in f]), np.array([x.absorbed for x in f]),
                      np.array([x.specular for x in f]), np.array([x.diffuse for x in f]))
    if surface.model == "mesh":
        return Facets.from_mesh(str(resolve(surface.mesh_file, base_dir)), surface.mesh_scale,
                                center_of_mass_B=np.zeros(3) if com_G is None else com_G,
                                absorbed=surface.absorbed, specular=surface.specular, diffuse=surface.diffuse)
    return None


def make_magnetic_field(scenario: Scenario) -> IGRF | TiltedDipole | None:
    m = scenario.environment.magnetic_field
    if m.model == "igrf":
        return IGRF(m.degree)
    if m.model == "dipole":
        return TiltedDipole(m.dipole_moment_wb_m, m.dipole_pole_lat_deg * DEG, m.dipole_pole_lon_deg * DEG,
                            m.dipole_reference_year, m.dipole_westward_drift_deg_per_year * DEG)
    return None


def gravity_field_path(scenario: Scenario, base_dir: Path | None = None) -> Path:
    """The coefficient file of the spherical-harmonic field: the scenario's, or the body's shipped one."""
    g = scenario.environment.gravity
    if g.coefficients_file is not None:
        return resolve(g.coefficients_file, base_dir)
    from importlib.resources import files

    return Path(str(files("ggncs_mb.data").joinpath(make_planet(scenario).gravity_field_file)))


def make_harmonic_field(scenario: Scenario, base_dir: Path | None = None) -> SphericalHarmonicGravity:
    """The field beyond the point mass (which stays in exudyn's C++ connector), in the planet-fixed frame."""
    g = scenario.environment.gravity
    order = g.order if g.order is not None else g.degree
    coefficients = read_gravity_file(gravity_field_path(scenario, base_dir), g.degree, order)
    return SphericalHarmonicGravity.from_coefficients(coefficients, g.degree, order, include_central=False,
                                                      exclude_zonal_through=min(ZONAL_IN_CPP_MAX_DEGREE, g.degree))


def make_perturbations(scenario: Scenario, body: RigidBodySection, base_dir: Path | None = None,
                       shared: dict | None = None, aerodynamics: AerodynamicsSection | None = None,
                       parachutes: list | None = None) -> list[Perturbation]:
    """The held environment loads on one rigid body. ``shared`` caches blocks common to all bodies;
    ``aerodynamics`` (the vehicle's table) replaces the surface's drag; ``parachutes`` (the vehicle's
    ``ParachuteSection`` list) add one drag load for all of them."""
    shared = {} if shared is None else shared
    env = scenario.environment
    planet = make_planet(scenario)
    out: list[Perturbation] = []
    if env.gravity.model == "spherical_harmonics":
        if "harmonics" not in shared:
            shared["harmonics"] = make_harmonic_field(scenario, base_dir)
        out.append(HarmonicGravityPerturbation(shared["harmonics"], env.gravity.update_interval_s))
    if env.gravity.gravity_gradient_torque and env.gravity.model != "none":
        out.append(GravityGradientTorque(planet.gm, env.gravity.update_interval_s))
    if env.third_body.bodies:
        gms = {name: get_planet(name).gm if name in ("sun", "moon", "earth", "mars") else _PLANET_GM[name]
               for name in env.third_body.bodies}
        out.append(ThirdBodyPerturbation(gms, env.third_body.update_interval_s))
    surface = body.surface
    com_G = body.mass_properties(base_dir)[2] if surface is not None and surface.model == "mesh" else None
    if env.atmosphere.model != "none" and aerodynamics is not None:
        out.append(make_aero_load(scenario, body, aerodynamics, base_dir, shared))
    elif env.atmosphere.model != "none" and surface is not None:
        if "atmosphere" not in shared:
            shared["atmosphere"] = make_atmosphere(scenario, base_dir)
        facets = make_facets(surface, base_dir, com_G)
        drag = (CannonballDrag(surface.drag_coefficient, surface.area_m2) if facets is None
                else FacetDrag(surface.drag_coefficient, facets))
        out.append(AtmosphericDrag(shared["atmosphere"], drag, env.atmosphere.corotating,
                                   env.atmosphere.density_scale, env.atmosphere.update_interval_s))
    if env.solar_radiation.pressure and surface is not None:
        facets = make_facets(surface, base_dir, com_G)
        srp = (CannonballSRP(surface.reflectivity_coefficient, surface.area_m2) if facets is None
               else FacetSRP(facets))
        out.append(SolarRadiationPressure(srp, env.solar_radiation.shadow, env.solar_radiation.flux_1au_w_m2,
                                          env.solar_radiation.update_interval_s))
    if env.atmosphere.model != "none" and parachutes:
        if "atmosphere" not in shared:
            shared["atmosphere"] = make_atmosphere(scenario, base_dir)
        out.append(ParachuteLoad(shared["atmosphere"], [p.spec() for p in parachutes], env.atmosphere.corotating,
                                 min(p.update_interval_s for p in parachutes)))
    field = make_magnetic_field(scenario)
    if field is not None and any(body.magnetic_dipole_A_m2):
        out.append(MagneticDipoleTorque(field, np.asarray(body.magnetic_dipole_A_m2, dtype=float),
                                        env.magnetic_field.update_interval_s))
    return out


def vehicle_table(scenario: Scenario, instance) -> str:
    """The field path of the table an instance's vehicle comes from (for messages)."""
    if instance.body is not None or instance.vehicle is None:
        return f"spacecraft[{scenario.spacecraft.index(instance)}]"
    return f"vehicles.{instance.vehicle}"


def make_force_blocks(scenario: Scenario, instance, vehicle, com_G) -> list[Perturbation]:
    """The held loads the GNC does not command: the vehicle's engines (one load for all of them, at
    the smallest of their update intervals) and each of its user loads (its class imported: needs
    ``scenario.user_code_allowed``, raises ``AvionicsBuildError`` naming the field otherwise)."""
    from ..environment.engine import EngineLoad
    from .instantiate_avionics import AvionicsBuildError, make_user_load

    out: list[Perturbation] = []
    if vehicle.engines:
        out.append(EngineLoad([e.spec(np.asarray(com_G, dtype=float)) for e in vehicle.engines],
                              min(e.update_interval_s for e in vehicle.engines)))
    table = vehicle_table(scenario, instance)
    for k, section in enumerate(vehicle.user_loads):
        field = f"{table}.user_loads[{k}]"
        if not scenario.user_code_allowed:
            raise AvionicsBuildError(f"{field}.custom_class: {section.custom_class!r} runs Python code; allow it "
                                     "with --allow-user-code (Python: load_scenario(..., allow_user_code=True))")
        out.append(make_user_load(section, field, scenario.base_dir))
    return out


def make_aero_load(scenario: Scenario, body: RigidBodySection, aerodynamics: AerodynamicsSection,
                   base_dir: Path | None = None, shared: dict | None = None) -> AerodynamicLoad:
    """The vehicle's aerodynamic table as a held load on its central body: the table's frame T placed in
    G, its moment reference point taken from the body's centre of mass (B has G's axes)."""
    shared = {} if shared is None else shared
    if "atmosphere" not in shared:
        shared["atmosphere"] = make_atmosphere(scenario, base_dir)
    database = aerodynamics.database(base_dir)
    C_GT = aerodynamics.C_GT
    com_G = body.mass_properties(base_dir)[2]
    reference_B = np.asarray(aerodynamics.position_G_m, dtype=float) + C_GT @ database.moment_reference_B_m - com_G
    return AerodynamicLoad(shared["atmosphere"], database, C_GT, reference_B,
                           scenario.environment.atmosphere.corotating, aerodynamics.update_interval_s,
                           hold=aerodynamics.hold)


# GM of the planets' systems (DE421, Folkner et al. 2008, km^3/s^2 -> m^3/s^2)
_PLANET_GM = {
    "mercury": 22032.090e9, "venus": 324858.592e9, "jupiter": 126712764.8e9, "saturn": 37940585.2e9,
    "uranus": 5794548.6e9, "neptune": 6836535e9, "pluto": 977.0e9,
}


def load_appendage_modes(appendage, base_dir: Path | None = None):
    """The mode set of a flexible appendage (from its file or its NASTRAN results), modes selected."""
    from ..flexible.modeset import ModeSet, ModeSetError

    band = tuple(appendage.modes_band_hz) if appendage.modes_band_hz else None
    files = [resolve(f, base_dir) for f in (appendage.modes_file, appendage.nastran_bdf, appendage.nastran_op2)
             if f is not None]
    op4 = [f for f in files if f.suffix.lower() == ".op4"]
    if op4:  # a Craig-Bampton superelement: refused with the reason (no grids to build the body from)
        from ..flexible.nastran import craig_bampton_appendage_problem

        raise ModeSetError(craig_bampton_appendage_problem(op4[0], appendage.nastran_units or "m-kg-s"))
    if appendage.modes_file is not None:
        modes = ModeSet.load(files[0])
        label = str(files[0])
    else:
        from ..flexible.nastran import read_nastran_modes

        modes = read_nastran_modes(files[0], files[1], appendage.nastran_units, interface_grid=appendage.interface_grid,
                                   name=appendage.name)
        label = f"{files[0]} + {files[1]}"
    problem = modes.appendage_problem()  # before the selection: the rigid-body modes are those of the file
    if problem is not None:
        raise ModeSetError(f"{label}: {problem}")
    modes = modes.select(appendage.mode_count, band, appendage.damping_ratio)
    if appendage.orientation_in_joint != type(appendage.orientation_in_joint)():
        modes = modes.rotated(appendage.C_JA)  # the builders and the reference take it in the joint frame
    return modes
