"""Which build a vehicle gets, and why: the one place that decides it (pure, no exudyn)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class BuildChoice:
    """A build kind (a key of :data:`ggncs_mb.builds.BUILDS`) and the reason, in words."""

    kind: str
    reason: str


def _names(items: list[Any]) -> str:
    return ", ".join(repr(item.name) for item in items)


def choose_build(vehicle: Any) -> BuildChoice:
    """The build of ``vehicle`` (a :class:`ggncs_mb.scenario.schema.VehicleDefinition`).

    - 'tree' when it has moving joints or wheels and every appendage is rigid: one
      ``ObjectKinematicTree`` (minimal coordinates, explicit solvers hold its conservation);
    - 'joints' when an appendage moves and one is flexible: FFRF bodies attach to rigid-body nodes,
      not to tree links, so each moving appendage is a body on a revolute joint (maximal
      coordinates, generalized-alpha);
    - 'node' otherwise: fixed and locked appendages share the central body's node (no constraint,
      the cheapest); wheels beside flexible appendages make its central body a gyrostat.
    """
    moving = [a for a in vehicle.appendages if a.joint.moves]
    flexible = [a for a in vehicle.appendages if a.type == "flexible"]
    wheels = list(vehicle.wheels)
    if (wheels or moving) and not flexible:
        what = " and ".join(part for part in (f"moving joints ({_names(moving)})" if moving else "",
                                              f"wheels ({_names(wheels)})" if wheels else "") if part)
        return BuildChoice("tree", f"{what}, all appendages rigid: one kinematic tree (minimal coordinates, "
                                   "explicit solver)")
    if moving:
        return BuildChoice("joints", f"flexible appendages ({_names(flexible)}) and moving joints ({_names(moving)}): "
                                     "bodies on revolute joints (maximal coordinates, generalized-alpha)"
                           + (f"; wheels as a gyrostat on the central body ({_names(wheels)})" if wheels else ""))
    if not vehicle.appendages and not wheels:
        return BuildChoice("node", "a single rigid body")
    reason = (f"appendages ({_names(vehicle.appendages)}) on fixed or locked joints share the central body's node"
              if vehicle.appendages else "no appendages")
    if wheels:
        reason += f"; wheels as a gyrostat on the central body, beside flexible appendages ({_names(wheels)})"
    return BuildChoice("node", reason)
