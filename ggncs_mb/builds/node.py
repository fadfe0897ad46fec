"""The node build: a central body whose appendages on fixed and locked joints share its node.

No constraint: explicit solvers stay usable, and a flexible array on a locked joint is cheapest
this way (DESIGN, Multi-body). The central body is a rigid body; each rigid appendage is a rigid
body on the same node, each flexible one an ``ObjectFFRFreducedOrder`` on it; wheels beside
flexible appendages make the central body a gyrostat (:mod:`.gyrostat`). Gravity: the point-mass
pull on each part at its own centre of mass, the zonal terms at the system's; the held field forces
at the system's undeformed centre of mass (:meth:`NodeBuild.add_held_load`).

Its output channels (energies, powers, mass properties, modal coordinates and grid motion) are
derived per batch (:class:`NodeBuildOutputs`): at each output instant the run captures only what
exudyn holds (the central body's velocity and rate in B, each flexible appendage's modal coordinates
and rates) and the few scalars that depend on Python-side state then (the power of the held loads,
the wheels' spin energy); the channels are derived from a batch of captures at once
(:mod:`ggncs_mb.flexible.energy`), where a numpy call costs the same for one instant as for
hundreds: per sample this measured 280 us one at a time on the seed's flexible example (273 grids
per wing) against some 20 us in batches.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import exudyn as exu
import numpy as np
from exudyn.utilities import MarkerBodyPosition, MarkerBodyRigid
from numpy.typing import NDArray

from ..bodies.appendages import (
    FlexibleAppendageItems,
    RigidAppendageItems,
    add_flexible_appendage,
    add_rigid_appendage,
    joint_rotation,
    mass_centre_marker,
)
from ..bodies.central_gravity import CentralGravityItems, add_central_gravity, add_point_mass_gravity
from ..bodies.gyrostat_wheels import GyrostatWheels
from ..bodies.held_loads import HeldLoad, add_actuator_load, add_held_load, held_loads_power
from ..bodies.rigid import RigidBodyItems, add_rigid_body, node_state_I, set_rigid_body_mass
from ..environment.gravity import ZonalGravity
from ..environment.perturbations import BodyState
from ..flexible import energy as fe
from ..frames.rotation import cross
from ..outputs.appendages import SYSTEM_CHANNELS, flexible_appendage_channels, modal_coordinates
from ..outputs.channels import BatchedGroup, ChannelSpec
from .base import BuildContext, Ports, own_names, spin_inertia
from .gyrostat import add_gyrostat, gyrostat_channels, gyrostat_sample

FloatArray = NDArray[np.float64]
_ovt = exu.OutputVariableType


@dataclass
class PropellantTank:
    """The propellant in the central body: the thrusters' tank, a uniform sphere of ``radius``, and
    each engine's own (``engine_radii``, in the order of the vehicle's engines), all at its centre of
    mass (slosh and the centre-of-mass shift left out). ``dry_mass``, ``dry_inertia_B``: the central
    body without them."""

    dry_mass: float
    dry_inertia_B: np.ndarray
    radius: float
    engine_radii: tuple[float, ...] = ()

    def mass_properties(self, propellant: float, engines: tuple[float, ...] | list[float] = ()
                        ) -> tuple[float, np.ndarray]:
        """Mass and inertia of the central body with ``propellant`` kg in the thrusters' tank and
        ``engines`` kg in the engines' (none given: empty)."""
        inertia = propellant * 0.4 * self.radius**2
        inertia += sum(m * 0.4 * r**2 for m, r in zip(engines, self.engine_radii, strict=False))
        return self.dry_mass + propellant + sum(engines), self.dry_inertia_B + inertia * np.eye(3)


def thruster_propellant(vehicle) -> float:
    """The propellant of the vehicle's thrusters (kg; 0: not tracked)."""
    return sum(a.propellant_kg for a in vehicle.actuators if a.type == "thrusters")


def propellant_tank(vehicle, hub_mass: float, hub_inertia: FloatArray) -> PropellantTank | None:
    """The tank of the vehicle's thrusters and its engines' tanks (None without propellant)."""
    engines = getattr(vehicle, "engines", [])
    if thruster_propellant(vehicle) <= 0.0 and not engines:
        return None
    radius = max((a.tank_radius_m for a in vehicle.actuators if a.type == "thrusters"), default=0.0)
    return PropellantTank(hub_mass, hub_inertia, radius, tuple(e.tank_radius_m for e in engines))


