"""A spacecraft with moving joints or wheels, built as one exudyn ``ObjectKinematicTree``.

Why a tree (measured on the Basilisk hinged-panel case, DESIGN.md): in maximal coordinates the
joints need generalized-alpha, whose momentum and energy drift by 1e-5; the tree has minimal
coordinates, no constraints, runs with the explicit solvers and holds angular momentum to 1e-13.

Links (each a rigid body; exudyn computes the mass matrix and forces in C++):

- 0-2: massless prismatic X, Y, Z links: the central body's centre of mass in the frame F;
- 3-5: revolute X, Y, Z about the axes of a base rotation C_FR: link 5 is the central body, its
  frame B the G axes with origin at its centre of mass. Fixed appendages and appendages on locked
  joints are merged into link 5. The three angles are singular at +-90 deg of the middle one, so
  the run re-bases (:meth:`TreeSpacecraft.rebase`): C_FR becomes the current attitude, the angles
  zero, their rates the body rates;
- one revolute-Z link per moving appendage (free, spring or driven joint), its joint frame J given
  in G and its link frame the appendage frame A;
- one revolute-Z link per wheel, z along the spin axis.

The frame F is parallel to I and falls with the spacecraft's centre of mass C. C itself is a point
mass of the whole spacecraft's mass under the central gravity (in C++, as for a single body) and
carries the held external forces; in F the central body feels the surface forces (drag, radiation
pressure, thrust) too, and each link its share -m_i F_ext / M (the tree's link force and uniform
"gravity" parameters, evaluated inside the tree), so that C stays at F's origin. Field forces
(third bodies, harmonics) move every link alike and act on C alone. The tree's coordinates stay
small (metres, not thousands of kilometres) and keep their precision. Left out: the tidal
difference of the central gravity across the spacecraft (1e-7 g over 10 m in LEO); its torque is
the gravity-gradient perturbation's, which takes the whole system's inertia about C.

Joint torques are exudyn's built-in joint P and D control: spring joints are P = k, D = c about
the rest angle; a drive is its servo gains about a reference that the run updates at the drive's
interval; a wheel's friction is D, its motor torque the joint force.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn.utilities import (
    LoadTorqueVector,
    MarkerBodyPosition,
    MarkerKinematicTreeRigid,
    NodeGenericODE2,
    NodePoint,
    ObjectKinematicTree,
    ObjectMassPoint,
    SensorKinematicTree,
)

from ..frames.rotation import cross3
from ..scenario.schema import DriveSection, VehicleDefinition, WheelSection
from .appendages import inertia_about_point, joint_rotation
from .drive_profile import drive_reference

HUB_LINK = 5
_BASE_ROTATION_LINK = 3
REBASE_MIDDLE_ANGLE = 0.5  # rad: re-base once the middle base angle passes this (singular at pi/2)
GIVE_UP_MIDDLE_ANGLE = 1.3  # rad: past this between two checks the base angles have lost accuracy
_ovt = exu.OutputVariableType


@dataclass(frozen=True)
class TreeJoint:
    """A joint coordinate of the tree: a moving appendage's hinge or a wheel's spin."""

    name: str
    coordinate: int
    kind: str  # 'free', 'spring', 'driven' or 'wheel'
    stiffness: float = 0.0  # N m / rad (spring; a drive's servo)
    damping: float = 0.0  # N m s / rad (spring; a drive's servo; a wheel's viscous friction)
    rest_angle: float = 0.0  # rad (spring)
    initial_angle: float = 0.0  # rad
    drive: DriveSection | None = None
    wheel: WheelSection | None = None

    def reference(self, t: float) -> tuple[float, float]:
        """(angle rad, rate rad/s) the drive commands at t; a spring's rest angle otherwise."""
        if self.drive is None:
            return self.rest_angle, 0.0
        return drive_reference(self.drive, self.initial_angle, t)


