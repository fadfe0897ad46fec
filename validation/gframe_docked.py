"""Independent G-frame reference of two spacecraft joined by a 6-axis linear spring-damper docking link.

Extends :mod:`validation.gframe` (one spacecraft, minimum coordinates in its G-frame) to a docked stack:
a *target* (index 0) and a *chaser* (index 1), each a :class:`~validation.gframe.Spacecraft` (rigid central
body with its rigid or modal appendages, free space, no gravity), joined between a port frame P0 fixed in the
target's central body and a port frame P1 fixed in the chaser's. Like gframe.py it never imports exudyn.

Coordinates: stacked, not relative
----------------------------------
    x = [x_0, x_1],   x_k = [q_k, u_k] the state of :class:`~validation.gframe.GFrameModel` k
    (r_I, q_IG, joint angles, modal coordinates eta, wheel angles; v_I, omega_G, their rates).

Each spacecraft keeps its own 6 rigid-body and internal coordinates. The stacked form was chosen over a
relative one (the chaser's pose relative to the target) because it reuses each spacecraft's G-frame model
unchanged (so the two-body reference is exactly as tested as the one-body one), the mass matrix stays block
diagonal M = diag(M_0(q_0), M_1(q_1)), and the link enters only as generalized forces; a relative
formulation would couple the two mass matrices through the kinematics of the relative pose and gains nothing
for a spring link (it would for a rigid joint, which is left out here).

The link (the physics of exudyn's ObjectConnectorRigidBodySpringDamper, useIntrinsicFormulation=False)
-------------------------------------------------------------------------------------------------------
Port k sits at p_Gk in G_k with axes C_GkPk. In I: p_k = r_k + C_IGk p_Gk, C_IPk = C_IGk C_GkPk, its velocity
v_k = v_Ik + C_IGk (omega_Gk x p_Gk) and angular velocity omega_k = C_IGk omega_Gk. The link measures, in the
target port frame P0 (exudyn's marker 0; its source, CObjectConnectorRigidBodySpringDamper.cpp, which the
item's documentation describes only in words):

    dp     = C_P0I (p_1 - p_0)                     relative position (m)
    theta  = RotXYZ(C_P0I C_IP1)                   Tait-Bryan x-y-z angles of P1 relative to P0 (rad), the full
                                                   non-linear angles, not a small-rotation vector: C = Rx Ry Rz
    dv     = C_P0I (v_1 - v_0)                     NOT d(dp)/dt (P0's own rotation is left out, as exudyn does)
    domega = C_P0I (omega_1 - omega_0)             relative angular velocity (rad/s)
    [f; m] = K [dp - offset_t; theta - offset_r] + D [dv; domega]     (N, N m, in P0)

and applies -C_IP0 f at the chaser's port point and the torque -C_IP0 m to the chaser's central body, +C_IP0 f at
the target's port point and +C_IP0 m to the target. K, D (6x6, SI) are used as given (they need not be
symmetric). The two forces act at different points when the ports are apart, so the pair has a moment
(p_1 - p_0) x F_1 about any point: the angular momentum of the stack is not conserved exactly by this link (it
is to second order in the separation); :meth:`DockedStack.simulate` integrates that moment so the balance
L(t) - L(0) = int (p_1 - p_0) x F_1 dt can be checked exactly, and linear momentum is conserved exactly.

(These definitions were read from the item's C++ source in exudyn's public repository; that they are
1.13.6's is shown by tests/test_gframe_docked.py, where a stack on that connector agrees with this reference
to 3e-9 in frequency and 1e-6 of range in a transient.) ``DockingLink(translation="springs")`` replaces the
translational part by the frame-indifferent springs of ggncs_mb's docking link (ggncs_mb/links/docking.py:
for each P0 axis two point springs from target anchors at +-arm_m along it to the chaser's port point):
central forces, so the stack's angular momentum is conserved exactly; linearised, both are the same.

Linearisation (coupled eigenfrequencies)
---------------------------------------
About the docked rest state (ports coincident and aligned, offset zero, every velocity zero, modal coordinates
zero: the link force is zero there, so there is no geometric stiffness), with the small rotation dphi_Gk of G_k
(d dphi/dt = omega_Gk, as gframe.eigenfrequencies) and B_k = [[I, -C_IGk [p_Gk x]], [0, C_IGk]] taking
[dr_Ik; dphi_Gk] to the port's [dp_I; dphi_I], theta -> C_P0I (dphi_1I - dphi_0I) (RotXYZ of I + [theta x]) and

    e = T (B_1 dq_1 - B_0 dq_0),  T = diag(C_P0I, C_P0I),   K_link = G^T T^T K T G,  G = [-B_0 | B_1]

on the rigid-body rows of the stacked velocity coordinates (D_link likewise). The frequencies are those of
M x'' + (K_modal + K_link) x = 0 (undamped; a non-symmetric K is solved as a general eigenproblem).

Left out: the link on an appendage (ports are on the central bodies), contact before capture, latching to a
rigid joint, a non-zero offset in the linearisation (the transient keeps it), gravity and every external load
but the spacecraft's own (StepLoad / FunctionLoad of each spacecraft act as in gframe.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp
from scipy.linalg import eig, eigh

from .gframe import GFrameModel, Spacecraft, quat_to_dcm, skew

FloatArray = NDArray[np.float64]

__all__ = ["DockedResult", "DockedStack", "DockingLink", "Port", "dcm_to_quat", "rot_xyz_angles"]


def rot_xyz_angles(C: ArrayLike) -> FloatArray:
    """Tait-Bryan angles [a, b, c] (rad) with C = Rx(a) Ry(b) Rz(c), each wrapped to (-pi, pi] as exudyn's
    RotationMatrix2RotXYZ is used by its rigid-body spring-damper."""
    C = np.asarray(C, dtype=float)
    a = math.atan2(-C[1, 2], C[2, 2])
    b = math.atan2(C[0, 2], math.hypot(C[0, 0], C[0, 1]))
    c = math.atan2(-C[0, 1], C[0, 0])
    return np.array([a, b, c])


def dcm_to_quat(C_IG: ArrayLike) -> FloatArray:
    """The scalar-first quaternion q_IG of a rotation matrix C_IG (Shepperd's method)."""
    C = np.asarray(C_IG, dtype=float)
    tr = np.trace(C)
    cands = np.array([tr, C[0, 0], C[1, 1], C[2, 2]])
    k = int(np.argmax(cands))
    if k == 0:
        q0 = 0.5 * math.sqrt(1.0 + tr)
        q = [q0, (C[2, 1] - C[1, 2]) / (4 * q0), (C[0, 2] - C[2, 0]) / (4 * q0), (C[1, 0] - C[0, 1]) / (4 * q0)]
    else:
        i, j, m = [(0, 1, 2), (1, 2, 0), (2, 0, 1)][k - 1]
        s = 2.0 * math.sqrt(1.0 + C[i, i] - C[j, j] - C[m, m])
        q = np.zeros(4)
        q[0] = (C[m, j] - C[j, m]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (C[j, i] + C[i, j]) / s
        q[1 + m] = (C[m, i] + C[i, m]) / s
    q = np.asarray(q, dtype=float)
    return q if q[0] >= 0 else -q


@dataclass(frozen=True)
class Port:
    """A port frame P fixed in a central body: origin position_G (m, in G), axes C_GP (P components to G)."""

    position_G: ArrayLike = (0.0, 0.0, 0.0)
    C_GP: ArrayLike = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))

    def __post_init__(self) -> None:
        p = np.array(self.position_G, dtype=float).reshape(-1)
        C = np.array(self.C_GP, dtype=float)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ValueError(f"Port.position_G must be a finite 3-vector, got {self.position_G!r}")
        if C.shape != (3, 3) or not np.allclose(C @ C.T, np.eye(3), atol=1e-10) or np.linalg.det(C) < 0:
            raise ValueError("Port.C_GP must be a proper rotation matrix")
        object.__setattr__(self, "position_G", p)
        object.__setattr__(self, "C_GP", C)