def add_appendages(mbs: exu.MainSystem, hub: RigidBodyItems, vehicle, com_G: np.ndarray, node_type: exu.NodeType,
                   base_dir, prefix: str = "") -> tuple[list[RigidAppendageItems], list[FlexibleAppendageItems]]:
    """The appendages of a vehicle on the central body's node (fixed and locked joints); exudyn
    items named ``prefix + name`` (:func:`.base.own_names`)."""
    from ..scenario.instantiate import load_appendage_modes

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
    return own_names(rigid, prefix), own_names(flexible, prefix)


def add_node_gravity(mbs: exu.MainSystem, planet_marker: int, hub: RigidBodyItems,
                     rigid: list[RigidAppendageItems], flexible: list[FlexibleAppendageItems],
                     gravity) -> CentralGravityItems:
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


@dataclass
class NodeBuild:
    """A central body with its fixed and locked appendages on its node (see the module's docstring)."""

    kind: ClassVar[str] = "node"
    reads_parts_in_I: ClassVar[bool] = False  # its parts are read in B: exudyn's frame E may be turned

    body: RigidBodyItems
    mass: float
    inertia_B: FloatArray
    com_G: FloatArray
    ports: Ports
    node_rigid: list[RigidAppendageItems] = field(default_factory=list)  # rigid appendages and wheel parts
    node_flexible: list[FlexibleAppendageItems] = field(default_factory=list)
    gyrostat: GyrostatWheels | None = None
    propellant: PropellantTank | None = None
    gravity: CentralGravityItems | None = None
    origin_I: FloatArray = field(default_factory=lambda: np.zeros(3))
    C_IE: FloatArray = field(default_factory=lambda: np.eye(3))
    system_com_B: FloatArray = field(default_factory=lambda: np.zeros(3))  # undeformed, from the node

    @classmethod
    def add(cls, ctx: BuildContext, instance, vehicle, hub_mass: float, hub_inertia: FloatArray,
            hub_com_G: FloatArray, r_I: FloatArray, v_I: FloatArray, C_IB: FloatArray, omega_B: FloatArray
            ) -> NodeBuild:
        """Add the spacecraft ``instance`` of ``vehicle`` to ``ctx.mbs``: the central body at r_I, v_I,
        C_IB, omega_B (I), its appendages, wheels and gravity."""
        mbs, C_EI = ctx.mbs, ctx.C_IE.T
        r_E, v_E, C_EB = C_EI @ (r_I - ctx.origin_I), C_EI @ v_I, C_EI @ C_IB
        tank = propellant_tank(vehicle, hub_mass, hub_inertia)
        if tank is not None:
            hub_mass, hub_inertia = tank.mass_properties(thruster_propellant(vehicle),
                                                         [e.propellant_kg for e in getattr(vehicle, "engines", [])])
        body = add_rigid_body(mbs, hub_mass, hub_inertia, r_E, v_E, C_EB, omega_B, ctx.node_type, name=instance.name)
        prefix = f"{instance.name}/"  # exudyn item names: unique although several spacecraft are one vehicle
        rigid, flexible = add_appendages(mbs, body, vehicle, hub_com_G, ctx.node_type, ctx.scenario.base_dir, prefix)
        moving = cls._add_moving_appendages(ctx, body, vehicle, hub_com_G, (r_E, v_E, C_EB, omega_B), prefix)
        wheel_parts, gyrostat = add_gyrostat(ctx, body, vehicle, instance, omega_B, hub_com_G)
        rigid += wheel_parts
        gravity = None
        if ctx.gravity_E is not None:
            gravity = add_node_gravity(mbs, ctx.planet_marker, body, rigid, flexible, ctx.gravity_E)
            ctx.keep_alive += gravity.keep_alive
            cls._add_moving_gravity(ctx, moving)
        system_com_B = node_system_com_B(body, rigid, flexible)[1]
        body_marker = int(mbs.AddMarker(MarkerBodyRigid(bodyNumber=body.body, localPosition=[0.0, 0.0, 0.0])))
        com_marker = int(mbs.AddMarker(MarkerBodyPosition(bodyNumber=body.body, localPosition=system_com_B.tolist())))
        build = cls(body, hub_mass, hub_inertia, hub_com_G, Ports(body.body, body_marker, com_marker, body.node),
                    rigid, flexible, gyrostat, tank, gravity, ctx.origin_I, ctx.C_IE, system_com_B)
        build._set_moving(moving)
        return build

    # the joints build's hooks (appendages on moving joints): none here
    @classmethod
    def _add_moving_appendages(cls, ctx, body, vehicle, hub_com_G, hub_state, prefix: str = "") -> list:
        return []

    @classmethod
    def _add_moving_gravity(cls, ctx, moving) -> None:
        return None

    def _set_moving(self, moving: list) -> None:
        return None

    def __post_init__(self) -> None:
        self._own_inertia_B = self._appendage_own_inertia_B()

    # --- state and loads -----------------------------------------------------------------------------
    @property
    def total_mass(self) -> float:
        return self.mass + sum(a.mass for a in self.node_rigid) + sum(a.modeset.total_mass for a in self.node_flexible)

    def body_state(self, mbs: exu.MainSystem) -> BodyState:
        return BodyState(*node_state_I(mbs, self.body.node, self.origin_I, self.C_IE), self.total_mass, self.inertia_B)

    def add_held_load(self, mbs: exu.MainSystem, perturbation: Any) -> HeldLoad:
        """Field forces at the centre of mass of the central body and the appendages on its node (in
        the joints build the moving appendages' share acts there too; left out: its lever arm)."""
        return add_held_load(mbs, self.body.body, perturbation, self.system_com_B, C_IE=self.C_IE)

    def add_actuator_load(self, mbs: exu.MainSystem) -> HeldLoad:
        return add_actuator_load(mbs, self.body.body, self.body.body, C_IE=self.C_IE)

    def loads_changed(self, mbs: exu.MainSystem, held: list[HeldLoad]) -> None:
        return None  # exudyn's own loads hold them

    def controls(self) -> list[Any]:
        return [self.gyrostat] if self.gyrostat is not None else []

    def wheel_speeds(self, mbs: exu.MainSystem, t: float) -> dict[str, float]:
        if self.gyrostat is None:
            return {}
        return dict(zip(self.gyrostat.names, self.gyrostat.speeds(mbs, t).tolist(), strict=True))

    def set_wheel_torques(self, mbs: exu.MainSystem, t: float, torques: dict[str, float]) -> None:
        if self.gyrostat is not None and torques:
            self.gyrostat.set_avionics_torques(mbs, t, torques)

    @property
    def mass_changes(self) -> bool:
        return self.propellant is not None

    def set_propellant(self, mbs: exu.MainSystem, propellant: float, engines: tuple[float, ...] | list[float] = ()
                       ) -> None:
        if self.propellant is None:
            return
        mass, inertia = self.propellant.mass_properties(propellant, engines)
        if mass != self.mass:
            set_rigid_body_mass(mbs, self.body.body, mass, inertia)
            if self.gravity is not None:
                # the central body's own pull, and the zonal terms' on the whole spacecraft
                self.gravity.set_mass(mbs, mass, zonal_mass=self.total_mass - self.mass + mass)
            self.mass, self.inertia_B = mass, inertia

    # --- outputs and mass properties -------------------------------------------------------------------
    def flexible_appendages(self) -> list[Any]:
        return list(self.node_flexible)

    def moving_joints(self) -> list[str]:
        return []

    @property
    def needs_accelerations(self) -> bool:
        return any(app.output_grids for app in self.flexible_appendages())

    def channels(self) -> list[ChannelSpec]:
        return gyrostat_channels(self.gyrostat) if self.gyrostat is not None else []

    def sample(self, mbs: exu.MainSystem, state: BodyState) -> dict[str, FloatArray]:
        return gyrostat_sample(mbs, self.gyrostat) if self.gyrostat is not None else {}

    def batched(self, sc: Any) -> list[BatchedGroup]:
        return [NodeBuildOutputs(sc, self)] if (self.node_rigid or self.node_flexible) else []

    def rigid_parts(self) -> list[fe.RigidPart]:
        """The appendages on the node as rigid parts (the central body not among them)."""
        return [fe.RigidPart(app.mass, app.com_B, app.inertia_cm_B) for app in self.node_rigid]

    def flexible_parts(self) -> list[fe.FlexiblePart]:
        return [fe.FlexiblePart(app.point_masses, app.positions_B, app.shapes_B, app.stiffness, app.damping)
                for app in self.node_flexible]

    def nominal_mass_properties(self, mbs: exu.MainSystem) -> tuple[float, FloatArray]:
        """Undeformed appendages (:mod:`ggncs_mb.flexible.energy`), the wheels' spin inertia added."""
        rigid = [fe.RigidPart(self.mass, np.zeros(3), self.inertia_B), *self.rigid_parts()]
        flexible = [(part, np.zeros((1, app.modeset.n_modes)))
                    for part, app in zip(self.flexible_parts(), self.node_flexible, strict=True)]
        mass, _, inertia = fe.mass_properties(rigid, flexible)
        return mass, inertia[0] + spin_inertia(self.gyrostat)

    def _appendage_own_inertia_B(self) -> FloatArray:
        """Sum of the inertias (kg m^2, B) of the appendages on the node, each about its own centre of
        mass (a flexible one undeformed)."""
        total = sum((app.inertia_cm_B for app in self.node_rigid), np.zeros((3, 3)))
        for part, app in zip(self.flexible_parts(), self.node_flexible, strict=True):
            total = total + fe.mass_properties([], [(part, np.zeros((1, app.modeset.n_modes)))])[2][0]
        return total

    def gradient_inertia_B(self, mbs: exu.MainSystem, state: BodyState) -> FloatArray:
        """Every part already feels the central pull at its own centre of mass, which makes the
        gradient torque of their offsets; the perturbation adds that of each part's own inertia about
        its centre (the moving appendages' own left out)."""
        return self.inertia_B + self._own_inertia_B


