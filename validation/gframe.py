"""Independent G-frame reference dynamics of a spacecraft with rigid and modal appendages and momentum wheels.

This is the reference formulation of the seed's section 2.4 (the role ESA's DCAP played for the original
Simulink toolbox, section 4.3): the motion of every appendage is described relative to the geometric
frame G of the central body, with the minimum set of degrees of freedom. It shares input data with the
library (the plain-data :class:`ModeSet`) but no dynamics code, and it never imports exudyn.

Frames
------
I   inertial. ``r_I``, ``v_I`` are the position and velocity of the origin of G, components in I.
G   geometric frame of the central body; ``q_IG`` (scalar first) its attitude, ``C_IG`` takes G
    components to I components; ``omega_G`` is the angular velocity of G relative to I, in G.
J   frame of a joint, fixed in G: origin ``Joint.position_G``, axes ``C_GJ`` (J components to G).
A   frame of an appendage. Its origin is the joint origin and ``C_GA = C_GJ Rz(theta)``, with
    ``Rz(theta) = C_JA`` the rotation by the joint angle theta about the joint's z axis
    (``Rz = [[c, -s, 0], [s, c, 0], [0, 0, 1]]``). A mode set's grid positions and shapes are in A.

Generalized coordinates (minimum set) and velocities
----------------------------------------------------
    q = [r_I (3, m), q_IG (4), theta (n_j, rad), eta (n_e), psi (n_w, rad)]
    u = [v_I (3, m/s), omega_G (3, rad/s), theta_dot (n_j), eta_dot (n_e), Omega (n_w, rad/s)]

theta are the angles of the joints that have a degree of freedom ("free" or "spring"), in appendage order;
eta the modal coordinates of the modal appendages, appendage after appendage; psi the wheel angles and
Omega the wheel speeds relative to G, about their spin axes. The internal coordinates
(theta, eta, psi) have u = dq/dt; the rigid-body part has dr_I/dt = v_I and dq_IG/dt = q_IG * [0, omega_G] / 2.

Kinematics of the mass elements
-------------------------------
Every piece of mass is one of two elements, attached to a *carrier* frame K (G itself or an appendage frame
A, whose origin is p_G in G and whose rotation relative to G is about the fixed axis n_G = C_GJ e_z):

* a **point mass** m at s_G = p_G + C_GK d_K, with d_K = P_K + Phi_T eta (undeformed position plus the
  modal translation; for a rigid body: its centre of mass). Its inertial velocity, in G components, is

      v_G = C_GI v_I + omega_G x s_G + s_dot_G,      s_dot_G = theta_dot n_G x d_G + C_GK Phi_T eta_dot

  so v_G = L u with the columns  L = [C_GI | -[s_G x] | n_G x d_G | C_GK Phi_T]. Its inertial acceleration is

      a_G = C_GI dv_I/dt + domega_G/dt x s_G + L_int du_int/dt + a_v,
      a_v = omega x (omega x s) + 2 omega x s_dot + theta_dot^2 n x (n x d) + 2 theta_dot n x (C_GK Phi_T eta_dot).

* a **rotational inertia** J_K (constant in K, kg m^2) spinning with the carrier plus a "rotor" rate
  w_K = Psi u_rot (K components; the wheel's spin a Omega, or a grid's small modal rotation Phi_R eta_dot):

      T_rot = 1/2 (Omega_K + w_K)^T J_K (Omega_K + w_K),   Omega_K = C_KG (omega_G + n_G theta_dot).

  This is exactly a gyrostat. For a momentum wheel (axisymmetric about its spin axis) it is exact.

* a **grid's first moment** s = sum m r (kg m, in A: the grid's mass off the grid, an offset CONM2; the coupling
  block -[s x] of its 6x6 mass) moves with the same linear field as its rotary inertia (below), material at
  d + (I + [theta x]) r, and adds the cross term of the grid's velocity v_g and the material's rotation about it:

      T_s = v_g . (Omega_K x (s + theta x s) + theta_dot x s),

  exact for that field (M gains L_g^T W + W^T L_g with W = -[(s + theta x s) x] E_K - [s x] Phi_R on the modal
  columns, up to second order in eta). Its generalized inertia forces come from the virtual power of that
  material's acceleration (Kane), the terms linear in r: delta v_g . (dOmega_K/dt x Qs + theta_ddot x s +
  Omega_K x (Omega_K x Qs) + 2 Omega_K x (theta_dot x s)) + delta Omega_K . (Qs x a_g) + delta theta_dot . (s x a_g),
  Qs = s + theta x s, a_g the grid's acceleration. The point mass m of the grid stays at the grid and its
  rotary inertia J about the grid (second moment S below), so m, s and J are the grid's 6x6 mass exactly.

* a **grid's rotary inertia** J (3x3, about the grid, in A) with its elastic rotation theta = Phi_R eta: the
  grid's material, of second moment S = tr(J)/2 I - J about the grid (so that J = tr(S) I - S), moves by the
  linear field d -> (I + [theta x]) d of linear finite elements, with velocity Omega_K x (I + [theta x]) d +
  theta_dot x d. Its kinetic energy is the rotational element's above with w_K = Phi_R eta_dot plus

      T_turn = 1/2 Omega_K^T (J(theta) - J) Omega_K + Omega_K^T S [theta x] theta_dot,

  J(theta) = tr(P) I - P, P = (I + [theta x]) S (I + [theta x])^T = S + [theta x] S + S [theta x]^T + [theta x] S
  [theta x]^T: J(theta) - J = ([theta x] J - J [theta x]) + Q(theta), the inertia turned to first order and
  that of the stretched material [theta x] S [theta x]^T (second order, as the translations' exact quadratic
  terms). The coupling term S [theta x] theta_dot is the gyroscopic coupling of the grid's rotation rates in a
  turning frame. Both are evaluated from J and Phi_R directly (:class:`_Block`): M and h gain the terms
  linear and quadratic in eta of 1/2 u^T M_rot(eta) u (Lagrange's equations for eta, Euler-Poincare for the
  carrier's rotation with H = dT/dOmega_K).

Equations of motion (virtual power, Kane/Jourdain form)
-------------------------------------------------------
The virtual velocities are delta v_G = L delta u for a point and (delta Omega_K, delta w) for a rotational
element. The principle of virtual power  sum(delta v . (m a - F)) + rotational terms = 0  gives

    M(q) du/dt + h(q, u) = Q(t, q, u),

    M = sum_points m L^T L + sum_rot R^T J R,           R = [R_K | Psi],  R_K = C_KG [I | n_G]
    h = sum_points m L^T a_v + sum_rot ( R_K^T (J alpha_v + Omega_K x H) ;  Psi^T J alpha_v ),
    H = J (Omega_K + w),   alpha_v = C_KG (theta_dot omega_G x n_G).

The rotational terms are the Euler-Poincare equations of T_rot: dH/dt + Omega_K x H for the carrier's
rotation and d/dt (dT/dw) = Psi^T J (dOmega_K/dt + dw/dt) for the rotor (T_rot does not depend on the
rotor angle), with dOmega_K/dt (K components) = C_KG (domega/dt + n theta_ddot + theta_dot omega x n).
u^T (M du/dt + h) = dT/dt holds identically, which is why energy is conserved (checked in the tests
together with a Lagrange-equation check of h against M by finite differences).

Q holds the applied loads: modal stiffness and damping -K eta - D eta_dot with K = diag(omega_i^2 mu_i),
D = diag(2 zeta_i omega_i mu_i) (mu_i the mode set's generalized masses); joint springs and dampers
-k (theta - theta_rest) - c theta_dot; wheel motor torques +tau_m on the wheel-speed rows (the reaction on
the central body is implicit: the motor torque does virtual work only on the relative speed); and the
external force F_I at the point p_G of the central body and torque tau_G on it: Q_v = F_I,
Q_omega = p_G x (C_GI F_I) + tau_G.

What is in and what is left out
-------------------------------
In: the full geometrically non-linear rigid motion of every body (large rotations of G and of the joints,
all centrifugal, Coriolis and gyroscopic terms), the exact inertia coupling of the linear elastic
translations (M depends on eta: the quadratic eta terms of M_omega_omega and the linear ones of the
couplings are kept), the grids' rotary inertia moved by the linear field of their rotations (above), modal
damping, joint springs, wheels.
Out: geometric (centrifugal) stiffening - the second-order strain terms that would add a velocity- and
load-dependent stiffness - so a spinning appendage is too soft, as in any linear-elastic FFRF model (a grid's
material moved by the linear field theta x d, rather than turned, adds to that softening); elastic forces
other than the modal K eta (no K coupling between modes); loads on the appendages; gravity.

exudyn's ObjectFFRFreducedOrder holds translational DOF of points only; the library represents each grid's
rotary inertia by offset point masses that follow the grid's rotation (ggncs_mb.flexible.point_masses), the
same linear field, reached another way: this module does not use those points. ``ModalAppendage(
include_rotation=False)`` (or :func:`translational_only`) drops the grid rotational inertias and the
rotational mode components, as the former translational-only FFRF body did; the stiffness stays omega^2 mu
in either case. The mode shapes are taken as
cantilevered at the interface (A moves with the joint); a free-free mode set must have its rigid-body modes
removed first. :func:`modal_mass_check` shows how far Phi^T M_lumped Phi is from diag(mu) (a NASTRAN
generalized mass from a coupled mass matrix is not the lumped one).

Evaluation
----------
The sums are evaluated per carrier in the carrier's own components (:class:`_Block`), where the joint axis
is e_z and the mode shapes are constant: point-mass Jacobians are stacked (3N x n_cols) and
M = L^T diag(m) L is one matrix product; the rotational sums are precomputed. The state derivative solves
M du/dt = Q - h (dense, n_u = 6 + joints + modes + wheels). About 0.2-0.3 ms per evaluation on this machine
for two 19-grid, 9-mode arrays; run with OPENBLAS_NUM_THREADS=1 (threads only slow these small matrices).

Interface
---------
Inputs: :class:`CentralBody`, :class:`Joint`, :class:`RigidAppendage`, :class:`ModalAppendage`,
:class:`MomentumWheel`, :class:`StepLoad`, :class:`FunctionLoad`, :class:`Spacecraft`; helpers
:func:`lock_joints`, :func:`translational_only`. Model: ``GFrameModel(spacecraft)`` with ``initial_state``,
``unpack``, ``mass_matrix`` (u with v_I, or v_G), ``velocity_terms``, ``accelerations``, ``state_derivative``,
``eigenfrequencies`` (about rest, joints free or locked), ``simulate`` (solve_ivp, DOP853, work integrals),
``energies``, ``powers``, ``momentum``, ``mass_properties``, ``power_balance``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp
from scipy.linalg import eigh

from ggncs_mb.flexible.modeset import ModeSet

FloatArray = NDArray[np.float64]
JointKind = Literal["fixed", "free", "spring", "locked"]

__all__ = [
    "CentralBody",
    "FunctionLoad",
    "GFrameModel",
    "Joint",
    "ModalAppendage",
    "MomentumWheel",
    "Result",
    "RigidAppendage",
    "Spacecraft",
    "State",
    "StepLoad",
    "lock_joints",
    "modal_mass_check",
    "quat_to_dcm",
    "rot_z",
    "skew",
    "translational_only",
]

_EYE3 = np.eye(3)
_EZ_CROSS = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # [e_z x]
_EZ_CROSS_T = _EZ_CROSS.T  # d @ _EZ_CROSS_T = e_z x d, row-wise
_EZ_CROSS2_T = (_EZ_CROSS @ _EZ_CROSS).T  # d @ _EZ_CROSS2_T = e_z x (e_z x d)


# ----------------------------------------------------------------------------------------------------------
# small rotation helpers (written here, not imported, to keep the reference independent and fast)
# ----------------------------------------------------------------------------------------------------------
def skew(v: ArrayLike) -> FloatArray:
    """Cross-product matrix, ``skew(a) @ b == a x b``; accepts (3,) or (N, 3)."""
    v = np.asarray(v, dtype=float)
    out = np.zeros((*v.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """a x b over the last axis (broadcasting), cheaper than numpy.cross for small arrays."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def quat_to_dcm(q_IG: ArrayLike) -> FloatArray:
    """C_IG (G components to I components) of the quaternion q_IG (scalar first; normalised here)."""
    q0, q1, q2, q3 = np.asarray(q_IG, dtype=float) / math.sqrt(float(np.dot(q_IG, q_IG)))
    return np.array([
        [q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
        [2 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 - q0 * q1)],
        [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3],
    ])


