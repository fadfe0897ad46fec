"""Tests of the independent G-frame reference dynamics, each against a reference gframe.py did not compute.

References: Euler's analytic torque-free solution of an axisymmetric body and the constant-torque spin-up
(textbook closed forms); conservation of linear and angular momentum and of energy (laws, computed here from
mass-point kinematics written in this file); two-body linear analyses and a Newton-Euler two-body model
written by hand in this file; the kinetic energy of the mass points, differentiated by complex step in this
file, for the mass matrix; Lagrange's equations by finite differences for the velocity terms; the mode set's
own finite-element frequencies (scipy's eigensolver in beam_modeset.py).

Tolerances: every check goes through :func:`check`, which records the measured error; conftest.py prints
them all beside their bounds at the end of the run. Algebraic identities (mass matrix, frequencies, momenta at
one state) are bounded near round-off (1e-12 to 1e-14 relative). Time histories integrated with DOP853 at
rtol = atol = 1e-12 measured some 1e-12 to 1e-11 over tens of periods; their bounds (1e-10, the brief's ~1e-10
for conservation and ~1e-9 for the power balance) sit 10-1000x above that, and far below the 1e-4 or more
that a wrong or missing term gives.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from ggncs_mb.frames.quaternion import quat_error_angle, quat_from_axis_angle, quat_multiply, quat_to_matrix
from validation.beam_modeset import ladder_array_modes, spring_mass_modes, torsion_rotor_modes
from validation.gframe import (
    CentralBody,
    FunctionLoad,
    GFrameModel,
    Joint,
    ModalAppendage,
    MomentumWheel,
    RigidAppendage,
    Spacecraft,
    StepLoad,
    modal_mass_check,
    translational_only,
)

FloatArray = NDArray[np.float64]
RNG_SEED = 20240611

#: measured error and bound of every check, by name; printed in pytest's terminal summary (conftest.py)
MEASURED: dict[str, tuple[float, float]] = {}


def check(name: str, value: float, bound: float) -> None:
    """Record a measured error and assert it is below its bound (the worst value is kept per name)."""
    value = float(value)
    MEASURED[name] = (max(value, MEASURED.get(name, (0.0, bound))[0]), bound)
    assert value < bound, f"{name}: {value:.3e} >= {bound:.1e}"


# ----------------------------------------------------------------------------------------------------------
# helpers written independently of gframe.py (complex-capable where the complex step needs it)
# ----------------------------------------------------------------------------------------------------------
def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0 * v[0], -v[2], v[1]], [v[2], 0 * v[0], -v[0]], [-v[1], v[0], 0 * v[0]]])


def _rodrigues(axis: ArrayLike, angle: complex | float) -> np.ndarray:
    """Active rotation matrix by ``angle`` about the unit ``axis``: I + sin K + (1 - cos) K^2."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = _skew(k)
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)


def _rz(angle: complex | float) -> np.ndarray:
    return _rodrigues((0.0, 0.0, 1.0), angle)


def _dcm(q: np.ndarray) -> np.ndarray:
    """C_IG of a quaternion, divided by q.q so that it is analytic (complex step) and exact for unit q."""
    q0, q1, q2, q3 = q
    n = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
    return np.array([
        [q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
        [2 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 - q0 * q1)],
        [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3],
    ]) / n


def _elements(model: GFrameModel, q: np.ndarray, u: np.ndarray) -> tuple[list, list, list]:
    """Mass points [(m, x_I(q))] and rotational inertias [(J_K, C_IK(q), w_K(u))] from first principles.

    Uses only the spacecraft data and the coordinate layout (which index is which DOF): the hub's centre of
    mass, wheel masses at their positions and wheels turned by psi about their axes, appendage frames
    C_GA = C_GJ Rz(theta), grids at P + Phi_T eta, each grid's inertia turning with A plus Phi_R eta_dot, and
    for A's rotation turned by its elastic rotation theta = Phi_R eta to first order ([theta x] J - J [theta x]).
    """
    sc = model.spacecraft
    r, C_IG = q[0:3], _dcm(q[3:7])
    points = [(sc.central.mass, r + C_IG @ np.asarray(sc.central.com_G))]
    rots = [(np.asarray(sc.central.inertia_G), C_IG, np.zeros(3))]
    couplings = []
    for w in sc.wheels:
        k = model.wheel_k[w.name]
        a = np.asarray(w.axis_G)
        if w.mass > 0:
            points.append((w.mass, r + C_IG @ np.asarray(w.position_G)))
        J_W = w.transverse_inertia * (np.eye(3) - np.outer(a, a)) + w.axial_inertia * np.outer(a, a)
        rots.append((J_W, C_IG @ _rodrigues(a, q[7 + k]), np.zeros(3)))
    for app in sc.appendages:
        j = app.joint
        theta = q[7 + model.joint_names.index(app.name)] if j.has_dof else j.angle
        C_IA = C_IG @ np.asarray(j.C_GJ) @ _rz(theta)
        origin_I = r + C_IG @ np.asarray(j.position_G)
        if isinstance(app, RigidAppendage):
            points.append((app.mass, origin_I + C_IA @ np.asarray(app.com_A)))
            rots.append((np.asarray(app.inertia_A), C_IA, np.zeros(3)))
            continue
        ms = app.modes
        sl = model.mode_slices[app.name]
        eta = q[7 + sl.start:7 + sl.stop]
        eta_dot = u[6 + sl.start:6 + sl.stop]
        for g in range(ms.n_grids):
            d_A = ms.positions_A[g] + ms.shapes[:, g, 0:3].T @ eta
            J_g, S = ms.grid_inertias[g], _skew(ms.shapes[:, g, 3:6].T @ eta)
            s_g = np.asarray(ms.grid_first_moments[g]) if app.include_rotation else np.zeros(3)
            if np.any(s_g):  # the grid's mass off the grid: at its centre of mass c = s / m, moved by the linear
                c = s_g / ms.grid_masses[g]  # field (I + [theta x]) c, its inertia J_c about c (parallel axes)
                d_A = d_A + (np.eye(3) + S) @ c
                J_g = J_g - ms.grid_masses[g] * (c @ c * np.eye(3) - np.outer(c, c))
            points.append((ms.grid_masses[g], origin_I + C_IA @ d_A))
            if app.include_rotation:
                theta_dot = ms.shapes[:, g, 3:6].T @ eta_dot
                rots.append((J_g, C_IA, theta_dot))
                # its material (second moment S about the grid, J = tr(S) I - S) displaced by the linear field
                # theta x d: velocities Omega_A x (I + [theta x]) d + theta_dot x d, whose energy is that of
                # (J, Omega_A + theta_dot) plus 1/2 Omega_A^T (J' - J) Omega_A + Omega_A^T S [theta x] theta_dot,
                # J' the inertia of (I + [theta x]) S (I + [theta x])^T
                S_g = 0.5 * np.trace(J_g) * np.eye(3) - J_g
                P = (np.eye(3) + S) @ S_g @ (np.eye(3) + S).T
                couplings.append((np.trace(P) * np.eye(3) - P - J_g, S_g @ S, C_IA, theta_dot))
    return points, rots, couplings


