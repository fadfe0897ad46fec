"""Scenario -> exudyn system: each block adds itself.

The exudyn global frame E is the inertial frame I of the central body, moved (generalized-alpha:
:func:`exudyn_origin_I`) or turned (rotation-vector nodes: :func:`exudyn_frame_C_IE`). The planet is a ground
object at the origin; each spacecraft is a rigid body (its central body; appendages, wheels and
the rest join it in later blocks) attracted by the planet's gravity at every solver stage.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import exudyn as exu
import numpy as np
from exudyn.utilities import MarkerBodyPosition

from .avionics.loop import AvionicsLoop
from .bodies.applied_loads import StepTorque
from .bodies.held_loads import HeldLoad
from .bodies.rigid import lie_group_frame_C_IE, rigid_body_node_type
from .builds import build_class, choose_build
from .builds.base import BuildContext, SpacecraftBuild
from .environment.gravity import PointMassGravity, ZonalGravity
from .environment.parachute import ParachuteLoad
from .environment.perturbations import BodyState
from .environment.planets import Planet
from .environment.probe import EnvironmentProbe
from .frames.planet_rotation import PlanetRotation
from .frames.quaternion import quat_to_matrix
from .frames.time import Epoch
from .links.base import BuiltLink, LinkSpec, add_links
from .outputs.channels import SystemGroup
from .scenario.instantiate import (
    make_atmosphere,
    make_ephemeris_for,
    make_epoch,
    make_force_blocks,
    make_gravity,
    make_magnetic_field,
    make_perturbations,
    make_planet,
    make_planet_rotation,
)
from .scenario.instantiate_avionics import make_avionics
from .scenario.schema import Scenario


@dataclass
class BuiltSpacecraft:
    """One spacecraft in the system: its build (what exudyn holds, :mod:`ggncs_mb.builds`), the held
    loads on it and its avionics. Everything build-specific is asked of ``build`` (where exudyn's
    frame is, ``build.origin_I`` and ``build.C_IE``: :func:`exudyn_origin_I`, :func:`exudyn_frame_C_IE`)."""

    name: str
    build: SpacecraftBuild
    held_loads: list[HeldLoad] = field(default_factory=list)
    avionics: AvionicsLoop | None = None
    actuator_load: HeldLoad | None = None  # the avionics' force and torque, held between their updates
    build_reason: str = ""  # why it got its build (:func:`ggncs_mb.builds.choose_build`)

    @property
    def mass(self) -> float:
        """The central body's mass (kg; a burn changes it)."""
        return self.build.mass

    @property
    def inertia_B(self) -> np.ndarray:
        """The central body's inertia about its centre of mass (kg m^2, B)."""
        return self.build.inertia_B

    @property
    def total_mass(self) -> float:
        return self.build.total_mass

    def loads(self) -> list[HeldLoad]:
        """The held loads and the actuators' load."""
        return self.held_loads + ([self.actuator_load] if self.actuator_load is not None else [])

    def state(self, mbs: exu.MainSystem) -> BodyState:
        """The central body's true state in I now (mass: the whole spacecraft's)."""
        return self.build.body_state(mbs)


@dataclass
class BuiltSystem:
    """The exudyn system of a scenario and the pure blocks it was made of: spacecraft plus links."""

    scenario: Scenario
    system_container: exu.SystemContainer
    mbs: exu.MainSystem
    epoch: Epoch
    planet: Planet
    rotation: PlanetRotation
    gravity: PointMassGravity | ZonalGravity | None
    spacecraft: list[BuiltSpacecraft]
    ephemeris: Any = None
    probe: EnvironmentProbe | None = None
    keep_alive: list[Any] = field(default_factory=list)
    links: list[BuiltLink] = field(default_factory=list)
    system_outputs: list[SystemGroup] = field(default_factory=list)  # channels made from several spacecraft

    def spacecraft_named(self, name: str) -> BuiltSpacecraft:
        for sc in self.spacecraft:
            if sc.name == name:
                return sc
        raise KeyError(f"no spacecraft {name!r} (spacecraft: {', '.join(sc.name for sc in self.spacecraft)})")