@dataclass(frozen=True)
class TreeLinkBody:
    """A rigid body of the tree, for energies, momenta and mass properties."""

    name: str
    link: int
    mass: float
    com_L: np.ndarray  # centre of mass in the link frame, from the link's joint origin
    inertia_cm_L: np.ndarray  # about the centre of mass, in the link frame
    sensors: tuple[int, int, int, int]  # rotation matrix, angular velocity (F), COM position, COM velocity


@dataclass(frozen=True)
class TreeLayout:
    """The tree's structure as built: per link its joint axis (0, 1, 2 for x, y, z), whether it is
    prismatic, its parent, its constant joint transformation and offset (the base rotation link's
    transformation is :attr:`TreeSpacecraft.base_rotation` instead)."""

    axes: tuple[int, ...]
    prismatic: tuple[bool, ...]
    parents: tuple[int, ...]
    transformations: np.ndarray  # (n, 3, 3)
    offsets: np.ndarray  # (n, 3)


@dataclass
class TreeSpacecraft:
    """exudyn items of a tree-built spacecraft and what its run needs to read and steer them."""

    tree: int
    node: int
    n_coordinates: int
    com_node: int
    com_body: int
    com_marker: int
    hub_marker: int
    hub_torque_load: int  # body-fixed LoadTorqueVector: the sum of the held torques
    hub_mass: float  # the central body with its merged fixed appendages
    hub_inertia_B: np.ndarray  # about the hub link's centre of mass, in B
    hub_com_B: np.ndarray  # that centre of mass from the central body's own one (merged appendages)
    total_mass: float
    links: list[TreeLinkBody]
    joints: list[TreeJoint]
    p_control: np.ndarray
    d_control: np.ndarray
    joint_force: np.ndarray = field(default_factory=lambda: np.zeros(0))
    layout: TreeLayout | None = None  # what the outputs' own forward kinematics needs
    base_rotation: np.ndarray = field(default_factory=lambda: np.eye(3))  # C_FR, changed by a re-base
    origin_I: np.ndarray = field(default_factory=lambda: np.zeros(3))  # exudyn's origin in I (assembly)
    _references: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)

    def references(self) -> tuple[np.ndarray, np.ndarray]:
        """(angle, rate) references of every coordinate as last set into the joint control."""
        if self._references is None:
            return np.zeros(self.n_coordinates), np.zeros(self.n_coordinates)
        return self._references

    # --- state -------------------------------------------------------------------------------------
    def coordinates(self, mbs: exu.MainSystem) -> tuple[np.ndarray, np.ndarray]:
        q = np.asarray(mbs.GetNodeOutput(self.node, _ovt.Coordinates))
        q_t = np.asarray(mbs.GetNodeOutput(self.node, _ovt.Coordinates_t))
        return q, q_t

    def com_state(self, mbs: exu.MainSystem) -> tuple[np.ndarray, np.ndarray]:
        """Position and velocity of the spacecraft's centre of mass C in I."""
        return (np.asarray(mbs.GetNodeOutput(self.com_node, _ovt.Position)) + self.origin_I,
                np.asarray(mbs.GetNodeOutput(self.com_node, _ovt.Velocity)))

    def link_states(self, mbs: exu.MainSystem) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        """Per link body: (C_FL, omega_F, centre-of-mass position in F, its velocity in F)."""
        out = []
        for body in self.links:
            rot, omega, pos, vel = (np.asarray(mbs.GetSensorValues(s)) for s in body.sensors)
            out.append((rot.reshape(3, 3), omega, pos, vel))
        return out

    def hub_state(self, mbs: exu.MainSystem) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The central body: r_I, v_I of its own centre of mass, C_IB, omega_B."""
        r_C, v_C = self.com_state(mbs)
        rot, omega, pos, vel = (np.asarray(mbs.GetSensorValues(s)) for s in self.links[0].sensors)
        C_IB = rot.reshape(3, 3)
        omega_B = C_IB.T @ omega
        # the link's centre of mass includes merged appendages; the central body's own is at the origin
        origin = pos - C_IB @ self.hub_com_B
        v_origin = vel - C_IB @ cross3(omega_B, self.hub_com_B)
        return r_C + origin, v_C + v_origin, C_IB, omega_B

    # --- steering ----------------------------------------------------------------------------------
    def set_references(self, mbs: exu.MainSystem, t: float) -> None:
        """Spring rest angles and drive references at t into the tree's joint control."""
        position = np.zeros(self.n_coordinates)
        velocity = np.zeros(self.n_coordinates)
        for joint in self.joints:
            position[joint.coordinate], velocity[joint.coordinate] = joint.reference(t)
        # a changed tree parameter costs the next solver call about 0.4 ms (measured): set only changes
        if self._references is None or not (np.array_equal(position, self._references[0])
                                            and np.array_equal(velocity, self._references[1])):
            mbs.SetObjectParameter(self.tree, "jointPositionOffsetVector", position.tolist())
            mbs.SetObjectParameter(self.tree, "jointVelocityOffsetVector", velocity.tolist())
            self._references = (position, velocity)

    def set_joint_forces(self, mbs: exu.MainSystem, forces: dict[int, float]) -> None:
        """Motor torques (N m) by coordinate; the rest zero."""
        joint_force = np.zeros(self.n_coordinates)
        for coordinate, value in forces.items():
            joint_force[coordinate] = value
        if self.joint_force.size == 0 or not np.array_equal(joint_force, self.joint_force):
            mbs.SetObjectParameter(self.tree, "jointForceVector", joint_force.tolist())
        self.joint_force = joint_force

    def set_held_loads(self, mbs: exu.MainSystem, force_I: np.ndarray, torque_B: np.ndarray) -> None:
        """The sums of the held external loads. The force moves C; in F it acts on the central body
        at its origin (the tree's link force) and, as the tree's uniform "gravity" -F / M, on every
        link at its centre of mass, so that C stays at F's origin. The torque acts on the central
        body, fixed in its axes."""
        force_I = np.asarray(force_I, dtype=float)
        link_forces = np.zeros((self.n_coordinates, 3))
        # measured (exudyn 1.13.6): a link force enters the tree's equations with the opposite sign
        # to its documentation (+F along x accelerates the tree along -x), unlike "gravity"
        link_forces[HUB_LINK] = -force_I
        mbs.SetObjectParameter(self.tree, "linkForces", exu.Vector3DList(link_forces.tolist()))
        mbs.SetObjectParameter(self.tree, "gravity", (-force_I / self.total_mass).tolist())
        mbs.SetLoadParameter(self.hub_torque_load, "loadVector", np.asarray(torque_B, dtype=float).tolist())

    def needs_rebase(self, mbs: exu.MainSystem) -> bool:
        q, _ = self.coordinates(mbs)
        middle = abs(q[_BASE_ROTATION_LINK + 1])
        if middle > GIVE_UP_MIDDLE_ANGLE:
            raise RuntimeError(
                f"the attitude turned {np.degrees(middle):.0f} deg about the base's middle axis between two "
                "checks: shorten the output step so that the run re-bases the kinematic tree in time")
        return middle > REBASE_MIDDLE_ANGLE or abs(q[3]) > np.pi or abs(q[5]) > np.pi

    def rebase(self, mbs: exu.MainSystem) -> None:
        """Make the current attitude the base rotation: base angles 0, their rates the body rates."""
        q, q_t = self.coordinates(mbs)
        _, _, C_IB, omega_B = self.hub_state(mbs)
        transformations = exu.Matrix3DList(_base_transformations(C_IB, mbs.GetObjectParameter(
            self.tree, "jointTransformations")))
        mbs.SetObjectParameter(self.tree, "jointTransformations", transformations)
        self.base_rotation = np.array(C_IB, dtype=float)
        q = q.copy()
        q_t = q_t.copy()
        q[3:6] = 0.0
        q_t[3:6] = omega_B
        coordinates = mbs.systemData.GetODE2Coordinates()
        velocities = mbs.systemData.GetODE2Coordinates_t()
        index = mbs.systemData.GetObjectLTGODE2(self.tree)
        for k, global_index in enumerate(index):
            coordinates[global_index] = q[k]
            velocities[global_index] = q_t[k]
        mbs.systemData.SetODE2Coordinates(coordinates)
        mbs.systemData.SetODE2Coordinates_t(velocities)

    # --- outputs -----------------------------------------------------------------------------------
    def joint_torques(self, mbs: exu.MainSystem) -> dict[str, float]:
        """Torque of each joint's spring, damper, servo and motor on its link (N m, about its axis)."""
        q, q_t = self.coordinates(mbs)
        position = np.asarray(mbs.GetObjectParameter(self.tree, "jointPositionOffsetVector"))
        velocity = np.asarray(mbs.GetObjectParameter(self.tree, "jointVelocityOffsetVector"))
        out = {}
        for joint in self.joints:
            k = joint.coordinate
            out[joint.name] = float(self.p_control[k] * (position[k] - q[k]) + self.d_control[k] *
                                    (velocity[k] - q_t[k]) + (self.joint_force[k] if self.joint_force.size else 0.0))
        return out


