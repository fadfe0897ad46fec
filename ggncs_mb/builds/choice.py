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

    A vehicle with docking ports is a docking party: a link needs rigid-body markers on both
    spacecraft, and a kinematic tree cannot carry one. Its links move in a frame F that falls with
    the spacecraft's centre of mass C, a point mass of its own that carries the orbit; a link force on
    a tree marker (a ``MarkerKinematicTreeRigid``) would act in F only, and C would not feel it (no
    exudyn item applies one force to both at every stage). So a docking party that would be a tree
    gets the joints build when it has moving joints (maximal coordinates, generalized-alpha; each
    moving rigid appendage a rigid body on a revolute joint) and the node build with its wheels as a
    gyrostat when it has wheels alone (explicit solvers stay usable). Measured (this machine, idle;
    the hinged-panel pair of tests/test_docking_parties.py, 1 ms steps): the joints build with the
    link, generalized-alpha, 43 us per step; the tree with the link's seven connectors on its hub
    marker (a ``MarkerKinematicTreeRigid``), RK44, 340 us (57 without the link); a rigid pair, RK44,
    42 us with the link and 5 us without. So a tree port would be the slower as well as the wrong
    choice.
    """
    moving = [a for a in vehicle.appendages if a.joint.moves]
    flexible = [a for a in vehicle.appendages if a.type == "flexible"]
    wheels = list(vehicle.wheels)
    ports = list(getattr(vehicle, "docking_ports", []))
    ports += [p for p in getattr(vehicle, "parachutes", []) if p.canopy is not None]  # a riser needs a node too
    if (wheels or moving) and not flexible and ports:
        party = (f"docking ports or parachute canopies ({_names(ports)}) need rigid-body markers, which a "
                 "kinematic tree (moving in a frame that falls with its centre of mass) cannot carry")
        if moving:
            return BuildChoice("joints", f"moving joints ({_names(moving)}) and {party}: bodies on revolute joints "
                                         "(maximal coordinates, generalized-alpha)"
                               + (f"; wheels as a gyrostat on the central body ({_names(wheels)})" if wheels else ""))
        return BuildChoice("node", f"wheels ({_names(wheels)}) and {party}: the wheels as a gyrostat on the central "
                                   "body's node (explicit solvers)")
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
        canopies = [p for p in getattr(vehicle, "parachutes", []) if p.canopy is not None]
        on_risers = f" and its parachute canopies on risers ({_names(canopies)})" if canopies else ""
        return BuildChoice("node", "a single rigid body" + on_risers)
    reason = (f"appendages ({_names(vehicle.appendages)}) on fixed or locked joints share the central body's node"
              if vehicle.appendages else "no appendages")
    if wheels:
        reason += f"; wheels as a gyrostat on the central body, beside flexible appendages ({_names(wheels)})"
    return BuildChoice("node", reason)
