"""Orbit-based frames: the local vertical / local horizontal frame L (LVLH).

LVLH as in CCSDS and Basilisk's Hill-frame counterpart with z toward nadir: z_L = -r/|r|,
y_L = -h/|h| (opposite the orbital angular momentum), x_L = y_L x z_L (along the velocity for a
circular orbit). A nadir-pointing spacecraft holds C_BL constant.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .rotation import cross3

FloatArray = NDArray[np.float64]


def lvlh_frame(r_I: ArrayLike, v_I: ArrayLike, a_I: ArrayLike | None = None) -> tuple[FloatArray, FloatArray]:
    """C_LI and omega_L (rad/s, L relative to I, in L) of one orbit state r_I (m), v_I (m/s), in
    plain floats for the per-cycle paths of the flight software; a_I (m/s^2, I) adds the
    out-of-plane term of :func:`lvlh_angular_velocity` (None: left out)."""
    r = np.asarray(r_I, dtype=float)
    v = np.asarray(v_I, dtype=float)
    h = cross3(r, v)
    hn = math.sqrt(float(h @ h))
    rn2 = float(r @ r)
    z = -r / math.sqrt(rn2)
    y = -h / hn
    wz = 0.0 if a_I is None else math.sqrt(rn2) * float(np.asarray(a_I, dtype=float) @ y) / hn
    return np.array([cross3(y, z), y, z]), np.array([0.0, -hn / rn2, wz])


def lvlh_matrix(r_I: ArrayLike, v_I: ArrayLike) -> FloatArray:
    """C_LI (rows: x_L, y_L, z_L in I components) of the state r_I (m), v_I (m/s)."""
    r = np.asarray(r_I, dtype=float)
    v = np.asarray(v_I, dtype=float)
    if r.shape == (3,) and v.shape == (3,):  # one state: the per-cycle path of the guidance
        return lvlh_frame(r, v)[0]
    h = np.cross(r, v)
    z = -r / np.linalg.norm(r, axis=-1, keepdims=True)
    y = -h / np.linalg.norm(h, axis=-1, keepdims=True)
    x = np.cross(y, z)
    return np.stack([x, y, z], axis=-2)


def lvlh_angular_velocity(r_I: ArrayLike, v_I: ArrayLike, a_I: ArrayLike | None = None) -> FloatArray:
    """Angular velocity of L relative to I, in L components (rad/s).

    omega_L = [0, -|h|/r^2, 0] plus, when the acceleration a_I is given, the term r (a . y_L) / |h|
    about z_L (the radial axis) that an out-of-plane force adds (the orbital plane turns about r).
    """
    r = np.asarray(r_I, dtype=float)
    v = np.asarray(v_I, dtype=float)
    if r.shape == (3,) and v.shape == (3,) and (a_I is None or np.shape(a_I) == (3,)):
        return lvlh_frame(r, v, a_I)[1]
    h = np.cross(r, v)
    hn = np.linalg.norm(h, axis=-1)
    rn = np.linalg.norm(r, axis=-1)
    wz = np.zeros_like(rn)
    if a_I is not None:
        y = -h / hn[..., None]
        wz = rn * np.sum(np.asarray(a_I, dtype=float) * y, axis=-1) / hn
    return np.stack([np.zeros_like(rn), -hn / rn**2, wz], axis=-1)