@dataclass(frozen=True)
class DockingLink:
    """The 6-axis linear spring-damper in the target port frame P0.

    stiffness (6x6: N/m on dp, N m/rad on theta and their couplings), damping (6x6: N s/m, N m s/rad),
    offset (6: m and rad) the rest values of [dp, theta]; see the module docstring for the definitions.

    translation="connector": the whole 6x6 acts as exudyn's RigidBodySpringDamper (module docstring).
    translation="springs": the translational part is the frame-indifferent one of ggncs_mb's docking link
    (ggncs_mb/links/docking.py): for each P0 axis e_i two point-to-point springs (stiffness k_i/2, damping
    c_i/2, rest length arm_m) from anchors fixed in the target at p_0 +- arm_m C_IP0 e_i to the chaser's
    port point, force along the line (k (l - L) + c dl/dt); central forces, so the stack's angular momentum
    is conserved exactly. The translational blocks must then be diagonal and uncoupled from the rotational
    ones, which act as in the connector (torques only). Linearised about the mated pose both are the same.
    """

    stiffness: ArrayLike
    damping: ArrayLike = tuple(tuple(0.0 for _ in range(6)) for _ in range(6))
    offset: ArrayLike = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    translation: str = "connector"
    arm_m: float = 1000.0

    def __post_init__(self) -> None:
        for name in ("stiffness", "damping"):
            arr = np.array(getattr(self, name), dtype=float)
            if arr.shape == (6,):
                arr = np.diag(arr)
            if arr.shape != (6, 6) or not np.all(np.isfinite(arr)):
                raise ValueError(f"DockingLink.{name} must be a finite 6x6 matrix (or its diagonal)")
            object.__setattr__(self, name, arr)
        off = np.array(self.offset, dtype=float).reshape(-1)
        if off.shape != (6,):
            raise ValueError("DockingLink.offset must have 6 elements")
        object.__setattr__(self, "offset", off)
        if self.translation not in ("connector", "springs"):
            raise ValueError(f"DockingLink.translation must be 'connector' or 'springs', got {self.translation!r}")
        if self.translation == "springs":
            for name in ("stiffness", "damping"):
                arr = getattr(self, name)
                off_diag = arr[0:3, 0:3] - np.diag(np.diag(arr[0:3, 0:3]))
                if np.any(off_diag) or np.any(arr[0:3, 3:6]) or np.any(arr[3:6, 0:3]):
                    raise ValueError(f"DockingLink.{name}: translation='springs' needs diagonal, uncoupled "
                                     "translational blocks")
            if np.any(off[0:3]) or not self.arm_m > 0:
                raise ValueError("DockingLink: translation='springs' needs a zero translational offset, arm_m > 0")