def build(scenario: Scenario, links: Sequence[LinkSpec] = ()) -> BuiltSystem:
    """Create and assemble the exudyn system of ``scenario`` (relative file names are taken from
    the folder of the scenario file it was loaded from): its spacecraft, each as the build
    :func:`ggncs_mb.builds.choose_build` gives it, and the ``links`` between their ports."""
    system_container = exu.SystemContainer()
    mbs = system_container.AddSystem()
    epoch = make_epoch(scenario)
    planet = make_planet(scenario)
    rotation = make_planet_rotation(scenario, epoch)
    gravity = make_gravity(scenario, rotation, scenario.base_dir)

    base_dir = scenario.base_dir
    ephemeris = make_ephemeris_for(scenario, epoch)
    shared: dict[str, Any] = {}
    probe = EnvironmentProbe(make_atmosphere(scenario, base_dir), scenario.environment.atmosphere.corotating,
                             make_magnetic_field(scenario), ephemeris is not None,
                             scenario.environment.solar_radiation.shadow)
    shared["atmosphere"] = probe.atmosphere

    origin_I = exudyn_origin_I(scenario, planet.gm)
    node_type = rigid_body_node_type(scenario.simulation.solver)
    C_IE = exudyn_frame_C_IE(scenario, planet.gm, node_type)
    C_EI = C_IE.T
    planet_ground = mbs.CreateGround(referencePosition=list(-C_EI @ origin_I))  # the planet's centre in E
    planet_marker = mbs.AddMarker(MarkerBodyPosition(bodyNumber=planet_ground, localPosition=[0.0, 0.0, 0.0]))
    gravity_E = gravity  # the central gravity exudyn computes, in E
    if isinstance(gravity, ZonalGravity):
        gravity_E = dataclasses.replace(gravity, pole_I=tuple(C_EI @ np.asarray(gravity.pole_I)))
    ctx = BuildContext(mbs, scenario, planet_ground, planet_marker, gravity_E, node_type, origin_I, C_IE)

    built_spacecraft = []
    for instance in scenario.spacecraft:
        vehicle = scenario.vehicle_of(instance)
        r_I, v_I, q_IB, omega_B = scenario.initial_state(instance, planet.gm)
        hub_mass, hub_inertia, hub_com_G = vehicle.body.mass_properties(base_dir)
        loads = make_perturbations(scenario, vehicle.body, base_dir, shared, vehicle.aerodynamics, vehicle.parachutes)
        loads += [StepTorque(np.asarray(load.torque_G_N_m, dtype=float), load.start_s, load.end_s)
                  for load in instance.loads if load.type == "step_torque"]
        loads += make_force_blocks(scenario, instance, vehicle, hub_com_G)
        choice = choose_build(vehicle)
        spacecraft_build = build_class(choice.kind).add(ctx, instance, vehicle, hub_mass, hub_inertia, hub_com_G,
                                                        r_I, v_I, quat_to_matrix(q_IB), omega_B)
        held = [spacecraft_build.add_held_load(mbs, p) for p in loads]
        add_canopies(ctx, spacecraft_build, instance.name, vehicle, loads, r_I, v_I, quat_to_matrix(q_IB), rotation,
                     planet)
        actuator_load = spacecraft_build.add_actuator_load(mbs) if _has_avionics(vehicle, instance) else None
        built_spacecraft.append(BuiltSpacecraft(instance.name, spacecraft_build, held, actuator_load=actuator_load,
                                                build_reason=choice.reason))
    scenario_links, port_positions_B = scenario_link_specs(scenario, built_spacecraft)
    built_links = add_links(mbs, {sc.name: sc.build.ports for sc in built_spacecraft}, [*scenario_links, *links],
                            port_positions_B)

    canopy_step_drag(mbs, [p for sc in built_spacecraft for p in (h.perturbation for h in sc.held_loads)
                           if getattr(p, "canopies", None)], ctx.keep_alive)
    mbs.Assemble()
    for instance, sc in zip(scenario.spacecraft, built_spacecraft, strict=True):
        vehicle = scenario.vehicle_of(instance)
        if _has_avionics(vehicle, instance):
            mass, inertia_B = nominal_mass_properties(mbs, sc)
            sc.avionics = make_avionics(scenario, instance, vehicle, mass, inertia_B, sc.build.com_G, planet.gm,
                                        onboard_sun(epoch, planet), gravity)
            mission = getattr(sc.avionics.gnc, "mission", None)
            for load in sc.held_loads:  # the mission manager's deploy command reaches the parachutes
                if isinstance(load.perturbation, ParachuteLoad):
                    load.perturbation.mission = mission
    built = BuiltSystem(scenario, system_container, mbs, epoch, planet, rotation, gravity, built_spacecraft,
                        ephemeris, probe, ctx.keep_alive, built_links)
    built.system_outputs = system_outputs(built)
    return built


