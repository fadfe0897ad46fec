"""Energies, powers and mass properties of a central body with rigid and flexible appendages (no
exudyn), at many instants at once (the run derives them per batch of output samples).

From the central body's state (v, omega in its node frame B) and the modal coordinates of each
flexible appendage, with the data the builder used (the FFRF body's points n: the grids and the offset
points that hold their rotary inertia, :mod:`ggncs_mb.flexible.point_masses`; positions x_n and
translational mode shapes Psi_in in B, point masses m_n, modal stiffness and damping):

- kinetic energy: 1/2 m v^2 + 1/2 omega.J omega of the central body; 1/2 m |v + omega x c|^2 +
  1/2 omega.J_c omega of each rigid appendage; 1/2 sum_n m_n |v + omega x (x_n + u_n) + u_n'|^2 over
  the points of each flexible appendage (u = Psi eta, the model the FFRF body uses; the offset points make
  it the grids' translations and, through the linear field of their rotations, their rotary inertia);
- elastic energy 1/2 sum k_i eta_i^2; elastic power -sum k_i eta_i eta_i'; damping power
  -sum d_i eta_i'^2; external power torque_B . omega_B + force . v.
The power balance: d(T)/dt = P_external + P_elastic + P_damping, i.e. d(T + V)/dt = P_external + P_damping.

The sums over the grids are expanded in the modal coordinates once per appendage
(:class:`ModalInvariants`: the usual FFRF inertia invariants), so that an instant costs O(modes^2)
and not O(grids): the seed's wing has 273 grids and 9 modes.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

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
class ModalInvariants:
    """Sums over the grids of a flexible part (m_n, x_n, Psi_in as in the module's docstring):
    mass = sum m; s0 = sum m x; s1[i] = sum m Psi_i; q0 = sum m x x^T; a[i] = sum m x Psi_i^T;
    b[i, j] = sum m Psi_i Psi_j^T; c[i] = sum m x cross Psi_i; d[i, j] = sum m Psi_i cross Psi_j;
    g[i, j] = sum m Psi_i . Psi_j."""

    mass: float
    s0: FloatArray  # (3,)
    s1: FloatArray  # (m, 3)
    q0: FloatArray  # (3, 3)
    a: FloatArray  # (m, 3, 3)
    b: FloatArray  # (m, m, 3, 3)
    c: FloatArray  # (m, 3)
    d: FloatArray  # (m, m, 3)
    g: FloatArray  # (m, m)

    @classmethod
    def of(cls, masses: FloatArray, x: FloatArray, psi: FloatArray) -> ModalInvariants:
        """From the point masses (N,), positions (N, 3) and shapes (m, N, 3), by matrix products (the
        seed's wings have 1911 points with their offset points): the cross-product sums c and d are
        the antisymmetric parts of a and b."""
        m = psi.shape[0]
        mx = masses[:, None] * x
        m_psi = masses[None, :, None] * psi
        flat = psi.transpose(1, 0, 2).reshape(len(masses), 3 * m)  # (N, 3m)
        b = (m_psi.transpose(0, 2, 1).reshape(3 * m, -1) @ flat).reshape(m, 3, m, 3).transpose(0, 2, 1, 3)
        a = (mx.T @ flat).reshape(3, m, 3).transpose(1, 0, 2)

        def axial(t: FloatArray) -> FloatArray:  # sum u x v from sum u v^T over the last two axes
            return np.stack([t[..., 1, 2] - t[..., 2, 1], t[..., 2, 0] - t[..., 0, 2], t[..., 0, 1] - t[..., 1, 0]],
                            axis=-1)

        return cls(float(masses.sum()), mx.sum(axis=0), m_psi.sum(axis=1), x.T @ mx, a, np.ascontiguousarray(b),
                   axial(a), axial(b), np.trace(b, axis1=2, axis2=3))

    def first_moment(self, eta: FloatArray) -> FloatArray:
        """(K, 3) sum m p over the deformed grids p = x + u."""
        return self.s0 + eta @ self.s1

    def second_moment(self, eta: FloatArray) -> FloatArray:
        """(K, 3, 3) sum m p p^T about the node origin."""
        linear = np.einsum("ki,iab->kab", eta, self.a)
        quadratic = (np.einsum("ki,kj->kij", eta, eta).reshape(len(eta), -1) @ self.b.reshape(-1, 9)).reshape(-1, 3, 3)
        return self.q0 + linear + np.swapaxes(linear, 1, 2) + quadratic


@dataclass(frozen=True)
class FlexiblePart:
    grid_masses: FloatArray  # (P,) the FFRF body's point masses (grids and offset points)
    positions_B: FloatArray  # (P, 3)
    shapes_B: FloatArray  # (m, P, 3)
    stiffness: FloatArray  # (m,)
    damping: FloatArray  # (m,)

    @cached_property
    def invariants(self) -> ModalInvariants:
        return ModalInvariants.of(self.grid_masses, self.positions_B, self.shapes_B)


def _inertia_of_second_moment(second: FloatArray) -> FloatArray:
    """sum m (|p|^2 I - p p^T) from sum m p p^T, (K, 3, 3)."""
    return np.trace(second, axis1=1, axis2=2)[:, None, None] * np.eye(3) - second


def kinetic_energy_parts(v_B: FloatArray, omega_B: FloatArray, rigid: list[RigidPart],
                         flexible: list[tuple[FlexiblePart, FloatArray, FloatArray]]
                         ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(total, rigid-motion part, modal-rate part) of the kinetic energy (J) at K instants at once:
    the total; the same with the modal rates set to zero; 1/2 sum m |u'|^2 alone. ``v_B`` and
    ``omega_B`` are (K, 3); ``flexible`` pairs each part with its (K, m) eta and eta_dot."""
    v_B = np.asarray(v_B, dtype=float)
    omega_B = np.asarray(omega_B, dtype=float)
    total = np.zeros(len(v_B))
    rigid_motion = np.zeros(len(v_B))
    elastic = np.zeros(len(v_B))
    for part in rigid:
        v_c = v_B + cross(omega_B, part.com_B)
        value = 0.5 * part.mass * np.einsum("ki,ki->k", v_c, v_c) + 0.5 * np.einsum(
            "ki,ij,kj->k", omega_B, part.inertia_cm_B, omega_B)
        total += value
        rigid_motion += value
    for part, eta, eta_dot in flexible:
        inv = part.invariants
        # rigid motion: 1/2 M v^2 + v . (omega x s) + 1/2 omega . J omega
        s = inv.first_moment(eta)
        J = _inertia_of_second_moment(inv.second_moment(eta))
        motion = (0.5 * inv.mass * np.einsum("ki,ki->k", v_B, v_B) + np.einsum("ki,ki->k", v_B, cross(omega_B, s))
                  + 0.5 * np.einsum("ki,kij,kj->k", omega_B, J, omega_B))
        # coupling of the modal rates: v . sum m u' + omega . sum m p x u'
        p_cross_u_dot = eta_dot @ inv.c + np.einsum("ki,kj,ija->ka", eta, eta_dot, inv.d)
        coupling = np.einsum("ki,ki->k", v_B, eta_dot @ inv.s1) + np.einsum("ki,ki->k", omega_B, p_cross_u_dot)
        modal = 0.5 * np.einsum("ki,ij,kj->k", eta_dot, inv.g, eta_dot)
        total += motion + coupling + modal
        rigid_motion += motion
        elastic += modal
    return total, rigid_motion, elastic


def elastic_energy(part: FlexiblePart, eta: FloatArray) -> FloatArray:
    """1/2 sum k_i eta_i^2 (J) over the last axis of ``eta``."""
    return 0.5 * np.sum(part.stiffness * eta * eta, axis=-1)


def elastic_power(part: FlexiblePart, eta: FloatArray, eta_dot: FloatArray) -> FloatArray:
    return -np.sum(part.stiffness * eta * eta_dot, axis=-1)


def damping_power(part: FlexiblePart, eta_dot: FloatArray) -> FloatArray:
    return -np.sum(part.damping * eta_dot * eta_dot, axis=-1)


def moments(rigid: list[RigidPart], flexible: list[tuple[FlexiblePart, FloatArray]], count: int | None = None
            ) -> tuple[float, FloatArray, FloatArray, FloatArray]:
    """Mass (kg), first moment sum m p (K, 3) and second moment sum m p p^T (K, 3, 3) about the node
    origin, and the rigid parts' own inertias (3, 3), of the parts at K instants (``flexible`` pairs
    each part with its (K, m) modal coordinates; its grids at x + Psi eta; ``count``: K when no part
    is flexible, 1 by default)."""
    count = len(flexible[0][1]) if flexible else (count or 1)
    mass = sum(part.mass for part in rigid) + sum(part.invariants.mass for part, _ in flexible)
    first = np.zeros((count, 3))
    second = np.zeros((count, 3, 3))
    own = np.zeros((3, 3))
    for part in rigid:
        first += part.mass * part.com_B
        second += part.mass * np.outer(part.com_B, part.com_B)
        own += part.inertia_cm_B
    for part, eta in flexible:
        first += part.invariants.first_moment(eta)
        second += part.invariants.second_moment(eta)
    return float(mass), first, second, own


def about_centre(mass: float | FloatArray, first: FloatArray, second: FloatArray, own: FloatArray
                 ) -> tuple[FloatArray, FloatArray]:
    """Centre of mass (K, 3) and inertia about it (K, 3, 3) from :func:`moments` (``mass`` scalar or (K,))."""
    mass = np.broadcast_to(np.asarray(mass, dtype=float), (len(first),))
    com = first / mass[:, None]
    return com, _inertia_of_second_moment(second - mass[:, None, None] * np.einsum("ki,kj->kij", com, com)) + own


def momenta(v_B: FloatArray, omega_B: FloatArray, rigid: list[RigidPart],
            flexible: list[tuple[FlexiblePart, FloatArray, FloatArray]]) -> tuple[FloatArray, FloatArray]:
    """Linear momentum sum m v_p and angular momentum about the node origin sum (m p x v_p + J omega)
    of the parts at K instants (both (K, 3), B); for a flexible part
    s x v + J(eta) omega + sum m p x u' from its invariants."""
    linear = np.zeros((len(v_B), 3))
    angular = np.zeros((len(v_B), 3))
    for part in rigid:
        v_c = v_B + cross(omega_B, part.com_B)
        linear += part.mass * v_c
        angular += part.mass * cross(part.com_B, v_c) + omega_B @ part.inertia_cm_B.T
    for part, eta, eta_dot in flexible:
        inv = part.invariants
        s = inv.first_moment(eta)
        J = _inertia_of_second_moment(inv.second_moment(eta))
        linear += inv.mass * v_B + cross(omega_B, s) + eta_dot @ inv.s1
        angular += (cross(s, v_B) + np.einsum("kij,kj->ki", J, omega_B) + eta_dot @ inv.c
                    + np.einsum("ki,kj,ija->ka", eta, eta_dot, inv.d))
    return linear, angular


def mass_properties(rigid: list[RigidPart], flexible: list[tuple[FlexiblePart, FloatArray]]
                    ) -> tuple[float, FloatArray, FloatArray]:
    """Total mass (kg), centre of mass (K, 3; m, node frame) and inertia about it (K, 3, 3; kg m^2)
    of the deformed system at K instants.

    ``flexible`` pairs each part with its (K, m) modal coordinates; the points sit at x_k + Psi eta
    (the model the FFRF body holds, the grids' rotary inertia in its offset points).
    """
    mass, first, second, own = moments(rigid, flexible)
    com, inertia = about_centre(mass, first, second, own)
    return mass, com, inertia