def _qdot(model: GFrameModel, x: FloatArray) -> FloatArray:
    q, u = x[:model.nq], x[model.nq:]
    return np.concatenate([u[0:3], 0.5 * quat_multiply(q[3:7], np.r_[0.0, u[3:6]]), u[6:]])


def _kinematics(model: GFrameModel, x: FloatArray) -> tuple[list, list, list]:
    """Velocities by complex step: [(m, x_I, v_I)], [(J_K, C_IK, Omega_K + w_K)] and the grids' turned-inertia
    terms [(A, B, C_IK, Omega_K, theta_dot)]."""
    h = 1e-30
    q, u = x[:model.nq], x[model.nq:]
    points, rots, couplings = _elements(model, q + 1j * h * _qdot(model, x), u)
    pts = [(m, p.real, p.imag / h) for m, p in points]

    def rate(C: np.ndarray) -> FloatArray:
        W = C.real.T @ (C.imag / h)  # [Omega_K x] = C_IK^T dC_IK/dt
        return np.array([W[2, 1], W[0, 2], W[1, 0]])

    out = [(np.real(J), C.real, rate(C) + w) for J, C, w in rots]
    turned = [(np.real(A), np.real(B), C.real, rate(C), w) for A, B, C, w in couplings]
    return pts, out, turned


def kinetic_energy(model: GFrameModel, x: FloatArray) -> float:
    pts, rots, turned = _kinematics(model, x)
    return (sum(0.5 * m * v @ v for m, _, v in pts) + sum(0.5 * Om @ J @ Om for J, _, Om in rots)
            + sum(0.5 * Om @ A @ Om + Om @ B @ w for A, B, _, Om, w in turned)).real