def add_canopies(ctx: BuildContext, spacecraft_build: SpacecraftBuild, owner: str, vehicle, loads: list,
                 r_I: np.ndarray, v_I: np.ndarray, C_IB: np.ndarray, rotation: PlanetRotation, planet: Planet) -> None:
    """The canopy bodies of the vehicle's parachutes that have a ``canopy`` table
    (:mod:`ggncs_mb.bodies.canopy`), handed to the vehicle's parachute load, which drives them."""
    from .bodies.canopy import add_canopy
    from .environment.parachute import ParachuteLoad

    chutes = [p for p in vehicle.parachutes if p.canopy is not None]
    load = next((p for p in loads if isinstance(p, ParachuteLoad)), None)
    if not chutes or load is None:
        return
    if spacecraft_build.ports.node is None:
        raise NotImplementedError("a kinematic-tree spacecraft carries no canopy (builds.choose_build gives it another "
                                  "build)")
    for chute in chutes:
        canopy = add_canopy(ctx, spacecraft_build, owner, chute.name, chute.canopy.spec(), r_I, v_I, C_IB, rotation,
                            planet.rotation_rate, load.corotating)
        ctx.keep_alive += canopy.keep_alive
        load.canopies[chute.name] = canopy


def canopy_step_drag(mbs: exu.MainSystem, loads: list, keep_alive: list[Any]) -> None:
    """exudyn's pre-step function setting the drag of the flying canopy bodies of ``loads`` (parachute
    loads with canopies) before every solver step (:meth:`ggncs_mb.environment.parachute.ParachuteLoad.step_drag`).

    A Python call per step (not per stage): exudyn calls it with the step's end time and the state at
    its start, so the drag is held over each step, at the step's start (:mod:`ggncs_mb.bodies.canopy` says
    why not at update instants). Measured: 0.2-0.3 ms a step while a canopy flies (its state, a
    geodetic conversion, the atmosphere), about 1 us otherwise."""
    if not loads:
        return
    start = [0.0]
    canopies = [c for load in loads for c in load.canopies.values()]

    def pre_step(mbs: exu.MainSystem, t: float) -> bool:
        if any(c.deployed and not c.released for c in canopies):
            for load in loads:
                load.step_drag(start[0])
        start[0] = t
        return True

    mbs.SetPreStepUserFunction(pre_step)
    keep_alive.append(pre_step)


def scenario_link_specs(scenario: Scenario, built_spacecraft: Sequence[BuiltSpacecraft]
                        ) -> tuple[list[LinkSpec], dict[tuple[str, str], tuple[int | None, np.ndarray]]]:
    """The links of the scenario's ``[[links]]`` tables (:mod:`ggncs_mb.links`) and where the docking
    ports they join are: (exudyn body, None for the central body; position in that body's frame from
    its node), :func:`ggncs_mb.builds.base.place_port` (the central body: B from its centre of mass,
    the port's ``position_G_m`` less the central body's centre of mass in G; B's axes are G's). A
    link's port orientations (``C_B_chaser``, ``C_B_target``) are set in the frames of those bodies."""
    from .builds.base import place_port
    from .links import link_class
    from .links.base import PortRef

    by_name = {sc.name: sc for sc in built_spacecraft}
    instances = {instance.name: instance for instance in scenario.spacecraft}
    specs, positions = [], {}
    for section in scenario.links:
        refs, ports, frames = [], [], []
        for ref in (section.chaser_port, section.target_port):
            sc_name, port_name = ref.split(".")
            vehicle = scenario.vehicle_of(instances[sc_name])
            port = next(p for p in vehicle.docking_ports if p.name == port_name)
            placement = place_port(by_name[sc_name].build, vehicle, port)
            positions[(sc_name, port_name)] = (placement.body, placement.position_L)
            refs.append(PortRef(sc_name, port_name))
            ports.append(port)
            frames.append(placement.C_LP)
        link = link_class(section.type).from_section(section, *ports)
        if hasattr(link, "C_B_chaser"):  # a port on an appendage: its frame in the appendage body's
            link.C_B_chaser, link.C_B_target = frames
        specs.append(LinkSpec(link, *refs))
    return specs, positions


def system_outputs(built: BuiltSystem) -> list[SystemGroup]:
    """The system-level channel groups of ``built`` (:class:`ggncs_mb.outputs.channels.SystemGroup`):
    channels made from several spacecraft at once: each deputy's motion about its chief
    (``[outputs] relative_to``)."""
    from .outputs.relative import RelativeOutputs

    relative = RelativeOutputs.of(built)
    groups: list[SystemGroup] = [relative] if relative.pairs else []
    if built.probe is not None and built.probe.atmosphere is not None:
        from .outputs.environment import HeatLoadOutputs

        groups.append(HeatLoadOutputs([sc.name for sc in built.spacecraft]))
    stack = stack_outputs(built)
    return groups + ([stack] if stack is not None else [])


