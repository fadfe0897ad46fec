"""Reading a scenario file and turning every problem into a message that names file and field."""

from __future__ import annotations

import difflib
import os
import re
import stat
import tomllib
import typing
from pathlib import Path
from typing import Any

import tomli_w
from pydantic import BaseModel, ValidationError

from .schema import Scenario

MAX_SCENARIO_BYTES = 16 * 2**20  # a scenario is a page of text; a bigger file is not one


class ScenarioError(Exception):
    """A scenario that cannot be used; ``messages`` are 'file: field.path: what was expected'."""

    def __init__(self, source: str, messages: list[str]):
        self.source = source
        self.messages = messages
        super().__init__("\n".join(f"{source}: {m}" for m in messages))


def load_scenario(path: str | Path, allow_user_code: bool = False) -> Scenario:
    """Read and validate a TOML scenario file.

    ``allow_user_code``: import (and so check) and later run a gnc.custom_class the file names; off,
    the class is not imported and a run refuses it. The file's ``allow_user_code = true`` alone is
    not enough: the user's Python code runs only when the caller says so."""
    path = Path(path)
    try:
        mode = os.stat(path).st_mode
        if not stat.S_ISREG(mode):  # reading a FIFO or a device would hang or never end
            kind = "a folder" if stat.S_ISDIR(mode) else "a FIFO, a device or a socket"
            raise ScenarioError(str(path), [f"not a regular file ({kind}); expected a TOML scenario file"])
        if os.stat(path).st_size > MAX_SCENARIO_BYTES:
            raise ScenarioError(str(path), [f"larger than {MAX_SCENARIO_BYTES // 2**20} MiB; expected a TOML "
                                            "scenario file"])
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(str(path), ["no such file"]) from None
    except (OSError, ValueError) as exc:  # ValueError: a NUL in the name, a UnicodeDecodeError
        raise ScenarioError(str(path), [f"cannot read the file ({exc})"]) from None
    scenario = parse_scenario(text, source=str(path), allow_user_code=allow_user_code)
    scenario._base_dir = path.resolve().parent
    missing = missing_files(scenario)
    if missing:
        raise ScenarioError(str(path), missing)
    return scenario


def missing_files(scenario: Scenario) -> list[str]:
    """'field: no such file' for every file a scenario names that is not there."""
    base = scenario.base_dir
    named: list[tuple[str, str | None]] = [
        ("environment.gravity.coefficients_file", scenario.environment.gravity.coefficients_file),
        ("environment.atmosphere.table_file", scenario.environment.atmosphere.table_file),
    ]
    for table, vehicle in scenario.vehicle_tables():
        if vehicle.body.mesh is not None:
            named.append((f"{table}.body.mesh.file", vehicle.body.mesh.file))
        if vehicle.body.surface is not None:
            named.append((f"{table}.body.surface.mesh_file", vehicle.body.surface.mesh_file))
        for k, appendage in enumerate(vehicle.appendages):
            for field_name in ("modes_file", "nastran_bdf", "nastran_op2"):
                named.append((f"{table}.appendages[{k}].{field_name}", getattr(appendage, field_name)))
        if vehicle.aerodynamics is not None:
            named.append((f"{table}.aerodynamics.table_file", vehicle.aerodynamics.table_file))
    for k, sc in enumerate(scenario.spacecraft):
        if sc.body is not None and sc.body.surface is not None:
            named.append((f"spacecraft[{k}].body.surface.mesh_file", sc.body.surface.mesh_file))
    problems = []
    for field, value in named:
        if value is None:
            continue
        path = Path(value) if Path(value).is_absolute() or base is None else base / value
        if not path.is_file():
            problems.append(f"{field}: no such file {str(path)!r}")
    if scenario.environment.gravity.model == "spherical_harmonics" and not problems:
        problems += _gravity_file_problems(scenario)
    if not problems:
        problems += _appendage_problems(scenario) + _surface_and_table_problems(scenario) + aero_problems(scenario)
    if not problems:
        problems += avionics_problems(scenario)
    return problems


def avionics_problems(scenario: Scenario) -> list[str]:
    """Every sensor and actuator block must build from its section, and a user's GNC class must
    import and implement the GNC interface, a user load's class import, have ``load`` and build from
    its parameters (checked here, before anything runs, when user code is allowed)."""
    import numpy as np

    from .instantiate_avionics import AvionicsBuildError, load_user_class, make_actuator, make_sensor, make_user_load

    problems = []
    rng = np.random.default_rng(0)
    for table, vehicle in scenario.vehicle_tables():
        for k, sensor in enumerate(vehicle.sensors):
            try:
                make_sensor(sensor, rng)
            except ValueError as exc:
                problems.append(f"{table}.sensors[{k}] ({sensor.name}): {exc}")
        for k, actuator in enumerate(vehicle.actuators):
            try:
                make_actuator(actuator, vehicle, np.zeros(3), rng)
            except ValueError as exc:
                problems.append(f"{table}.actuators[{k}] ({actuator.name}): {exc}")
        for k, section in enumerate(vehicle.user_loads):
            if scenario.user_code_allowed:  # imported and built (not called: it is called with the run's state)
                try:
                    make_user_load(section, f"{table}.user_loads[{k}]", scenario.base_dir)
                except AvionicsBuildError as exc:
                    problems.append(str(exc))
    for k, sc in enumerate(scenario.spacecraft):
        if sc.gnc is not None and sc.gnc.custom_class is not None and scenario.user_code_allowed:
            try:
                load_user_class(sc.gnc.custom_class, scenario.base_dir)
            except AvionicsBuildError as exc:
                problems.append(f"spacecraft[{k}].{exc}")
    return problems


