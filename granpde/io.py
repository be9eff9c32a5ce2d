"""Scene files (TOML) in, results (JSON) out.

A scene file is checked against the schema (:mod:`granpde.schema`: every section and key
with its type, unit, default and range, and the checks across keys), then built into a
scene, whose constructor checks what no unit system makes sensible. Every error is a
:class:`SceneError`, one line naming the file and the key. Results are written atomically
(:mod:`granpde._output`) and never contain NaN or inf.
"""

from __future__ import annotations

import math
import os
import re
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np

from . import _output
from .scenes.couette import Couette, Wall
from .scenes.simple_shear import SimpleShear
from .schema import SceneError, ValidScene, validate

__all__ = ["BUILDERS", "SceneError", "couette_from_dict", "dump_toml", "load_scene",
           "load_toml", "scene_from_dict", "scene_kind", "simple_shear_from_dict",
           "write_json"]


def load_toml(path: str | os.PathLike) -> dict:
    """The parsed file; every failure (missing, unreadable, not UTF-8, not TOML) is a
    :class:`SceneError` naming it."""
    path = Path(path)
    name = repr(str(path))
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        msg = f"scene file {name} does not exist"
    except IsADirectoryError:
        msg = f"scene file {name} is a folder"
    except PermissionError:
        msg = f"scene file {name} cannot be read (permission denied)"
    except UnicodeDecodeError as err:
        msg = f"scene file {name} is not UTF-8 text (byte {err.start}: {err.reason})"
    except tomllib.TOMLDecodeError as err:
        msg = f"scene file {name} is not valid TOML: {err}"
    except OSError as err:
        msg = f"scene file {name} cannot be read: {err.strerror or err}"
    raise SceneError(msg)


def _build(cls, source, *args, **kwargs):
    """A scene from checked values; the constructor's own errors become SceneErrors."""
    try:
        return cls(*args, **kwargs)
    except ValueError as err:
        raise SceneError(f"{source}: {err}" if source else str(err)) from None


def _simple_shear(v: ValidScene, source=None) -> tuple[SimpleShear, dict]:
    drive, material = v.values["drive"], v.values["material"]
    return _build(SimpleShear, source, v.model, v.values["confinement"]["fill"],
                  drive["shear_rate"], material["diameter"], material["density"]), {}


def _couette(v: ValidScene, source=None) -> tuple[Couette, dict]:
    geom, drive, material = v.values["geometry"], v.values["drive"], v.values["material"]
    conf, numerics = v.values["confinement"], v.values["numerics"]
    speed = drive["wall_speed"] if "wall_speed" in drive else drive["omega"] * geom["r_inner"]
    walls = {side: _build(Wall, source, **v.values[f"walls.{side}"])
             for side in ("inner", "outer")}
    optional = {k: numerics[k] for k in ("cells", "radial_mobility") if k in numerics}
    optional.update(v.values["physics"])
    scene = _build(Couette, source, v.model, geom["r_inner"], geom["r_outer"], speed,
                   material["diameter"], material["density"], fill=conf.get("fill"),
                   pressure=conf.get("pressure"), inner=walls["inner"], outer=walls["outer"],
                   outer_speed=drive["outer_speed"], **optional)
    return scene, {k: numerics[k] for k in ("tol", "max_iter", "order", "rtol")
                   if k in numerics}


def _cylinder(v: ValidScene, source=None) -> tuple[object, dict]:
    """An (r, z) cell (:data:`granpde.scenes.cylinder.KINDS`) from a checked file."""
    from .scenes.cylinder import KINDS, CellWall, default_wall

    geom, material, numerics = v.values["geometry"], v.values["material"], v.values["numerics"]
    options = {**geom, "omega": v.values["drive"]["omega"], "gravity": v.values["gravity"]["g"],
               "p_top": v.values["top"].get("pressure"), "diameter": material["diameter"],
               "density": material["density"]}
    if material.get("fraction") is not None:
        options["fraction"] = material["fraction"]
    options.update({k: numerics[k] for k in ("cells_r", "cells_z", "shear_rate_reg",
                                             "radial_mobility") if numerics.get(k) is not None})
    walls = {}
    for side in ("inner", "outer", "bottom", "top"):
        given = {k: x for k, x in v.values[f"walls.{side}"].items() if x is not None}
        if "frictionless" in given:  # the viscous families' switch
            given["slip"] = "frictionless" if given.pop("frictionless") else "no_slip"
        if any(k in given for k in ("slip", "temperature", "value")):
            walls[side] = _build(CellWall, source, **given)
        elif "fluidity" in given:  # alone: the side's default wall with that condition
            walls[side] = replace(default_wall(v.kind, side), fluidity=given["fluidity"])
    if v.kind == "split_bottom":
        sides = {walls[s] for s in ("inner", "outer", "bottom") if s in walls}
        if len(sides) > 1:
            msg = ("a split_bottom scene has one wall condition for its cylinders and floor: "
                   "give the same [walls.inner], [walls.outer] and [walls.bottom]")
            raise SceneError(f"{source}: {msg}" if source else msg)
        if sides:
            options["wall"] = sides.pop()
        if "top" in walls:
            options["top"] = walls["top"]
    else:
        options.update(walls)
    model = v.model
    scene = _build(lambda **kw: KINDS[v.kind](model, **kw), source, **options)
    return scene, {k: numerics[k] for k in ("tol", "max_iter", "rtol")
                   if numerics.get(k) is not None}