def _base_transformations(C_FR: np.ndarray, current) -> list[np.ndarray]:
    transformations = [np.asarray(m) for m in current]
    transformations[_BASE_ROTATION_LINK] = C_FR
    return transformations


def _frame_with_z(axis: np.ndarray) -> np.ndarray:
    """A rotation matrix whose third column is the unit vector ``axis``."""
    z = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def merged_hub(hub_mass: float, hub_inertia: np.ndarray, hub_com_G: np.ndarray, vehicle: VehicleDefinition
               ) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, inertia about the common centre of mass (B) and that centre from the central body's
    own, of the central body with its fixed and locked rigid appendages."""
    parts = [(hub_mass, np.zeros(3), np.asarray(hub_inertia, dtype=float))]
    for appendage in vehicle.appendages:
        if appendage.joint.moves:
            continue
        joint = appendage.joint
        C_BA = joint_rotation(joint.orientation.matrix(), np.radians(joint.angle_deg))
        r_BJ = np.asarray(joint.position_G_m, dtype=float) - hub_com_G
        com_B = r_BJ + C_BA @ appendage.center_of_mass_J_m
        parts.append((appendage.mass_kg, com_B, C_BA @ appendage.inertia_J @ C_BA.T))
    mass = sum(m for m, _, _ in parts)
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = sum(inertia_about_point(m, i, c - com) for m, c, i in parts)
    return float(mass), inertia, com


def add_tree_spacecraft(mbs: exu.MainSystem, vehicle: VehicleDefinition, hub_mass: float, hub_inertia: np.ndarray,
                        hub_com_G: np.ndarray, r_I: np.ndarray, v_I: np.ndarray, C_IB: np.ndarray,
                        omega_B: np.ndarray, name: str) -> TreeSpacecraft:
    """Build the tree and its centre-of-mass point; r_I, v_I, C_IB, omega_B: the central body's own
    centre of mass and attitude (the scenario's initial state)."""
    merged_mass, merged_inertia, merged_com_B = merged_hub(hub_mass, hub_inertia, hub_com_G, vehicle)
    zero3 = np.zeros(3)
    types = [exu.JointType.PrismaticX, exu.JointType.PrismaticY, exu.JointType.PrismaticZ,
             exu.JointType.RevoluteX, exu.JointType.RevoluteY, exu.JointType.RevoluteZ]
    parents = [-1, 0, 1, 2, 3, 4]
    transformations = [np.eye(3), np.eye(3), np.eye(3), np.asarray(C_IB, dtype=float), np.eye(3), np.eye(3)]
    offsets = [zero3] * 6
    masses = [0.0] * 5 + [merged_mass]
    inertias = [np.zeros((3, 3))] * 5 + [merged_inertia]
    coms = [zero3] * 5 + [merged_com_B]
    names = ["", "", "", "", "", name]
    joints: list[TreeJoint] = []
    q0 = [0.0] * 6
    q0_t = [0.0] * 3 + list(map(float, omega_B))
    # relative positions and velocities of each body's centre of mass from the hub origin, in B
    rho_B, rho_dot_B = [merged_com_B], [np.cross(omega_B, merged_com_B)]

    for appendage in vehicle.appendages:
        if not appendage.joint.moves:
            continue
        joint = appendage.joint
        C_BJ = joint.orientation.matrix()
        angle, rate = np.radians(joint.angle_deg), np.radians(joint.rate_deg_s)
        r_BJ = np.asarray(joint.position_G_m, dtype=float) - hub_com_G
        com_A = appendage.center_of_mass_J_m
        k = len(types)
        types.append(exu.JointType.RevoluteZ)
        parents.append(HUB_LINK)
        transformations.append(C_BJ)
        offsets.append(r_BJ)
        masses.append(float(appendage.mass_kg))
        inertias.append(appendage.inertia_J)
        coms.append(com_A)
        names.append(appendage.name)
        q0.append(float(angle))
        q0_t.append(float(rate))
        if joint.state == "spring":
            joints.append(TreeJoint(appendage.name, k, "spring", joint.stiffness_N_m_rad, joint.damping_N_m_s_rad,
                                    np.radians(joint.rest_angle_deg), angle))
        elif joint.state == "driven":
            joints.append(TreeJoint(appendage.name, k, "driven", joint.drive.stiffness_N_m_rad,
                                    joint.drive.damping_N_m_s_rad, 0.0, angle, drive=joint.drive))
        else:
            joints.append(TreeJoint(appendage.name, k, "free", initial_angle=angle))
        C_BA = joint_rotation(C_BJ, angle)
        arm_B = C_BA @ com_A
        rho_B.append(r_BJ + arm_B)
        rho_dot_B.append(np.cross(omega_B, r_BJ + arm_B) + rate * np.cross(C_BJ[:, 2], arm_B))

    for wheel in vehicle.wheels:
        k = len(types)
        r_BW = np.asarray(wheel.position_G_m, dtype=float) - hub_com_G
        speed = wheel.speed_rpm * 2.0 * np.pi / 60.0
        types.append(exu.JointType.RevoluteZ)
        parents.append(HUB_LINK)
        transformations.append(_frame_with_z(wheel.axis_unit_G))
        offsets.append(r_BW)
        masses.append(float(wheel.mass_kg))
        inertias.append(np.diag([wheel.transverse_inertia_kg_m2, wheel.transverse_inertia_kg_m2,
                                 wheel.spin_inertia_kg_m2]))
        coms.append(zero3)
        names.append(wheel.name)
        q0.append(0.0)
        q0_t.append(float(speed))
        joints.append(TreeJoint(wheel.name, k, "wheel", 0.0, wheel.viscous_friction_N_m_s_rad, wheel=wheel))
        rho_B.append(r_BW)
        rho_dot_B.append(np.cross(omega_B, r_BW))

    n = len(types)
    total_mass = float(sum(masses))
    body_masses = [masses[HUB_LINK], *masses[6:]]
    c_B = sum(m * r for m, r in zip(body_masses, rho_B, strict=True)) / total_mass
    u_B = sum(m * r for m, r in zip(body_masses, rho_dot_B, strict=True)) / total_mass
    C_IB = np.asarray(C_IB, dtype=float)
    q0[0:3] = (-C_IB @ c_B).tolist()  # the hub origin in F, so that C is at F's origin
    q0_t[0:3] = (-C_IB @ u_B).tolist()
    r_C = np.asarray(r_I, dtype=float) + C_IB @ c_B
    v_C = np.asarray(v_I, dtype=float) + C_IB @ u_B

    p_control = np.zeros(n)
    d_control = np.zeros(n)
    for joint in joints:
        p_control[joint.coordinate] = joint.stiffness
        d_control[joint.coordinate] = joint.damping

    node = mbs.AddNode(NodeGenericODE2(name=f"{name}_tree", numberOfODE2Coordinates=n, referenceCoordinates=[0.0] * n,
                                       initialCoordinates=q0, initialCoordinates_t=q0_t))
    tree = mbs.AddObject(ObjectKinematicTree(
        name=name, nodeNumber=node, jointTypes=types, linkParents=parents,
        jointTransformations=exu.Matrix3DList(transformations), jointOffsets=exu.Vector3DList(offsets),
        linkInertiasCOM=exu.Matrix3DList(inertias), linkCOMs=exu.Vector3DList(coms), linkMasses=masses,
        baseOffset=[0.0, 0.0, 0.0], gravity=[0.0, 0.0, 0.0],
        jointPControlVector=p_control.tolist(), jointDControlVector=d_control.tolist(),
        jointPositionOffsetVector=[0.0] * n, jointVelocityOffsetVector=[0.0] * n, jointForceVector=[0.0] * n,
        linkForces=exu.Vector3DList([[0.0, 0.0, 0.0]] * n),
        visualization={"show": False, "showLinks": False, "showJoints": False, "color": [-1.0] * 4,
                       "graphicsDataList": []}))

    com_node = mbs.AddNode(NodePoint(referenceCoordinates=r_C.tolist(), initialVelocities=v_C.tolist()))
    com_body = mbs.AddObject(ObjectMassPoint(mass=total_mass, nodeNumber=com_node))
    com_marker = mbs.AddMarker(MarkerBodyPosition(bodyNumber=com_body, localPosition=[0.0, 0.0, 0.0]))
    hub_marker = mbs.AddMarker(MarkerKinematicTreeRigid(objectNumber=tree, linkNumber=HUB_LINK,
                                                        localPosition=[0.0, 0.0, 0.0]))

    links = []
    for link in [HUB_LINK, *range(6, n)]:
        sensors = tuple(int(mbs.AddSensor(SensorKinematicTree(
            objectNumber=tree, linkNumber=link, localPosition=list(map(float, local)), outputVariableType=variable,
            writeToFile=False, storeInternal=False)))
            for variable, local in ((_ovt.RotationMatrix, zero3), (_ovt.AngularVelocity, zero3),
                                    (_ovt.Position, coms[link]), (_ovt.Velocity, coms[link])))
        links.append(TreeLinkBody(names[link], link, masses[link], np.asarray(coms[link], dtype=float),
                                  np.asarray(inertias[link], dtype=float), sensors))
    # one torque load for all held torques: each load on a tree marker costs ~12 us per step
    hub_torque = mbs.AddLoad(LoadTorqueVector(markerNumber=hub_marker, loadVector=[0.0, 0.0, 0.0], bodyFixed=True))
    axis_of = {exu.JointType.PrismaticX: (0, True), exu.JointType.PrismaticY: (1, True),
               exu.JointType.PrismaticZ: (2, True), exu.JointType.RevoluteX: (0, False),
               exu.JointType.RevoluteY: (1, False), exu.JointType.RevoluteZ: (2, False)}
    layout = TreeLayout(tuple(axis_of[t][0] for t in types), tuple(axis_of[t][1] for t in types), tuple(parents),
                        np.array(transformations, dtype=float), np.array(offsets, dtype=float))
    return TreeSpacecraft(int(tree), int(node), n, int(com_node), int(com_body), int(com_marker), int(hub_marker),
                          int(hub_torque), merged_mass, merged_inertia, merged_com_B, total_mass, links, joints,
                          p_control, d_control, np.zeros(n), layout, np.array(C_IB, dtype=float))