def _appendage_problems(scenario: Scenario) -> list[str]:
    """Mode sets must read and hold the selected modes and the grids asked for."""
    from ..bodies.mesh_mass import MeshError
    from ..flexible.modeset import ModeSetError
    from .instantiate import load_appendage_modes

    problems = []
    for table, vehicle in scenario.vehicle_tables():
        if vehicle.body.mesh is not None:
            try:
                vehicle.body.mass_properties(scenario.base_dir)
            except MeshError as exc:
                problems.append(f"{table}.body.mesh.file: {exc}")
        for k, appendage in enumerate(vehicle.appendages):
            if appendage.type != "flexible":
                continue
            where = f"{table}.appendages[{k}]"
            try:
                modes = load_appendage_modes(appendage, scenario.base_dir)
            except (ModeSetError, ValueError, OSError) as exc:
                problems.append(f"{where}: {exc}")
                continue
            missing = sorted(set(appendage.output_grids) - set(modes.grid_ids.tolist()))
            if missing:
                problems.append(f"{where}.output_grids: no grid {', '.join(map(str, missing))} in the mode set")
    return problems


def _surface_and_table_problems(scenario: Scenario) -> list[str]:
    """Surface meshes must read and hold triangles, an atmosphere table file must have its columns
    (checked here so that a bad file stops ``check``, not the run)."""
    from .instantiate import make_atmosphere, make_facets

    problems = []
    surfaces = [(f"{table}.body.surface", v.body.surface) for table, v in scenario.vehicle_tables()]
    surfaces += [(f"spacecraft[{k}].body.surface", sc.body.surface) for k, sc in enumerate(scenario.spacecraft)
                 if sc.body is not None]
    for where, surface in surfaces:
        if surface is None or surface.model != "mesh":
            continue
        try:
            facets = make_facets(surface, scenario.base_dir)
        except Exception as exc:  # trimesh raises what its readers raise; the file's text is not echoed
            problems.append(f"{where}.mesh_file: cannot read the mesh ({type(exc).__name__})")
            continue
        if len(facets.area) == 0:
            problems.append(f"{where}.mesh_file: the mesh has no triangles of positive area")
    if scenario.environment.atmosphere.model == "tabulated":
        try:
            make_atmosphere(scenario, scenario.base_dir)
        except (ValueError, OSError) as exc:  # UnicodeDecodeError is a ValueError
            problems.append(f"environment.atmosphere.table_file: {exc}")
    return problems


def aero_problems(scenario: Scenario) -> list[str]:
    """Every vehicle's aerodynamic table must read and validate (its axes, grid, values and reference
    values); the message names the scenario field and the table's file and column."""
    from ..environment.aerodatabase import AeroTableError

    fields = {"moment_reference_B_m": "moment_reference_T_m"}
    problems = []
    for table, vehicle in scenario.vehicle_tables():
        if vehicle.parachutes and scenario.environment.atmosphere.model == "none":
            problems.append(f"{table}.parachutes: need an atmosphere (environment.atmosphere.model is 'none')")
        aero = vehicle.aerodynamics
        if aero is None:
            continue
        if scenario.environment.atmosphere.model == "none":
            problems.append(f"{table}.aerodynamics: needs an atmosphere (environment.atmosphere.model is 'none')")
            continue
        try:
            aero.database(scenario.base_dir)
        except AeroTableError as exc:
            field = fields.get(exc.field, exc.field) if exc.field is not None else aero.field_name
            problems.append(f"{table}.aerodynamics.{field}: {exc}")
        except (ValueError, OSError) as exc:  # not a CSV or HDF5 file at all (UnicodeDecodeError, h5py's OSError)
            problems.append(f"{table}.aerodynamics.{aero.field_name}: cannot read the table ({type(exc).__name__})")
    return problems


def _gravity_file_problems(scenario: Scenario) -> list[str]:
    """The coefficient file must read and reach the degree and order asked for."""
    from ..environment.spherical_harmonics import read_gravity_file
    from .instantiate import gravity_field_path

    g = scenario.environment.gravity
    try:
        read_gravity_file(gravity_field_path(scenario, scenario.base_dir), g.degree,
                          g.order if g.order is not None else g.degree)
    except ValueError as exc:  # GravityFileError (a malformed file) or a degree/order beyond the file's
        return [f"environment.gravity: {exc}"]
    return []