#: scene kind -> builder of the scene and its solver options from a checked file
BUILDERS = {"simple_shear": _simple_shear, "couette": _couette,
            "couette_depth": _cylinder, "split_bottom": _cylinder, "bowl": _cylinder}


def scene_from_dict(data: dict, source: str | None = None) -> tuple[str, object, dict]:
    """``(kind, scene, solver options)`` from a parsed scene file (``source``: its name,
    for messages)."""
    valid = validate(data, source)
    scene, options = BUILDERS[valid.kind](valid, source)
    return valid.kind, scene, options


def load_scene(path: str | os.PathLike) -> tuple[str, object, dict]:
    """``(kind, scene, solver options)`` of a scene file."""
    return scene_from_dict(load_toml(path), str(path))


def _of_kind(kind: str, data: dict, source: str | None):
    found, scene, options = scene_from_dict(data, source)
    if found != kind:
        msg = f"expected a scene of kind {kind!r}, got {found!r}"
        raise SceneError(msg)
    return scene, options


def simple_shear_from_dict(data: dict, source: str | None = None) -> SimpleShear:
    """The scene of a ``kind = "simple_shear"`` file."""
    return _of_kind("simple_shear", data, source)[0]


def couette_from_dict(data: dict, source: str | None = None) -> tuple[Couette, dict]:
    """Scene and steady-solver options from a ``kind = "couette"`` file."""
    return _of_kind("couette", data, source)


def scene_kind(data: dict) -> str:
    """The checked kind of a parsed scene file."""
    return validate(data).kind


# -- TOML out (a scene from data) ---------------------------------------------------------
_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def _toml_string(text: str) -> str:
    """A TOML basic string: quotes and backslashes escaped, control characters (DEL
    included, which JSON leaves alone) as \\uXXXX."""
    body = "".join(f"\\{c}" if c in '"\\' else f"\\u{ord(c):04x}"
                   if ord(c) < 0x20 or ord(c) == 0x7F else c for c in text)
    return f'"{body}"'


def _toml_key(key: str) -> str:
    return key if _BARE.match(key) else _toml_string(key)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ("nan" if value != value else
                                                          "inf" if value > 0 else "-inf")
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}"
                               for k, v in value.items()) + "}"
    msg = f"cannot write {value!r} to TOML"
    raise ValueError(msg)


def dump_toml(data: dict) -> str:
    """A scene file's text from its nested tables (the inverse of :func:`load_toml` for
    the strings, numbers, booleans, lists and tables a scene file holds)."""
    lines: list[str] = []

    def table(prefix: str, content: dict) -> None:
        scalars = {k: v for k, v in content.items() if not isinstance(v, dict)}
        subs = {k: v for k, v in content.items() if isinstance(v, dict)}
        if prefix and (scalars or not subs):
            lines.append(f"[{prefix}]")
        lines.extend(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in scalars.items())
        if scalars or (prefix and not subs):
            lines.append("")
        for k, v in subs.items():
            table(f"{prefix}.{_toml_key(k)}" if prefix else _toml_key(k), v)

    table("", data)
    return "\n".join(lines)


# -- JSON out -------------------------------------------------------------------------------
def _clean(value):
    """JSON-ready copy; raises on NaN/inf so no such value is ever written."""
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if isinstance(value, np.ndarray):
        return _clean(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        msg = "refusing to write a non-finite number into a result"
        raise ValueError(msg)
    return value


def write_json(path: str | os.PathLike, data: dict) -> Path:
    """Write ``data`` atomically (a unique temporary file in the folder, then renamed)."""
    return _output.write_json(path, _clean(data))
