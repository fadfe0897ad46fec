"""Central gravity acting on a body at every solver stage, in exudyn's C++.

The point mass is an ``ObjectConnectorGravity`` between the planet (a ground marker at the origin
of I) and the body. The zonal terms are a ``CartesianSpringDamper`` between the same markers
whose force is a symbolic (C++) user function of the relative position r_I, recorded from
:func:`ggncs_mb.environment.gravity.zonal_perturbation_factors` with exudyn's symbolic reals.
Measured cost per evaluation (this machine): 3.6 us with J2 alone, about 7 us to J6.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import exudyn as exu
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.utilities import CartesianSpringDamper, ObjectConnectorGravity

from ..environment.gravity import PointMassGravity, ZonalGravity, zonal_perturbation_factors

# exudyn's connector wants masses and G; only their product G * m_planet = mu enters the force.
_G = 6.6743e-11


@dataclass
class CentralGravityItems:
    objects: list[int]
    keep_alive: list[Any] = field(default_factory=list)  # the symbolic expression trees
    zonal: int | None = None

    def set_mass(self, mbs: exu.MainSystem, mass: float, zonal_mass: float | None = None) -> None:
        """The attracted body's mass changed (a burn): its gravity follows (``zonal_mass``: the
        mass the zonal terms pull, when that is not ``mass``)."""
        mbs.SetObjectParameter(self.objects[0], "mass1", float(mass))
        if self.zonal is not None:
            zonal = mass if zonal_mass is None else zonal_mass
            mbs.SetObjectParameter(self.zonal, "stiffness", [float(zonal), 0.0, 0.0])


def add_central_gravity(mbs: exu.MainSystem, planet_marker: int, body_marker: int, body_mass: float,
                        gravity: PointMassGravity | ZonalGravity, zonal_marker: int | None = None,
                        zonal_mass: float | None = None) -> CentralGravityItems:
    """Attract the body (through its centre-of-mass marker) to the planet's centre (``planet_marker``).
    The zonal terms pull ``zonal_mass`` at ``zonal_marker`` when these are given (a spacecraft
    whose parts each get their own point-mass pull, :func:`add_point_mass_gravity`)."""
    zonal_marker = body_marker if zonal_marker is None else zonal_marker
    zonal_mass = body_mass if zonal_mass is None else zonal_mass
    point = mbs.AddObject(ObjectConnectorGravity(
        markerNumbers=[planet_marker, body_marker],
        mass0=gravity.mu / _G, mass1=body_mass, gravitationalConstant=_G))
    items = CentralGravityItems(objects=[point])
    if isinstance(gravity, ZonalGravity):
        esym = exu.symbolic

        def zonal_force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
            x, y, z = displacement[0], displacement[1], displacement[2]
            k, a, b = zonal_perturbation_factors(x, y, z, gravity.mu, gravity.radius, gravity.zonal_j,
                                                 gravity.pole_I, sqrt=esym.sqrt)
            position = esym.Vector([x, y, z])
            pole = esym.Vector([float(c) for c in gravity.pole_I])
            # A spring force f acts as -f on the second marker (the body): f = -m a. The body's mass is
            # read from the spring's (otherwise unused) stiffness[0] so that a burn can change it.
            return (position * a - pole * b) * (k * (-stiffness[0]))

        symbolic = CreateSymbolicUserFunction(mbs, zonal_force, "springForceUserFunction",
                                              itemTypeName="ObjectConnectorCartesianSpringDamper")
        zonal = mbs.AddObject(CartesianSpringDamper(
            markerNumbers=[planet_marker, zonal_marker], stiffness=[zonal_mass, 0.0, 0.0],
            springForceUserFunction=symbolic))
        items.objects.append(zonal)
        items.zonal = int(zonal)
        items.keep_alive.append(symbolic)
    return items


def add_point_mass_gravity(mbs: exu.MainSystem, planet_marker: int, marker: int, mass: float,
                           gravity: PointMassGravity | ZonalGravity) -> int:
    """The point-mass pull alone on ``mass`` at ``marker`` (a part of a spacecraft at its centre of mass)."""
    return int(mbs.AddObject(ObjectConnectorGravity(markerNumbers=[planet_marker, marker], mass0=gravity.mu / _G,
                                                    mass1=float(mass), gravitationalConstant=_G)))
