"""Spacecraft builds: the ways exudyn can hold one spacecraft, one module each, behind one protocol.

- :mod:`.base`: the protocol (:class:`~.base.SpacecraftBuild`), the ports a link or a load attaches
  to (:class:`~.base.Ports`) and what every build is given (:class:`~.base.BuildContext`).
- :mod:`.choice`: :func:`~.choice.choose_build`, the one place that decides which build a vehicle
  gets, and why (pure: the scenario's checks use it too).
- :mod:`.node`: appendages on fixed and locked joints share the central body's node.
- :mod:`.tree`: moving rigid appendages and wheels: one kinematic tree, minimal coordinates.
- :mod:`.joints`: a flexible appendage and a moving joint: bodies on revolute joints.
- :mod:`.gyrostat`: wheels beside flexible appendages, a component of the node and joints builds
  (it adds the wheels' spin to the central body whichever way that body's appendages are held;
  it holds no body of its own, so it is not a build).

A new build is one module with a class following :class:`~.base.SpacecraftBuild`, a line in
:data:`BUILDS` and a case in :func:`~.choice.choose_build`.
"""

from __future__ import annotations

import importlib

from .choice import BuildChoice, choose_build

# build kind -> "module:class" (imported when first used: the scenario's checks import this package
# for choose_build, and must not import exudyn)
BUILDS: dict[str, str] = {
    "node": "ggncs_mb.builds.node:NodeBuild",
    "tree": "ggncs_mb.builds.tree:TreeBuild",
    "joints": "ggncs_mb.builds.joints:JointsBuild",
}


def build_class(kind: str) -> type:
    """The class of the build registered as ``kind``."""
    module, _, name = BUILDS[kind].partition(":")
    return getattr(importlib.import_module(module), name)


__all__ = ["BUILDS", "BuildChoice", "build_class", "choose_build"]