def stack_outputs(built: BuiltSystem) -> SystemGroup | None:
    """The docked stack's mass-property channels (:mod:`ggncs_mb.outputs.stack`) of every link that can be
    captured (one with a ``state`` channel: free, captured, latched), None without such a link."""
    from .builds.base import spin_inertia
    from .outputs.stack import PartMass, StackLink, StackOutputs

    links = [StackLink(b.link.name, b.owner, b.spec.second.spacecraft) for b in built.links
             if any(c.name == "state" for c in b.link.channels())]
    if not links:
        return None
    parts = {}
    for sc in built.spacecraft:
        tank = getattr(sc.build, "propellant", None)  # the node builds' tank: its mass and inertia per propellant
        parts[sc.name] = PartMass(np.asarray(sc.build.com_G, dtype=float), float(sc.build.total_mass),
                                  np.asarray(sc.build.inertia_B, dtype=float),
                                  spin_inertia(getattr(sc.build, "gyrostat", None)),  # left out of system_inertia_G
                                  tank.mass_properties if tank is not None else None,
                                  tuple(e.name for load in sc.held_loads
                                        for e in getattr(load.perturbation, "engines", ())))
    return StackOutputs(links, parts)


def exudyn_origin_I(scenario: Scenario, gm: float) -> np.ndarray:
    """Where exudyn's global origin is in I (m): exudyn holds positions r_I - origin_I.

    Generalized-alpha solves index-3 joint constraints with a Jacobian that grows as 1/h^2: with
    positions of 7e6 m their round-off (1e-9 m) stopped the joints build converging below 1 ms
    (hub rate 3e-5, modal coordinates 1e-3 of their ranges; measured). With the origin at the first
    spacecraft's initial position the same runs converge at second order (1.5e-5 and 1.1e-3 at 1 ms,
    4e-6 and 2.7e-4 at 0.5 ms). The explicit solvers keep the planet's centre as origin: their
    adaptive step control weighs the coordinates' size, and they hold no constraints.
    """
    if scenario.simulation.solver != "generalized_alpha" or not scenario.spacecraft:
        return np.zeros(3)
    return np.asarray(scenario.initial_orbit(scenario.spacecraft[0], gm)[0], dtype=float)


def exudyn_frame_C_IE(scenario: Scenario, gm: float, node_type: exu.NodeType) -> np.ndarray:
    """C_IE, how exudyn's global frame E is turned from I: r_I = origin_I + C_IE r_E.

    With rotation-vector nodes (the explicit solvers), E is turned so that every central body's
    attitude in E starts far from the identity, where exudyn's Lie-group update loses rotation
    increments (:mod:`ggncs_mb.bodies.rigid`; tests/test_lie_group_frame.py). Not turned (the identity)
    for generalized-alpha (Euler-parameter nodes, which have no such loss) and in a system with a
    kinematic tree or an appendage on a moving joint, whose exudyn parts are read in I directly
    (left out there: a central body starting at the identity keeps the loss)."""
    if node_type != exu.NodeType.RotationRotationVector:
        return np.eye(3)
    attitudes = []
    for instance in scenario.spacecraft:
        vehicle = scenario.vehicle_of(instance)
        if build_class(choose_build(vehicle).kind).reads_parts_in_I:
            return np.eye(3)
        attitudes.append(quat_to_matrix(scenario.initial_state(instance, gm)[2]))
    return lie_group_frame_C_IE(attitudes)


def _has_avionics(vehicle, instance) -> bool:
    return bool(vehicle.sensors or vehicle.actuators or instance.gnc is not None)


def nominal_mass_properties(mbs: exu.MainSystem, sc: BuiltSpacecraft) -> tuple[float, np.ndarray]:
    """Mass (kg) and inertia about the system's centre of mass (kg m^2, B) of the spacecraft as
    built: what its flight software is told (undeformed appendages, joints at their initial angles)."""
    return sc.build.nominal_mass_properties(mbs)


def onboard_sun(epoch: Epoch, planet: Planet):
    """The flight software's Sun model: the Sun's position (m, in I, from the central body) as a
    function of t; None for a body with no ephemeris entry.

    About the Earth: the low-order series of Montenbruck & Gill (1 arcmin), what flight software
    carries. About any other body (Mars, the Moon, a custom body sharing a DE421 body's position):
    JPL DE421, the ephemeris the environment uses there (the series is geocentric only); a
    low-order planetary theory on board is not modelled."""
    from .environment.ephemerides import make_ephemeris

    if planet.ephemeris_name is None:
        return None
    if planet.ephemeris_name == "sun":
        return lambda t: np.zeros(3)
    model = "low_order" if planet.ephemeris_name == "earth" else "de421"
    ephemeris = make_ephemeris(model, epoch, planet.ephemeris_name)
    return lambda t: ephemeris.position_I("sun", t)
