"""The joints build: a flexible appendage and a moving joint — each appendage on a moving joint is a
body of its own (a rigid body, or an FFRF body on its own floating frame) on a revolute joint to the
central body (maximal coordinates, generalized-alpha); the fixed and locked appendages share the
central body's node as in the node build (:class:`JointsBuild` extends :class:`~.node.NodeBuild`).
Gravity: each moving appendage is pulled at its own centre of mass; the held field forces act at the
centre of mass of the central body and its node's appendages (left out: the moving appendages'
lever arm).

Its output channels are read at once (no batch):

Everything is summed over its mass elements in I: the central body and the appendages on its node
(rigid bodies, and the flexible ones' grids as point masses, the translational model the FFRF body
holds), and each appendage on a moving joint (a rigid body at its node, or the grids of a flexible
one on its own floating frame):

- angular momentum about the system's centre of mass, in I;
- kinetic energy, elastic energy (1/2 eta^T K eta), joint spring energy (1/2 k (angle - offset)^2);
- joint angles, rates and torques; modal coordinates and rates; chosen grids' elastic displacement
  and velocity, in A;
- the system's centre of mass in G and its inertia about it, in G's axes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import exudyn as exu
import numpy as np
from numpy.typing import NDArray

from ..bodies.central_gravity import add_central_gravity
from ..bodies.jointed import JointedAppendage, JointedDrives, add_jointed_appendage, gravity_marker
from ..environment.perturbations import BodyState
from ..outputs.appendages import SYSTEM_CHANNELS, flexible_appendage_channels, modal_coordinates
from ..outputs.channels import BatchedGroup, ChannelSpec
from .base import own_names, spin_inertia
from .node import NodeBuild

FloatArray = NDArray[np.float64]
_ovt = exu.OutputVariableType


def add_jointed_appendages(mbs: exu.MainSystem, hub, vehicle, com_G: np.ndarray, hub_state: tuple,
                           base_dir, prefix: str = "") -> list[JointedAppendage]:
    """The appendages of a vehicle on moving joints, each a body of its own on a revolute joint
    (exudyn items named ``prefix + name``, :func:`.base.own_names`)."""
    from ..scenario.instantiate import load_appendage_modes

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
    return own_names(out, prefix)


@dataclass
class JointsBuild(NodeBuild):
    """A node build whose moving appendages are bodies on revolute joints (see the module's docstring)."""

    kind: ClassVar[str] = "joints"
    reads_parts_in_I: ClassVar[bool] = True  # the moving appendages' nodes are read in I directly

    jointed: list[JointedAppendage] = field(default_factory=list)
    drives: JointedDrives | None = None

    @classmethod
    def _add_moving_appendages(cls, ctx, body, vehicle, hub_com_G, hub_state, prefix: str = ""
                               ) -> list[JointedAppendage]:
        return add_jointed_appendages(ctx.mbs, body, vehicle, hub_com_G, hub_state, ctx.scenario.base_dir, prefix)

    @classmethod
    def _add_moving_gravity(cls, ctx, moving: list[JointedAppendage]) -> None:
        for appendage in moving:
            ctx.keep_alive += add_central_gravity(ctx.mbs, ctx.planet_marker, gravity_marker(ctx.mbs, appendage),
                                                  appendage.mass, ctx.gravity_E).keep_alive

    def _set_moving(self, moving: list[JointedAppendage]) -> None:
        self.jointed = moving
        self.drives = JointedDrives(moving) if any(a.section.state == "driven" for a in moving) else None

    @property
    def total_mass(self) -> float:
        return super().total_mass + sum(a.mass for a in self.jointed)

    def controls(self) -> list[Any]:
        return ([self.drives] if self.drives is not None else []) + super().controls()

    def flexible_appendages(self) -> list[Any]:
        return [*self.node_flexible, *(a for a in self.jointed if a.flexible)]

    def moving_joints(self) -> list[str]:
        return [a.name for a in self.jointed]

    def channels(self) -> list[ChannelSpec]:
        return jointed_channels(self) + super().channels()

    def sample(self, mbs: exu.MainSystem, state: BodyState) -> dict[str, FloatArray]:
        return {**jointed_sample(mbs, self, state), **super().sample(mbs, state)}

    def batched(self, sc: Any) -> list[BatchedGroup]:
        return []  # read at once: the moving bodies' states are exudyn's own

    def nominal_mass_properties(self, mbs: exu.MainSystem) -> tuple[float, FloatArray]:
        """From the channels' own sums over the mass elements, joints at their angles now (as built:
        the initial ones), the wheels' spin inertia added."""
        spin = spin_inertia(self.gyrostat)[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]
        xx, yy, zz, xy, xz, yz = jointed_sample(mbs, self, self.body_state(mbs))["system_inertia_G"] + spin
        return self.total_mass, np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def jointed_channels(build: JointsBuild) -> list[ChannelSpec]:
    specs = [
        *SYSTEM_CHANNELS,
        ChannelSpec("kinetic_energy", 1, "J", "", "kinetic energy of all bodies"),
        ChannelSpec("elastic_energy", 1, "J", "", "elastic energy of the flexible appendages"),
        ChannelSpec("kinetic_energy_elastic", 1, "J", "", "kinetic energy of the modal rates alone (1/2 sum m |u'|^2)"),
        ChannelSpec("joint_spring_energy", 1, "J", "", "energy in the joint springs and drive servos"),
    ]
    for app in build.jointed:
        specs += [ChannelSpec(f"joint_angle_{app.name}", 1, "rad", "", f"{app.section.state} joint angle"),
                  ChannelSpec(f"joint_rate_{app.name}", 1, "rad/s", "", "joint rate"),
                  ChannelSpec(f"joint_torque_{app.name}", 1, "N m", "",
                              "spring, damper or drive torque on the appendage about the joint axis")]
    for app in [*build.node_flexible, *(a for a in build.jointed if a.flexible)]:
        specs += flexible_appendage_channels(app)
    return specs


def _node_state(mbs: exu.MainSystem, node: int, origin_I: FloatArray
                ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Position (I, exudyn's origin at ``origin_I``), velocity, C_IA and angular velocity (I) of a node."""
    return (np.asarray(mbs.GetNodeOutput(node, _ovt.Position)) + origin_I,
            np.asarray(mbs.GetNodeOutput(node, _ovt.Velocity)),
            np.asarray(mbs.GetNodeOutput(node, _ovt.RotationMatrix)).reshape(3, 3),
            np.asarray(mbs.GetNodeOutput(node, _ovt.AngularVelocity)))


def _grid_index(modeset, grid: int) -> int:
    return int(np.nonzero(modeset.grid_ids == grid)[0][0])


def jointed_sample(mbs: exu.MainSystem, build: JointsBuild, hub: BodyState) -> dict[str, FloatArray]:
    """The channels of :func:`jointed_channels` now; ``hub`` is the central body's state."""
    points: list[tuple[FloatArray, FloatArray, FloatArray]] = []  # (masses (n,), x_I (n, 3), v_I (n, 3))
    bodies: list[tuple[float, FloatArray, FloatArray, FloatArray, FloatArray]] = []  # m, x, v, J_I, omega_I
    out: dict[str, FloatArray] = {}
    elastic = 0.0
    C_IB, omega_I = hub.C_IB, hub.C_IB @ hub.omega_B
    bodies.append((build.mass, hub.r_I, hub.v_I, C_IB @ build.inertia_B @ C_IB.T, omega_I))
    for app in build.node_rigid:
        arm = C_IB @ app.com_B
        bodies.append((app.mass, hub.r_I + arm, hub.v_I + np.cross(omega_I, arm), C_IB @ app.inertia_cm_B @ C_IB.T,
                       omega_I))

    elastic_kinetic = 0.0

    def flexible_points(app, origin, velocity, C_IA, omega_A, masses, positions_A, shapes_A):
        nonlocal elastic, elastic_kinetic
        eta = modal_coordinates(mbs, app.modal_node, _ovt.Coordinates)
        eta_t = modal_coordinates(mbs, app.modal_node, _ovt.Coordinates_t)
        u_A = positions_A + np.einsum("i,ikl->kl", eta, shapes_A)
        u_t_A = np.einsum("i,ikl->kl", eta_t, shapes_A)
        x = origin + u_A @ C_IA.T
        v = velocity + np.cross(omega_A, u_A @ C_IA.T) + u_t_A @ C_IA.T
        points.append((masses, x, v))
        elastic += 0.5 * float(np.sum(app.stiffness * eta * eta))
        elastic_kinetic += 0.5 * float(np.sum(masses * np.sum(u_t_A * u_t_A, axis=1)))
        out[f"modal_{app.name}"] = eta
        out[f"modal_rate_{app.name}"] = eta_t
        for grid in app.output_grids:
            k = _grid_index(app.modeset, grid)
            shapes = app.modeset.shapes[:, k, :3]
            out[f"grid_{app.name}_{grid}_u_A"] = eta @ shapes
            out[f"grid_{app.name}_{grid}_v_A"] = eta_t @ shapes
            out[f"grid_{app.name}_{grid}_a_A"] = modal_coordinates(mbs, app.modal_node, _ovt.Coordinates_tt) @ shapes

    for app in build.node_flexible:  # on the central body's node, positions and shapes in B
        flexible_points(app, hub.r_I, hub.v_I, C_IB, omega_I, app.point_masses, app.positions_B, app.shapes_B)
    spring = 0.0
    for app in build.jointed:
        x, v, C_IA, w = _node_state(mbs, app.node, build.origin_I)
        if app.flexible:
            flexible_points(app, x, v, C_IA, w, app.points.masses, app.points.positions_A, app.points.shapes_A)
        else:
            bodies.append((app.mass, x, v, C_IA @ app.inertia_A @ C_IA.T, w))
        out[f"joint_angle_{app.name}"] = np.array([app.angle(mbs)])
        out[f"joint_rate_{app.name}"] = np.array([app.rate(mbs)])
        out[f"joint_torque_{app.name}"] = np.array([app.torque(mbs)])
        spring += app.spring_energy(mbs)

    masses = np.concatenate([p[0] for p in points] + [np.array([b[0] for b in bodies])])
    x = np.vstack([p[1] for p in points] + [np.array([b[1] for b in bodies])])
    v = np.vstack([p[2] for p in points] + [np.array([b[2] for b in bodies])])
    total = float(masses.sum())
    com, com_v = masses @ x / total, masses @ v / total
    d, d_t = x - com, v - com_v
    momentum = np.sum(masses[:, None] * np.cross(d, d_t), axis=0)
    kinetic = 0.5 * float(np.sum(masses * np.sum(v * v, axis=1)))
    inertia_I = np.einsum("k,kij->ij", masses, np.einsum("ki,ki->k", d, d)[:, None, None] * np.eye(3)
                          - np.einsum("ki,kj->kij", d, d))
    for _, _, _, J_I, w in bodies:
        momentum += J_I @ w
        kinetic += 0.5 * float(w @ J_I @ w)
        inertia_I += J_I
    inertia_B = C_IB.T @ inertia_I @ C_IB
    if build.gyrostat is not None:  # the wheels' spin: momentum h and energy H^2 / (2 J_s)
        t = mbs.systemData.GetTime()
        momentum += C_IB @ build.gyrostat.momentum_B(t)
        kinetic += 0.5 * float(np.sum(build.gyrostat.momenta(t) ** 2 / build.gyrostat.spin_inertia))
    out.update({"angular_momentum_I": momentum, "kinetic_energy": np.array([kinetic]),
                "elastic_energy": np.array([elastic]), "kinetic_energy_elastic": np.array([elastic_kinetic]),
                "joint_spring_energy": np.array([spring]),
                "system_com_G": build.com_G + C_IB.T @ (com - hub.r_I),
                "system_inertia_G": inertia_B[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]})
    return out