def _quat_rate(q: FloatArray, omega_G: FloatArray) -> FloatArray:
    """dq_IG/dt = q_IG * [0, omega_G] / 2 (Hamilton product, scalar first)."""
    q0, q1, q2, q3 = q
    w1, w2, w3 = omega_G
    return 0.5 * np.array([-q1 * w1 - q2 * w2 - q3 * w3,
                           q0 * w1 + q2 * w3 - q3 * w2,
                           q0 * w2 + q3 * w1 - q1 * w3,
                           q0 * w3 + q1 * w2 - q2 * w1])


def rot_z(angle_rad: float) -> FloatArray:
    """C_JA = Rz(theta): components in A to components in J for A turned by theta about J's z axis."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _vec3(value: ArrayLike, name: str) -> FloatArray:
    arr = np.array(value, dtype=float).reshape(-1)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite 3-vector, got {value!r}")
    arr.setflags(write=False)
    return arr


def _inertia(value: ArrayLike, name: str) -> FloatArray:
    arr = np.array(value, dtype=float)
    if arr.shape == (3,):
        arr = np.diag(arr)
    if arr.shape != (3, 3) or not np.allclose(arr, arr.T, rtol=0, atol=1e-12 * max(1.0, np.abs(arr).max())):
        raise ValueError(f"{name} must be a symmetric 3x3 matrix (kg m^2)")
    if np.linalg.eigvalsh(arr).min() < -1e-12 * max(1.0, np.abs(arr).max()):
        raise ValueError(f"{name} must be positive semi-definite")
    arr.setflags(write=False)
    return arr


# ----------------------------------------------------------------------------------------------------------
# input data (plain dataclasses, SI)
# ----------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CentralBody:
    """The rigid central body that carries G.

    mass (kg); inertia_G (kg m^2) about the body's centre of mass, G axes (3x3 or its diagonal);
    com_G (m) the centre of mass in G.
    """

    mass: float
    inertia_G: ArrayLike
    com_G: ArrayLike = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if not self.mass > 0:
            raise ValueError("central body mass must be > 0")
        object.__setattr__(self, "inertia_G", _inertia(self.inertia_G, "inertia_G"))
        object.__setattr__(self, "com_G", _vec3(self.com_G, "com_G"))


@dataclass(frozen=True)
class Joint:
    """The joint attaching an appendage frame A to G.

    position_G (m): origin of J (and of A) in G. C_GJ: J components to G components. kind:
    "fixed" (0 DOF), "free" (1 rotational DOF about J's z axis), "spring" (that DOF with a torsional
    spring-damper: stiffness N m/rad, damping N m s/rad, rest_angle rad) or "locked" (the DOF held at
    ``angle``). angle (rad): the initial angle of a free or spring joint, the constant one of a fixed or
    locked joint; C_GA = C_GJ Rz(angle).
    """

    position_G: ArrayLike = (0.0, 0.0, 0.0)
    C_GJ: ArrayLike = field(default_factory=lambda: np.eye(3))
    kind: JointKind = "fixed"
    stiffness: float = 0.0
    damping: float = 0.0
    rest_angle: float = 0.0
    angle: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "position_G", _vec3(self.position_G, "position_G"))
        C = np.array(self.C_GJ, dtype=float)
        if C.shape != (3, 3) or not np.allclose(C @ C.T, _EYE3, atol=1e-10) or np.linalg.det(C) < 0:
            raise ValueError("C_GJ must be a proper rotation matrix")
        C.setflags(write=False)
        object.__setattr__(self, "C_GJ", C)
        if self.kind not in ("fixed", "free", "spring", "locked"):
            raise ValueError(f"joint kind must be fixed, free, spring or locked, got {self.kind!r}")
        if self.stiffness < 0 or self.damping < 0:
            raise ValueError("joint stiffness and damping must be >= 0")
        if self.kind == "free" and (self.stiffness or self.damping):
            raise ValueError("a free joint has no stiffness or damping; use kind='spring'")

    @property
    def has_dof(self) -> bool:
        """True when the joint angle is a degree of freedom (free or spring)."""
        return self.kind in ("free", "spring")


@dataclass(frozen=True)
class RigidAppendage:
    """A rigid appendage: mass (kg), inertia_A (kg m^2) about its own centre of mass in A axes, com_A (m)."""

    name: str
    mass: float
    inertia_A: ArrayLike
    com_A: ArrayLike
    joint: Joint

    def __post_init__(self) -> None:
        if not self.mass > 0:
            raise ValueError(f"{self.name}: mass must be > 0")
        object.__setattr__(self, "inertia_A", _inertia(self.inertia_A, f"{self.name}.inertia_A"))
        object.__setattr__(self, "com_A", _vec3(self.com_A, f"{self.name}.com_A"))


@dataclass(frozen=True)
class ModalAppendage:
    """A flexible appendage described by a ModeSet (grids, lumped masses and inertias, modes, all in A).

    include_rotation: keep the grid rotational inertias, the grids' first moments (masses off their grids)
    and the rotational mode components (R1-R3); False drops them, as the former translational-only FFRF
    body did.
    """

    name: str
    modes: ModeSet
    joint: Joint
    include_rotation: bool = True


@dataclass(frozen=True)
class MomentumWheel:
    """A momentum wheel spinning relative to the central body.

    axis_G: spin axis in G (normalised here). axial_inertia, transverse_inertia (kg m^2) about the wheel's
    centre. mass (kg) at position_G (m, in G): zero by default (then it is lumped in the central body).
    motor_torque (N m, about the axis, on the wheel; its reaction on the central body): a constant or a
    function (t, x) -> torque. The wheel speed Omega (rad/s) is relative to G.
    """

    name: str
    axis_G: ArrayLike
    axial_inertia: float
    transverse_inertia: float
    mass: float = 0.0
    position_G: ArrayLike = (0.0, 0.0, 0.0)
    motor_torque: float | Callable[[float, FloatArray], float] = 0.0

    def __post_init__(self) -> None:
        a = _vec3(self.axis_G, f"{self.name}.axis_G")
        if np.linalg.norm(a) == 0:
            raise ValueError(f"{self.name}: axis_G must not be zero")
        a = a / np.linalg.norm(a)
        a.setflags(write=False)
        object.__setattr__(self, "axis_G", a)
        object.__setattr__(self, "position_G", _vec3(self.position_G, f"{self.name}.position_G"))
        if not self.axial_inertia > 0 or self.transverse_inertia < 0 or self.mass < 0:
            raise ValueError(f"{self.name}: axial inertia must be > 0, transverse inertia and mass >= 0")

    @property
    def inertia_G(self) -> FloatArray:
        """Inertia about the wheel centre in G axes (kg m^2): J_t (I - a a^T) + J_a a a^T."""
        a = np.asarray(self.axis_G)
        return self.transverse_inertia * (_EYE3 - np.outer(a, a)) + self.axial_inertia * np.outer(a, a)


@dataclass(frozen=True)
class StepLoad:
    """Constant loads on the central body for t_on <= t < t_off (s).

    torque_G (N m, G components); force_G (N, G components: turns with the body) and force_I (N, I
    components), applied at point_G (m, in G; the central body's centre of mass when None). The seed's
    example is ``StepLoad(torque_G=(0, 0, 1), t_on=1.0)``. The switching times are integration breakpoints.
    """

    torque_G: ArrayLike = (0.0, 0.0, 0.0)
    force_G: ArrayLike = (0.0, 0.0, 0.0)
    force_I: ArrayLike = (0.0, 0.0, 0.0)
    point_G: ArrayLike | None = None
    t_on: float = 0.0
    t_off: float = math.inf

    def __post_init__(self) -> None:
        for name in ("torque_G", "force_G", "force_I"):
            object.__setattr__(self, name, _vec3(getattr(self, name), name))
        if self.point_G is not None:
            object.__setattr__(self, "point_G", _vec3(self.point_G, "point_G"))


@dataclass(frozen=True)
class FunctionLoad:
    """General loads on the central body: function(t, x) -> (force_I (N, I comps), torque_G (N m, G comps)).

    The force acts at point_G (m, in G; the central body's centre of mass when None). x is the state vector
    (see :meth:`GFrameModel.unpack`). breakpoints: times (s) where the function jumps.
    """

    function: Callable[[float, FloatArray], tuple[ArrayLike, ArrayLike]]
    point_G: ArrayLike | None = None
    breakpoints: Sequence[float] = ()


@dataclass(frozen=True)
class Spacecraft:
    """A central body, its appendages (each on its own joint), momentum wheels and external loads."""

    central: CentralBody
    appendages: Sequence[RigidAppendage | ModalAppendage] = ()
    wheels: Sequence[MomentumWheel] = ()
    loads: Sequence[StepLoad | FunctionLoad] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "appendages", tuple(self.appendages))
        object.__setattr__(self, "wheels", tuple(self.wheels))
        object.__setattr__(self, "loads", tuple(self.loads))
        names = [a.name for a in self.appendages] + [w.name for w in self.wheels]
        if len(set(names)) != len(names):
            raise ValueError(f"appendage and wheel names must be unique, got {names}")


def modal_mass_check(modes: ModeSet, include_rotation: bool = True) -> tuple[FloatArray, float]:
    """Phi^T M_lumped Phi of a mode set (kg, n x n) and its largest departure from diag(mu), relative to max mu.

    M_lumped holds the grid masses (and, with include_rotation, the grid inertias and the translation-rotation
    coupling of the grids' first moments: the full 6x6 grid masses). Zero departure means the
    kinetic energy used here (lumped) and the stiffness omega^2 mu (from the generalized masses) describe the
    same cantilevered frequencies.
    """
    n = modes.n_modes
    phi = np.asarray(modes.shapes)
    T = phi[:, :, 0:3].reshape(n, -1)
    M = T @ (np.repeat(np.asarray(modes.grid_masses), 3)[:, None] * T.T)
    if include_rotation:
        M = M + np.einsum("mka,kab,nkb->mn", phi[:, :, 3:6], np.asarray(modes.grid_inertias), phi[:, :, 3:6])
        s = np.asarray(modes.grid_first_moments)  # T^T (-[s x]) R + R^T [s x] T = 2 sym(T . (R x s))
        C = np.einsum("mka,nka->mn", phi[:, :, 0:3], np.cross(phi[:, :, 3:6], s[None]))
        M = M + C + C.T
    mu = np.asarray(modes.generalized_masses)
    return M, float(np.max(np.abs(M - np.diag(mu))) / np.max(mu))


def lock_joints(spacecraft: Spacecraft, angles: Mapping[str, float] | None = None) -> Spacecraft:
    """The same spacecraft with every free or spring joint locked, at ``angles[name]`` or its own angle."""
    angles = dict(angles or {})
    apps = []
    for app in spacecraft.appendages:
        if app.joint.has_dof:
            joint = replace(app.joint, kind="locked", stiffness=0.0, damping=0.0,
                            angle=float(angles.get(app.name, app.joint.angle)))
            app = replace(app, joint=joint)
        apps.append(app)
    return replace(spacecraft, appendages=tuple(apps))


def translational_only(spacecraft: Spacecraft) -> Spacecraft:
    """The same spacecraft with grid rotational inertias and rotational mode components dropped (FFRF-like)."""
    apps = tuple(replace(a, include_rotation=False) if isinstance(a, ModalAppendage) else a
                 for a in spacecraft.appendages)
    return replace(spacecraft, appendages=apps)


@dataclass(frozen=True)
class State:
    """A decoded state: G-frame pose and rates, joint angles and rates, modal coordinates, wheels (SI)."""

    r_I: FloatArray
    q_IG: FloatArray
    v_I: FloatArray
    omega_G: FloatArray
    theta: dict[str, float]
    theta_dot: dict[str, float]
    eta: dict[str, FloatArray]
    eta_dot: dict[str, FloatArray]
    psi: dict[str, float]
    wheel_speed: dict[str, float]


@dataclass
class Result:
    """Time histories: t (s), x (n_t, n_x) states, work (n_t, 5) J of the loads since the start.

    The work columns are named in ``work_names``: external loads, modal elastic forces, joint springs,
    damping (modal and joint), wheel motors.
    """

    t: FloatArray
    x: FloatArray
    work: FloatArray
    work_names: tuple[str, ...] = ("external", "elastic", "spring", "damping", "motor")
    n_rhs: int = 0


# ----------------------------------------------------------------------------------------------------------
# compiled model
# ----------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Carrier:
    """A frame K that carries mass: G itself or an appendage frame A on its joint."""

    origin_G: FloatArray
    C_GJ: FloatArray
    angle: float  # constant angle of a 0-DOF joint
    k_joint: int | None  # internal index of the joint angle, None for no DOF


class _Block:
    """Everything carried by one frame K, in K components, on its local velocity columns.

    Local velocity columns: u_loc = [v_I, omega_G, (theta_dot), (eta_dot of the appendage), (wheel speeds)];
    in K components they are u~ = D u_loc with D = diag(C_KI, C_KG, 1, ...). In K components the joint
    axis is e_z and the mode shapes are constant, so per evaluation only the point positions change:

    * point masses: v_K = L~ u~ with L~ = [I | -[rho x] | e_z x d | Phi_T | 0], rho = C_KG p_G + d,
      d = P + Phi_T eta;
    * rotational inertias: Omega_K + w = E u~ with the constant E = [0 | I | e_z | Psi]; their sums
      JE = sum J_k E_k and M~_rot = sum E_k^T J_k E_k are precomputed.
    """

    def __init__(self, carrier: _Carrier, cols: list[int], masses: FloatArray, P_K: FloatArray,
                 Phi_T: FloatArray | None, modal_local: list[int], J_list: FloatArray, E_list: FloatArray,
                 first_moments: FloatArray | None = None, Phi_R: FloatArray | None = None) -> None:
        self.carrier = carrier
        self.cols = np.array(cols, dtype=np.int64)
        self.ix = np.ix_(self.cols, self.cols)
        self.ncol = len(cols)
        self.has_joint = carrier.k_joint is not None
        self.masses = np.asarray(masses, dtype=float)
        self.m3 = np.repeat(self.masses, 3)[:, None]
        self.P_K = np.asarray(P_K, dtype=float)
        self.N = len(self.masses)
        self.modal_local = np.array(modal_local, dtype=np.int64)
        self.Phi_T = Phi_T  # (N, 3, n_e) or None
        template = np.zeros((self.N, 3, self.ncol))
        template[:, :, 0:3] = _EYE3
        if Phi_T is not None:
            template[:, :, self.modal_local] = Phi_T
        self.L_template = template
        self.JE = np.einsum("kab,kbc->ac", J_list, E_list)  # (3, ncol)
        self.M_rot = np.einsum("kac,kab,kbd->cd", E_list, J_list, E_list)  # (ncol, ncol)
        # The material of a grid moves with its elastic rotation theta = Phi_R eta by the linear field theta x d
        # (see the module docstring): T_rot = 1/2 u~^T M_rot(eta) u~, H = JE(eta) u~ with
        #   M_rot(eta) = M_rot + sum_i eta_i M_rot1[i] + sum_ij eta_i eta_j M_rot2[i, j], JE(eta) likewise,
        # from A_i = [r_i x] J - J [r_i x] (the inertia turned, first order), B_i = S [r_i x] (the coupling of
        # Omega_K and theta_dot), Q_ij (the inertia of [r_i x] S [r_j x]^T), S = tr(J)/2 I - J the grid's second
        # moment, r_i = Phi_R e_i (the E columns of the modes); E_K = E with those columns zeroed gives Omega_K,
        # E_m = E - E_K the grid's rate Phi_R eta_dot.
        self.turning = Phi_T is not None and len(self.modal_local) > 0 and bool(np.any(J_list))
        if self.turning:
            r = np.transpose(E_list[:, :, self.modal_local], (0, 2, 1))  # (K, n_e, 3)
            R = skew(r)  # (K, n_e, 3, 3)
            S_list = 0.5 * np.trace(J_list, axis1=1, axis2=2)[:, None, None] * _EYE3 - J_list
            A = R @ J_list[:, None] - J_list[:, None] @ R
            B = S_list[:, None] @ R
            P = np.einsum("kiab,kbc,kjdc->kijad", R, S_list, R)  # [r_i x] S [r_j x]^T
            P = 0.5 * (P + np.transpose(P, (0, 2, 1, 3, 4)))
            Q = np.trace(P, axis1=3, axis2=4)[..., None, None] * _EYE3 - P  # (K, n_e, n_e, 3, 3)
            E_K = E_list.copy()
            E_K[:, :, self.modal_local] = 0.0
            E_m = E_list - E_K
            self.JE1 = np.einsum("kiab,kbc->iac", A, E_K) + np.einsum("kiab,kbc->iac", B, E_m)  # (n_e, 3, ncol)
            self.JE2 = np.einsum("kijab,kbc->ijac", Q, E_K)  # (n_e, n_e, 3, ncol)
            coupling = np.einsum("kac,kiab,kbd->icd", E_K, B, E_m)
            self.M_rot1 = (np.einsum("kac,kiab,kbd->icd", E_K, A, E_K) + coupling
                           + np.transpose(coupling, (0, 2, 1)))  # (n_e, ncol, ncol)
            self.M_rot2 = np.einsum("kac,kijab,kbd->ijcd", E_K, Q, E_K)  # (n_e, n_e, ncol, ncol)
        # Grids whose mass is off the grid: first moment s = sum m r about the grid (the 6x6 grid mass's coupling
        # -[s x]); their material at d + (I + [theta x]) r adds T_s = v_g . (Omega_K x (s + theta x s) + theta_dot x s)
        # (see the module docstring). Kept for those grids only: indices, s, Phi_R (n_s, 3, n_e).
        self.s_idx = np.zeros(0, dtype=np.int64)
        if first_moments is not None and np.any(first_moments):
            self.s_idx = np.nonzero(np.any(np.asarray(first_moments) != 0.0, axis=1))[0]
            self.s = np.asarray(first_moments, dtype=float)[self.s_idx]
            self.s_cross = skew(self.s)
            self.Phi_R_s = np.asarray(Phi_R, dtype=float)[self.s_idx]
            W0 = np.zeros((len(self.s_idx), 3, self.ncol))  # -[s x] E_m: the theta_dot columns of W
            W0[:, :, self.modal_local] = -self.s_cross @ self.Phi_R_s
            self.W_modal = W0


class GFrameModel:
    """The G-frame equations of motion of a :class:`Spacecraft`.

    Main methods: :meth:`initial_state`, :meth:`unpack`, :meth:`mass_matrix`, :meth:`accelerations`,
    :meth:`eigenfrequencies`, :meth:`simulate`, :meth:`energies`, :meth:`momentum`, :meth:`power_balance`.
    """

    def __init__(self, spacecraft: Spacecraft) -> None:
        self.spacecraft = spacecraft
        apps = spacecraft.appendages
        # internal coordinate layout: joint angles, modal coordinates, wheel angles
        self.joint_names = [a.name for a in apps if a.joint.has_dof]
        joint_k = {name: i for i, name in enumerate(self.joint_names)}
        k = len(self.joint_names)
        self.mode_slices: dict[str, slice] = {}
        for a in apps:
            if isinstance(a, ModalAppendage):
                self.mode_slices[a.name] = slice(k, k + a.modes.n_modes)
                k += a.modes.n_modes
        self.wheel_k = {w.name: k + i for i, w in enumerate(spacecraft.wheels)}
        k += len(spacecraft.wheels)
        self.n_int = k
        self.nq = 7 + k
        self.nu = 6 + k
        self.nx = self.nq + self.nu

        # modal stiffness and damping, joint springs (diagonal)
        self.K_int = np.zeros(k)
        self.D_int = np.zeros(k)
        self.rest_int = np.zeros(k)
        modal_k: list[int] = []
        spring_k: list[int] = []
        self.blocks: list[_Block] = []
        self.app_block: dict[str, int] = {}

        # the central body, wheel masses and wheel rotors ride on G
        c = spacecraft.central
        wheels = spacecraft.wheels
        cols = [0, 1, 2, 3, 4, 5] + [6 + self.wheel_k[w.name] for w in wheels]
        masses = [c.mass] + [w.mass for w in wheels if w.mass > 0]
        P = [np.asarray(c.com_G)] + [np.asarray(w.position_G) for w in wheels if w.mass > 0]
        J_list = [np.asarray(c.inertia_G)] + [w.inertia_G for w in wheels]
        E_list = []
        for i in range(1 + len(wheels)):
            E = np.zeros((3, len(cols)))
            E[:, 3:6] = _EYE3
            if i:
                E[:, 5 + i] = wheels[i - 1].axis_G
            E_list.append(E)
        self.blocks.append(_Block(_Carrier(np.zeros(3), _EYE3, 0.0, None), cols, np.array(masses), np.array(P),
                                  None, [], np.array(J_list), np.array(E_list)))

        for a in apps:
            j = a.joint
            kj = joint_k.get(a.name)
            carrier = _Carrier(np.asarray(j.position_G), np.asarray(j.C_GJ), float(j.angle), kj)
            cols = [0, 1, 2, 3, 4, 5]
            if kj is not None:
                cols.append(6 + kj)
                self.K_int[kj] = j.stiffness if j.kind == "spring" else 0.0
                self.D_int[kj] = j.damping if j.kind == "spring" else 0.0
                self.rest_int[kj] = j.rest_angle
                spring_k.append(kj)
            n_c = len(cols)
            if isinstance(a, RigidAppendage):
                E = np.zeros((3, n_c))
                E[:, 3:6] = _EYE3
                if kj is not None:
                    E[2, 6] = 1.0
                block = _Block(carrier, cols, np.array([a.mass]), np.asarray(a.com_A)[None, :], None, [],
                               np.asarray(a.inertia_A)[None], E[None])
            else:
                ms = a.modes
                sl = self.mode_slices[a.name]
                cols += [6 + i for i in range(sl.start, sl.stop)]
                modal_local = list(range(n_c, len(cols)))
                phi = np.asarray(ms.shapes)  # (n, N, 6)
                Phi_T = np.ascontiguousarray(phi[:, :, 0:3].transpose(1, 2, 0))  # (N, 3, n)
                if a.include_rotation:
                    E = np.zeros((ms.n_grids, 3, len(cols)))
                    E[:, :, 3:6] = _EYE3
                    if kj is not None:
                        E[:, 2, 6] = 1.0
                    E[:, :, modal_local] = phi[:, :, 3:6].transpose(1, 2, 0)
                    J_grid = np.asarray(ms.grid_inertias)
                else:
                    E = np.zeros((1, 3, len(cols)))
                    J_grid = np.zeros((1, 3, 3))
                block = _Block(carrier, cols, np.asarray(ms.grid_masses), np.asarray(ms.positions_A), Phi_T,
                               modal_local, J_grid, E,
                               np.asarray(ms.grid_first_moments) if a.include_rotation else None,
                               np.ascontiguousarray(phi[:, :, 3:6].transpose(1, 2, 0)))
                self.K_int[sl] = ms.omega ** 2 * ms.generalized_masses
                self.D_int[sl] = 2.0 * ms.damping_ratios * ms.omega * ms.generalized_masses
                modal_k.extend(range(sl.start, sl.stop))
            self.app_block[a.name] = len(self.blocks)
            self.blocks.append(block)
        self.wheel_torques = [(self.wheel_k[w.name], w.motor_torque) for w in wheels]
        self.modal_k_arr = np.array(modal_k, dtype=np.int64)
        self.spring_k_arr = np.array(spring_k, dtype=np.int64)
        self._central_com = np.asarray(c.com_G)

    # ------------------------------------------------------------------------------------------------------
    # state handling
    # ------------------------------------------------------------------------------------------------------
    def initial_state(self, r_I: ArrayLike = (0, 0, 0), q_IG: ArrayLike = (1, 0, 0, 0), v_I: ArrayLike = (0, 0, 0),
                      omega_G: ArrayLike = (0, 0, 0), theta: Mapping[str, float] | None = None,
                      theta_dot: Mapping[str, float] | None = None, eta: Mapping[str, ArrayLike] | None = None,
                      eta_dot: Mapping[str, ArrayLike] | None = None, psi: Mapping[str, float] | None = None,
                      wheel_speed: Mapping[str, float] | None = None) -> FloatArray:
        """The state vector x = [q, u] (SI). Joint angles default to Joint.angle, all else to zero.

        Mappings are keyed by appendage or wheel name; unknown names are an error.
        """
        x = np.zeros(self.nx)
        x[0:3] = _vec3(r_I, "r_I")
        q = np.asarray(q_IG, dtype=float)
        x[3:7] = q / np.linalg.norm(q)
        u0 = self.nq
        x[u0:u0 + 3] = _vec3(v_I, "v_I")
        x[u0 + 3:u0 + 6] = _vec3(omega_G, "omega_G")
        apps = {a.name: a for a in self.spacecraft.appendages}
        for name in self.joint_names:
            x[7 + self.joint_names.index(name)] = apps[name].joint.angle

        def put(values: Mapping[str, ArrayLike] | None, index: Mapping[str, int | slice], offset: int,
                what: str) -> None:
            for name, value in (values or {}).items():
                if name not in index:
                    raise KeyError(f"{what}: no such DOF {name!r}; known {sorted(index)}")
                where = index[name]
                sel = np.arange(where.start, where.stop) if isinstance(where, slice) else np.array([where])
                x[offset + sel] = value

        joint_index = {n: i for i, n in enumerate(self.joint_names)}
        put(theta, joint_index, 7, "theta")
        put(theta_dot, joint_index, u0 + 6, "theta_dot")
        put(eta, self.mode_slices, 7, "eta")
        put(eta_dot, self.mode_slices, u0 + 6, "eta_dot")
        put(psi, self.wheel_k, 7, "psi")
        put(wheel_speed, self.wheel_k, u0 + 6, "wheel_speed")
        return x

    def unpack(self, x: ArrayLike) -> State:
        """Decode a state vector into named parts."""
        x = np.asarray(x, dtype=float)
        q, u = x[:self.nq], x[self.nq:self.nx]
        return State(
            r_I=q[0:3].copy(), q_IG=q[3:7] / np.linalg.norm(q[3:7]), v_I=u[0:3].copy(), omega_G=u[3:6].copy(),
            theta={n: float(q[7 + i]) for i, n in enumerate(self.joint_names)},
            theta_dot={n: float(u[6 + i]) for i, n in enumerate(self.joint_names)},
            eta={n: q[7 + s.start:7 + s.stop].copy() for n, s in self.mode_slices.items()},
            eta_dot={n: u[6 + s.start:6 + s.stop].copy() for n, s in self.mode_slices.items()},
            psi={n: float(q[7 + k]) for n, k in self.wheel_k.items()},
            wheel_speed={n: float(u[6 + k]) for n, k in self.wheel_k.items()},
        )

    def appendage_pose(self, x: ArrayLike, name: str) -> tuple[FloatArray, FloatArray]:
        """Origin (m, in G) and C_GA of appendage ``name``'s frame A at state x."""
        car = self.blocks[self.app_block[name]].carrier
        return car.origin_G.copy(), self._carrier_rotation(car, np.asarray(x, dtype=float))[0]

    # ------------------------------------------------------------------------------------------------------
    # mass matrix and velocity terms
    # ------------------------------------------------------------------------------------------------------
    def _carrier_rotation(self, car: _Carrier, x: FloatArray) -> tuple[FloatArray, float]:
        """C_GK = C_GJ Rz(theta) of a carrier and its joint rate (0 without DOF)."""
        if car.k_joint is None:
            return (car.C_GJ if car.angle == 0.0 else car.C_GJ @ rot_z(car.angle)), 0.0
        return car.C_GJ @ rot_z(float(x[7 + car.k_joint])), float(x[self.nq + 6 + car.k_joint])

    def _assemble(self, x: FloatArray, velocity_terms: bool = True) -> tuple[FloatArray, FloatArray, FloatArray]:
        """M(q) (nu x nu), h(q, u) (nu) and C_IG at state x, summed over the carriers' blocks.

        Per block (K components, see :class:`_Block`): M~ = L~^T m L~ + M~_rot and
        h~ = L~^T m a_v + JE^T alpha_v + E_car^T (Omega_K x H), then M_loc = D^T M~ D, h_loc = D^T h~.
        With omega = omega_K, n = e_z, s = rho, s_dot = theta_dot e_z x d + Phi_T eta_dot and e = Phi_T eta_dot:
        a_v = omega x (omega x rho) + 2 omega x s_dot + theta_dot^2 e_z x (e_z x d) + 2 theta_dot e_z x e,
        alpha_v = theta_dot omega x e_z, Omega_K = omega + theta_dot e_z, H = JE u~.
        """
        q, u = x[:self.nq], x[self.nq:self.nx]
        C_IG = quat_to_dcm(q[3:7])
        M = np.zeros((self.nu, self.nu))
        h = np.zeros(self.nu)
        for b in self.blocks:
            car = b.carrier
            C_GK, thd = self._carrier_rotation(car, x)
            C_KG = C_GK.T
            D = np.eye(b.ncol)
            D[0:3, 0:3] = C_KG @ C_IG.T
            D[3:6, 3:6] = C_KG
            u_loc = u[b.cols]
            u_t = D @ u_loc
            omega_K = u_t[3:6]
            d = b.P_K
            if b.Phi_T is not None:
                d = d + b.Phi_T @ q[1 + b.cols[b.modal_local]]  # q index of eta = u index + 1
            rho = (C_KG @ car.origin_G) + d
            L = b.L_template.copy()
            L[:, 0, 4], L[:, 0, 5] = rho[:, 2], -rho[:, 1]
            L[:, 1, 3], L[:, 1, 5] = -rho[:, 2], rho[:, 0]
            L[:, 2, 3], L[:, 2, 4] = rho[:, 1], -rho[:, 0]
            if b.has_joint:
                L[:, 0, 6], L[:, 1, 6] = -d[:, 1], d[:, 0]
            L = L.reshape(3 * b.N, b.ncol)
            Lm = b.m3 * L
            M_rot, JE = b.M_rot, b.JE
            if b.turning:
                eta_b = q[1 + b.cols[b.modal_local]]
                # M_rot2 and JE2 are symmetric in (i, j): sum_j eta_j X2[i, j] = eta @ X2 over the first index
                n_e = len(eta_b)
                M2_eta = (eta_b @ b.M_rot2.reshape(n_e, -1)).reshape(b.M_rot1.shape)  # (n_e, ncol, ncol)
                M_rot = M_rot + (eta_b @ (b.M_rot1 + M2_eta).reshape(n_e, -1)).reshape(M_rot.shape)
                JE2_eta = (eta_b @ b.JE2.reshape(n_e, -1)).reshape(b.JE1.shape)
                JE = JE + (eta_b @ (b.JE1 + JE2_eta).reshape(n_e, -1)).reshape(JE.shape)
                dM_deta = b.M_rot1 + 2.0 * M2_eta  # dM_rot/deta_i
            M_t = Lm.T @ L + M_rot
            if len(b.s_idx):
                # T_s = u~^T L_g^T W u~ with W = -[Qs x] E_K - [s x] E_m, Qs = s + theta x s
                eta_b = q[1 + b.cols[b.modal_local]]
                Qs = b.s + _cross(b.Phi_R_s @ eta_b, b.s)
                L_g = L.reshape(b.N, 3, b.ncol)[b.s_idx]
                W_s = b.W_modal.copy()
                Qs_cross = skew(Qs)
                W_s[:, :, 3:6] = -Qs_cross
                if b.has_joint:
                    W_s[:, :, 6] = -Qs_cross[:, :, 2]  # -[Qs x] e_z
                X = np.einsum("kac,kad->cd", L_g, W_s)
                M_t = M_t + X + X.T
            M[b.ix] += D.T @ M_t @ D
            if not velocity_terms:
                continue
            W = skew(omega_K)
            # point masses
            a_v = rho @ (W @ W).T
            s_dot = np.zeros((b.N, 3))
            if b.Phi_T is not None:
                e = b.Phi_T @ u_t[b.modal_local]
                s_dot = s_dot + e
            if b.has_joint:
                s_dot = s_dot + thd * (d @ _EZ_CROSS_T)
                a_v = a_v + thd * thd * (d @ _EZ_CROSS2_T)
                if b.Phi_T is not None:
                    a_v = a_v + 2.0 * thd * (e @ _EZ_CROSS_T)
            a_v = a_v + 2.0 * (s_dot @ W.T)
            h_t = Lm.T @ a_v.reshape(-1)
            if len(b.s_idx):
                # virtual power of the offset material (linear in r): delta v_g . (alpha_v x Qs + Omega x (Omega x
                # Qs) + 2 Omega x (theta_dot x s)) + delta Omega_K . (Qs x a_v,g) + delta theta_dot . (s x a_v,g)
                Omega = omega_K + thd * np.array([0.0, 0.0, 1.0])
                theta_dot = b.Phi_R_s @ u_t[b.modal_local]
                acc = _cross(Omega, _cross(Omega, Qs)) + 2.0 * _cross(Omega, _cross(theta_dot, b.s))
                if b.has_joint:
                    acc = acc + _cross(thd * (_EZ_CROSS_T @ omega_K), Qs)
                h_t += np.einsum("kac,ka->c", L_g, acc)
                a_g = a_v[b.s_idx]
                t_K = _cross(Qs, a_g).sum(axis=0)
                h_t[3:6] += t_K
                if b.has_joint:
                    h_t[6] += t_K[2]
                h_t[b.modal_local] += np.einsum("kan,ka->n", b.Phi_R_s, _cross(b.s, a_g))
            # rotational inertias
            H = JE @ u_t
            if b.has_joint:
                alpha_v = thd * (_EZ_CROSS_T @ omega_K)  # = theta_dot omega x e_z
                h_t += JE.T @ alpha_v
            if b.turning:  # E^T dJ/dt nu on every column, and -dT_rot/deta on the modal ones
                eta_dot_b = u_t[b.modal_local]
                M1u = dM_deta @ u_t  # (n_e, ncol)
                h_t += eta_dot_b @ M1u
                h_t[b.modal_local] -= 0.5 * (M1u @ u_t)
            gyro = W @ H + (_EZ_CROSS @ H) * thd  # Omega_K x H
            h_t[3:6] += gyro
            if b.has_joint:
                h_t[6] += gyro[2]
            h[b.cols] += D.T @ h_t
        return M, h, C_IG

    def mass_matrix(self, x: ArrayLike, translation_frame: Literal["I", "G"] = "I") -> FloatArray:
        """The system mass matrix M(q) for u = [v_I, omega_G, theta_dot, eta_dot, Omega] (kg, kg m, kg m^2).

        translation_frame="G" gives it for the translational velocity in G components, v_G = C_GI v_I, as
        DCAP and the seed assemble it: M_G = D^T M D with D = diag(C_IG, I); M_G does not depend on q_IG.
        """
        x = np.asarray(x, dtype=float)
        M, _, C_IG = self._assemble(x, velocity_terms=False)
        if translation_frame == "G":
            D = np.eye(self.nu)
            D[0:3, 0:3] = C_IG
            M = D.T @ M @ D
        elif translation_frame != "I":
            raise ValueError("translation_frame must be 'I' or 'G'")
        return 0.5 * (M + M.T)

    def velocity_terms(self, x: ArrayLike) -> FloatArray:
        """h(q, u): centrifugal, Coriolis and gyroscopic generalized inertia forces (N, N m)."""
        return self._assemble(np.asarray(x, dtype=float))[1]

    # ------------------------------------------------------------------------------------------------------
    # applied loads
    # ------------------------------------------------------------------------------------------------------
    def _external(self, t: float, x: FloatArray, C_IG: FloatArray, t_switch: float | None) -> FloatArray:
        """Generalized external forces on the central body (Q_v = F_I, Q_omega = p_G x F_G + tau_G)."""
        Q = np.zeros(self.nu)
        ts = t if t_switch is None else t_switch
        for load in self.spacecraft.loads:
            if isinstance(load, StepLoad):
                if not (load.t_on <= ts < load.t_off):
                    continue
                F_I = np.asarray(load.force_I) + C_IG @ np.asarray(load.force_G)
                tau_G = np.asarray(load.torque_G)
            else:
                F, tau = load.function(t, x)
                F_I = np.asarray(F, dtype=float)
                tau_G = np.asarray(tau, dtype=float)
            p_G = self._central_com if load.point_G is None else np.asarray(load.point_G)
            Q[0:3] += F_I
            Q[3:6] += _cross(p_G, C_IG.T @ F_I) + tau_G
        return Q

    def _internal(self, t: float, x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """Internal generalized forces (internal rows): elastic, spring, damping, motor; and the motor torques."""
        q_int = x[7:self.nq]
        u_int = x[self.nq + 6:self.nx]
        elastic = np.zeros(self.n_int)
        spring = np.zeros(self.n_int)
        mk, sk = self.modal_k_arr, self.spring_k_arr
        elastic[mk] = -self.K_int[mk] * q_int[mk]
        spring[sk] = -self.K_int[sk] * (q_int[sk] - self.rest_int[sk])
        damping = -self.D_int * u_int
        motor = np.zeros(self.n_int)
        for kw, torque in self.wheel_torques:
            motor[kw] = torque(t, x) if callable(torque) else torque
        return elastic, spring, damping, motor, u_int

    # ------------------------------------------------------------------------------------------------------
    # equations of motion
    # ------------------------------------------------------------------------------------------------------
    def _derivatives(self, t: float, x: FloatArray, t_switch: float | None = None) -> tuple[FloatArray, FloatArray]:
        """dx/dt (nx) and the powers [external, elastic, spring, damping, motor] (W)."""
        M, h, C_IG = self._assemble(x)
        Q_ext = self._external(t, x, C_IG, t_switch)
        elastic, spring, damping, motor, u_int = self._internal(t, x)
        Q = Q_ext.copy()
        Q[6:] += elastic + spring + damping + motor
        u = x[self.nq:self.nx]
        u_dot = np.linalg.solve(M, Q - h)
        dx = np.empty(self.nx)
        dx[0:3] = u[0:3]
        dx[3:7] = _quat_rate(x[3:7], u[3:6])
        dx[7:self.nq] = u_int
        dx[self.nq:] = u_dot
        powers = np.array([Q_ext @ u, elastic @ u_int, spring @ u_int, damping @ u_int, motor @ u_int])
        return dx, powers

    def state_derivative(self, t: float, x: ArrayLike) -> FloatArray:
        """dx/dt of the state vector x = [q, u] at time t (s)."""
        return self._derivatives(t, np.asarray(x, dtype=float))[0]

    def accelerations(self, t: float, x: ArrayLike) -> FloatArray:
        """du/dt = M^-1 (Q - h) at time t: [dv_I/dt (I), domega_G/dt (G), theta_ddot, eta_ddot, Omega_dot]."""
        return self.state_derivative(t, x)[self.nq:]

    def breakpoints(self) -> list[float]:
        """Times (s) where the loads jump."""
        times: list[float] = []
        for load in self.spacecraft.loads:
            if isinstance(load, StepLoad):
                times += [load.t_on, load.t_off]
            else:
                times += list(load.breakpoints)
        return sorted(t for t in set(times) if math.isfinite(t))

    def simulate(self, x0: ArrayLike, t_end: float, t_eval: ArrayLike | None = None, *, t_start: float = 0.0,
                 rtol: float = 1e-12, atol: float = 1e-12, method: str = "DOP853", max_step: float = math.inf,
                 breakpoints: Sequence[float] = ()) -> Result:
        """Integrate from t_start to t_end (s) with scipy's solve_ivp (DOP853 by default).

        The work of every kind of load is integrated with the state, so the power balance is checked
        against integrals of the same accuracy as the motion. The run is cut at the loads' breakpoints
        (and those given), and step loads are switched by segment, so no step straddles a jump.
        The first output row is always t_start; then t_eval's points in (t_start, t_end] (the segment ends
        when t_eval is None), at which solve_ivp interpolates its dense output.
        """
        x0 = np.asarray(x0, dtype=float)
        if x0.shape != (self.nx,):
            raise ValueError(f"x0 must have {self.nx} elements")
        cuts = sorted({t for t in [*self.breakpoints(), *breakpoints] if t_start < t < t_end})
        edges = [t_start, *cuts, t_end]
        t_eval_all = None if t_eval is None else np.asarray(t_eval, dtype=float)
        y = np.concatenate([x0, np.zeros(5)])
        ts: list[FloatArray] = [np.array([t_start])]
        ys: list[FloatArray] = [y[None, :]]
        n_rhs = 0
        for a, b in itertools.pairwise(edges):
            t_mid = 0.5 * (a + b)

            def rhs(t: float, y: FloatArray, t_mid: float = t_mid) -> FloatArray:
                dx, powers = self._derivatives(t, y[:self.nx], t_switch=t_mid)
                return np.concatenate([dx, powers])

            te = np.array([b]) if t_eval_all is None else np.append(t_eval_all[(t_eval_all > a) & (t_eval_all < b)], b)
            sol = solve_ivp(rhs, (a, b), y, method=method, t_eval=te, rtol=rtol, atol=atol, max_step=max_step)
            if sol.status != 0:
                raise RuntimeError(f"integration failed in [{a}, {b}] s: {sol.message}")
            n_rhs += sol.nfev
            y = sol.y[:, -1].copy()
            keep = np.ones(sol.t.size, dtype=bool)
            if t_eval_all is not None:  # a breakpoint that was not asked for is not output
                keep = np.isin(sol.t, t_eval_all) | (sol.t == t_end)
            ts.append(sol.t[keep])
            ys.append(sol.y.T[keep])
        t = np.concatenate(ts)
        Y = np.concatenate(ys)
        return Result(t=t, x=Y[:, :self.nx], work=Y[:, self.nx:], n_rhs=n_rhs)

    # ------------------------------------------------------------------------------------------------------
    # linear analysis
    # ------------------------------------------------------------------------------------------------------
    def stiffness_matrix(self) -> FloatArray:
        """K of the linearisation about rest, on the velocity coordinates (rigid-body rows are zero)."""
        K = np.zeros((self.nu, self.nu))
        K[6:, 6:] = np.diag(self.K_int)
        return K

    def damping_matrix(self) -> FloatArray:
        """D of the linearisation about rest (modal and joint damping)."""
        D = np.zeros((self.nu, self.nu))
        D[6:, 6:] = np.diag(self.D_int)
        return D

    def eigenfrequencies(self, x: ArrayLike, lock_joints: bool = False) -> FloatArray:
        """Undamped coupled eigenfrequencies (Hz, ascending) linearised about the configuration of x at rest.

        At rest h = 0 and its linearisation vanishes (it is quadratic in u), and a small rotation delta phi
        of G has d(delta phi)/dt = delta omega_G, so the linear equations are M(q) x'' + K x = 0 on the
        velocity coordinates. The velocities of x are ignored. A free system has 6 rigid-body zeros, one
        more per free joint and per wheel. lock_joints=True removes the joint DOF (joints held).
        """
        x = np.asarray(x, dtype=float)
        M = self.mass_matrix(x)
        K = self.stiffness_matrix()
        keep = np.ones(self.nu, dtype=bool)
        if lock_joints:
            keep[6:6 + len(self.joint_names)] = False
        lam = eigh(K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], eigvals_only=True)
        scale = max(1.0, float(np.max(np.abs(lam))))
        lam = np.where(np.abs(lam) < 1e-11 * scale, 0.0, lam)
        return np.sqrt(np.clip(lam, 0.0, None)) / (2.0 * np.pi)

    # ------------------------------------------------------------------------------------------------------
    # energies, momentum, power
    # ------------------------------------------------------------------------------------------------------
    def energies(self, x: ArrayLike) -> dict[str, float]:
        """Kinetic energy and its parts, elastic and joint-spring potential energy, total energy (J).

        T = u^T M u / 2 = T_rigid + T_coupling + T_elastic with T_rigid = u_r^T M_rr u_r / 2 for all
        velocities but the modal rates, T_elastic = eta_dot^T M_ee eta_dot / 2, T_coupling = u_r^T M_re eta_dot.
        """
        x = np.asarray(x, dtype=float)
        M = self.mass_matrix(x)
        u = x[self.nq:self.nx]
        e = np.zeros(self.nu, dtype=bool)
        e[6 + self.modal_k_arr] = True
        r = ~e
        q_int = x[7:self.nq]
        mk, sk = self.modal_k_arr, self.spring_k_arr
        T = 0.5 * u @ M @ u
        V_el = 0.5 * float(np.sum(self.K_int[mk] * q_int[mk] ** 2))
        V_sp = 0.5 * float(np.sum(self.K_int[sk] * (q_int[sk] - self.rest_int[sk]) ** 2))
        return {
            "kinetic": float(T),
            "kinetic_rigid": float(0.5 * u[r] @ M[np.ix_(r, r)] @ u[r]),
            "kinetic_coupling": float(u[r] @ M[np.ix_(r, e)] @ u[e]),
            "kinetic_elastic": float(0.5 * u[e] @ M[np.ix_(e, e)] @ u[e]),
            "elastic": V_el,
            "spring": V_sp,
            "total": float(T) + V_el + V_sp,
        }

    def powers(self, t: float, x: ArrayLike) -> dict[str, float]:
        """Power (W) of the external loads, modal elastic forces, joint springs, damping and wheel motors."""
        _, p = self._derivatives(t, np.asarray(x, dtype=float))
        return dict(zip(("external", "elastic", "spring", "damping", "motor"), p.tolist(), strict=True))

    def momentum(self, x: ArrayLike) -> dict[str, FloatArray]:
        """Linear momentum P_I (N s), angular momentum H_G about the G origin (G comps) and L_I about I's origin.

        P_I = dT/dv_I and H_G = dT/domega_G are the first rows of M u; L_I = r_I x P_I + C_IG H_G.
        """
        x = np.asarray(x, dtype=float)
        M, _, C_IG = self._assemble(x, velocity_terms=False)
        p = M @ x[self.nq:self.nx]
        P_I, H_G = p[0:3], p[3:6]
        return {"P_I": P_I, "H_G": H_G, "L_I": np.cross(x[0:3], P_I) + C_IG @ H_G}

    def mass_properties(self, x: ArrayLike) -> dict[str, float | FloatArray]:
        """Total mass (kg), centre of mass in G (m) and inertia about it in G axes (kg m^2) at state x.

        Read from M_G: M_vv = m I, M_v_omega = -m [c x], M_omega_omega = inertia about the G origin.
        """
        M = self.mass_matrix(x, translation_frame="G")
        m = M[0, 0]
        S = -M[0:3, 3:6] / m
        c = np.array([S[2, 1], S[0, 2], S[1, 0]])
        inertia = M[3:6, 3:6] - m * (np.dot(c, c) * _EYE3 - np.outer(c, c))
        return {"mass": float(m), "com_G": c, "inertia_G": inertia}

    def power_balance(self, result: Result) -> dict[str, FloatArray]:
        """Energies, works and the balance residuals along a run (J).

        kinetic_residual = T(t) - T(0) - (work of all loads, elastic and damping included, as the seed's
        Fig. 12 counts them); energy_residual = E(t) - E(0) - (work of external, damping and motor loads),
        E = T + V_elastic + V_spring. Both vanish for exact equations of motion integrated exactly.
        """
        rows = [self.energies(x) for x in result.x]
        out = {k: np.array([r[k] for r in rows]) for k in rows[0]}
        W = {name: result.work[:, i] for i, name in enumerate(result.work_names)}
        for name, w in W.items():
            out[f"work_{name}"] = w
        out["kinetic_residual"] = out["kinetic"] - out["kinetic"][0] - sum(W.values())
        out["energy_residual"] = (out["total"] - out["total"][0]
                                  - (W["external"] + W["damping"] + W["motor"]))
        return out
