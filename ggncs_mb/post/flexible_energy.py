"""Energies and powers of a central body with rigid and flexible appendages (no exudyn).

From the central body's state (v, omega in its node frame B) and the modal coordinates of each
flexible appendage, with the data the builder used (grid positions and translational mode shapes
in B, lumped grid masses, modal stiffness and damping):

- kinetic energy: 1/2 m v^2 + 1/2 omega.J omega of the central body; 1/2 m |v + omega x c|^2 +
  1/2 omega.J_c omega of each rigid appendage; 1/2 sum_k m_k |v + omega x (x_k + u_k) + u_k'|^2 over
  the grids of each flexible appendage (u = Psi eta, the translational model the FFRF body uses);
- elastic energy 1/2 sum k_i eta_i^2; elastic power -sum k_i eta_i eta_i'; damping power
  -sum d_i eta_i'^2; external power torque_B . omega_B + force . v.
The power balance: d(T)/dt = P_external + P_elastic + P_damping, i.e. d(T + V)/dt = P_external + P_damping.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..frames.rotation import cross

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class RigidPart:
    mass: float
    com_B: FloatArray  # from the node
    inertia_cm_B: FloatArray


@dataclass(frozen=True)
class FlexiblePart:
    grid_masses: FloatArray  # (N,)
    positions_B: FloatArray  # (N, 3)
    shapes_B: FloatArray  # (m, N, 3)
    stiffness: FloatArray  # (m,)
    damping: FloatArray  # (m,)


def kinetic_energy_parts(v_B: FloatArray, omega_B: FloatArray, rigid: list[RigidPart],
                         flexible: list[tuple[FlexiblePart, FloatArray, FloatArray]]) -> tuple[float, float, float]:
    """(total, rigid-motion part, modal-rate part) of the kinetic energy (J), in one pass: the total;
    the same with the modal rates set to zero; 1/2 sum m |u'|^2 alone. ``flexible`` pairs each part
    with its (eta, eta_dot)."""
    total = rigid_motion = elastic = 0.0
    for part in rigid:
        v_c = v_B + cross(omega_B, part.com_B)
        value = 0.5 * part.mass * float(v_c @ v_c) + 0.5 * float(omega_B @ part.inertia_cm_B @ omega_B)
        total += value
        rigid_motion += value
    for part, eta, eta_dot in flexible:
        m, n = part.shapes_B.shape[:2]
        flat = part.shapes_B.reshape(m, 3 * n)
        u = (eta @ flat).reshape(n, 3)
        u_dot = (eta_dot @ flat).reshape(n, 3)
        base = v_B + cross(omega_B, part.positions_B + u)
        moving = base + u_dot
        total += 0.5 * float(part.grid_masses @ np.einsum("ij,ij->i", moving, moving))
        rigid_motion += 0.5 * float(part.grid_masses @ np.einsum("ij,ij->i", base, base))
        elastic += 0.5 * float(part.grid_masses @ np.einsum("ij,ij->i", u_dot, u_dot))
    return total, rigid_motion, elastic


def elastic_energy(part: FlexiblePart, eta: FloatArray) -> float:
    return 0.5 * float(np.sum(part.stiffness * eta * eta))


def elastic_power(part: FlexiblePart, eta: FloatArray, eta_dot: FloatArray) -> float:
    return -float(np.sum(part.stiffness * eta * eta_dot))


def damping_power(part: FlexiblePart, eta_dot: FloatArray) -> float:
    return -float(np.sum(part.damping * eta_dot * eta_dot))


def mass_properties(rigid: list[RigidPart], flexible: list[tuple[FlexiblePart, FloatArray]]
                    ) -> tuple[float, FloatArray, FloatArray]:
    """Total mass (kg), centre of mass (m, node frame) and inertia about it (kg m^2) of the deformed system.

    ``flexible`` pairs each part with its modal coordinates; the grids sit at x_k + Psi eta (the
    translational model the FFRF body holds, so no grid rotational inertia).
    """
    masses, points, inertias = [], [], []
    for part in rigid:
        masses.append(np.array([part.mass]))
        points.append(part.com_B[None, :])
        inertias.append(part.inertia_cm_B)
    for part, eta in flexible:
        masses.append(part.grid_masses)
        points.append(part.positions_B + np.einsum("i,ikl->kl", eta, part.shapes_B))
    m = np.concatenate(masses)
    p = np.vstack(points)
    total = float(m.sum())
    com = (m[:, None] * p).sum(axis=0) / total
    d = p - com
    inertia = np.einsum("k,kij->ij", m, np.einsum("ki,ki->k", d, d)[:, None, None] * np.eye(3)
                        - np.einsum("ki,kj->kij", d, d)) + sum(inertias)
    return total, com, inertia
