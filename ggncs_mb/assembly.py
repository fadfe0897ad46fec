"""Scenario -> exudyn system: each block adds itself.

The exudyn global frame E is the inertial frame I of the central body, moved (generalized-alpha:
:func:`exudyn_origin_I`) or turned (rotation-vector nodes: :func:`exudyn_frame_C_IE`). The planet is a ground
object at the origin; each spacecraft is a rigid body (its central body; appendages, wheels and
the rest join it in later blocks) attracted by the planet's gravity at every solver stage.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import exudyn as exu
import numpy as np
from exudyn.utilities import MarkerBodyPosition

from .avionics.loop import AvionicsLoop
from .bodies.appendages import (
    FlexibleAppendageItems,
    RigidAppendageItems,
    add_flexible_appendage,
    add_rigid_appendage,
    joint_rotation,
    mass_centre_marker,
)
from .bodies.applied_loads import StepTorque
from .bodies.central_gravity import CentralGravityItems, add_central_gravity, add_point_mass_gravity
from .bodies.gyrostat_wheels import GyrostatWheels, add_gyrostat_wheels, wheel_rigid_parts
from .bodies.held_loads import HeldLoad, add_actuator_load, add_held_load, add_held_load_on_tree
from .bodies.joint_control import JointControl
from .bodies.jointed import JointedAppendage, JointedDrives, add_jointed_appendage, gravity_marker
from .bodies.kinematic_tree import TreeSpacecraft, add_tree_spacecraft
from .bodies.rigid import RigidBodyItems, add_rigid_body, lie_group_frame_C_IE, node_state_I, rigid_body_node_type
from .environment.gravity import PointMassGravity, ZonalGravity
from .environment.planets import Planet
from .environment.probe import EnvironmentProbe
from .frames.planet_rotation import PlanetRotation
from .frames.quaternion import quat_to_matrix
from .frames.time import Epoch
from .scenario.instantiate import (
    make_atmosphere,
    make_ephemeris_for,
    make_epoch,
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
    name: str
    mass: float
    inertia_B: np.ndarray
    body: RigidBodyItems | None  # None when built as a kinematic tree
    held_loads: list[HeldLoad] = field(default_factory=list)
    rigid_appendages: list[RigidAppendageItems] = field(default_factory=list)
    flexible_appendages: list[FlexibleAppendageItems] = field(default_factory=list)
    com_G: np.ndarray = field(default_factory=lambda: np.zeros(3))  # the central body's centre of mass in G
    tree: TreeSpacecraft | None = None
    joint_control: JointControl | None = None
    gravity: CentralGravityItems | None = None
    avionics: AvionicsLoop | None = None
    actuator_load: HeldLoad | None = None  # the avionics' force and torque, held between their updates
    propellant: PropellantTank | None = None
    jointed: list[JointedAppendage] = field(default_factory=list)  # appendages on moving joints (joints build)
    gyrostat: GyrostatWheels | None = None  # wheels beside flexible appendages (node and joints builds)
    origin_I: np.ndarray = field(default_factory=lambda: np.zeros(3))  # see :func:`exudyn_origin_I`
    C_IE: np.ndarray = field(default_factory=lambda: np.eye(3))  # see :func:`exudyn_frame_C_IE`

    @property
    def total_mass(self) -> float:
        if self.tree is not None:
            return self.tree.total_mass
        return self.mass + sum(a.mass for a in self.rigid_appendages) + sum(
            a.modeset.total_mass for a in self.flexible_appendages) + sum(a.mass for a in self.jointed)


@dataclass
class PropellantTank:
    """The thrusters' propellant in the central body: a uniform sphere of ``radius`` at its centre of
    mass (slosh and the centre-of-mass shift left out). ``dry_mass``, ``dry_inertia_B``: the central
    body without it."""

    dry_mass: float
    dry_inertia_B: np.ndarray
    radius: float

    def mass_properties(self, propellant: float) -> tuple[float, np.ndarray]:
        return (self.dry_mass + propellant,
                self.dry_inertia_B + propellant * 0.4 * self.radius**2 * np.eye(3))


@dataclass
class BuiltSystem:
    """The exudyn system of a scenario and the pure blocks it was made of."""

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


def add_appendages(mbs: exu.MainSystem, hub: RigidBodyItems, vehicle, com_G: np.ndarray, node_type: exu.NodeType,
                   base_dir, prefix: str = "") -> tuple[list[RigidAppendageItems], list[FlexibleAppendageItems]]:
    """The appendages of a vehicle on the central body's node (fixed and locked joints); their
    exudyn items are named ``prefix + name`` (the spacecraft's name: exudyn names are unique, and
    several spacecraft may be one vehicle), the items returned keep the appendage's own name."""
    from .scenario.instantiate import load_appendage_modes

    rigid, flexible = [], []
    for appendage in vehicle.appendages:
        joint = appendage.joint
        if joint.moves:
            continue
        C_BA = joint_rotation(joint.orientation.matrix(), np.radians(joint.angle_deg))
        r_BJ = np.asarray(joint.position_G_m, dtype=float) - com_G  # node frame: origin at the centre of mass
        if appendage.type == "rigid":
            rigid.append(add_rigid_appendage(mbs, hub.node, prefix + appendage.name, appendage.mass_kg,
                                             appendage.inertia_J, appendage.center_of_mass_J_m, r_BJ, C_BA))
        else:
            modeset = load_appendage_modes(appendage, base_dir)
            flexible.append(add_flexible_appendage(mbs, hub.node, prefix + appendage.name, modeset, r_BJ, C_BA,
                                                   node_type, tuple(appendage.output_grids)))
    return _own_names(rigid, prefix), _own_names(flexible, prefix)


