"""A parachute's canopy as a rigid body of its own, joined to the payload (the central body) by a riser.

The model (``[vehicles.X.parachutes.canopy]``, :class:`ggncs_mb.scenario.parachute_schema.CanopySection`):
- the canopy: a rigid body of mass m_c and principal inertia in its frame C (origin at its centre of
  mass, z_C along the suspension lines towards the payload), pulled by the planet's point-mass gravity
  (exudyn's C++ connector, every stage). Its drag is the parachute's, F = -rho CDS(t) |v_rel| v_rel / 2
  with CDS(t) the parachute's inflation law (:mod:`ggncs_mb.environment.parachute`), the density at
  the canopy's own altitude and v_rel its centre of mass's velocity relative to the (co-rotating)
  air (``flight.relative_velocity_I``), applied at the centre of mass (so no aerodynamic moment).
- the riser: an ``ObjectConnectorSpringDamper`` from ``riser_attachment_G_m`` on the payload to the
  confluence point ``lines_length_m`` along z_C of the canopy, of rest length L, stiffness k and
  damping c. ``tension_only``: a SYMBOLIC ``springForceUserFunction`` (:func:`pull_only`, C++ at
  every stage) T = max(0, k d + c d') while the stretch d = length - L > 0, else 0 (the mirror of the
  docking contact's push-only law, ``links/contact.py``). ``rigid``: the same connector, built-in
  and bilateral (T = k d + c d' in both senses): a stiff link, not a distance constraint, because
  the explicit solvers the atmospheric cases run with (dopri5, RK44) hold no constraints; the
  stiffness given should then be high, its period still well above the solver's step.
The riser force acts along the line through its two points: the pair's momentum is exchanged
exactly and its work is the elastic energy k d^2 / 2 (while stretched; both senses when rigid) and
the dissipated power (T - k d) d' (c d'^2 while the law is unclamped, k d |d'| while it is clamped
at zero on a fast retraction), the ``riser_damping_power`` channel.

Phases: stowed (before the trigger) the canopy is not connected and carries no drag: at every update
of the parachute load it is put back at the attachment point with the attachment point's velocity
(it does not load the payload: its mass is left out of the payload's motion until it deploys). At
the first update at or after the trigger it is placed on its riser, unstretched, straight behind the
attachment point along -v_rel of the payload (its centre L + lines_length_m back, z_C along v_rel;
straight above it if the payload is at rest in the air), moving with the attachment point's velocity
and no angular rate, and the riser is connected: the stretch and its rate start at zero. This leaves
out the deployment itself: the bag's extraction, the line stretch and the snatch force of the canopy
being accelerated to the payload's speed (the canopy starts at it), and the canopy's attitude and
rate during deployment. At a release the riser is disconnected and the drag set to zero (the riser's
stored elastic energy leaves the balance there: no recoil is modelled).

Solvers: the placement sets the canopy's node coordinates between solver calls, checked with the
explicit solvers (RK44, dopri5) and run with generalized-alpha, whose numerical damping
(``spectral_radius``) takes energy out of the riser's axial mode (measured: 1.4e-4 of the kinetic
energy at deployment in the energy test's case, against 6e-8 with RK44): the issue's 1e-6
balance is an explicit solver's.

The drag is a Python load held over each solver step: exudyn's pre-step function
(:func:`ggncs_mb.assembly.canopy_step_drag`) sets it from the state at the step's start (it depends
on the tabulated or exponential atmosphere and the parachute's state machine, which exudyn's
symbolic functions cannot reach). Not at the parachute load's update instants: a hold must be short
against the canopy's time constant tau = m_c / (rho CDS v) (the drag's rate of change with the
canopy's velocity) and against the riser's axial period 2 pi sqrt(mu / k) (mu the reduced mass),
for a held drag lags the canopy's velocity by half a hold, which on the riser's oscillation is a
phase lag omega h / 2 that turns the drag's damping into excitation as it nears pi / 2. For the Mars
main (m_c 12 kg, CDS 113 m^2, rho 0.01-0.02 kg/m^3, 50-210 m/s: tau 0.05-0.2 s) and its riser
(period 0.1 s) that needs holds of a few ms: an update interval that short would make every few ms
an update instant from the start of the run (measured: 27 s for the first 230 s of
``scenarios/mars_lander_riser.toml`` at 5 ms), while the step's hold costs only while a canopy
flies, about 0.2-0.3 ms a step (the state, a geodetic conversion and the atmosphere; about 1 us a
step otherwise), and follows the solver's own step (bound it with ``simulation.step_s``, which is
dopri5's largest step). The work of the held drag is exact for how it is applied: F_k . (r(t_k+1) -
r(t_k)) per step (``canopy_aero_work``), so that the energy balance closes to the solver's error.

Left out: added (apparent) air mass (a fraction of the enclosed air rho V, about 20 kg for a 20 m
canopy at Mars's rho 0.01 kg/m^3: of the order of the canopy's own mass, so the canopy's transient
motion is faster here than in flight), canopy breathing and the inflation's overshoot beyond the
law, porosity and a drag coefficient changing with Mach or angle of attack, the canopy's
aerodynamic moment (static stability) and damping, the lines' and riser's own mass and sail,
riser bending and twist (a straight two-force member), the snatch force, the J2 and other field
forces on the canopy (point-mass gravity only) and winds other than co-rotation.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import exudyn as exu
import numpy as np
from exudyn.rigidBodyUtilities import RotationMatrix2EulerParameters, RotationMatrix2RotationVector
from exudyn.utilities import CreateSymbolicUserFunction, MarkerBodyPosition, ObjectConnectorSpringDamper
from numpy.typing import NDArray

from ..environment.flight import relative_velocity_I
from ..frames.quaternion import matrix_to_quat
from .central_gravity import add_point_mass_gravity
from .rigid import add_rigid_body, node_state_I

FloatArray = NDArray[np.float64]
_ovt = exu.OutputVariableType


def pull_only(mbs: Any, t: Any, itemNumber: Any, deltaL: Any, deltaL_t: Any, stiffness: Any, damping: Any,
              force: Any) -> Any:
    """The riser's tension (N, exudyn's springForceUserFunction, written with exudyn.symbolic): the
    Kelvin-Voigt force k deltaL + c deltaL' clamped to tension, while stretched (deltaL > 0)."""
    esym = exu.symbolic
    f = stiffness * deltaL + damping * deltaL_t
    return esym.IfThenElse(deltaL > esym.Real(0.0), esym.max(f, esym.Real(0.0)), esym.Real(0.0))


