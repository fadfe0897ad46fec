"""Forward kinematics of a kinematic tree in numpy, at many instants at once (no exudyn).

The same kinematics as exudyn's ``ObjectKinematicTree`` (Featherstone's conventions as its
documentation gives them): link i's joint frame is its parent's link frame moved by the constant
offset (in the parent's axes) and turned by the constant transformation T_i; a revolute joint then
turns it by q_i about the joint axis, a prismatic joint moves it by q_i along that axis. The outputs
read the tree's state through this instead of one exudyn sensor call per link and quantity (4 us
each); tests/test_joints.py checks it against exudyn's sensors.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..frames.rotation import cross

FloatArray = NDArray[np.float64]


def axis_rotations(axis: int, angle: FloatArray) -> FloatArray:
    """(K, 3, 3) rotation matrices by ``angle`` (K,) about the coordinate axis 0, 1 or 2."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros((len(angle), 3, 3))
    j, k = (axis + 1) % 3, (axis + 2) % 3
    out[:, axis, axis] = 1.0
    out[:, j, j] = c
    out[:, k, k] = c
    out[:, j, k] = -s
    out[:, k, j] = s
    return out


def link_frames(layout, base_rotation: FloatArray, q: FloatArray, q_t: FloatArray, base_link: int
                ) -> list[tuple[FloatArray, FloatArray, FloatArray, FloatArray]]:
    """Per link: (C_FL (K, 3, 3), origin in F (K, 3), angular velocity in F (K, 3), origin velocity
    in F (K, 3)) at K instants, from the coordinates ``q`` and rates ``q_t`` (K, n) and the base
    rotation C_FR (K, 3, 3) that link ``base_link`` uses as its transformation."""
    count = len(q)
    frames: list[tuple[FloatArray, FloatArray, FloatArray, FloatArray]] = []
    identity = np.broadcast_to(np.eye(3), (count, 3, 3))
    zero = np.zeros((count, 3))
    for i, parent in enumerate(layout.parents):
        C_p, p_p, w_p, v_p = (identity, zero, zero, zero) if parent < 0 else frames[parent]
        transformation = base_rotation if i == base_link else layout.transformations[i]
        C_joint = C_p @ transformation
        arm = C_p @ layout.offsets[i]
        origin = p_p + arm
        v_origin = v_p + cross(w_p, arm)
        axis_F = C_joint[:, :, layout.axes[i]]
        if layout.prismatic[i]:
            frames.append((C_joint, origin + axis_F * q[:, i, None], w_p,
                           v_origin + axis_F * q_t[:, i, None] + cross(w_p, axis_F * q[:, i, None])))
        else:
            frames.append((C_joint @ axis_rotations(layout.axes[i], q[:, i]), origin,
                           w_p + axis_F * q_t[:, i, None], v_origin))
    return frames


def point_states(frame: tuple[FloatArray, FloatArray, FloatArray, FloatArray], local: FloatArray
                 ) -> tuple[FloatArray, FloatArray]:
    """Position and velocity in F (K, 3) of a point fixed at ``local`` in a link's frame."""
    C, origin, omega, v_origin = frame
    arm = C @ np.asarray(local, dtype=float)
    return origin + arm, v_origin + cross(omega, arm)