def _own_names(items: list, prefix: str) -> list:
    """Items built under ``prefix + name`` with their own name back (the channels are named by it)."""
    return [dataclasses.replace(item, name=item.name.removeprefix(prefix)) for item in items]


def add_jointed_appendages(mbs: exu.MainSystem, hub: RigidBodyItems, vehicle, com_G: np.ndarray, hub_state: tuple,
                           base_dir, prefix: str = "") -> list[JointedAppendage]:
    """The appendages of a vehicle on moving joints, each a body of its own on a revolute joint
    (exudyn items named as in :func:`add_appendages`)."""
    from .scenario.instantiate import load_appendage_modes

    out = []
    for appendage in vehicle.appendages:
        joint = appendage.joint
        if not joint.moves:
            continue
        r_BJ = np.asarray(joint.position_G_m, dtype=float) - com_G
        if appendage.type == "rigid":
            out.append(add_jointed_appendage(mbs, hub.body, prefix + appendage.name, joint, r_BJ, hub_state,
                                             mass=appendage.mass_kg, inertia_A=appendage.inertia_J,
                                             com_A=appendage.center_of_mass_J_m))
        else:
            out.append(add_jointed_appendage(mbs, hub.body, prefix + appendage.name, joint, r_BJ, hub_state,
                                             modeset=load_appendage_modes(appendage, base_dir),
                                             output_grids=tuple(appendage.output_grids)))
    return _own_names(out, prefix)