def riser_tension(spec: CanopySpec, stretch: float, rate: float) -> float:
    """The riser's tension (N) at stretch d (m) and rate d' (m/s), as the connector applies it."""
    tension = spec.riser_stiffness * stretch + spec.riser_damping * rate
    if spec.riser == "rigid":
        return tension
    return max(tension, 0.0) if stretch > 0.0 else 0.0


def frame_along(axis_I: FloatArray) -> FloatArray:
    """A rotation matrix whose third column is the unit vector ``axis_I`` (the first two complete it)."""
    z = axis_I / np.linalg.norm(axis_I)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


@dataclass(frozen=True)
class CanopySpec:
    """A canopy body in SI: mass (kg), principal inertia in C (kg m^2), lines length (m), the riser's
    attachment on the central body in G (m), its rest length (m), stiffness (N/m), damping (N s/m) and
    kind ('tension_only' or 'rigid')."""

    mass: float
    inertia_C: tuple[float, float, float]
    lines_length: float
    attachment_G: tuple[float, float, float]
    riser_length: float
    riser_stiffness: float
    riser_damping: float
    riser: str = "tension_only"


@dataclass
class CanopyItems:
    """The exudyn items of one canopy and its riser, and what drives and reads them
    (:class:`ggncs_mb.environment.parachute.CanopyBody`)."""

    name: str
    spec: CanopySpec
    mbs: exu.MainSystem
    node: int
    body: int
    riser_spring: int
    drag_load: int
    payload_node: int
    attachment_B: FloatArray  # on the central body, from its centre of mass (its node), in B
    origin_I: FloatArray
    C_IE: FloatArray
    rotation: Any  # PlanetRotation: C_FI(t) for the air-relative velocity of the swing angle
    rotation_rate: float
    corotating: bool
    deployed: bool = False
    released: bool = False
    work: float = 0.0  # of the held drag since the deployment (J)
    force_I: FloatArray = field(default_factory=lambda: np.zeros(3))
    _r_last_I: FloatArray = field(default_factory=lambda: np.zeros(3))
    keep_alive: list[Any] = field(default_factory=list)

    # --- state --------------------------------------------------------------------------------------
    def state(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """(r_I, v_I, C_IC, omega_C) of the canopy now."""
        return node_state_I(self.mbs, self.node, self.origin_I, self.C_IE)

    def state_I(self) -> tuple[FloatArray, FloatArray]:
        """(r_I, v_I) of the canopy's centre of mass now (m, m/s)."""
        get = self.mbs.GetNodeOutput
        return (self.origin_I + self.C_IE @ np.asarray(get(self.node, _ovt.Position)),
                self.C_IE @ np.asarray(get(self.node, _ovt.Velocity)))

    def _attachment(self, payload: Any) -> tuple[FloatArray, FloatArray]:
        """The attachment point's position and velocity in I (m, m/s) for a payload BodyState."""
        arm_I = payload.C_IB @ self.attachment_B
        return payload.r_I + arm_I, payload.v_I + payload.C_IB @ np.cross(payload.omega_B, self.attachment_B)

    def _set_state(self, r_I: FloatArray, v_I: FloatArray, C_IC: FloatArray) -> None:
        """Put the canopy's node at r_I, v_I, attitude C_IC and no angular rate (between solver calls)."""
        C_EI = self.C_IE.T
        reference = np.asarray(self.mbs.GetNodeParameter(self.node, "referenceCoordinates"), dtype=float)
        C_EC = C_EI @ C_IC
        if len(reference) == 7:  # Euler parameters
            rotation = np.asarray(RotationMatrix2EulerParameters(C_EC), dtype=float)
        else:
            rotation = np.asarray(RotationMatrix2RotationVector(C_EC), dtype=float)
        total = np.concatenate([C_EI @ (r_I - self.origin_I), rotation])
        start = self.mbs.GetNodeODE2Index(self.node)
        q = np.array(self.mbs.systemData.GetODE2Coordinates())
        q_t = np.array(self.mbs.systemData.GetODE2Coordinates_t())
        q[start:start + len(reference)] = total - reference
        q_t[start:start + len(reference)] = 0.0
        q_t[start:start + 3] = C_EI @ v_I
        self.mbs.systemData.SetODE2Coordinates(q.tolist())
        self.mbs.systemData.SetODE2Coordinates_t(q_t.tolist())

    # --- the parachute load drives these (environment/parachute.py) --------------------------------
    def stow(self, payload: Any) -> None:
        r_I, v_I = self._attachment(payload)
        self._set_state(r_I, v_I, payload.C_IB)

    def deploy(self, payload: Any, v_rel_I: FloatArray) -> None:
        r_att, v_att = self._attachment(payload)
        speed = float(np.linalg.norm(v_rel_I))
        axis = v_rel_I / speed if speed > 0.0 else -payload.r_I / np.linalg.norm(payload.r_I)  # still air: above
        r_I = r_att - (self.spec.riser_length + self.spec.lines_length) * axis
        self._set_state(r_I, v_att, frame_along(axis))
        self.mbs.SetObjectParameter(self.riser_spring, "activeConnector", True)
        self.deployed = True
        self.work, self.force_I, self._r_last_I = 0.0, np.zeros(3), r_I

    def set_force(self, force_I: FloatArray, r_I: FloatArray | None = None) -> None:
        """The drag (N, in I) from now on; ``r_I``: the canopy's position now, if known."""
        if r_I is None:
            r_I, _ = self.state_I()
        self.work += float(self.force_I @ (r_I - self._r_last_I))  # the held force over its interval
        self._r_last_I = r_I
        self.force_I = np.asarray(force_I, dtype=float)
        self.mbs.SetLoadParameter(self.drag_load, "loadVector", (self.C_IE.T @ self.force_I).tolist())

    def release(self) -> None:
        self.set_force(np.zeros(3))
        self.mbs.SetObjectParameter(self.riser_spring, "activeConnector", False)
        self.released = True

    def riser_force_on_payload_I(self) -> FloatArray:
        """The riser's pull on the payload now (N, in I; zero while not connected)."""
        if not self.deployed or self.released:
            return np.zeros(3)
        return self.C_IE @ np.asarray(self.mbs.GetObjectOutput(self.riser_spring, _ovt.Force), dtype=float)

    # --- outputs ------------------------------------------------------------------------------------
    def channel_specs(self) -> list[tuple[str, int, str, str, str]]:
        p = f"parachute_{self.name}_"
        return [(p + "canopy_position_I", 3, "m", "I", "canopy centre of mass"),
                (p + "canopy_velocity_I", 3, "m/s", "I", "canopy centre of mass"),
                (p + "canopy_q_IC", 4, "-", "C relative to I", "canopy attitude, scalar first (z_C: its axis "
                                                               "towards the payload)"),
                (p + "canopy_omega_C", 3, "rad/s", "C", "canopy angular velocity relative to I"),
                (p + "canopy_kinetic_energy", 1, "J", "", "canopy translation and rotation"),
                (p + "canopy_aero_work", 1, "J", "", "work of the held drag on the canopy since it deployed"),
                (p + "riser_tension", 1, "N", "", "riser force (0 while slack or stowed)"),
                (p + "riser_stretch", 1, "m", "", "riser length less its rest length"),
                (p + "riser_energy", 1, "J", "", "elastic energy of the riser"),
                (p + "riser_damping_power", 1, "W", "", "power the riser's damping takes out of the motion"),
                (p + "swing_angle", 1, "rad", "", "between the riser (payload to canopy) and -v_rel of the payload"),
                (p + "swing_angle_vertical", 1, "rad", "", "between the riser and the local (geocentric) up"),
                (p + "payload_riser_angle", 1, "rad", "", "between the riser and the payload's arm to its attachment "
                                                          "point (how the payload hangs on it)"),
                (p + "canopy_tilt", 1, "rad", "", "between the canopy's axis -z_C and the riser"),
                (p + "canopy_airspeed", 1, "m/s", "", "the canopy's speed relative to the air")]

    def sample(self) -> dict[str, FloatArray]:
        p = f"parachute_{self.name}_"
        r_I, v_I, C_IC, omega_C = self.state()
        inertia = np.asarray(self.spec.inertia_C)
        kinetic = 0.5 * self.spec.mass * float(v_I @ v_I) + 0.5 * float(omega_C @ (inertia * omega_C))
        r_p, v_p, C_IB, _ = node_state_I(self.mbs, self.payload_node, self.origin_I, self.C_IE)
        d_I = self.C_IE @ np.asarray(self.mbs.GetObjectOutput(self.riser_spring, _ovt.Displacement), dtype=float)
        w_I = self.C_IE @ np.asarray(self.mbs.GetObjectOutput(self.riser_spring, _ovt.Velocity), dtype=float)
        length = float(np.linalg.norm(d_I))
        stretch = length - self.spec.riser_length
        rate = float(w_I @ d_I) / length if length > 0.0 else 0.0
        connected = self.deployed and not self.released
        tension = riser_tension(self.spec, stretch, rate) if connected else 0.0
        taut = connected and (self.spec.riser == "rigid" or stretch > 0.0)
        energy = 0.5 * self.spec.riser_stiffness * stretch**2 if taut else 0.0
        power = (tension - self.spec.riser_stiffness * stretch) * rate if taut else 0.0
        C_FI = self.rotation.C_FI(self.mbs.systemData.GetTime())
        v_rel = relative_velocity_I(r_p, v_p, C_FI, self.rotation_rate, self.corotating)
        airspeed = float(np.linalg.norm(relative_velocity_I(r_I, v_I, C_FI, self.rotation_rate, self.corotating)))
        riser_I = d_I if connected else np.zeros(3)  # from the attachment point to the confluence point
        work = self.work + (float(self.force_I @ (r_I - self._r_last_I)) if connected else 0.0)
        return {p + "canopy_position_I": r_I, p + "canopy_velocity_I": v_I, p + "canopy_q_IC": matrix_to_quat(C_IC),
                p + "canopy_omega_C": omega_C, p + "canopy_kinetic_energy": np.array([kinetic]),
                p + "canopy_aero_work": np.array([work]), p + "riser_tension": np.array([tension]),
                p + "riser_stretch": np.array([stretch if connected else 0.0]),
                p + "riser_energy": np.array([energy]), p + "riser_damping_power": np.array([power]),
                p + "swing_angle": np.array([_angle(riser_I, -v_rel)]),
                p + "swing_angle_vertical": np.array([_angle(riser_I, r_p)]),
                p + "payload_riser_angle": np.array([_angle(riser_I, C_IB @ self.attachment_B)]),
                p + "canopy_tilt": np.array([_angle(riser_I, -C_IC[:, 2])]),
                p + "canopy_airspeed": np.array([airspeed])}


def _angle(a: FloatArray, b: FloatArray) -> float:
    """The angle between two vectors (rad), NaN if one is zero."""
    if not (np.any(a) and np.any(b)):
        return float("nan")
    return float(np.arctan2(np.linalg.norm(np.cross(a, b)), float(a @ b)))


def add_canopy(ctx: Any, build: Any, owner: str, name: str, spec: CanopySpec, r_I: FloatArray, v_I: FloatArray,
               C_IB: FloatArray, rotation: Any, rotation_rate: float, corotating: bool) -> CanopyItems:
    """The canopy of parachute ``name`` on spacecraft ``owner``'s build ``build`` (a node or joints build: a
    central body with its own node), stowed at the attachment point of the central body at r_I, v_I,
    C_IB; its gravity, its riser (off until it deploys) and its drag load (zero)."""
    mbs, C_EI = ctx.mbs, ctx.C_IE.T
    attachment_B = np.asarray(spec.attachment_G, dtype=float) - np.asarray(build.com_G, dtype=float)
    r_c = r_I + C_IB @ attachment_B
    items = add_rigid_body(mbs, spec.mass, np.diag(spec.inertia_C), C_EI @ (r_c - ctx.origin_I), C_EI @ v_I,
                           C_EI @ C_IB, np.zeros(3), ctx.node_type, name=f"{owner}/canopy_{name}")
    if ctx.gravity_E is not None:
        add_point_mass_gravity(mbs, ctx.planet_marker, items.marker, spec.mass, ctx.gravity_E)
    payload = int(mbs.AddMarker(MarkerBodyPosition(bodyNumber=build.ports.body, localPosition=attachment_B.tolist())))
    confluence = int(mbs.AddMarker(MarkerBodyPosition(bodyNumber=items.body,
                                                      localPosition=[0.0, 0.0, spec.lines_length])))
    keep = []
    extra = {}
    if spec.riser == "tension_only":
        function = CreateSymbolicUserFunction(mbs, pull_only, "springForceUserFunction",
                                              itemTypeName="ObjectConnectorSpringDamper")
        keep.append(function)
        extra["springForceUserFunction"] = function
    spring = int(mbs.AddObject(ObjectConnectorSpringDamper(
        name=f"{owner}/canopy_{name}/riser", markerNumbers=[payload, confluence],
        referenceLength=spec.riser_length, stiffness=spec.riser_stiffness, damping=spec.riser_damping,
        activeConnector=False, **extra)))
    drag = int(mbs.CreateForce(itemNumber=items.body, loadVector=[0.0, 0.0, 0.0], bodyFixed=False))
    return CanopyItems(name, spec, mbs, items.node, items.body, spring, drag, int(build.ports.node), attachment_B,
                       np.asarray(ctx.origin_I, dtype=float), np.asarray(ctx.C_IE, dtype=float), rotation,
                       rotation_rate, corotating, keep_alive=keep)
