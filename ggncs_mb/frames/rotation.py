"""Rotation-matrix helpers and Euler angles in all twelve sequences.

Matrices are passive (frame transformations): ``C_BI`` takes I components to B components.
The elementary rotations are those of the aerospace textbooks (Wertz, Wie, Schaub & Junkins)::

    C1(a) = [[1, 0, 0], [0, cos a, sin a], [0, -sin a, cos a]]

An Euler sequence "321" with angles (psi, theta, phi) means: turn I about its axis 3 by psi, the
result about its new axis 2 by theta, that about its new axis 1 by phi, so that
``C_BI = C1(phi) @ C2(theta) @ C3(psi)``. The angles are given in the order they are applied.
"""

from __future__ import annotations

import warnings

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

FloatArray = NDArray[np.float64]

EULER_SEQUENCES: tuple[str, ...] = (
    "121", "123", "131", "132", "212", "213", "231", "232", "312", "313", "321", "323",
)


def elementary_rotation(axis: int, angle_rad: ArrayLike) -> FloatArray:
    """Passive elementary rotation C_axis(angle) about axis 1, 2 or 3 (shape (3,3) or (N,3,3))."""
    if axis not in (1, 2, 3):
        raise ValueError(f"axis must be 1, 2 or 3, got {axis}")
    a = np.asarray(angle_rad, dtype=float)
    c, s = np.cos(a), np.sin(a)
    out = np.zeros((*a.shape, 3, 3))
    i = axis - 1
    j, k = (i + 1) % 3, (i + 2) % 3
    out[..., i, i] = 1.0
    out[..., j, j] = c
    out[..., k, k] = c
    out[..., j, k] = s
    out[..., k, j] = -s
    return out


def cross(a: ArrayLike, b: ArrayLike) -> FloatArray:
    """a x b over the last axis; written out because numpy.cross costs some 20 us on 3-vectors."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def cross3(a: ArrayLike, b: ArrayLike) -> FloatArray:
    """a x b of two single 3-vectors in plain floats (2 us; :func:`cross` takes stacks, 10 us)."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def skew(v: ArrayLike) -> FloatArray:
    """Cross-product matrix: skew(a) @ b == cross(a, b)."""
    v = np.asarray(v, dtype=float)
    out = np.zeros((*v.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def orthonormalize(C: ArrayLike) -> FloatArray:
    """Nearest proper rotation matrix (polar decomposition via SVD)."""
    u, _, vt = np.linalg.svd(np.asarray(C, dtype=float))
    d = np.sign(np.linalg.det(u @ vt))
    u[..., :, -1] *= d[..., None] if np.ndim(d) else d
    return u @ vt


def is_rotation_matrix(C: ArrayLike, tol: float = 1e-9) -> bool:
    """True when C is orthonormal with determinant +1 to within ``tol``."""
    C = np.asarray(C, dtype=float)
    eye = np.eye(3)
    return bool(np.allclose(C @ np.swapaxes(C, -1, -2), eye, atol=tol)
                and np.allclose(np.linalg.det(C), 1.0, atol=tol))


def _check_sequence(sequence: str) -> str:
    if sequence not in EULER_SEQUENCES:
        raise ValueError(f"Euler sequence must be one of {', '.join(EULER_SEQUENCES)}; got {sequence!r}")
    return sequence


def _scipy_axes(sequence: str) -> str:
    # Intrinsic (upper-case) axes: scipy builds the active matrix C_IB = R_a(t1) R_b(t2) R_c(t3),
    # whose transpose is the passive product C_c(t3) C_b(t2) C_a(t1) = C_BI.
    return "".join("XYZ"[int(c) - 1] for c in sequence)


def euler_to_matrix(sequence: str, angles_rad: ArrayLike) -> FloatArray:
    """C_BI of the Euler sequence (e.g. "321") and its three angles in the order applied."""
    rot = Rotation.from_euler(_scipy_axes(_check_sequence(sequence)), np.asarray(angles_rad, dtype=float))
    return np.swapaxes(rot.as_matrix(), -1, -2)


def matrix_to_euler(sequence: str, C_BI: ArrayLike) -> FloatArray:
    """Euler angles (rad, order applied) of C_BI.

    At a singular attitude (gimbal lock) only a sum or difference of two angles is defined; scipy
    then picks one split of it and this function returns that without its warning.
    """
    C_IB = np.swapaxes(np.asarray(C_BI, dtype=float), -1, -2)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Gimbal lock detected")
        return Rotation.from_matrix(C_IB).as_euler(_scipy_axes(_check_sequence(sequence)))


def euler_to_quat(sequence: str, angles_rad: ArrayLike) -> FloatArray:
    """Attitude quaternion q_IB (scalar first, q0 >= 0) of B reached from I by the Euler sequence."""
    from .quaternion import matrix_to_quat

    return matrix_to_quat(np.swapaxes(euler_to_matrix(sequence, angles_rad), -1, -2))


def quat_to_euler(sequence: str, q_IB: ArrayLike) -> FloatArray:
    """Euler angles (rad, order applied) of the attitude q_IB."""
    from .quaternion import quat_to_matrix

    return matrix_to_euler(sequence, np.swapaxes(quat_to_matrix(q_IB), -1, -2))
