"""Clohessy-Wiltshire (Hill) relative motion in the target's LVLH frame L, and CW targeting.

The frame is this project's L (:mod:`ggncs_mb.frames.orbital`), which is also Fehse's local orbital
frame (W. Fehse, *Automated Rendezvous and Docking of Spacecraft*, Cambridge University Press 2003,
section 3.2): x_L along-track (V-bar, along the velocity of a circular orbit), y_L opposite the orbit
normal (-H-bar), z_L toward the centre of the Earth (R-bar). With the target on a circular orbit of
mean motion n and a specific force a_L on the chaser, the linearised relative motion rho_L is
(Fehse eq. 3.21)::

    xdd - 2 n zd             = a_x
    ydd + n^2 y              = a_y
    zdd + 2 n xd - 3 n^2 z   = a_z

Left out, by name: the target's eccentricity (Tschauner-Hempel / Yamanaka-Ankersen), J2 and drag
on the relative motion (Schweighart-Sedwick), and every term of second order in |rho| / r (the
nonlinear differential gravity): the error of the model grows as (|rho| / r) |rho| over an orbit.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm

FloatArray = NDArray[np.float64]

# Hill's frame H (x radial out, y along-track, z orbit normal) to L: x_L = y_H, y_L = -z_H, z_L = -x_H
_L_FROM_H = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]])


def free_acceleration_L(n: float, rho_L: ArrayLike, rhodot_L: ArrayLike) -> FloatArray:
    """The CW relative acceleration with no force (m/s^2, L): Coriolis and differential gravity."""
    _, y, z = np.asarray(rho_L, dtype=float)
    xd, _, zd = np.asarray(rhodot_L, dtype=float)
    return np.array([2.0 * n * zd, -n * n * y, -2.0 * n * xd + 3.0 * n * n * z])


def cw_system_matrices(n: float) -> tuple[FloatArray, FloatArray]:
    """(A, B) of the CW model in L: d/dt [rho_L, rhodot_L] = A [rho_L, rhodot_L] + B a_L."""
    a = np.zeros((6, 6))
    a[0:3, 3:6] = np.eye(3)
    a[3, 5] = 2.0 * n
    a[4, 1] = -n * n
    a[5, 2] = 3.0 * n * n
    a[5, 3] = -2.0 * n
    b = np.vstack([np.zeros((3, 3)), np.eye(3)])
    return a, b


def cw_stm(n: float, t: float) -> FloatArray:
    """The 6x6 state transition matrix of the free CW motion over t (s) in L: the closed form of
    Clohessy and Wiltshire (1960) written in Hill's frame, then turned into L."""
    s, c, nt = math.sin(n * t), math.cos(n * t), n * t
    rr = np.array([[4.0 - 3.0 * c, 0.0, 0.0], [6.0 * (s - nt), 1.0, 0.0], [0.0, 0.0, c]])
    rv = np.array([[s / n, 2.0 * (1.0 - c) / n, 0.0], [2.0 * (c - 1.0) / n, (4.0 * s - 3.0 * nt) / n, 0.0],
                   [0.0, 0.0, s / n]])
    vr = np.array([[3.0 * n * s, 0.0, 0.0], [6.0 * n * (c - 1.0), 0.0, 0.0], [0.0, 0.0, -n * s]])
    vv = np.array([[c, 2.0 * s, 0.0], [-2.0 * s, 4.0 * c - 3.0, 0.0], [0.0, 0.0, c]])
    p = _L_FROM_H
    return np.block([[p @ rr @ p.T, p @ rv @ p.T], [p @ vr @ p.T, p @ vv @ p.T]])


def cw_propagate(n: float, t: float, rho_L: ArrayLike, rhodot_L: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Free CW motion: (rho_L, rhodot_L) after t seconds."""
    state = cw_stm(n, t) @ np.concatenate([np.asarray(rho_L, dtype=float), np.asarray(rhodot_L, dtype=float)])
    return state[:3], state[3:]


def cw_propagate_thrust(n: float, t: float, rho_L: ArrayLike, rhodot_L: ArrayLike, accel_L: ArrayLike
                        ) -> tuple[FloatArray, FloatArray]:
    """CW motion under a constant specific force accel_L (m/s^2, L): (rho_L, rhodot_L) after t
    seconds (the exponential of the system augmented with the constant input)."""
    a, b = cw_system_matrices(n)
    augmented = np.zeros((9, 9))
    augmented[:6, :6], augmented[:6, 6:] = a, b
    state = expm(augmented * t) @ np.concatenate([np.asarray(rho_L, dtype=float), np.asarray(rhodot_L, dtype=float),
                                                  np.asarray(accel_L, dtype=float)])
    return state[:3], state[3:6]


def cw_two_impulse(n: float, rho0_L: ArrayLike, rhodot0_L: ArrayLike, rho_f_L: ArrayLike, transfer_s: float,
                   rhodot_f_L: ArrayLike = (0.0, 0.0, 0.0)) -> tuple[FloatArray, FloatArray]:
    """The two impulses (m/s, L) that take the chaser from (rho0_L, rhodot0_L) to rho_f_L in
    ``transfer_s`` seconds of free CW motion and leave it there with rhodot_f_L.

    dv1 = Phi_rv^-1 (rho_f - Phi_rr rho0) - rhodot0, dv2 = rhodot_f - (Phi_vr rho0 + Phi_vv (rhodot0 + dv1)).
    The in-plane (x, z) and out-of-plane (y) parts are solved apart: where the out-of-plane part is
    singular (n t a multiple of pi, e.g. the half-orbit radial hop) and the target's y is where the
    free motion brings it anyway, the first impulse has no y component; otherwise ValueError (so
    also for n t a multiple of 2 pi in plane, where no two-impulse transfer exists).
    """
    if transfer_s <= 0.0:
        raise ValueError(f"the transfer time must be positive, got {transfer_s} s")
    phi = cw_stm(n, transfer_s)
    rho0, v0 = np.asarray(rho0_L, dtype=float), np.asarray(rhodot0_L, dtype=float)
    rho_f, v_f = np.asarray(rho_f_L, dtype=float), np.asarray(rhodot_f_L, dtype=float)
    miss = rho_f - phi[0:3, 0:3] @ rho0
    rv = phi[0:3, 3:6]
    v_start = np.zeros(3)
    plane = [0, 2]
    block = rv[np.ix_(plane, plane)]
    if abs(np.linalg.det(block)) < 1e-9 * (transfer_s**2):
        raise ValueError(f"no in-plane two-impulse CW transfer takes {transfer_s} s (n t = "
                         f"{n * transfer_s / math.pi:.6g} pi): the transfer time is a whole number of orbits")
    v_start[plane] = np.linalg.solve(block, miss[plane])
    if abs(rv[1, 1]) > 1e-9 * transfer_s:
        v_start[1] = miss[1] / rv[1, 1]
    elif abs(miss[1]) > 1e-9 * max(1.0, float(np.linalg.norm(rho_f))):
        raise ValueError(f"the cross-track target cannot be reached in {transfer_s} s (n t a multiple of pi)")
    dv1 = v_start - v0
    v_arrive = phi[3:6, 0:3] @ rho0 + phi[3:6, 3:6] @ v_start
    return dv1, v_f - v_arrive