def momenta(model: GFrameModel, x: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Linear momentum P_I and angular momentum L_I about the inertial origin, from the mass points."""
    pts, rots, turned = _kinematics(model, x)
    P = sum(m * v for m, _, v in pts)
    L = (sum(m * np.cross(p, v) for m, p, v in pts) + sum(C @ (J @ Om) for J, C, Om in rots)
         + sum(C @ (A @ Om + B @ w) for A, B, C, Om, w in turned))
    return P, L


def _state_block(n: int, rng: np.random.Generator, scale: float) -> FloatArray:
    return scale * rng.standard_normal(n)


@pytest.fixture(scope="module")
def kitchen() -> tuple[GFrameModel, FloatArray]:
    """Every element at once, at a random deformed and moving state."""
    rng = np.random.default_rng(RNG_SEED)
    C_GJ1 = _rodrigues((0.3, 1.0, -0.2), 0.8)
    C_GJ2 = _rodrigues((1.0, -0.5, 0.4), 2.1)
    ladder = ladder_array_modes(n_modes=4, n_bays=2, length=2.0, width=0.8, panel_mass=8.0, long_axis="z")
    sm = spring_mass_modes(3.0, (1.5, 0.2, -0.1), (0.2, 1.0, 0.3), 1.3, interface_mass=0.4)
    inertia = np.array([[300.0, 12.0, -7.0], [12.0, 250.0, 5.0], [-7.0, 5.0, 280.0]])
    sc = Spacecraft(
        CentralBody(900.0, inertia, (0.05, -0.03, 0.08)),
        appendages=(
            ModalAppendage("array", ladder, Joint((0.9, 0.1, -0.2), C_GJ1, "free", angle=0.4)),
            RigidAppendage("panel", 25.0, [[3.0, 0.2, 0.1], [0.2, 2.0, -0.3], [0.1, -0.3, 4.0]], (0.7, 0.1, 0.05),
                           Joint((-0.6, 0.4, 0.3), C_GJ2, "spring", stiffness=80.0, damping=1.5, rest_angle=0.2)),
            ModalAppendage("tip", sm, Joint((0.2, -0.8, 0.1), C_GJ2.T, "locked", angle=0.7)),
        ),
        wheels=(MomentumWheel("rw", (0.3, -0.4, 0.8), 0.08, 0.05, mass=4.0, position_G=(0.3, 0.2, -0.4),
                              motor_torque=0.02),),
    )
    model = GFrameModel(sc)
    x = model.initial_state(
        r_I=(10.0, -4.0, 2.5), q_IG=quat_from_axis_angle((1.0, 2.0, -0.5), 0.9), v_I=(0.3, -0.2, 0.1),
        omega_G=(0.05, -0.08, 0.12), theta={"array": 0.4, "panel": -0.5}, theta_dot={"array": 0.3, "panel": -0.2},
        eta={"array": _state_block(4, rng, 0.02), "tip": [0.05]},
        eta_dot={"array": _state_block(4, rng, 0.05), "tip": [-0.1]},
        psi={"rw": 1.0}, wheel_speed={"rw": 30.0},
    )
    return model, x


@pytest.fixture(scope="module")
def kitchen_offset(kitchen: tuple[GFrameModel, FloatArray]) -> tuple[GFrameModel, FloatArray]:
    """The kitchen with the array's grids' mass off the grids (first moments s = m c, |c| up to 0.15 m, their
    inertia about the grid by parallel axes from an inertia about c), as offset CONM2s give."""
    model, x = kitchen
    rng = np.random.default_rng(RNG_SEED + 7)
    apps = []
    for app in model.spacecraft.appendages:
        if app.name == "array":
            ms = app.modes
            c = 0.15 * rng.uniform(-1.0, 1.0, (ms.n_grids, 3))
            c[0] = 0.0  # the interface grid
            m = np.asarray(ms.grid_masses)[:, None]
            J = np.asarray(ms.grid_inertias) + m[:, :, None] * (np.einsum("ki,ki->k", c, c)[:, None, None] * np.eye(3)
                                                               - np.einsum("ki,kj->kij", c, c))
            app = dataclasses.replace(app, modes=dataclasses.replace(ms, grid_inertias=J, grid_first_moments=m * c))
        apps.append(app)
    return GFrameModel(dataclasses.replace(model.spacecraft, appendages=tuple(apps))), x


def test_first_moments_mass_matrix_and_velocity_terms(kitchen_offset: tuple[GFrameModel, FloatArray]) -> None:
    """With the grids' mass off the grids (an offset CONM2's static moment m r): M is still the Hessian of the
    kinetic energy of mass points written in this file (each grid's mass at its centre of mass, carried by the
    grid's rotation, with its inertia about that point), and h satisfies Lagrange's equations of that energy;
    the mass properties are those of the points. The same checks and bounds as for the grids without offsets."""
    model, _ = kitchen_offset
    assert model.spacecraft.appendages[0].modes.has_first_moments
    test_mass_matrix_is_kinetic_energy_hessian(kitchen_offset)
    test_velocity_terms_satisfy_lagrange(kitchen_offset)


# ----------------------------------------------------------------------------------------------------------
# (1) a single rigid body
# ----------------------------------------------------------------------------------------------------------
def test_euler_axisymmetric_torque_free() -> None:
    """Torque-free axisymmetric body: Euler's closed form for rates and attitude; the centre of mass drifts.

    Principal axes P turned in G and the centre of mass off the G origin, so G's motion is not the body's
    principal motion. Analytic (the textbook axisymmetric case, e.g. Wie or Schaub & Junkins): with
    lambda = (I_a - I_t) w3 / I_t, omega_P = (w1 cos lt - w2 sin lt, w1 sin lt + w2 cos lt, w3), and the body
    precesses about the fixed H at |H|/I_t while spinning at -lambda about e3:
    C_IP(t) = Rot(h_I, |H| t / I_t) C_IP(0) Rot(e3, -lambda t).
    """
    It, Ia, mass = 80.0, 120.0, 500.0
    C_GP = _rodrigues((1.0, 2.0, 3.0), 0.7)
    com_G = np.array([0.3, -0.2, 0.1])
    model = GFrameModel(Spacecraft(CentralBody(mass, C_GP @ np.diag([It, It, Ia]) @ C_GP.T, com_G)))
    omega_P0 = np.array([0.3, -0.2, 1.1])
    omega_G0 = C_GP @ omega_P0
    q_IG0 = quat_from_axis_angle((0.2, -1.0, 0.5), 1.2)
    C_IG0 = quat_to_matrix(q_IG0)
    r_cm0, v_cm = np.array([10.0, -5.0, 3.0]), np.array([0.5, -0.1, 0.2])
    x0 = model.initial_state(r_I=r_cm0 - C_IG0 @ com_G, q_IG=q_IG0,
                             v_I=v_cm - C_IG0 @ np.cross(omega_G0, com_G), omega_G=omega_G0)
    t = np.linspace(0.0, 30.0, 16)
    res = model.simulate(x0, 30.0, t_eval=t)
    assert np.allclose(res.t, t)

    C_IP0 = C_IG0 @ C_GP
    H_I = C_IP0 @ (np.diag([It, It, Ia]) @ omega_P0)
    Hn = np.linalg.norm(H_I)
    lam = (Ia - It) / It * omega_P0[2]
    for ti, xi in zip(res.t, res.x, strict=True):
        c, s = math.cos(lam * ti), math.sin(lam * ti)
        omega_P = np.array([omega_P0[0] * c - omega_P0[1] * s, omega_P0[0] * s + omega_P0[1] * c, omega_P0[2]])
        C_IG = _rodrigues(H_I, Hn * ti / It) @ C_IP0 @ _rodrigues((0, 0, 1), -lam * ti) @ C_GP.T
        st = model.unpack(xi)
        check("euler: |C_IG - analytic|", np.linalg.norm(quat_to_matrix(st.q_IG) - C_IG), 1e-10)
        check("euler: |omega_G - analytic| rad/s", np.linalg.norm(st.omega_G - C_GP @ omega_P), 1e-11)
        check("euler: |r_I - analytic| m", np.linalg.norm(st.r_I - (r_cm0 + v_cm * ti - C_IG @ com_G)), 1e-10)


def test_constant_torque_spin_up() -> None:
    """The seed's step torque (1 N m about G z after 1 s) plus a force through the centre of mass.

    Body at rest, z a principal axis about the centre of mass (off the G origin): omega_z = tau (t - 1)/I_z,
    turned angle tau (t - 1)^2 / (2 I_z); the centre of mass moves by F (t - 1)^2 / (2 m). Nothing moves before
    1 s (the step is a breakpoint).
    """
    mass, I_z = 500.0, 120.0
    com_G = np.array([0.3, -0.2, 0.1])
    F_I = np.array([2.0, -1.0, 0.5])
    model = GFrameModel(Spacecraft(CentralBody(mass, np.diag([80.0, 95.0, I_z]), com_G),
                                   loads=(StepLoad(torque_G=(0.0, 0.0, 1.0), force_I=F_I, t_on=1.0),)))
    q_IG0 = quat_from_axis_angle((0.4, 0.1, -1.0), 0.6)
    C_IG0 = quat_to_matrix(q_IG0)
    r_cm0 = np.array([1.0, 2.0, 3.0])
    x0 = model.initial_state(r_I=r_cm0 - C_IG0 @ com_G, q_IG=q_IG0)
    t = np.array([0.0, 0.5, 1.0, 2.0, 5.0, 10.0])
    res = model.simulate(x0, 10.0, t_eval=t)
    for ti, xi in zip(res.t, res.x, strict=True):
        dt = max(ti - 1.0, 0.0)
        C_IG = C_IG0 @ _rz(dt * dt / (2 * I_z))
        st = model.unpack(xi)
        check("spin-up: |omega_G - analytic| rad/s", np.linalg.norm(st.omega_G - np.array([0.0, 0.0, dt / I_z])),
              1e-12)
        check("spin-up: |C_IG - analytic|", np.linalg.norm(quat_to_matrix(st.q_IG) - C_IG), 1e-11)
        check("spin-up: |r_I - analytic| m",
              np.linalg.norm(st.r_I - (r_cm0 + F_I * dt * dt / (2 * mass) - C_IG @ com_G)), 1e-10)


# ----------------------------------------------------------------------------------------------------------
# (2) hub + rigid panel on a hinge
# ----------------------------------------------------------------------------------------------------------
def test_hinged_panel_conserves_momentum_and_energy() -> None:
    """Free hinge, tumbling hub: P_I, L_I (about I's origin) and T constant; momenta checked against mass points.

    """
    C_GJ = _rodrigues((0.5, -1.0, 0.3), 1.1)
    sc = Spacecraft(
        CentralBody(300.0, [[60.0, 3.0, -2.0], [3.0, 70.0, 1.0], [-2.0, 1.0, 50.0]], (0.05, 0.02, -0.04)),
        appendages=(RigidAppendage("panel", 20.0, [[2.0, 0.1, 0.0], [0.1, 3.0, 0.2], [0.0, 0.2, 4.0]],
                                   (0.9, 0.05, -0.02), Joint((0.8, 0.1, 0.2), C_GJ, "free", angle=0.3)),),
    )
    model = GFrameModel(sc)
    x0 = model.initial_state(r_I=(1.0, -2.0, 0.5), q_IG=quat_from_axis_angle((1, 1, 0), 0.4), v_I=(0.2, 0.1, -0.3),
                             omega_G=(0.1, -0.2, 0.3), theta_dot={"panel": 0.8})
    res = model.simulate(x0, 30.0, t_eval=np.linspace(0, 30, 31))
    P0, L0 = momenta(model, res.x[0])
    mom0 = model.momentum(res.x[0])
    check("hinge: model P_I vs mass points (rel)", np.linalg.norm(mom0["P_I"] - P0) / np.linalg.norm(P0), 1e-13)
    check("hinge: model L_I vs mass points (rel)", np.linalg.norm(mom0["L_I"] - L0) / np.linalg.norm(L0), 1e-13)
    T0 = kinetic_energy(model, res.x[0])
    check("hinge: model T vs mass points (rel)", abs(model.energies(res.x[0])["kinetic"] - T0) / T0, 1e-13)
    for xi in res.x[1:]:
        P, L = momenta(model, xi)
        check("hinge: |P_I - P_I(0)|/|P| over 30 s", np.linalg.norm(P - P0) / np.linalg.norm(P0), 1e-10)
        check("hinge: |L_I - L_I(0)|/|L| over 30 s", np.linalg.norm(L - L0) / np.linalg.norm(L0), 1e-10)
        check("hinge: |T - T(0)|/T over 30 s", abs(kinetic_energy(model, xi) - T0) / T0, 1e-10)
    swing = [model.unpack(xi).theta["panel"] - 0.3 for xi in res.x]
    assert np.ptp(swing) > 1.0  # the panel did swing


def test_hinged_panel_frequency_by_hand() -> None:
    """Hub free, panel on a torsional spring: one elastic frequency from a hand-made 3-DOF linear model.

    Hub mass M, inertia I_h (z) with its centre of mass at the G origin; hinge at a on G x, axis G z; panel mass
    m, inertia I_p (z) with its centre of mass at b along the panel. Small motion of (y, phi, theta) only:
    the panel's centre of mass moves with y + (a + b) phi + b theta and turns by phi + theta, so
        T = M y'^2/2 + I_h phi'^2/2 + m (y' + (a + b) phi' + b theta')^2/2 + I_p (phi' + theta')^2/2,
    V = k theta^2/2, and omega^2 = k / (M_tt - M_tr M_rr^-1 M_rt). Locking the hinge leaves six zeros.
    """
    Mh, I_h, m, I_p, a, b, k = 200.0, 50.0, 15.0, 4.0, 1.0, 1.1, 40.0
    sc = Spacecraft(CentralBody(Mh, np.diag([60.0, 70.0, I_h])),
                    appendages=(RigidAppendage("panel", m, np.diag([2.0, 3.0, I_p]), (b, 0.0, 0.0),
                                               Joint((a, 0.0, 0.0), np.eye(3), "spring", stiffness=k)),))
    model = GFrameModel(sc)
    x0 = model.initial_state()
    M_rr = np.array([[Mh + m, m * (a + b)], [m * (a + b), I_h + m * (a + b) ** 2 + I_p]])
    M_rt = np.array([m * b, m * b * (a + b) + I_p])
    M_tt = m * b * b + I_p
    f_hand = math.sqrt(k / (M_tt - M_rt @ np.linalg.solve(M_rr, M_rt))) / (2 * math.pi)
    f = model.eigenfrequencies(x0)
    assert np.all(f[:6] == 0.0)
    check("hinge spring: frequency vs hand (rel)", abs(f[6] / f_hand - 1), 1e-12)
    assert np.all(model.eigenfrequencies(x0, lock_joints=True) == 0.0)
    # a free hinge adds a seventh zero
    free = GFrameModel(Spacecraft(sc.central, (RigidAppendage("panel", m, np.diag([2.0, 3.0, I_p]), (b, 0, 0),
                                                              Joint((a, 0, 0), kind="free")),)))
    assert np.all(free.eigenfrequencies(free.initial_state()) == 0.0)


# ----------------------------------------------------------------------------------------------------------
# (3) one-mode appendage = spring-mass on a rigid massless arm, against a hand-written Newton-Euler model
# ----------------------------------------------------------------------------------------------------------
def test_spring_mass_mode_against_hand_model() -> None:
    """Planar hub (mass M, inertia I about its centre of mass at the G origin) carrying a point mass m on a
    massless arm, free to slide along a direction e on a spring k (the one mode), against Newton-Euler by hand.

    In G components, with rho the mass position and phi the hub angle, the mass's inertial acceleration is
    a = A + phi'' z x rho - phi'^2 rho + 2 phi' z x rho' + e eta'' (A: hub acceleration, in G). Unknowns A,
    phi'', eta'' from: M A + m a = 0 (momentum), I phi'' + (rho x m a)_z = 0 (hub's angular momentum about its
    centre of mass, the arm's force passing through the mass), m e.a = -k eta (the slider). Integrated with
    DOP853. The elastic frequency from the hand linear analysis (k over the Schur complement of the 4-DOF
    mass matrix).
    """
    Mh, I_h, m, f = 50.0, 20.0, 5.0, 0.8
    p_J, arm, C_GJ = np.array([1.2, 0.3, 0.0]), np.array([2.0, 0.0, 0.0]), _rz(0.4)
    k = (2 * math.pi * f) ** 2 * m
    modes = spring_mass_modes(m, arm, (0.0, 1.0, 0.0), f)
    model = GFrameModel(Spacecraft(CentralBody(Mh, np.diag([30.0, 25.0, I_h])),
                                   (ModalAppendage("sm", modes, Joint(p_J, C_GJ, "fixed")),)))
    e = (C_GJ @ np.array([0.0, 1.0, 0.0]))[:2]
    rho0 = (p_J + C_GJ @ arm)[:2]

    def cross2(a: FloatArray, b: FloatArray) -> float:
        return float(a[0] * b[1] - a[1] * b[0])

    def perp(v: FloatArray) -> FloatArray:
        return np.array([-v[1], v[0]])

    def hand(t: float, y: FloatArray) -> FloatArray:
        _, _, phi, eta, VX, VY, w, etad = y
        rho = rho0 + eta * e
        c0 = -w * w * rho + 2 * w * perp(etad * e)
        A = np.zeros((4, 4))
        rhs = np.zeros(4)
        A[0:2, 0:2] = (Mh + m) * np.eye(2)
        A[0:2, 2] = m * perp(rho)
        A[0:2, 3] = m * e
        rhs[0:2] = -m * c0
        A[2, 0:2] = m * np.array([-rho[1], rho[0]])  # (rho x A)_z
        A[2, 2] = I_h + m * rho @ rho
        A[2, 3] = m * cross2(rho, e)
        rhs[2] = -m * cross2(rho, c0)
        A[3, 0:2] = m * e
        A[3, 2] = m * e @ perp(rho)
        A[3, 3] = m
        rhs[3] = -m * e @ c0 - k * eta
        Ag_x, Ag_y, phidd, etadd = np.linalg.solve(A, rhs)
        c, s = math.cos(phi), math.sin(phi)
        return np.array([VX, VY, w, etad, c * Ag_x - s * Ag_y, s * Ag_x + c * Ag_y, phidd, etadd])

    y0 = np.array([0.0, 0.0, 0.0, 0.05, 0.1, -0.2, 0.3, 0.0])
    t = np.linspace(0.0, 10.0, 11)
    ref = solve_ivp(hand, (0, 10), y0, method="DOP853", t_eval=t, rtol=1e-12, atol=1e-12)
    x0 = model.initial_state(v_I=(0.1, -0.2, 0.0), omega_G=(0.0, 0.0, 0.3), eta={"sm": [0.05]})
    res = model.simulate(x0, 10.0, t_eval=t)
    for yi, xi in zip(ref.y.T, res.x, strict=True):
        st = model.unpack(xi)
        check("spring-mass: |r_I - hand| m", np.linalg.norm(st.r_I - np.array([yi[0], yi[1], 0.0])), 1e-10)
        check("spring-mass: attitude - hand, rad",
              quat_error_angle(st.q_IG, quat_from_axis_angle((0, 0, 1), yi[2])), 1e-10)
        check("spring-mass: |eta - hand|", abs(st.eta["sm"][0] - yi[3]), 1e-10)
        check("spring-mass: |omega_G - hand| rad/s", np.linalg.norm(st.omega_G - np.array([0.0, 0.0, yi[6]])),
              1e-10)
    # linear analysis by hand: velocity of the mass V + phi' z x rho0 + e eta', so on (V_x, V_y, phi', eta')
    # M = [[(M + m) I2, m z x rho0, m e], [., I + m |rho0|^2, m (z x rho0).e], [., ., m]], V = k eta^2/2
    A = np.zeros((3, 3))
    A[0:2, 0:2] = (Mh + m) * np.eye(2)
    A[0:2, 2] = A[2, 0:2] = m * perp(rho0)
    A[2, 2] = I_h + m * rho0 @ rho0
    b = np.r_[m * e, m * perp(rho0) @ e]
    f_hand = math.sqrt(k / (m - b @ np.linalg.solve(A, b))) / (2 * math.pi)
    freqs = model.eigenfrequencies(model.initial_state())  # undeformed, at rest
    assert np.count_nonzero(freqs) == 1
    check("spring-mass: frequency vs hand (rel)", abs(freqs[-1] / f_hand - 1), 1e-12)


def test_rotational_mode_equals_rigid_disc_on_torsion_spring() -> None:
    """A grid with an axisymmetric inertia and one rotational mode about its symmetry axis is a disc on a
    torsion spring-damper. The modal route moves the grid's material by the linear field theta x d (as a
    linear finite-element model does); the joint route turns the rigid disc exactly. An axisymmetric inertia
    turned about its axis is unchanged and the first-order terms ([theta x] J - J [theta x], S [theta x]
    theta_dot) vanish, so the two differ only by the inertia of the stretched material, by hand
    Q = theta^2 ((tr P) I - P), P = [e_z x] S [e_z x]^T = diag(s_y, s_x, 0), S = tr(J)/2 I - J: for
    J = diag(0.3, 0.3, 0.5), Q = theta^2 diag(0.25, 0.25, 0.5) in A, in the mass matrix's omega_G block.
    With the hub turning only by the disc's reaction (rate of the order of the amplitude a) that term's energy
    is O(a^4): the histories agree to third order in a (halving it quarters the difference relative to a). A
    spinning hub sees it as the centrifugal softening that linear-elastic models have without geometric
    stiffening (module docstring).
    """
    J_disc = np.diag([0.3, 0.3, 0.5])
    f, zeta, mass = 1.7, 0.05, 4.0
    w = 2 * math.pi * f
    C_GJ = _rodrigues((0.2, 0.9, -0.4), 1.3)
    hub = CentralBody(120.0, [[20.0, 1.0, 0.0], [1.0, 25.0, -0.5], [0.0, -0.5, 18.0]], (0.02, 0.0, -0.05))
    modal = GFrameModel(Spacecraft(hub, (ModalAppendage(
        "disc", torsion_rotor_modes(mass, J_disc, (0, 0, 1), f, zeta), Joint((0.5, 0.2, -0.1), C_GJ)),)))
    rigid = GFrameModel(Spacecraft(hub, (RigidAppendage(
        "disc", mass, J_disc, (0, 0, 0), Joint((0.5, 0.2, -0.1), C_GJ, "spring", stiffness=w * w * 0.5,
                                             damping=2 * zeta * w * 0.5)),)))
    spinning = {"v_I": (0.1, 0.0, -0.1), "omega_G": (0.2, -0.1, 0.4)}
    xm = modal.initial_state(**spinning, eta={"disc": [0.3]}, eta_dot={"disc": [2.0]})
    xr = rigid.initial_state(**spinning, theta={"disc": 0.3}, theta_dot={"disc": 2.0})
    expected = np.zeros((modal.nu, modal.nu))
    expected[3:6, 3:6] = 0.3**2 * C_GJ @ np.diag([0.25, 0.25, 0.5]) @ C_GJ.T
    check("rotor mode = disc on spring: M - M vs the stretched material's Q by hand",
          np.max(np.abs(modal.mass_matrix(xm) - rigid.mass_matrix(xr) - expected)), 1e-13)
    t = np.linspace(0, 8, 5)
    errors = []
    for amplitude in (1e-3, 5e-4):
        xm = modal.initial_state(v_I=(0.1, 0.0, -0.1), eta={"disc": [0.3 * amplitude]},
                                 eta_dot={"disc": [2.0 * amplitude]})
        xr = rigid.initial_state(v_I=(0.1, 0.0, -0.1), theta={"disc": 0.3 * amplitude},
                                 theta_dot={"disc": 2.0 * amplitude})
        rm, rr = modal.simulate(xm, 8.0, t_eval=t), rigid.simulate(xr, 8.0, t_eval=t)
        error = 0.0
        for a, b in zip(rm.x, rr.x, strict=True):
            sa, sb = modal.unpack(a), rigid.unpack(b)
            check("rotor mode = disc on spring: |r_I| m", np.linalg.norm(sa.r_I - sb.r_I), 1e-12)
            check("rotor mode = disc on spring: attitude rad", quat_error_angle(sa.q_IG, sb.q_IG), 1e-12)
            check("rotor mode = disc on spring: omega_G rad/s", np.linalg.norm(sa.omega_G - sb.omega_G), 1e-12)
            error = max(error, abs(sa.eta["disc"][0] - sb.theta["disc"]) / amplitude)
        errors.append(error)
    check("rotor mode = disc on spring: (eta - theta) / amplitude", errors[0], 1e-9)
    check("... third order: halving the amplitude quarters it relative to the amplitude (ratio - 4)",
          abs(errors[0] / errors[1] - 4.0), 0.05)


# ----------------------------------------------------------------------------------------------------------
# (4) the mass matrix and the velocity terms
# ----------------------------------------------------------------------------------------------------------
def test_mass_matrix_is_kinetic_energy_hessian(kitchen: tuple[GFrameModel, FloatArray]) -> None:
    """M symmetric positive definite and equal to d^2 T / du^2 of the mass points' kinetic energy.

    T is computed in this file from first-principles positions and orientations, velocities by complex step
    (exact to round-off); it is quadratic in u, so the central second difference with a unit step is exact.
    """
    model, x = kitchen
    M = model.mass_matrix(x)
    assert np.array_equal(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 0
    nq, nu = model.nq, model.nu
    H = np.zeros((nu, nu))
    step = 1.0

    def T(du: FloatArray) -> float:
        y = x.copy()
        y[nq:] += du
        return kinetic_energy(model, y)

    E = np.eye(nu) * step
    for i in range(nu):
        for j in range(i, nu):
            H[i, j] = H[j, i] = (T(E[i] + E[j]) - T(E[i] - E[j]) - T(E[j] - E[i]) + T(-E[i] - E[j])) / (4 * step**2)
    check("M vs kinetic-energy Hessian (rel to max|M|)", np.max(np.abs(H - M)) / np.max(np.abs(M)), 1e-12)
    check("u^T M u / 2 vs mass points (rel)", abs(model.energies(x)["kinetic"] / kinetic_energy(model, x) - 1),
          1e-13)
    # the G-frame mass matrix does not depend on the attitude
    y = x.copy()
    y[3:7] = quat_from_axis_angle((0.3, 0.1, 1.0), 2.0)
    check("M_G independent of attitude (rel)",
          np.max(np.abs(model.mass_matrix(x, "G") - model.mass_matrix(y, "G"))) / np.max(M), 1e-13)
    # mass properties from the mass points
    pts, _, _ = _kinematics(model, x)
    m_tot = sum(m for m, _, _ in pts)
    C_IG = quat_to_matrix(x[3:7])
    com_G = C_IG.T @ (sum(m * p for m, p, _ in pts) / m_tot - x[0:3])
    props = model.mass_properties(x)
    check("mass from M vs mass points (rel)", abs(props["mass"] / m_tot - 1), 1e-14)
    check("centre of mass from M vs mass points, m", np.linalg.norm(props["com_G"] - com_G), 1e-13)


def test_velocity_terms_satisfy_lagrange(kitchen: tuple[GFrameModel, FloatArray]) -> None:
    """h(q, u) against Lagrange's equations of T(p, p') = u^T M u / 2, by finite differences.

    Coordinates p = [r_I, phi, theta, eta, psi] with q_IG = q_ref * exp(phi) about the state's attitude
    (phi = 0), omega_G = J_r(phi) phi' (the right Jacobian of SO(3)), so u = B(p) p' with B(0) = I and
    dB/dt p' = 0 at phi = 0; hence du/dt = p''. Lagrange: d/dt dT/dp' - dT/dp = M du/dt + h. The time
    derivative along p(t) = p + p' t + p'' t^2/2 and dT/dp are fourth-order central differences.
    """
    model, x = kitchen
    nq, nu = model.nq, model.nu
    q_ref = x[3:7]

    def jr(phi: FloatArray) -> FloatArray:
        a = float(np.linalg.norm(phi))
        K = _skew(phi)
        if a < 1e-5:
            return np.eye(3) - K / 2 + K @ K / 6
        return np.eye(3) - (1 - math.cos(a)) / a**2 * K + (a - math.sin(a)) / a**3 * (K @ K)

    def state(p: FloatArray, pd: FloatArray) -> tuple[FloatArray, FloatArray]:
        phi = p[3:6]
        a = float(np.linalg.norm(phi))
        dq = np.r_[1.0, 0, 0, 0] if a == 0 else np.r_[math.cos(a / 2), math.sin(a / 2) / a * phi]
        B = np.eye(nu)
        B[3:6, 3:6] = jr(phi)
        return np.concatenate([p[0:3], quat_multiply(q_ref, dq), p[6:], B @ pd]), B

    def kinetic(p: FloatArray, pd: FloatArray) -> float:
        y, _ = state(p, pd)
        return 0.5 * y[nq:] @ model.mass_matrix(y) @ y[nq:]

    def momentum(p: FloatArray, pd: FloatArray) -> FloatArray:
        y, B = state(p, pd)
        return B.T @ model.mass_matrix(y) @ y[nq:]

    p0 = np.concatenate([x[0:3], np.zeros(3), x[7:nq]])
    pd0 = x[nq:].copy()
    pdd = np.random.default_rng(RNG_SEED + 1).standard_normal(nu) * 0.1
    tau = 1e-3
    g = {s: momentum(p0 + pd0 * s * tau + 0.5 * pdd * (s * tau) ** 2, pd0 + pdd * s * tau) for s in (-2, -1, 1, 2)}
    ddt = (g[-2] - 8 * g[-1] + 8 * g[1] - g[2]) / (12 * tau)
    dTdp = np.zeros(nu)
    delta = 1e-3
    for j in range(nu):
        e = np.zeros(nu)
        e[j] = delta
        dTdp[j] = (kinetic(p0 - 2 * e, pd0) - 8 * kinetic(p0 - e, pd0) + 8 * kinetic(p0 + e, pd0)
                   - kinetic(p0 + 2 * e, pd0)) / (12 * delta)
    lagrange = ddt - dTdp
    gframe_side = model.mass_matrix(x) @ pdd + model.velocity_terms(x)
    check("M du/dt + h vs Lagrange by differences (rel)",
          np.max(np.abs(lagrange - gframe_side)) / np.max(np.abs(gframe_side)), 1e-8)


def test_cantilever_frequencies_are_the_mode_set_s(kitchen: tuple[GFrameModel, FloatArray]) -> None:
    """The elastic block M_ee with K = omega^2 mu gives back the FE model's own frequencies (scipy in
    beam_modeset, full lumped mass with rotational inertia); dropping the grid rotation gives those of
    (K, Phi_T^T M_T Phi_T), the FFRF-like model.
    """
    model, x = kitchen
    ms = model.spacecraft.appendages[0].modes
    sl = model.mode_slices["array"]
    cols = np.arange(6 + sl.start, 6 + sl.stop)
    M_ee = model.mass_matrix(x)[np.ix_(cols, cols)]
    K_ee = model.stiffness_matrix()[np.ix_(cols, cols)]
    f = np.sqrt(np.linalg.eigvals(np.linalg.solve(M_ee, K_ee)).real) / (2 * np.pi)
    check("cantilever frequencies vs FE (rel)", np.max(np.abs(np.sort(f) / ms.frequencies_hz - 1)), 1e-12)
    trans = GFrameModel(translational_only(model.spacecraft))
    M_t = trans.mass_matrix(x)[np.ix_(cols, cols)]
    PhiT = ms.shapes[:, :, 0:3].reshape(ms.n_modes, -1)
    M_T = PhiT @ np.diag(np.repeat(ms.grid_masses, 3)) @ PhiT.T
    check("translational-only M_ee vs Phi_T^T M_T Phi_T (rel)", np.max(np.abs(M_t - M_T)) / np.max(M_T), 1e-13)
    f_t = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M_T, K_ee)).real)) / (2 * np.pi)
    assert np.all(f_t >= ms.frequencies_hz * (1 - 1e-12))  # less inertia, higher frequencies
    # the mode set's own consistency check: lumped Phi^T M Phi = diag(mu) with rotation, not without
    M_lumped, departure = modal_mass_check(ms)
    check("modal_mass_check: lumped vs generalized masses (rel)", departure, 1e-12)
    check("modal_mass_check: = the model's M_ee (rel)", np.max(np.abs(M_lumped - M_ee)) / np.max(M_ee), 1e-13)
    assert modal_mass_check(ms, include_rotation=False)[1] > 1e-3


# ----------------------------------------------------------------------------------------------------------
# (5) energy and power balance of a damped, loaded run
# ----------------------------------------------------------------------------------------------------------
def test_power_balance_damped_torqued_run() -> None:
    """Step torque after 1 s, a time-varying off-centre force, damped modes, a spring-damper hinge, a wheel
    motor: integral of the powers = change of energy, both for T (all loads, the seed's Fig. 12 bookkeeping)
    and for E = T + V (external, damping, motor). Power of the external loads checked against F.v + tau.omega
    of the load point computed here.
    """
    ladder = ladder_array_modes(n_modes=5, n_bays=3, length=3.0, width=1.0, panel_mass=12.0, damping=0.02,
                                long_axis="z")

    def force(t: float, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        return np.array([0.5 * math.sin(2.0 * t), 0.2, -0.3 * math.cos(t)]), np.array([0.0, 0.05 * t, 0.0])

    point_G = np.array([0.4, -0.3, 0.6])
    sc = Spacecraft(
        CentralBody(400.0, [[150.0, 2.0, 0.0], [2.0, 120.0, 1.0], [0.0, 1.0, 170.0]], (0.03, 0.0, 0.02)),
        appendages=(ModalAppendage("array", ladder, Joint((0.8, 0.0, 0.0), _rodrigues((1, 1, 1), 2.0944),
                                                           "spring", stiffness=30.0, damping=5.0)),),
        wheels=(MomentumWheel("rw", (0, 0, 1), 0.05, 0.03, motor_torque=lambda t, x: 0.1 * math.cos(3 * t)),),
        loads=(StepLoad(torque_G=(0.0, 0.0, 1.0), t_on=1.0), FunctionLoad(force, point_G=point_G)),
    )
    model = GFrameModel(sc)
    x0 = model.initial_state(omega_G=(0.01, 0.0, 0.02), eta={"array": [0.01, -0.005, 0.002, 0, 0]})
    res = model.simulate(x0, 4.0, t_eval=np.linspace(0, 4, 9))
    pb = model.power_balance(res)
    scale = max(np.max(np.abs(pb["total"])), *(np.max(np.abs(pb[f"work_{n}"])) for n in res.work_names))
    check("power balance: kinetic residual / energy scale", np.max(np.abs(pb["kinetic_residual"])) / scale, 1e-9)
    check("power balance: energy residual / energy scale", np.max(np.abs(pb["energy_residual"])) / scale, 1e-9)
    assert pb["work_damping"][-1] < 0 < pb["work_external"][-1]
    assert np.max(pb["elastic"]) > 1e-4 * np.max(pb["kinetic"])  # the modes are active
    # the external power at one state, from the load point's velocity
    xi = res.x[4]
    ti = res.t[4]
    F_I, tau_G = force(ti, xi)
    st = model.unpack(xi)
    C_IG = quat_to_matrix(st.q_IG)
    v_p = st.v_I + C_IG @ np.cross(st.omega_G, point_G)
    P_ext = F_I @ v_p + (tau_G + (np.array([0, 0, 1.0]) if ti >= 1.0 else 0)) @ st.omega_G
    check("external power vs F.v + tau.omega (rel)", abs(model.powers(ti, xi)["external"] / P_ext - 1), 1e-12)


# ----------------------------------------------------------------------------------------------------------
# (6) momentum wheels
# ----------------------------------------------------------------------------------------------------------
def test_wheel_spin_up_analytic() -> None:
    """Wheel on the principal axis z, motor torque tau from rest: the hub turns at -tau t / I_z (its own
    inertia), the wheel at tau t (1/J_a + 1/I_z) relative to it; L stays zero.
    """
    I_z, J_a, tau = 40.0, 0.05, 0.02
    sc = Spacecraft(CentralBody(200.0, np.diag([50.0, 45.0, I_z])),
                    wheels=(MomentumWheel("rw", (0, 0, 1), J_a, 0.03, mass=3.0, position_G=(0, 0, 0.3),
                                          motor_torque=tau),))
    model = GFrameModel(sc)
    res = model.simulate(model.initial_state(), 10.0, t_eval=np.linspace(0, 10, 6))
    for ti, xi in zip(res.t, res.x, strict=True):
        st = model.unpack(xi)
        check("wheel spin-up: hub rate - analytic, rad/s",
              np.linalg.norm(st.omega_G - np.array([0, 0, -tau * ti / I_z])), 1e-13)
        check("wheel spin-up: wheel speed - analytic, rad/s",
              abs(st.wheel_speed["rw"] - tau * ti * (1 / J_a + 1 / I_z)), 1e-11)
        check("wheel spin-up: |L_I| N m s", np.linalg.norm(model.momentum(xi)["L_I"]), 1e-13)


def test_wheel_motor_conserves_angular_momentum(kitchen: tuple[GFrameModel, FloatArray]) -> None:
    """Everything moving and a wheel motor torque (internal): P_I and L_I (from the mass points) constant;
    T + V changes by the motor's and the hinge damper's work.
    """
    model, x = kitchen
    res = model.simulate(x, 3.0, t_eval=np.linspace(0, 3, 4))
    P0, L0 = momenta(model, res.x[0])
    for xi in res.x[1:]:
        P, L = momenta(model, xi)
        check("all elements + motor: |dP_I|/|P| over 3 s", np.linalg.norm(P - P0) / np.linalg.norm(P0), 1e-10)
        check("all elements + motor: |dL_I|/|L| over 3 s", np.linalg.norm(L - L0) / np.linalg.norm(L0), 1e-10)
    pb = model.power_balance(res)
    assert abs(pb["work_motor"][-1]) > 1e-3
    check("all elements + motor: energy residual / E", np.max(np.abs(pb["energy_residual"])) / np.max(pb["total"]),
          1e-10)


def test_wheel_equals_disc_on_free_hinge() -> None:
    """A wheel is an axisymmetric rigid body on a free revolute joint along its axis: the two routes (rotor
    rate on the carrier G vs an appendage frame turned by the joint angle) agree.
    """
    a = np.array([0.3, -0.4, 0.8]) / np.linalg.norm([0.3, -0.4, 0.8])
    C_GJ = np.linalg.qr(np.column_stack([a, (1, 0, 0), (0, 1, 0)]))[0][:, [1, 2, 0]]
    C_GJ = C_GJ * np.sign(C_GJ[:, 2] @ a)
    if np.linalg.det(C_GJ) < 0:
        C_GJ[:, 0] *= -1
    assert np.allclose(C_GJ[:, 2], a)
    hub = CentralBody(100.0, [[20.0, 1.0, 0.0], [1.0, 25.0, -0.5], [0.0, -0.5, 18.0]], (0.02, 0.0, -0.05))
    pos = (0.3, 0.2, -0.4)
    wheel = GFrameModel(Spacecraft(hub, wheels=(MomentumWheel("w", a, 0.08, 0.05, 4.0, pos),)))
    disc = GFrameModel(Spacecraft(hub, (RigidAppendage("w", 4.0, np.diag([0.05, 0.05, 0.08]), (0, 0, 0),
                                                       Joint(pos, C_GJ, "free")),)))
    common = {"v_I": (0.1, 0.0, -0.1), "omega_G": (0.2, -0.1, 0.4)}
    xw = wheel.initial_state(**common, wheel_speed={"w": 50.0})
    xd = disc.initial_state(**common, theta_dot={"w": 50.0})
    t = np.linspace(0, 5, 3)
    rw, rd = wheel.simulate(xw, 5.0, t_eval=t), disc.simulate(xd, 5.0, t_eval=t)
    for p, q in zip(rw.x, rd.x, strict=True):
        sa, sb = wheel.unpack(p), disc.unpack(q)
        check("wheel = disc on free hinge: attitude rad", quat_error_angle(sa.q_IG, sb.q_IG), 1e-10)
        check("wheel = disc on free hinge: omega_G rad/s", np.linalg.norm(sa.omega_G - sb.omega_G), 1e-10)
        check("wheel = disc on free hinge: wheel speed rad/s", abs(sa.wheel_speed["w"] - sb.theta_dot["w"]), 1e-9)
        check("wheel = disc on free hinge: r_I m", np.linalg.norm(sa.r_I - sb.r_I), 1e-10)


# ----------------------------------------------------------------------------------------------------------
# the option that drops grid rotation, and the seed's spacecraft layout
# ----------------------------------------------------------------------------------------------------------
def test_joints_locked_vs_free_eigenfrequencies() -> None:
    """Hub + two flexible arrays: free hinges give 6 + 2 zeros, locked ones 6; locked frequencies equal those
    of the same arrays on fixed joints; locking (two constraints) raises each frequency by at most two places
    (Rayleigh's interlacing theorem: f_free[i] <= f_locked[i] <= f_free[i + 2]).
    """
    ladder = ladder_array_modes(n_modes=4, n_bays=3, long_axis="z")
    C1 = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    C2 = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    hub = CentralBody(1500.0, np.diag([1200.0, 1100.0, 1400.0]))

    def craft(kind: str) -> Spacecraft:
        return Spacecraft(hub, (ModalAppendage("sa1", ladder, Joint((1.0, 0, 0), C1, kind)),
                                ModalAppendage("sa2", ladder, Joint((-1.0, 0, 0), C2, kind))))

    free = GFrameModel(craft("free"))
    x = free.initial_state()
    f_free = free.eigenfrequencies(x)
    f_lock = free.eigenfrequencies(x, lock_joints=True)
    fixed = GFrameModel(craft("fixed"))
    assert np.count_nonzero(f_free == 0) == 8
    assert np.count_nonzero(f_lock == 0) == 6
    check("locked = fixed joints: frequencies (abs, Hz)",
          np.max(np.abs(f_lock - fixed.eigenfrequencies(fixed.initial_state()))), 1e-10)
    n = len(f_lock)
    assert np.all(f_free[:n] <= f_lock * (1 + 1e-12))
    assert np.all(f_lock <= f_free[2:] * (1 + 1e-12))
    assert np.any(f_free[:n] < f_lock * (1 - 1e-3))  # the hinges do matter
