"""The protocol of a spacecraft build: what it adds to the exudyn system, its ports, its channels,
its mass properties and how gravity and the field forces reach its parts.

A build object is made by its class's ``add`` (one spacecraft into ``ctx.mbs``) and carries all it
needs afterwards; the rest of the code (assembly, simulation, outputs, validation, the CLI) asks it
through the methods below instead of testing which build it is.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol

import exudyn as exu
import numpy as np
from numpy.typing import NDArray

from ..bodies.held_loads import HeldLoad
from ..environment.perturbations import BodyState
from ..outputs.channels import BatchedGroup, ChannelSpec

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Ports:
    """The exudyn markers a link or a load can attach to, by name.

    ``body``: the central body's exudyn body number (a tree: the ``ObjectKinematicTree``);
    ``body_marker``: a rigid-body marker on the central body at its centre of mass (a force and a
    torque act there; a 6-axis spring-damper joins two of them); ``com_marker``: a position marker
    at the spacecraft's centre of mass (node and joints builds: the undeformed one, fixed in the
    central body; tree: the centre-of-mass point that carries the orbit); ``node``: the central
    body's rigid-body node (None in a tree, whose coordinates are the tree's)."""

    body: int
    body_marker: int
    com_marker: int
    node: int | None = None

    def marker(self, name: str) -> int:
        """A port by its name: 'body' (the rigid-body marker) or 'com'."""
        markers = {"body": self.body_marker, "com": self.com_marker}
        if name not in markers:
            raise KeyError(f"no port {name!r} (ports: {', '.join(markers)})")
        return markers[name]

    def rigid_marker_at(self, mbs: exu.MainSystem, position_B: FloatArray, body: int | None = None) -> int:
        """A new rigid-body marker on the central body at ``position_B`` (m, in B from the central
        body's centre of mass: the node's body frame; B's axes are G's, so a point given in G is
        ``position_G - com_G``). Its axes are B's: a port frame's orientation goes into the link.
        A kinematic tree has none (``node`` None): its links move in a frame falling with its centre
        of mass, a point mass of its own that a link's force would not reach, so a vehicle with
        docking ports is never built as one (:func:`ggncs_mb.builds.choose_build`)."""
        from exudyn.utilities import MarkerBodyRigid

        if self.node is None:
            raise NotImplementedError("a kinematic-tree spacecraft carries no port marker (builds.choose_build gives a "
                                      "docking party another build)")
        return int(mbs.AddMarker(MarkerBodyRigid(bodyNumber=self.body if body is None else body,
                                                 localPosition=[float(c) for c in position_B])))


@dataclass(frozen=True)
class PortPlacement:
    """Where a docking port's marker goes: on exudyn body ``body`` (None: the central body) at
    ``position_L`` (m, in that body's frame L from its node), with the port frame's orientation
    C_LP in L."""

    body: int | None
    position_L: FloatArray
    C_LP: FloatArray


def place_port(build: Any, vehicle: Any, port: Any) -> PortPlacement:
    """The marker of docking port ``port`` (a :class:`ggncs_mb.scenario.docking_schema.DockingPortSection`)
    of a spacecraft built as ``build``.

    On the central body: B from its centre of mass, ``position_G_m - com_G``. On a rigid appendage,
    given in its frame A (origin at the joint point, C_JA its ``orientation_in_joint``): on a fixed or
    locked joint it shares the central body's node, at r_BJ + C_BJ' C_JA p_A with C_BJ' the joint
    frame turned by the joint's angle; on a moving joint (the joints build) it is a body of its own
    whose node is its centre of mass and whose frame is J', at C_JA p_A - c_J (c_J its centre of mass
    from the joint point, in J)."""
    from ..bodies.appendages import joint_rotation

    C_AP = port.orientation.matrix()
    if port.appendage is None:
        return PortPlacement(None, np.asarray(port.position_G_m, dtype=float) - build.com_G, C_AP)
    appendage = next(a for a in vehicle.appendages if a.name == port.appendage)
    p_J = appendage.C_JA @ np.asarray(port.position_A_m, dtype=float)
    C_JP = appendage.C_JA @ C_AP
    moving = {a.name: a for a in getattr(build, "jointed", [])}
    if appendage.name in moving:
        return PortPlacement(moving[appendage.name].body, p_J - appendage.center_of_mass_J_m, C_JP)
    joint = appendage.joint
    C_BJ = joint_rotation(joint.orientation.matrix(), np.radians(joint.angle_deg))
    r_BJ = np.asarray(joint.position_G_m, dtype=float) - build.com_G
    return PortPlacement(None, r_BJ + C_BJ @ p_J, C_BJ @ C_JP)


@dataclass
class BuildContext:
    """What every build is given: the system, the planet's ground and gravity (in exudyn's frame E),
    the node type of the solver and where E is (r_I = origin_I + C_IE r_E)."""

    mbs: exu.MainSystem
    scenario: Any
    planet_ground: int
    planet_marker: int
    gravity_E: Any  # PointMassGravity | ZonalGravity | None, its pole in E
    node_type: exu.NodeType
    origin_I: FloatArray
    C_IE: FloatArray
    keep_alive: list[Any] = field(default_factory=list)


class SpacecraftBuild(Protocol):
    """One spacecraft as exudyn holds it (:mod:`ggncs_mb.builds`)."""

    kind: ClassVar[str]
    reads_parts_in_I: ClassVar[bool]  # whether exudyn's frame E must be I's axes (no turned frame)
    ports: Ports
    mass: float  # the central body's mass (kg; a burn changes it)
    inertia_B: FloatArray  # the central body's inertia about its centre of mass (kg m^2, B)
    com_G: FloatArray  # the central body's centre of mass in G (m)
    origin_I: FloatArray
    C_IE: FloatArray

    @property
    def total_mass(self) -> float: ...

    def body_state(self, mbs: exu.MainSystem) -> BodyState:
        """The central body's state in I now (its mass: the whole spacecraft's, which field forces pull)."""

    # --- loads ---------------------------------------------------------------------------------------
    def add_held_load(self, mbs: exu.MainSystem, perturbation: Any) -> HeldLoad:
        """A held environment or applied load, placed where this build's field forces act."""

    def add_actuator_load(self, mbs: exu.MainSystem) -> HeldLoad:
        """The avionics' force and torque, held between their updates."""

    def loads_changed(self, mbs: exu.MainSystem, held: list[HeldLoad]) -> None:
        """Called after held loads were set (a tree sums them into its own loads)."""

    def controls(self) -> list[Any]:
        """Blocks the run updates at their own instants (``update_times(duration)``, ``apply(mbs, t)``)."""

    def wheel_speeds(self, mbs: exu.MainSystem, t: float) -> dict[str, float]:
        """Wheel speeds relative to the body (rad/s), by wheel name."""

    def set_wheel_torques(self, mbs: exu.MainSystem, t: float, torques: dict[str, float]) -> None:
        """The avionics' wheel motor torques (N m)."""

    def set_propellant(self, mbs: exu.MainSystem, propellant: float, engines: tuple[float, ...] | list[float] = ()
                       ) -> None:
        """The propellant left (kg) in the thrusters' tank and in each engine's (the vehicle's order):
        the central body's mass and inertia, and its gravity."""

    @property
    def mass_changes(self) -> bool:
        """Whether the mass may change during the run (a propellant tank)."""

    # --- outputs and mass properties -------------------------------------------------------------------
    def channels(self) -> list[ChannelSpec]:
        """The build's channels read at once (:meth:`sample`)."""

    def sample(self, mbs: exu.MainSystem, state: BodyState) -> dict[str, FloatArray]: ...

    def batched(self, sc: Any) -> list[BatchedGroup]:
        """The build's channel groups derived per batch (``sc``: the built spacecraft, for its loads)."""

    def nominal_mass_properties(self, mbs: exu.MainSystem) -> tuple[float, FloatArray]:
        """Mass (kg) and inertia about the system's centre of mass (kg m^2, B) as built."""

    def gradient_inertia_B(self, mbs: exu.MainSystem, state: BodyState) -> FloatArray:
        """The inertia (kg m^2, B) the gravity-gradient torque takes."""

    def flexible_appendages(self) -> list[Any]:
        """Every flexible appendage, wherever it is attached."""

    def moving_joints(self) -> list[str]:
        """The names of the appendages on moving joints (their ``joint_angle_<name>`` channels)."""

    @property
    def needs_accelerations(self) -> bool:
        """Whether a channel reads accelerations (chosen grids of a flexible appendage)."""


def own_names(items: list, prefix: str) -> list:
    """Appendage items whose exudyn items were named ``prefix + name`` (the spacecraft's name first:
    exudyn names are unique, and several spacecraft may be one vehicle), with their own name back
    (the channels are named by it)."""
    return [dataclasses.replace(item, name=item.name.removeprefix(prefix)) for item in items]


def spin_inertia(gyrostat: Any) -> FloatArray:
    """The gyrostat wheels' spin inertia J_s a a^T (kg m^2, B), which their rigid parts leave out."""
    if gyrostat is None:
        return np.zeros((3, 3))
    return np.einsum("k,ki,kj->ij", gyrostat.spin_inertia, gyrostat.axes_B, gyrostat.axes_B)
