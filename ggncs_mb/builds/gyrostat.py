"""The wheels of a spacecraft whose appendages include a flexible one: gyrostat momenta on its
central body (a component of the node and joints builds, not a build: it holds no body of its own
and adds the wheels' spin to the central body whichever way that body's appendages are held).

The wheels' masses are rigid parts on the central body's node; their spin is a momentum about each
axis that a Python connector turns into the gyroscopic torque (:mod:`ggncs_mb.bodies.gyrostat_wheels`).
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from numpy.typing import NDArray

from ..bodies.appendages import RigidAppendageItems, add_rigid_appendage
from ..bodies.gyrostat_wheels import GyrostatWheels, add_gyrostat_wheels, wheel_rigid_parts
from ..bodies.rigid import RigidBodyItems
from ..outputs.channels import ChannelSpec
from .base import BuildContext, own_names

FloatArray = NDArray[np.float64]


def add_gyrostat(ctx: BuildContext, body: RigidBodyItems, vehicle, instance, omega_B: FloatArray, com_G: FloatArray
                 ) -> tuple[list[RigidAppendageItems], GyrostatWheels | None]:
    """The wheels' rigid parts on the central body's node and their spin as a gyrostat (none without wheels)."""
    if not vehicle.wheels:
        return [], None
    mbs = ctx.mbs
    prefix = f"{instance.name}/"  # unique exudyn names (builds.base.own_names)
    rigid = own_names([add_rigid_appendage(mbs, body.node, prefix + name, mass, inertia, np.zeros(3), r_BW, np.eye(3))
                       for name, mass, r_BW, inertia in wheel_rigid_parts(vehicle, com_G)], prefix)
    wheels = add_gyrostat_wheels(mbs, body.body, body.node, ctx.planet_ground, vehicle, instance, omega_B,
                                 min(0.1, ctx.scenario.simulation.output_step_s))
    return rigid, wheels


def gyrostat_channels(wheels: GyrostatWheels) -> list[ChannelSpec]:
    """Wheel channels of a gyrostat spacecraft."""
    specs = []  # the angular momentum is the joints build's or the node build's channel
    for name in wheels.names:
        specs += [ChannelSpec(f"wheel_speed_{name}", 1, "rad/s", "", "rotor speed relative to the body"),
                  ChannelSpec(f"wheel_torque_{name}", 1, "N m", "", "motor and friction torque on the rotor, held"),
                  ChannelSpec(f"wheel_momentum_{name}", 1, "N m s", "", "rotor's absolute angular momentum along "
                              "its axis")]
    return specs


def gyrostat_sample(mbs: exu.MainSystem, wheels: GyrostatWheels) -> dict[str, FloatArray]:
    """The wheel channels of :func:`gyrostat_channels` now."""
    t = mbs.systemData.GetTime()
    speeds, momenta, torques = wheels.speeds(mbs, t), wheels.momenta(t), wheels.torques()
    out: dict[str, FloatArray] = {}
    for k, name in enumerate(wheels.names):
        out[f"wheel_speed_{name}"] = np.array([speeds[k]])
        out[f"wheel_torque_{name}"] = np.array([torques[k]])
        out[f"wheel_momentum_{name}"] = np.array([momenta[k]])
    return out