ENERGY_CHANNELS = (
    ("kinetic_energy", 1, "J", "", "kinetic energy of the central body and its appendages"),
    ("kinetic_energy_rigid", 1, "J", "", "its part from the rigid motion (modal rates zero)"),
    ("kinetic_energy_elastic", 1, "J", "", "its part from the modal rates alone (1/2 sum m |u'|^2)"),
    ("elastic_energy", 1, "J", "", "elastic energy of the flexible appendages"),
    ("power_external", 1, "W", "", "power of the applied, environment and actuator loads on the central body"),
    ("power_elastic", 1, "W", "", "power of the elastic forces"),
    ("power_damping", 1, "W", "", "power of the modal damping forces"),
)

_SIX = ([0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2])  # xx, yy, zz, xy, xz, yz of a 3x3 tensor


class NodeBuildOutputs:
    """Capture and batch derivation of the multi-body channels of one node-build spacecraft."""

    def __init__(self, sc, build: NodeBuild):
        self.sc = sc  # the built spacecraft: its held loads
        self.build = build
        self.rigid = build.rigid_parts()
        self.flexible = build.flexible_parts()
        self.grid_shapes = [{grid: app.grid_shapes_A(grid) for grid in app.output_grids}
                            for app in build.node_flexible]

    def channels(self) -> list[ChannelSpec]:
        specs = []
        for app in self.build.node_flexible:
            specs += flexible_appendage_channels(app)
        return specs + [ChannelSpec(*spec) for spec in ENERGY_CHANNELS] + list(SYSTEM_CHANNELS)

    def capture(self, mbs: exu.MainSystem, state: BodyState) -> tuple:
        """What the channels need of this instant: (v_B, omega_B, C_IB, the central body's mass and
        inertia (a burn changes them), P_external, the wheels' spin momentum in B and energy, and per
        flexible appendage eta, eta_dot and, with output grids, eta_ddot)."""
        build = self.build
        v_B = state.C_IB.T @ state.v_I
        p_external = held_loads_power(self.sc, state.v_I, state.omega_B, state.C_IB)
        spin_momentum_B, spin = np.zeros(3), 0.0
        if build.gyrostat is not None:  # the wheels' spin, which their rigid parts leave out
            t = mbs.systemData.GetTime()
            spin_momentum_B = build.gyrostat.momentum_B(t)
            spin = 0.5 * float(np.sum(build.gyrostat.momenta(t) ** 2 / build.gyrostat.spin_inertia))
        modal = []
        for app in build.node_flexible:
            modal.append(modal_coordinates(mbs, app.modal_node, _ovt.Coordinates))
            modal.append(modal_coordinates(mbs, app.modal_node, _ovt.Coordinates_t))
            # explicit solvers compute accelerations only with computeEndOfStepAccelerations (the run sets it)
            modal.append(modal_coordinates(mbs, app.modal_node, _ovt.Coordinates_tt) if app.output_grids else None)
        return (v_B, state.omega_B.copy(), state.C_IB, build.mass, build.inertia_B, p_external, spin_momentum_B, spin,
                *modal)

    def derive(self, captures: list[tuple]) -> dict[str, FloatArray]:
        """The channels at the captured instants, each (K, width)."""
        count = len(captures)
        columns = list(zip(*captures, strict=True))
        v_B, omega_B, C_IB = np.array(columns[0]), np.array(columns[1]), np.array(columns[2])
        hub_mass, hub_inertia = np.array(columns[3]), np.array(columns[4])
        p_external, spin_momentum_B, spin = np.array(columns[5]), np.array(columns[6]), np.array(columns[7])
        flexible, out = [], {}
        elastic = np.zeros(count)
        p_elastic = np.zeros(count)
        p_damping = np.zeros(count)
        for k, (part, app, grids) in enumerate(zip(self.flexible, self.build.node_flexible, self.grid_shapes,
                                                   strict=True)):
            eta, eta_dot = np.array(columns[8 + 3 * k]), np.array(columns[9 + 3 * k])
            flexible.append((part, eta, eta_dot))
            elastic += fe.elastic_energy(part, eta)
            p_elastic += fe.elastic_power(part, eta, eta_dot)
            p_damping += fe.damping_power(part, eta_dot)
            out[f"modal_{app.name}"] = eta
            out[f"modal_rate_{app.name}"] = eta_dot
            if grids:
                eta_ddot = np.array(columns[10 + 3 * k])
                for grid, shapes in grids.items():
                    out[f"grid_{app.name}_{grid}_u_A"] = eta @ shapes
                    out[f"grid_{app.name}_{grid}_v_A"] = eta_dot @ shapes
                    out[f"grid_{app.name}_{grid}_a_A"] = eta_ddot @ shapes
        # the central body, at the node's origin, with its mass and inertia of each instant
        hub = 0.5 * hub_mass * np.einsum("ki,ki->k", v_B, v_B) + 0.5 * np.einsum(
            "ki,kij,kj->k", omega_B, hub_inertia, omega_B)
        kinetic, kinetic_rigid, kinetic_elastic = fe.kinetic_energy_parts(v_B, omega_B, self.rigid, flexible)
        _, com_B, inertia_B, momentum_B = self.mass_and_momentum(v_B, omega_B, hub_mass, hub_inertia, flexible)
        momentum_I = np.einsum("kij,kj->ki", C_IB, momentum_B + spin_momentum_B)
        out.update({"kinetic_energy": kinetic + hub + spin, "kinetic_energy_rigid": kinetic_rigid + hub + spin,
                    "kinetic_energy_elastic": kinetic_elastic, "elastic_energy": elastic,
                    "power_external": p_external, "power_elastic": p_elastic, "power_damping": p_damping,
                    "angular_momentum_I": momentum_I, "system_com_G": com_B + self.build.com_G,
                    "system_inertia_G": inertia_B[:, _SIX[0], _SIX[1]]})
        return {key: np.asarray(value, dtype=float).reshape(count, -1) for key, value in out.items()}

    def mass_and_momentum(self, v_B, omega_B, hub_mass, hub_inertia, flexible):
        """Per instant: mass, centre of mass (B, from the node), inertia about it (B) and angular
        momentum about it (B, without the wheels' spin). The central body sits at the node's origin
        with the mass and inertia of each instant: H_c = H_o - c x P about the system's centre c."""
        mass, first, second, own = fe.moments(self.rigid, [(part, eta) for part, eta, _ in flexible], len(v_B))
        mass = hub_mass + mass
        com, inertia = fe.about_centre(mass, first, second, own + hub_inertia)
        linear, angular = fe.momenta(v_B, omega_B, self.rigid, flexible)
        linear = linear + hub_mass[:, None] * v_B
        angular = angular + np.einsum("kij,kj->ki", hub_inertia, omega_B)
        return mass, com, inertia, angular - cross(com, linear)
