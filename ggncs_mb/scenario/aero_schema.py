"""``[vehicles.NAME.aerodynamics]``: the vehicle's aerodynamic coefficient table and where its frame
sits on the central body.

The table (a shipped one, or a CSV/HDF5 file, see ``ggncs_mb/environment/aerodatabase.py``) has its
own frame T: its body axes and the origin its ``moment_reference_B_m`` is measured from. ``position_G_m``
and ``orientation`` place T in the central body's frame G. Reference values given here override the
file's. The table is read and validated when the scenario is loaded (``ggncs check``): a bad table is
a scenario error naming this field and the file's column. With an atmosphere the table's force and
moment act on the central body as a held load (``environment/aero_load.py``, every
``update_interval_s``) and replace the drag of its ``surface`` (which keeps radiation pressure).
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field, model_validator
from pydantic_core import PydanticCustomError

from .schema_base import OrientationSection, Position_m, Section, Vector3

SHIPPED_AERO_TABLES = {"apollo_cm_newtonian": "apollo_cm_newtonian.csv"}


class AerodynamicsSection(Section):
    """An aerodynamic database for the vehicle (forces and moments from Mach, alpha, beta)."""

    table: Literal["apollo_cm_newtonian"] | None = Field(
        None, description="a shipped table: apollo_cm_newtonian (modified Newtonian, Mach 1.5-25, all alpha, "
                          "beta within 20 deg; ggncs_mb/data/README.md)")
    table_file: str | None = Field(None, description="own CSV or HDF5 table, relative to the scenario file")
    axes: Literal["body", "wind"] | None = Field(None, description="the force columns' axes (default: the file's)")
    reference_area_m2: float | None = Field(None, gt=0.0, description="default: the file's")
    reference_length_m: float | None = Field(None, gt=0.0, description="default: the file's")
    moment_reference_T_m: Vector3 | None = Field(
        None, description="moment reference point in the table's frame T (default: the file's)")
    position_G_m: Position_m = Field([0.0, 0.0, 0.0], description="the origin of the table's frame T, in G")
    orientation: OrientationSection = Field(default_factory=OrientationSection,
                                            description="the table's axes T relative to G")
    out_of_range: Literal["clamp", "stop"] = Field(
        "stop", description="outside the table: stop the run naming the variable, or hold the edge values")
    update_interval_s: float = Field(0.1, gt=0.0, description="the load is evaluated this often and held between")
    hold: Literal["midpoint", "sample"] = Field(
        "midpoint", description="the attitude each held evaluation takes: half an interval on at the body's rate "
        "(no negative pitch damping from the hold), or the update's own (environment/aero_load.py)")

    @model_validator(mode="after")
    def _one_table(self) -> AerodynamicsSection:
        if (self.table is None) == (self.table_file is None):
            raise PydanticCustomError("aerodynamics", "give table (a shipped one) or table_file, one of them")
        if self.moment_reference_T_m is not None and not all(abs(c) <= 1e5 for c in self.moment_reference_T_m):
            raise PydanticCustomError("aerodynamics", "expected moment_reference_T_m within 1e5 m of T's origin")
        return self

    def table_path(self, base_dir: Path | None = None) -> Path:
        if self.table is not None:
            return Path(str(files("ggncs_mb.data").joinpath(SHIPPED_AERO_TABLES[self.table])))
        path = Path(self.table_file)
        return path if path.is_absolute() or base_dir is None else base_dir / path

    @property
    def field_name(self) -> str:
        return "table" if self.table is not None else "table_file"

    def database(self, base_dir: Path | None = None):
        """The validated ``AeroDatabase`` (raises ``AeroTableError``, whose ``field`` is the reference
        value it lacks, or None for a problem of the file's columns)."""
        from ..environment.aerodatabase import load_aero_table

        return load_aero_table(self.table_path(base_dir), axes=self.axes, reference_area_m2=self.reference_area_m2,
                               reference_length_m=self.reference_length_m,
                               moment_reference_B_m=self.moment_reference_T_m, out_of_range=self.out_of_range)

    @property
    def C_GT(self) -> np.ndarray:
        """Table-frame components to G components."""
        return self.orientation.matrix()