def parse_scenario(text: str, source: str = "<scenario>", allow_user_code: bool = False) -> Scenario:
    """Validate scenario TOML text; ``source`` names it in error messages (``allow_user_code``: as
    in :func:`load_scenario`)."""
    try:
        data = tomllib.loads(text)
        return scenario_from_dict(data, source, allow_user_code)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(source, [f"TOML syntax error: {exc}"]) from None
    except RecursionError:  # tomllib and pydantic recurse into nested arrays and tables
        raise ScenarioError(source, ["arrays or tables nested too deeply to read; a scenario nests a few "
                                     "levels"]) from None


def scenario_from_dict(data: dict[str, Any], source: str = "<scenario>", allow_user_code: bool = False) -> Scenario:
    """Validate a scenario given as nested dicts (``allow_user_code``: as in :func:`load_scenario`)."""
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(source, format_validation_error(exc, data)) from None
    scenario._allow_user_code = bool(allow_user_code)
    return scenario


def scenario_to_toml(scenario: Scenario) -> str:
    """TOML text that loads back to an equal Scenario."""
    return tomli_w.dumps(scenario.model_dump(mode="json", exclude_none=True))


_UNION_MEMBER = re.compile(r"(list|dict|float|int|str|bool|tuple|function-\w+)(\[.*\])?")


def _short(value: Any) -> str:
    """repr of a value, cut to 60 characters."""
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:57]}..."


def _path_text(loc: tuple[Any, ...]) -> str:
    text = ""
    for part in loc:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += ("." if text else "") + str(part)
    return text


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    """Every pydantic model class named anywhere in a type annotation."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in typing.get_args(annotation) for m in _models_in(arg)]


def _known_fields(loc: tuple[Any, ...], root: type[BaseModel] = Scenario) -> list[str]:
    """Field names of the table at ``loc`` (from the ``root`` model), for 'did you mean' hints."""
    candidates: list[type[BaseModel]] = [root]
    for part in loc:
        if isinstance(part, int):
            continue
        owners = [m for m in candidates if part in m.model_fields]
        if owners:
            candidates = _models_in(owners[0].model_fields[part].annotation)
            continue
        tagged = [m for m in candidates if "type" in m.model_fields
                  and part in typing.get_args(m.model_fields["type"].annotation)]
        if tagged:
            candidates = tagged
        # otherwise a dict key such as a vehicle name: the candidates stay
    return sorted({name for m in candidates for name in m.model_fields})


def format_validation_error(exc: ValidationError, data: dict[str, Any],
                            root: type[BaseModel] = Scenario) -> list[str]:
    """One line per problem: 'field.path: what was expected (got ...)' (paths from the ``root``
    model that was validated: the scenario, or a vehicle definition for its overrides)."""
    messages = []
    for err in exc.errors(include_url=False):
        loc = tuple(err["loc"])
        # drop the tags pydantic inserts into union paths: a discriminator ('orbit.kepler.x' -> 'orbit.x',
        # 'sensors[2].gps.rate_hz' -> 'sensors[2].rate_hz') and a member type ('inertia_kg_m2.list[float][0]')
        loc = tuple(p for i, p in enumerate(loc)
                    if not (i > 0 and loc[i - 1] == "orbit" and p in ("kepler", "cartesian", "relative"))
                    and not (isinstance(p, str) and _UNION_MEMBER.fullmatch(p))
                    and not (0 < i < len(loc) - 1 and isinstance(loc[i - 1], int) and isinstance(p, str)
                             and p not in _known_fields(loc[:i], root)))
        kind = err["type"]
        where = _path_text(loc)
        if kind == "extra_forbidden":
            key = str(loc[-1])
            hint = difflib.get_close_matches(key, _known_fields(err["loc"][:-1], root), n=1)
            suggestion = f"; did you mean {hint[0]!r}?" if hint else ""
            messages.append(f"{where}: unknown key{suggestion}")
        elif kind == "missing":
            messages.append(f"{where}: required field is missing")
        elif kind == "union_tag_invalid" or kind == "union_tag_not_found":
            tags = err.get("ctx", {}).get("expected_tags", "'kepler', 'cartesian', 'relative'")
            messages.append(f"{where}.type: expected one of {tags}")
        elif kind == "scenario":
            messages.extend(err["msg"].splitlines())
        elif kind in ("bool", "huge"):
            what = err["msg"].split(": ", 1)[1]
            messages.extend(f"{where + '.' if where else ''}{key}: {what}" for key in err["ctx"]["keys"].split(", "))
        else:
            got = err.get("input")
            text = err["msg"].removeprefix("Value error, ").replace("Input should be", "expected", 1)
            shown = "" if isinstance(got, dict) or got is None or str(got) in text else f" (got {_short(got)})"
            messages.append(f"{where}: {text}{shown}" if where else text)
    return list(dict.fromkeys(messages))  # union members can repeat a message
