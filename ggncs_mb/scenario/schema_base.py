"""Building blocks shared by the scenario schema's modules: the strict base table, 3-vectors,
names, orientations."""

from __future__ import annotations

import math
import typing
from typing import Annotated, Any

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, model_validator
from pydantic_core import PydanticCustomError

from ..frames.rotation import EULER_SEQUENCES, euler_to_matrix

Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]
MAX_SIZE_M = 1e5  # a spacecraft's parts lie within 100 km of its frames' origins (the ISS spans 109 m)


def _within_size(value: list[float]) -> list[float]:
    if any(abs(c) > MAX_SIZE_M for c in value):
        raise PydanticCustomError("size", f"expected coordinates within {MAX_SIZE_M:g} m of the origin (the "
                                          "parts of one spacecraft)")
    return value


Position_m = Annotated[list[float], Field(min_length=3, max_length=3), AfterValidator(_within_size)]
NAME_PATTERN = r"^[A-Za-z_][A-Za-z0-9_\-]*$"


def _takes_bool(annotation: Any) -> bool:
    """A field type that has bool (or Any) somewhere in it."""
    if annotation is bool or annotation is Any:
        return True
    return any(_takes_bool(arg) for arg in typing.get_args(annotation))


def _takes_number(annotation: Any) -> bool:
    """A field type that has float or int somewhere in it (not Any: the user's own parameters)."""
    if annotation is float or annotation is int:
        return True
    return annotation is not Any and any(_takes_number(arg) for arg in typing.get_args(annotation))


def _holds_bool(value: Any) -> bool:
    return isinstance(value, bool) or (isinstance(value, list) and any(_holds_bool(v) for v in value))


MAX_MAGNITUDE = 1e50  # above every quantity a scenario holds (the Sun's GM is 1.3e20 m^3/s^2)


def _holds_huge(value: Any) -> bool:
    if isinstance(value, int) and not isinstance(value, bool):
        return abs(value) > MAX_MAGNITUDE  # a TOML integer may have any number of digits
    if isinstance(value, float):
        return math.isfinite(value) and abs(value) > MAX_MAGNITUDE  # inf and nan: 'expected a finite number'
    return isinstance(value, list) and any(_holds_huge(v) for v in value)


class Section(BaseModel):
    """Base of every table: unknown keys are errors, NaN and infinities are refused in every float
    field (TOML has `nan` and `inf` literals), true and false in every field that is not a flag
    (pydantic would read them as 1 and 0), numbers above MAX_MAGNITUDE, values are checked on
    assignment too."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)

    @model_validator(mode="before")
    @classmethod
    def _no_bool_for_a_number(cls, data: Any) -> Any:
        if isinstance(data, dict):
            fields = cls.model_fields
            wrong = [key for key, value in data.items()
                     if key in fields and _holds_bool(value) and not _takes_bool(fields[key].annotation)]
            if wrong:
                raise PydanticCustomError("bool", "{keys}: expected a number or a text, not true or false",
                                          {"keys": ", ".join(wrong)})
            huge = [key for key, value in data.items()
                    if key in fields and _holds_huge(value) and _takes_number(fields[key].annotation)]
            if huge:  # 1e300 passes every bound of the fields and overflows the dynamics (its squares)
                raise PydanticCustomError("huge", "{keys}: " + f"expected magnitudes up to {MAX_MAGNITUDE:g}",
                                          {"keys": ", ".join(huge)})
        return data


class OrientationSection(Section):
    """A frame's orientation relative to its parent: a quaternion or Euler angles (default: aligned)."""

    q: Annotated[list[float], Field(min_length=4, max_length=4)] | None = None
    euler_sequence: str | None = None
    euler_angles_deg: Vector3 | None = None

    @model_validator(mode="after")
    def _one_form(self) -> OrientationSection:
        if self.q is not None and (self.euler_sequence is not None or self.euler_angles_deg is not None):
            raise PydanticCustomError("orientation", "give q or Euler angles, not both")
        if (self.euler_sequence is None) != (self.euler_angles_deg is None):
            raise PydanticCustomError("orientation", "euler_sequence and euler_angles_deg go together")
        if self.euler_sequence is not None and self.euler_sequence not in EULER_SEQUENCES:
            raise PydanticCustomError("orientation", "euler_sequence must be one of {seqs}",
                                      {"seqs": ", ".join(EULER_SEQUENCES)})
        if self.q is not None and abs(math.sqrt(sum(c * c for c in self.q)) - 1.0) > 1e-6:
            raise PydanticCustomError("orientation", "expected a unit quaternion q")
        return self

    def matrix(self) -> np.ndarray:
        """C_PC: child components to parent components."""
        from ..frames.quaternion import quat_to_matrix

        if self.q is not None:
            return quat_to_matrix(np.asarray(self.q) / np.linalg.norm(self.q))
        if self.euler_sequence is not None:
            return euler_to_matrix(self.euler_sequence, np.radians(self.euler_angles_deg)).T
        return np.eye(3)
