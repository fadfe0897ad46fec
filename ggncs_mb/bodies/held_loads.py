"""Loads that a pure block computes at its own rate and exudyn holds constant in between.

Each held load is a built-in exudyn ``LoadForceVector`` (exudyn's global frame E, the force in I
turned by C_EI: :mod:`ggncs_mb.bodies.rigid`; at the centre of mass) and
``LoadTorqueVector`` (body frame) whose vectors the simulation sets between solver calls, so
nothing of Python runs inside a solver stage.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from numpy.typing import ArrayLike

from ..environment.perturbations import Perturbation


@dataclass
class HeldLoad:
    perturbation: Perturbation
    force_load: int
    torque_load: int | None  # None: a tree's summed torque load carries it (TreeSpacecraft.set_held_loads)
    force_I: np.ndarray
    torque_B: np.ndarray
    C_IE: np.ndarray = field(default_factory=lambda: np.eye(3))  # exudyn's global frame E in I
    point_B: np.ndarray = field(default_factory=lambda: np.zeros(3))  # where the force acts, from the body's origin

    def set(self, mbs: exu.MainSystem, force_I: ArrayLike, torque_B: ArrayLike) -> None:
        """The force (N, in I) and torque (N m, in B) from now on."""
        self.force_I = np.asarray(force_I, dtype=float)
        self.torque_B = np.asarray(torque_B, dtype=float)
        mbs.SetLoadParameter(self.force_load, "loadVector", (self.C_IE.T @ self.force_I).tolist())
        if self.torque_load is not None:
            mbs.SetLoadParameter(self.torque_load, "loadVector", self.torque_B.tolist())


def _frame(C_IE: ArrayLike | None) -> np.ndarray:
    return np.eye(3) if C_IE is None else np.asarray(C_IE, dtype=float)


def acts_on_mass(perturbation: object) -> bool:
    """Whether a held load is a field force on the whole mass (see :class:`Perturbation`)."""
    return bool(getattr(perturbation, "acts_on_mass", False))


def add_held_load(mbs: exu.MainSystem, body: int, perturbation: Perturbation,
                  system_com_B: ArrayLike = (0.0, 0.0, 0.0), C_IE: ArrayLike | None = None) -> HeldLoad:
    """A held load on the central body: its force at the body's centre of mass, or, for a field
    force, at the system's centre of mass ``system_com_B`` (from the body's, in B), so that a
    uniform field turns nothing about it."""
    at = list(map(float, system_com_B)) if acts_on_mass(perturbation) else [0.0, 0.0, 0.0]
    force = mbs.CreateForce(itemNumber=body, loadVector=[0.0, 0.0, 0.0], localPosition=at, bodyFixed=False)
    torque = mbs.CreateTorque(itemNumber=body, loadVector=[0.0, 0.0, 0.0], bodyFixed=True)
    return HeldLoad(perturbation, int(force), int(torque), np.zeros(3), np.zeros(3), _frame(C_IE),
                    np.asarray(at, dtype=float))


def add_held_load_on_tree(mbs: exu.MainSystem, com_body: int, perturbation: Perturbation) -> HeldLoad:
    """A held load of a tree-built spacecraft: its force on the centre-of-mass point; its torque
    joins the others in the tree's one torque load. A surface force also acts on the central body
    inside the tree (:meth:`TreeSpacecraft.set_held_loads`); a field force does not: it moves every
    link alike, which the falling frame F already does."""
    force = mbs.CreateForce(itemNumber=com_body, loadVector=[0.0, 0.0, 0.0], bodyFixed=False)
    return HeldLoad(perturbation, int(force), None, np.zeros(3), np.zeros(3))


@dataclass(frozen=True)
class ActuatorLoadSource:
    """Stands for the avionics' actuators as the source of a held load (they set it themselves)."""

    name: str = "actuators"

    def update_times(self, duration: float) -> np.ndarray:
        return np.zeros(0)


def add_actuator_load(mbs: exu.MainSystem, force_body: int, torque_body: int | None,
                      C_IE: ArrayLike | None = None) -> HeldLoad:
    """The held force (on ``force_body``, in I) and torque (on ``torque_body``, in B; None: a tree's
    summed torque load) of a spacecraft's actuators."""
    force = mbs.CreateForce(itemNumber=force_body, loadVector=[0.0, 0.0, 0.0], bodyFixed=False)
    torque = None
    if torque_body is not None:
        torque = int(mbs.CreateTorque(itemNumber=torque_body, loadVector=[0.0, 0.0, 0.0], bodyFixed=True))
    return HeldLoad(ActuatorLoadSource(), int(force), torque, np.zeros(3), np.zeros(3), _frame(C_IE))


def held_loads_power(sc, v_I: np.ndarray, omega_B: np.ndarray, C_IB: np.ndarray,
                     v_com_I: np.ndarray | None = None) -> float:
    """Power (W) of every held load on spacecraft ``sc`` now: the environment's and the actuators'.

    A force (in I) does work at the velocity of its point: the central body's origin moves at ``v_I``
    and turns at ``omega_B`` (B axes, ``C_IB`` from B to I), so a field force held at the system's
    centre of mass ``point_B`` off that origin (node build) moves at v_I + C_IB (omega_B x point_B);
    in a tree a field force acts on the centre-of-mass point alone, moving at ``v_com_I``. A torque
    (in B) acts on the central body. The wheels' motor torques are internal: they are not in it."""
    loads = list(sc.held_loads) + ([sc.actuator_load] if sc.actuator_load is not None else [])
    total = 0.0
    for load in loads:
        if v_com_I is not None and acts_on_mass(load.perturbation):
            velocity_I = v_com_I
        else:
            velocity_I = v_I + C_IB @ np.cross(omega_B, load.point_B) if np.any(load.point_B) else v_I
        total += float(load.torque_B @ omega_B) + float(load.force_I @ velocity_I)
    return total