@dataclass
class DockedResult:
    """t (s), x (n_t, nx) stacked states, link_moment_impulse (n_t, 3): the time integral of the link's total
    moment about I's origin, (p_1 - p_0) x F_1 for the connector, zero for the springs (N m s, I)."""

    t: FloatArray
    x: FloatArray
    link_moment_impulse: FloatArray
    n_rhs: int = 0


class DockedStack:
    """Two G-frame models (target 0, chaser 1) joined by a :class:`DockingLink` between their ports."""

    def __init__(self, target: Spacecraft, chaser: Spacecraft, target_port: Port, chaser_port: Port,
                 link: DockingLink) -> None:
        self.models = (GFrameModel(target), GFrameModel(chaser))
        self.ports = (target_port, chaser_port)
        self.link = link
        self.nx0 = self.models[0].nx
        self.nx = self.nx0 + self.models[1].nx
        self.nu = self.models[0].nu + self.models[1].nu

    # ----------------------------------------------------------------------------------------------------
    def split(self, x: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """The target's and the chaser's state vectors."""
        x = np.asarray(x, dtype=float)
        return x[:self.nx0], x[self.nx0:self.nx]

    def docked_state(self, r_I: ArrayLike = (0, 0, 0), q_IG: ArrayLike = (1, 0, 0, 0),
                     relative_velocity_P0: ArrayLike = (0, 0, 0), relative_rate_P0: ArrayLike = (0, 0, 0),
                     target: dict | None = None, chaser: dict | None = None) -> FloatArray:
        """A stacked state with the ports coincident and aligned (the docked rest pose), the target at r_I, q_IG.

        The chaser's port moves relative to the target's port at relative_velocity_P0 (m/s) and turns at
        relative_rate_P0 (rad/s), both in P0 components; ``target`` and ``chaser`` are further keyword
        arguments of each model's ``initial_state`` (v_I, omega_G, eta, eta_dot, ...; the chaser's v_I and
        omega_G are set here from the target's and the relative ones).
        """
        target, chaser = dict(target or {}), dict(chaser or {})
        m0, m1 = self.models
        x0 = m0.initial_state(r_I=r_I, q_IG=q_IG, **target)
        C_IG0 = quat_to_dcm(x0[3:7])
        P0, P1 = self.ports
        C_IP0 = C_IG0 @ P0.C_GP
        C_IG1 = C_IP0 @ P1.C_GP.T
        p_port = np.asarray(x0[0:3]) + C_IG0 @ P0.position_G
        r1 = p_port - C_IG1 @ P1.position_G
        s0 = m0.unpack(x0)
        omega0_I = C_IG0 @ s0.omega_G
        omega1_I = omega0_I + C_IP0 @ np.asarray(relative_rate_P0, dtype=float)
        v_port0 = s0.v_I + C_IG0 @ np.cross(s0.omega_G, P0.position_G)
        v_port1 = v_port0 + C_IP0 @ np.asarray(relative_velocity_P0, dtype=float)
        omega1_G = C_IG1.T @ omega1_I
        v1 = v_port1 - C_IG1 @ np.cross(omega1_G, P1.position_G)
        chaser.update(v_I=v1, omega_G=omega1_G)
        x1 = m1.initial_state(r_I=r1, q_IG=dcm_to_quat(C_IG1), **chaser)
        return np.concatenate([x0, x1])

    def port_states(self, x: ArrayLike) -> list[tuple[FloatArray, FloatArray, FloatArray, FloatArray]]:
        """Per port: position p_I (m), C_IP, velocity v_I (m/s) and angular velocity omega_I (rad/s), I comps."""
        out = []
        for model, port, xk in zip(self.models, self.ports, self.split(x), strict=True):
            C_IG = quat_to_dcm(xk[3:7])
            u = xk[model.nq:model.nx]
            p_G = port.position_G
            out.append((xk[0:3] + C_IG @ p_G, C_IG @ port.C_GP, u[0:3] + C_IG @ np.cross(u[3:6], p_G),
                        C_IG @ u[3:6]))
        return out

    def relative(self, x: ArrayLike) -> dict[str, FloatArray]:
        """The link's measures in P0: dp (m), theta (rad, x-y-z angles), dv (m/s), domega (rad/s)."""
        (p0, C0, v0, w0), (p1, C1, v1, w1) = self.port_states(x)
        C_P0I = C0.T
        return {"dp": C_P0I @ (p1 - p0), "theta": rot_xyz_angles(C_P0I @ C1), "dv": C_P0I @ (v1 - v0),
                "domega": C_P0I @ (w1 - w0)}

    def link_wrench_P0(self, x: ArrayLike) -> FloatArray:
        """[f; m] (N, N m, in P0) of the link: the chaser gets -C_IP0 f at its port and -C_IP0 m."""
        rel = self.relative(x)
        u = np.concatenate([rel["dp"], rel["theta"]]) - self.link.offset
        return self.link.stiffness @ u + self.link.damping @ np.concatenate([rel["dv"], rel["domega"]])

    def _link_loads(self, x: FloatArray) -> list[tuple[int, FloatArray, FloatArray, FloatArray]]:
        """The link's loads: (spacecraft k, point in G_k (m), force F_I (N), torque tau_I (N m)) each."""
        ports = self.port_states(x)
        (p0, C_IP0, v0, _), (p1, _, v1, _) = ports
        w = self.link_wrench_P0(x)
        P0, P1 = self.ports
        tau1 = -C_IP0 @ w[3:6]
        if self.link.translation == "connector":
            F1 = -C_IP0 @ w[0:3]
            return [(1, P1.position_G, F1, tau1), (0, P0.position_G, -F1, -tau1)]
        loads = [(1, P1.position_G, np.zeros(3), tau1), (0, P0.position_G, np.zeros(3), -tau1)]
        x0 = self.split(x)[0]
        m0 = self.models[0]
        C_IG0 = quat_to_dcm(x0[3:7])
        u0 = x0[m0.nq:m0.nx]
        L = self.link.arm_m
        for i in range(3):
            k, c = 0.5 * self.link.stiffness[i, i], 0.5 * self.link.damping[i, i]
            if k == 0.0 and c == 0.0:
                continue
            for sign in (1.0, -1.0):
                anchor_G = P0.position_G + sign * L * P0.C_GP[:, i]
                a_I = x0[0:3] + C_IG0 @ anchor_G
                va_I = u0[0:3] + C_IG0 @ np.cross(u0[3:6], anchor_G)
                s_I = p1 - a_I
                length = float(np.linalg.norm(s_I))
                n_I = s_I / length
                rate = float(n_I @ (v1 - va_I))
                F1 = -(k * (length - L) + c * rate) * n_I
                loads += [(1, P1.position_G, F1, np.zeros(3)), (0, anchor_G, -F1, np.zeros(3))]
        del p0, v0
        return loads

    def _link_generalized(self, x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The link's generalized forces on the target's and the chaser's velocity rows, and its total moment
        about I's origin (N m; zero for central forces and opposite torques)."""
        Qs = [np.zeros(m.nu) for m in self.models]
        moment = np.zeros(3)
        xs = self.split(x)
        C_IG = [quat_to_dcm(xk[3:7]) for xk in xs]
        for k, point_G, F, tau in self._link_loads(x):
            C_GI = C_IG[k].T
            Qs[k][0:3] += F
            Qs[k][3:6] += np.cross(point_G, C_GI @ F) + C_GI @ tau
            moment += np.cross(xs[k][0:3] + C_IG[k] @ point_G, F) + tau
        return Qs[0], Qs[1], moment

    # ----------------------------------------------------------------------------------------------------
    def state_derivative(self, t: float, x: ArrayLike) -> FloatArray:
        """dx/dt of the stacked state at time t (s)."""
        return self._derivative(t, np.asarray(x, dtype=float))[0]

    def _derivative(self, t: float, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        Q_link = self._link_generalized(x)
        dxs = []
        for model, xk, Ql in zip(self.models, self.split(x), Q_link[:2], strict=True):
            M, h, C_IG = model._assemble(xk)
            Q = model._external(t, xk, C_IG, None)
            elastic, spring, damping, motor, u_int = model._internal(t, xk)
            Q[6:] += elastic + spring + damping + motor
            Q += Ql
            u = xk[model.nq:model.nx]
            dx = np.empty(model.nx)
            dx[0:3] = u[0:3]
            q0, q1, q2, q3 = xk[3:7]
            w1, w2, w3 = u[3:6]
            dx[3:7] = 0.5 * np.array([-q1 * w1 - q2 * w2 - q3 * w3, q0 * w1 + q2 * w3 - q3 * w2,
                                      q0 * w2 + q3 * w1 - q1 * w3, q0 * w3 + q1 * w2 - q2 * w1])
            dx[7:model.nq] = u_int
            dx[model.nq:] = np.linalg.solve(M, Q - h)
            dxs.append(dx)
        return np.concatenate(dxs), Q_link[2]

    def simulate(self, x0: ArrayLike, t_end: float, t_eval: ArrayLike | None = None, *, rtol: float = 1e-12,
                 atol: float = 1e-12, method: str = "DOP853") -> DockedResult:
        """Integrate from 0 to t_end (s) with solve_ivp; the link's moment (p_1 - p_0) x F_1 is integrated too.

        The spacecraft's own step loads are not cut at their switching times here (use loads that are
        smooth, or none, for a docked transient)."""
        x0 = np.asarray(x0, dtype=float)
        if x0.shape != (self.nx,):
            raise ValueError(f"x0 must have {self.nx} elements")

        def rhs(t: float, y: FloatArray) -> FloatArray:
            dx, moment = self._derivative(t, y[:self.nx])
            return np.concatenate([dx, moment])

        te = None if t_eval is None else np.asarray(t_eval, dtype=float)
        sol = solve_ivp(rhs, (0.0, t_end), np.concatenate([x0, np.zeros(3)]), method=method, t_eval=te,
                        rtol=rtol, atol=atol)
        if sol.status != 0:
            raise RuntimeError(f"integration failed: {sol.message}")
        return DockedResult(t=sol.t, x=sol.y[:self.nx].T, link_moment_impulse=sol.y[self.nx:].T, n_rhs=sol.nfev)

    # ----------------------------------------------------------------------------------------------------
    def mass_matrix(self, x: ArrayLike) -> FloatArray:
        """diag(M_0(q_0), M_1(q_1)) on u = [u_0, u_1] (v_I, omega_G, internal rates of each)."""
        x0, x1 = self.split(x)
        M = np.zeros((self.nu, self.nu))
        n0 = self.models[0].nu
        M[:n0, :n0] = self.models[0].mass_matrix(x0)
        M[n0:, n0:] = self.models[1].mass_matrix(x1)
        return M

    def _link_map(self, x: ArrayLike) -> FloatArray:
        """T G (6 x nu): the link's [dp; theta] (P0) per stacked velocity coordinate, about the pose of x."""
        n0 = self.models[0].nu
        Gm = np.zeros((6, self.nu))
        ports = self.port_states(x)
        for k, (model, port, xk) in enumerate(zip(self.models, self.ports, self.split(x), strict=True)):
            C_IG = quat_to_dcm(xk[3:7])
            B = np.zeros((6, 6))
            B[0:3, 0:3] = np.eye(3)
            B[0:3, 3:6] = -C_IG @ skew(port.position_G)
            B[3:6, 3:6] = C_IG
            cols = slice(0, 6) if k == 0 else slice(n0, n0 + 6)
            Gm[:, cols] = (-1.0 if k == 0 else 1.0) * B
            del model
        C_P0I = ports[0][1].T
        T = np.zeros((6, 6))
        T[0:3, 0:3] = C_P0I
        T[3:6, 3:6] = C_P0I
        return T @ Gm

    def stiffness_matrix(self, x: ArrayLike) -> FloatArray:
        """Linearised stiffness about the docked rest pose of x: modal/joint K of each plus the link's."""
        n0 = self.models[0].nu
        K = np.zeros((self.nu, self.nu))
        K[:n0, :n0] = self.models[0].stiffness_matrix()
        K[n0:, n0:] = self.models[1].stiffness_matrix()
        TG = self._link_map(x)
        return K + TG.T @ self.link.stiffness @ TG

    def damping_matrix(self, x: ArrayLike) -> FloatArray:
        """Linearised damping about the docked rest pose of x (modal, joint and link damping)."""
        n0 = self.models[0].nu
        D = np.zeros((self.nu, self.nu))
        D[:n0, :n0] = self.models[0].damping_matrix()
        D[n0:, n0:] = self.models[1].damping_matrix()
        TG = self._link_map(x)
        return D + TG.T @ self.link.damping @ TG

    def eigenfrequencies(self, x: ArrayLike) -> FloatArray:
        """Undamped coupled eigenfrequencies (Hz, ascending) of the stack about the docked rest pose of x.

        The pose of x must have the ports coincident and aligned (:meth:`docked_state`); its velocities are
        ignored. A free stack has 6 rigid-body zeros (more with free joints or wheels)."""
        rel = self.relative(x)
        if np.max(np.abs(np.concatenate([rel["dp"], rel["theta"]]))) > 1e-9 or np.any(self.link.offset):
            raise ValueError("eigenfrequencies linearise about the docked rest pose: ports coincident and aligned, "
                             "offset zero")
        M, K = self.mass_matrix(x), self.stiffness_matrix(x)
        if np.allclose(K, K.T, rtol=0, atol=1e-12 * np.max(np.abs(K))):
            lam = eigh(0.5 * (K + K.T), M, eigvals_only=True)
        else:
            lam = np.sort(eig(K, M, right=False).real)
        scale = max(1.0, float(np.max(np.abs(lam))))
        lam = np.where(np.abs(lam) < 1e-11 * scale, 0.0, lam)
        return np.sqrt(np.clip(lam, 0.0, None)) / (2.0 * np.pi)

    def momentum(self, x: ArrayLike) -> dict[str, FloatArray]:
        """Total linear momentum P_I (N s) and angular momentum L_I about I's origin (N m s) of the stack."""
        parts = [m.momentum(xk) for m, xk in zip(self.models, self.split(x), strict=True)]
        return {"P_I": parts[0]["P_I"] + parts[1]["P_I"], "L_I": parts[0]["L_I"] + parts[1]["L_I"]}
