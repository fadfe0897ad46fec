"""Mass properties of a body from a closed triangle mesh, through trimesh (no exudyn)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


class MeshError(ValueError):
    """A mesh that cannot give mass properties."""


def mesh_mass_properties(path: str | Path, scale: float = 1.0, density: float | None = None,
                         mass: float | None = None) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass kg, inertia about the centre of mass in the mesh axes kg m^2, centre of mass m) of a solid mesh.

    trimesh integrates the volume, centre of mass and inertia of the closed surface (uniform density);
    with ``mass`` instead of ``density``, the density is the mass over the volume.
    """
    import trimesh

    try:
        mesh = trimesh.load_mesh(str(path), force="mesh")
    except Exception as exc:  # trimesh raises what its readers raise (NotImplementedError for an unknown type)
        raise MeshError(f"{path}: cannot read the mesh ({type(exc).__name__})") from None
    if scale != 1.0:
        mesh.apply_scale(scale)
    if not mesh.is_watertight or mesh.volume <= 0:
        raise MeshError(f"{path}: the mesh is not a closed solid (watertight with positive volume); "
                        "it cannot give mass properties")
    mesh.density = density if density is not None else mass / mesh.volume
    return float(mesh.mass), np.asarray(mesh.moment_inertia, dtype=float), np.asarray(mesh.center_mass, dtype=float)
