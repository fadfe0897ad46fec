"""The docked stack's mass properties: a system-level channel group (``SystemGroup``) per link that can be
captured (a link with a ``state`` channel: the docking link).

Channels, stored with the link's own (under the chaser, ``link_<name>_stack_...``):

- ``stack_mass`` (kg): both spacecraft, appendages and wheels included;
- ``stack_com_I`` (m, I): the stack's centre of mass, as ``position_I`` is given (from the central body's
  centre, exudyn's frame already turned back to I);
- ``stack_com_G`` (m, the target's G): the same point in the target's geometric frame, as the target's own
  ``system_com_G``;
- ``stack_inertia_I`` and ``stack_inertia_G`` (kg m^2, xx, yy, zz, xy, xz, yz): the inertia tensor about the
  stack's centre of mass, in I and in the target's G axes (its B axes: B is G moved to the central body's
  centre of mass).

They are NaN while the link is free: no stack exists then, and the two free bodies' inertia about their
joint centre of mass changes with their separation without meaning anything for either (a user comparing
before and after would be misled by it). From capture on (``state`` 1 or 2) they are the parallel-axis sum
of the two spacecraft (Steiner: J_c = sum_k C_IBk J_k C_IBk^T + m_k (|d_k|^2 E - d_k d_k^T), d_k = c_k - c):
each spacecraft's own centre of mass and inertia about it as its build's channels give them at that instant
(``system_com_G``, ``system_inertia_G``: appendages deformed and turned; the wheels' spin inertia, which the
node and joints builds' channel leaves out, added here), or for a lone rigid central body its centre of mass
and inertia (after a burn, that of the propellant left: ``propellant_mass`` and the engines'
``engine_NAME_propellant_kg``), its mass the ``mass`` channel when thrusters or engines change it.
Derived per output batch from the rows (numpy, no exudyn read).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .channels import ChannelSpec

FloatArray = NDArray[np.float64]
_SIX = ([0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2])  # xx, yy, zz, xy, xz, yz of a 3x3 tensor


@dataclass(frozen=True)
class PartMass:
    """What the stack channels need of one spacecraft beside its rows: its central body's centre of mass
    in G (``com_G``, m), its mass as built (kg; used without a ``mass`` row), the central body's inertia
    about its centre of mass (kg m^2, B; used without a ``system_inertia_G`` row), the inertia the
    ``system_inertia_G`` channel leaves out (the gyrostat wheels' spin, B) and, with a propellant tank, the
    central body's (mass, inertia) of the propellant left (the thrusters' kg and each engine's, ``engines``
    naming them: their ``engine_NAME_propellant_kg`` rows)."""

    com_G: FloatArray
    mass: float
    hub_inertia_B: FloatArray
    extra_inertia_B: FloatArray
    tank: Callable[..., tuple[float, FloatArray]] | None = None
    engines: tuple[str, ...] = ()


@dataclass(frozen=True)
class StackLink:
    """A link whose stack is output: its name, the spacecraft its channels are under (the chaser), the target."""

    name: str
    owner: str
    target: str


def _matrices(q: FloatArray) -> FloatArray:
    """C_IB (K, 3, 3) of scalar-first unit quaternions q_IB (K, 4)."""
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
                     np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
                     np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1)], axis=1)


def _tensor(six: FloatArray) -> FloatArray:
    """(K, 3, 3) from (K, 6) xx, yy, zz, xy, xz, yz."""
    xx, yy, zz, xy, xz, yz = six.T
    return np.stack([np.stack([xx, xy, xz], -1), np.stack([xy, yy, yz], -1), np.stack([xz, yz, zz], -1)], axis=1)


def parallel_axis_sum(masses: Sequence[FloatArray], coms_I: Sequence[FloatArray], inertias_I: Sequence[FloatArray]
                      ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Mass (K,), centre of mass (K, 3) and inertia about it (K, 3, 3) of parts with masses (K,), centres of
    mass (K, 3) and inertias about their own centres (K, 3, 3), all in one frame."""
    mass = sum(masses)
    com = sum(m[:, None] * c for m, c in zip(masses, coms_I, strict=True)) / mass[:, None]
    inertia = np.zeros((len(mass), 3, 3))
    for m, c, J in zip(masses, coms_I, inertias_I, strict=True):
        d = c - com
        inertia += J + m[:, None, None] * (np.einsum("ki,ki->k", d, d)[:, None, None] * np.eye(3)
                                           - np.einsum("ki,kj->kij", d, d))
    return mass, com, inertia