def build(scenario: Scenario) -> BuiltSystem:
    """Create and assemble the exudyn system of ``scenario`` (relative file names are taken from
    the folder of the scenario file it was loaded from)."""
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

    built_spacecraft = []
    keep_alive: list[Any] = []
    for instance in scenario.spacecraft:
        vehicle = scenario.vehicle_of(instance)
        r_I, v_I = instance.orbit.state_si(planet.gm)
        r_exudyn, v_exudyn = C_EI @ (r_I - origin_I), C_EI @ v_I
        hub_mass, hub_inertia, hub_com_G = vehicle.body.mass_properties(base_dir)
        loads = make_perturbations(scenario, vehicle.body, base_dir, shared)
        loads += [StepTorque(np.asarray(load.torque_G_N_m, dtype=float), load.start_s, load.end_s)
                  for load in instance.loads if load.type == "step_torque"]
        q_IB, omega_B = instance.attitude.initial_state(r_I, v_I)
        C_IB = quat_to_matrix(q_IB)
        if vehicle.is_tree:
            assert np.array_equal(C_IE, np.eye(3))  # exudyn_frame_C_IE: E is not turned with a tree
            tree = add_tree_spacecraft(mbs, vehicle, hub_mass, hub_inertia, hub_com_G, r_exudyn, v_I, C_IB,
                                       omega_B, instance.name)
            gravity_items = None
            if gravity is not None:
                gravity_items = add_central_gravity(mbs, planet_marker, tree.com_marker, tree.total_mass, gravity_E)
                keep_alive += gravity_items.keep_alive
            held = [add_held_load_on_tree(mbs, tree.com_body, p) for p in loads]
            control = JointControl.from_scenario(tree, instance, scenario.simulation)
            actuator_load = add_actuator_load(mbs, tree.com_body, None) if _has_avionics(vehicle, instance) else None
            tree.origin_I = origin_I
            built_spacecraft.append(BuiltSpacecraft(instance.name, tree.hub_mass, tree.hub_inertia_B, None, held,
                                                    com_G=hub_com_G, tree=tree, joint_control=control,
                                                    gravity=gravity_items, actuator_load=actuator_load,
                                                    origin_I=origin_I))
            continue
        tank = None
        propellant = sum(a.propellant_kg for a in vehicle.actuators if a.type == "thrusters")
        if propellant > 0.0:
            radius = max(a.tank_radius_m for a in vehicle.actuators if a.type == "thrusters")
            tank = PropellantTank(hub_mass, hub_inertia, radius)
            hub_mass, hub_inertia = tank.mass_properties(propellant)
        body = add_rigid_body(
            mbs, hub_mass, hub_inertia, r_exudyn, v_exudyn, C_EI @ C_IB, omega_B, node_type,
            name=instance.name)
        prefix = f"{instance.name}/"  # exudyn item names: unique although several spacecraft are one vehicle
        rigid, flexible = add_appendages(mbs, body, vehicle, hub_com_G, node_type, base_dir, prefix)
        jointed = add_jointed_appendages(mbs, body, vehicle, hub_com_G, (r_exudyn, v_exudyn, C_EI @ C_IB, omega_B),
                                         base_dir, prefix)
        gyrostat = None
        if vehicle.wheels:
            rigid += _own_names([add_rigid_appendage(mbs, body.node, prefix + name, mass, inertia, np.zeros(3), r_BW,
                                                     np.eye(3))
                                 for name, mass, r_BW, inertia in wheel_rigid_parts(vehicle, hub_com_G)], prefix)
            gyrostat = add_gyrostat_wheels(mbs, body.body, body.node, planet_ground, vehicle, instance, omega_B,
                                           min(0.1, scenario.simulation.output_step_s))
        gravity_items = None
        if gravity is not None:
            gravity_items = add_node_gravity(mbs, planet_marker, body, rigid, flexible, gravity_E)
            keep_alive += gravity_items.keep_alive
            for appendage in jointed:
                keep_alive += add_central_gravity(mbs, planet_marker, gravity_marker(mbs, appendage), appendage.mass,
                                                  gravity_E).keep_alive
        # field forces at the centre of mass of the central body and the appendages on its node; in
        # the joints build the moving appendages' share acts there too (left out: its lever arm)
        system_com_B = node_system_com_B(body, rigid, flexible)[1]
        held = [add_held_load(mbs, body.body, p, system_com_B, C_IE=C_IE) for p in loads]
        actuator_load = add_actuator_load(mbs, body.body, body.body, C_IE=C_IE) if _has_avionics(vehicle, instance) \
            else None
        drives = JointedDrives(jointed) if any(a.section.state == "driven" for a in jointed) else None
        built_spacecraft.append(BuiltSpacecraft(instance.name, hub_mass, hub_inertia, body, held, rigid, flexible,
                                                hub_com_G, gravity=gravity_items, actuator_load=actuator_load,
                                                propellant=tank, jointed=jointed, joint_control=drives,
                                                gyrostat=gyrostat, origin_I=origin_I, C_IE=C_IE))

    mbs.Assemble()
    for instance, sc in zip(scenario.spacecraft, built_spacecraft, strict=True):
        vehicle = scenario.vehicle_of(instance)
        if _has_avionics(vehicle, instance):
            mass, inertia_B = nominal_mass_properties(mbs, sc)
            sc.avionics = make_avionics(scenario, instance, vehicle, mass, inertia_B, sc.com_G, planet.gm,
                                        onboard_sun(epoch, planet), gravity)
    return BuiltSystem(scenario, system_container, mbs, epoch, planet, rotation, gravity, built_spacecraft,
                       ephemeris, probe, keep_alive)


def add_node_gravity(mbs: exu.MainSystem, planet_marker: int, hub: RigidBodyItems,
                     rigid: list[RigidAppendageItems], flexible: list[FlexibleAppendageItems],
                     gravity: PointMassGravity | ZonalGravity) -> CentralGravityItems:
    """The central gravity on a central body and the appendages sharing its node: the point-mass
    pull on each part at its own centre of mass (a flexible one's spread over its grids by their
    masses), so that the weights add no torque about the system's centre of mass; the zonal terms
    (1e-3 of the pull in LEO) on the whole mass at the undeformed system centre of mass. The tidal
    difference across the spacecraft (1e-7 of g over 10 m in LEO) is left out. Measured, with the
    whole weight at the central body's centre of mass instead: a 1000 kg hub with a 50 kg panel
    3.5 m out hung from it as a pendulum, locked to the radial direction in a 7000 km orbit."""
    if not (rigid or flexible):
        return add_central_gravity(mbs, planet_marker, hub.marker, hub.mass, gravity)
    zonal_marker = zonal_mass = None
    if isinstance(gravity, ZonalGravity):  # the zonal terms on the whole mass at the system's centre of mass
        zonal_mass, com_B = node_system_com_B(hub, rigid, flexible)
        zonal_marker = int(mbs.AddMarker(MarkerBodyPosition(bodyNumber=hub.body, localPosition=com_B.tolist())))
    items = add_central_gravity(mbs, planet_marker, hub.marker, hub.mass, gravity, zonal_marker, zonal_mass)
    for app in rigid:
        marker = mbs.AddMarker(MarkerBodyPosition(bodyNumber=app.body, localPosition=app.com_B.tolist()))
        items.objects.append(add_point_mass_gravity(mbs, planet_marker, int(marker), app.mass, gravity))
    for app in flexible:
        marker = mass_centre_marker(mbs, app.body, app.point_masses, app.positions_B, app.shapes_B, app.modeset.n_grids)
        items.objects.append(add_point_mass_gravity(mbs, planet_marker, marker, app.modeset.total_mass, gravity))
    return items


