"""The pure models of a run's central body, recorded as values in its results and restored from them.

The run stores the epoch, the planet, its rotation and the central gravity (values, not code) in the
results' metadata (``models_json``), so that post-processing rebuilds exactly the models the run
used without the scenario's model factories (data flows one way: results -> post).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from typing import Any

from ..environment.gravity import PointMassGravity, ZonalGravity
from ..environment.planets import ExponentialAtmosphereConstants, Planet
from ..frames.planet_rotation import EarthOrientationIAU2006, PlanetRotation, UniformRotation
from ..frames.time import Epoch

METADATA_KEY = "models_json"


@dataclass(frozen=True)
class CentralBodyModels:
    """The epoch (UTC), the central body, its rotation and its central gravity (None: no gravity)."""

    epoch: Epoch
    planet: Planet
    rotation: PlanetRotation
    gravity: PointMassGravity | ZonalGravity | None


def _fields(obj: Any) -> dict[str, Any]:
    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj) if f.init}


def _epoch(epoch: Epoch) -> dict[str, Any]:
    return {"iso": epoch.utc.isoformat(timespec="microseconds"), "dut1_s": epoch.dut1_s}


def record(models: CentralBodyModels) -> str:
    """The models as a JSON text (SI values)."""
    planet = _fields(models.planet)
    planet["normalized_zonal_c"] = {str(n): c for n, c in models.planet.normalized_zonal_c.items()}
    if models.planet.exponential_atmosphere is not None:
        planet["exponential_atmosphere"] = _fields(models.planet.exponential_atmosphere)
    rotation = models.rotation
    if isinstance(rotation, EarthOrientationIAU2006):
        rotation_record = {"type": "iau2006", **_fields(rotation), "epoch": _epoch(rotation.epoch)}
    elif isinstance(rotation, UniformRotation):
        rotation_record = {"type": "uniform", **_fields(rotation)}
    else:
        raise TypeError(f"cannot record a planet rotation of type {type(rotation).__name__}")
    gravity = models.gravity
    if gravity is None:
        gravity_record = None
    elif isinstance(gravity, ZonalGravity):
        gravity_record = {"type": "zonal", "mu": gravity.mu, "radius": gravity.radius,
                          "zonal_j": {str(n): j for n, j in gravity.zonal_j.items()},
                          "pole_I": [float(x) for x in gravity.pole_I]}
    else:
        gravity_record = {"type": "point_mass", "mu": gravity.mu}
    return json.dumps({"epoch": _epoch(models.epoch), "planet": planet, "rotation": rotation_record,
                       "gravity": gravity_record})


def restore(text: str) -> CentralBodyModels:
    """The models of :func:`record`'s text."""
    data = json.loads(text)
    epoch = Epoch.from_iso(data["epoch"]["iso"], data["epoch"]["dut1_s"])
    planet = dict(data["planet"])
    planet["normalized_zonal_c"] = {int(n): c for n, c in planet["normalized_zonal_c"].items()}
    if planet.get("exponential_atmosphere") is not None:
        planet["exponential_atmosphere"] = ExponentialAtmosphereConstants(**planet["exponential_atmosphere"])
    rotation = dict(data["rotation"])
    kind = rotation.pop("type")
    if kind == "iau2006":
        epoch_data = rotation.pop("epoch")
        rotation_model: PlanetRotation = EarthOrientationIAU2006(Epoch.from_iso(epoch_data["iso"],
                                                                               epoch_data["dut1_s"]), **rotation)
    else:
        rotation_model = UniformRotation(**rotation)
    gravity = data["gravity"]
    gravity_model = None
    if gravity is not None and gravity["type"] == "zonal":
        zonal_j = {int(n): j for n, j in gravity["zonal_j"].items()}
        gravity_model = ZonalGravity(gravity["mu"], gravity["radius"], zonal_j, tuple(gravity["pole_I"]))
    elif gravity is not None:
        gravity_model = PointMassGravity(gravity["mu"])
    return CentralBodyModels(epoch, Planet(**planet), rotation_model, gravity_model)