class StackOutputs:
    """The stack channels (module docstring) of every link in ``links``; ``parts``: by spacecraft name."""

    def __init__(self, links: Sequence[StackLink], parts: dict[str, PartMass]) -> None:
        self.links = list(links)
        self.parts = dict(parts)

    @staticmethod
    def specs(target: str) -> list[ChannelSpec]:
        frame = f"G of {target}"
        return [
            ChannelSpec("stack_mass", 1, "kg", "", "mass of the docked stack (NaN while the link is free)"),
            ChannelSpec("stack_com_I", 3, "m", "I", "centre of mass of the docked stack (NaN while free)"),
            ChannelSpec("stack_com_G", 3, "m", frame, f"centre of mass of the docked stack in {target}'s G"),
            ChannelSpec("stack_inertia_I", 6, "kg m^2", "I", "inertia of the docked stack about its centre of "
                        "mass: xx, yy, zz, xy, xz, yz (NaN while free)"),
            ChannelSpec("stack_inertia_G", 6, "kg m^2", frame, f"the same in {target}'s G (= B) axes"),
        ]

    def channels(self) -> dict[str, list[ChannelSpec]]:
        out: dict[str, list[ChannelSpec]] = {}
        for link in self.links:
            out.setdefault(link.owner, []).extend(
                ChannelSpec(f"link_{link.name}_{c.name}", c.width, c.unit, c.frame, c.description)
                for c in self.specs(link.target))
        return out

    def part(self, name: str, rows: list[dict[tuple[str, str], FloatArray]]
             ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Spacecraft ``name``'s mass (K,), centre of mass (K, 3, I), inertia about it (K, 3, 3, I) and C_IB."""
        info = self.parts[name]

        def column(channel: str) -> FloatArray:
            return np.array([row[(name, channel)] for row in rows], dtype=float)

        C_IB = _matrices(column("q_IB"))
        mass = column("mass")[:, 0] if (name, "mass") in rows[0] else np.full(len(rows), info.mass)
        if (name, "system_inertia_G") in rows[0]:
            com_G = column("system_com_G")
            inertia_B = _tensor(column("system_inertia_G")) + info.extra_inertia_B
        else:
            com_G = np.broadcast_to(info.com_G, (len(rows), 3))
            thrusters = (name, "propellant_mass") in rows[0]
            if info.tank is not None and (thrusters or info.engines):
                p = column("propellant_mass")[:, 0] if thrusters else np.zeros(len(rows))
                engines = np.array([[row[(name, f"engine_{e}_propellant_kg")][0] for e in info.engines]
                                    for row in rows]).reshape(len(rows), len(info.engines))
                inertia_B = np.array([info.tank(float(pk), list(ek))[1] for pk, ek in zip(p, engines, strict=True)])
            else:
                inertia_B = np.broadcast_to(info.hub_inertia_B, (len(rows), 3, 3))
        com_I = column("position_I") + np.einsum("kij,kj->ki", C_IB, com_G - info.com_G)
        return mass, com_I, np.einsum("kij,kjl,kml->kim", C_IB, inertia_B, C_IB), C_IB

    def derive(self, times: FloatArray, rows: list[dict[tuple[str, str], FloatArray]]
               ) -> dict[tuple[str, str], FloatArray]:
        out: dict[tuple[str, str], FloatArray] = {}
        if not rows:
            return out
        for link in self.links:
            free = np.array([row[(link.owner, f"link_{link.name}_state")][0] == 0.0 for row in rows])
            target = self.part(link.target, rows)
            chaser = self.part(link.owner, rows)
            mass, com_I, inertia_I = parallel_axis_sum(*zip(target[:3], chaser[:3], strict=True))
            C_IB = target[3]
            com_G = self.parts[link.target].com_G + np.einsum(
                "kji,kj->ki", C_IB, com_I - np.array([row[(link.target, "position_I")] for row in rows]))
            inertia_G = np.einsum("kji,kjl,klm->kim", C_IB, inertia_I, C_IB)
            values = {"stack_mass": mass[:, None], "stack_com_I": com_I, "stack_com_G": com_G,
                      "stack_inertia_I": inertia_I[:, _SIX[0], _SIX[1]],
                      "stack_inertia_G": inertia_G[:, _SIX[0], _SIX[1]]}
            for key, value in values.items():
                value = np.array(value, dtype=float)
                value[free] = np.nan
                out[(link.owner, f"link_{link.name}_{key}")] = value
        return out