def node_system_com_B(hub: RigidBodyItems, rigid: list[RigidAppendageItems],
                      flexible: list[FlexibleAppendageItems]) -> tuple[float, np.ndarray]:
    """Mass (kg) and undeformed centre of mass (m, from the central body's, in B) of a central body
    with the appendages on its node."""
    parts = [(hub.mass, np.zeros(3))] + [(app.mass, app.com_B) for app in rigid]
    for app in flexible:
        masses = app.point_masses
        parts.append((app.modeset.total_mass, masses @ app.positions_B / masses.sum()))
    total = sum(m for m, _ in parts)
    return float(total), sum(m * c for m, c in parts) / total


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
    return np.asarray(scenario.spacecraft[0].orbit.state_si(gm)[0], dtype=float)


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
        if vehicle.is_tree or any(appendage.joint.moves for appendage in vehicle.appendages):
            return np.eye(3)
        r_I, v_I = instance.orbit.state_si(gm)
        attitudes.append(quat_to_matrix(instance.attitude.initial_state(r_I, v_I)[0]))
    return lie_group_frame_C_IE(attitudes)


def _has_avionics(vehicle, instance) -> bool:
    return bool(vehicle.sensors or vehicle.actuators or instance.gnc is not None)


def nominal_mass_properties(mbs: exu.MainSystem, sc: BuiltSpacecraft) -> tuple[float, np.ndarray]:
    """Mass (kg) and inertia about the system's centre of mass (kg m^2, B) of the spacecraft as
    built: what its flight software is told (undeformed appendages, joints at their initial angles)."""
    from .environment.perturbations import BodyState
    from .multibody_outputs import TreeOutputs
    from .post import flexible_energy as fe

    if sc.tree is not None or sc.jointed:
        from .jointed_outputs import jointed_sample

        if sc.tree is not None:
            hub = BodyState(*sc.tree.hub_state(mbs), sc.mass, sc.inertia_B)
            outputs = TreeOutputs(sc)
            six = outputs.derive([outputs.capture(mbs, hub)])["system_inertia_G"][0]
        else:
            hub = BodyState(*node_state_I(mbs, sc.body.node, sc.origin_I, sc.C_IE), sc.mass, sc.inertia_B)
            spin = _spin_inertia(sc)[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]
            six = jointed_sample(mbs, sc, hub)["system_inertia_G"] + spin
        xx, yy, zz, xy, xz, yz = six
        return sc.total_mass, np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    rigid = [fe.RigidPart(sc.mass, np.zeros(3), sc.inertia_B)]
    rigid += [fe.RigidPart(a.mass, a.com_B, a.inertia_cm_B) for a in sc.rigid_appendages]
    flexible = [(fe.FlexiblePart(a.point_masses, a.positions_B, a.shapes_B, a.stiffness, a.damping),
                 np.zeros((1, a.modeset.n_modes))) for a in sc.flexible_appendages]
    mass, _, inertia = fe.mass_properties(rigid, flexible)
    return mass, inertia[0] + _spin_inertia(sc)


def appendage_own_inertia_B(sc: BuiltSpacecraft) -> np.ndarray:
    """Sum of the inertias (kg m^2, B) of the appendages on the central body's node, each about its
    own centre of mass (a flexible one undeformed)."""
    from .post import flexible_energy as fe

    total = sum((app.inertia_cm_B for app in sc.rigid_appendages), np.zeros((3, 3)))
    for app in sc.flexible_appendages:
        part = fe.FlexiblePart(app.point_masses, app.positions_B, app.shapes_B, app.stiffness, app.damping)
        total = total + fe.mass_properties([], [(part, np.zeros((1, app.modeset.n_modes)))])[2][0]
    return total


def _spin_inertia(sc: BuiltSpacecraft) -> np.ndarray:
    """The gyrostat wheels' spin inertia J_s a a^T, which their rigid parts leave out."""
    if sc.gyrostat is None:
        return np.zeros((3, 3))
    g = sc.gyrostat
    return np.einsum("k,ki,kj->ij", g.spin_inertia, g.axes_B, g.axes_B)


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
