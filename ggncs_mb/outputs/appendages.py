"""Channels the node and joints builds share: the whole spacecraft's momentum and mass properties,
and a flexible appendage's modal coordinates and chosen grids."""

from __future__ import annotations

import exudyn as exu
import numpy as np
from numpy.typing import NDArray

from .channels import ChannelSpec

FloatArray = NDArray[np.float64]


def modal_coordinates(mbs: exu.MainSystem, node: int, variable: exu.OutputVariableType) -> FloatArray:
    """(n,) a modal node's coordinates, rates or accelerations (``variable``): exudyn gives a float,
    not an array, for a node of one coordinate (an appendage with ``mode_count = 1``)."""
    return np.atleast_1d(np.asarray(mbs.GetNodeOutput(node, variable), dtype=float))


# the whole spacecraft's, in every multi-body build (node, joints, tree)
SYSTEM_CHANNELS: tuple[ChannelSpec, ...] = (
    ChannelSpec("angular_momentum_I", 3, "N m s", "I", "angular momentum of the whole spacecraft about its centre "
                                                      "of mass (wheels' spin included)"),
    ChannelSpec("system_com_G", 3, "m", "G", "centre of mass of the spacecraft, appendages deformed and turned"),
    ChannelSpec("system_inertia_G", 6, "kg m^2", "G", "inertia about the system centre of mass: "
                                                       "xx, yy, zz, xy, xz, yz"),
)


def flexible_appendage_channels(app) -> list[ChannelSpec]:
    """Modal coordinates and rates of a flexible appendage, and its chosen grids' elastic motion."""
    m = app.modeset.n_modes
    specs = [ChannelSpec(f"modal_{app.name}", m, "-", app.name, "modal coordinates"),
             ChannelSpec(f"modal_rate_{app.name}", m, "1/s", app.name, "modal coordinate rates")]
    for grid in app.output_grids:
        specs += [ChannelSpec(f"grid_{app.name}_{grid}_u_A", 3, "m", app.name, f"elastic displacement of grid {grid}"),
                  ChannelSpec(f"grid_{app.name}_{grid}_v_A", 3, "m/s", app.name, f"elastic velocity of grid {grid}"),
                  ChannelSpec(f"grid_{app.name}_{grid}_a_A", 3, "m/s^2", app.name,
                              f"elastic acceleration of grid {grid}")]
    return specs
