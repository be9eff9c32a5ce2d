"""Scene files (TOML) in, results (JSON) out.

Scene files are validated key by key: an unknown section or key is an error
that names it and lists the valid ones. Results are written atomically and
never contain NaN or inf.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import tomllib
from pathlib import Path

import numpy as np

from . import models
from .scenes.couette import Couette, Wall
from .scenes.simple_shear import SimpleShear


class SceneError(ValueError):
    """A scene file that cannot be turned into a scene."""


def load_toml(path: str | os.PathLike) -> dict:
    path = Path(path)
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        msg = f"scene file {str(path)!r} does not exist"
        raise SceneError(msg) from None
    except tomllib.TOMLDecodeError as err:
        msg = f"scene file {str(path)!r} is not valid TOML: {err}"
        raise SceneError(msg) from None


def check_keys(where: str, table, allowed: set[str], required: set[str] = frozenset()) -> dict:
    if not isinstance(table, dict):
        msg = f"[{where}] must be a table, got {table!r}"
        raise SceneError(msg)
    unknown = set(table) - allowed
    if unknown:
        msg = (
            f"unknown key(s) {', '.join(sorted(unknown))} in [{where}]; "
            f"valid: {', '.join(sorted(allowed))}"
        )
        raise SceneError(msg)
    missing = required - set(table)
    if missing:
        msg = f"missing key(s) {', '.join(sorted(missing))} in [{where}]"
        raise SceneError(msg)
    return table


def model_from_table(table: dict, material: dict) -> models.Model:
    """Build a model from ``[model]`` and the restitution of ``[material]``."""
    if not isinstance(table, dict) or "family" not in table:
        msg = f"[model] needs a 'family'; known: {', '.join(models.FACTORIES)}"
        raise SceneError(msg)
    options = {k: v for k, v in table.items() if k != "family"}
    if "restitution" in material:
        options["restitution"] = material["restitution"]
    return models.build(table["family"], **options)


def simple_shear_from_dict(data: dict) -> SimpleShear:
    check_keys("top level", data, {"scene", "drive", "material", "confinement", "model"},
               {"scene", "drive", "material", "confinement", "model"})
    drive = check_keys("drive", data["drive"], {"shear_rate"}, {"shear_rate"})
    material = check_keys("material", data["material"], {"diameter", "density", "restitution"},
                          {"diameter", "density"})
    conf = check_keys("confinement", data["confinement"], {"fill"}, {"fill"})
    model = model_from_table(data["model"], material)
    return SimpleShear(model, conf["fill"], drive["shear_rate"], material["diameter"],
                       material["density"])


WALL_KEYS = {"slip", "temperature", "specularity", "wall_restitution", "value"}
NUMERICS_KEYS = {"cells", "radial_mobility", "tol", "max_iter", "order"}


def couette_from_dict(data: dict) -> tuple[Couette, dict]:
    """Scene and steady-solver options from a ``kind = "couette"`` file."""
    sections = {"scene", "geometry", "drive", "material", "confinement", "model", "walls",
                "physics", "numerics"}
    check_keys("top level", data, sections,
               {"scene", "geometry", "drive", "material", "confinement", "model"})
    geom = check_keys("geometry", data["geometry"], {"r_inner", "r_outer"},
                      {"r_inner", "r_outer"})
    drive = check_keys("drive", data["drive"], {"wall_speed", "omega", "outer_speed"})
    if ("wall_speed" in drive) == ("omega" in drive):
        msg = "[drive] needs exactly one of wall_speed (m/s) or omega (1/s)"
        raise SceneError(msg)
    material = check_keys("material", data["material"], {"diameter", "density", "restitution"},
                          {"diameter", "density"})
    conf = check_keys("confinement", data["confinement"], {"fill", "pressure"})
    walls = check_keys("walls", data.get("walls", {}), {"inner", "outer"})
    wall = {side: Wall(**check_keys(f"walls.{side}", walls.get(side, {}), WALL_KEYS))
            for side in ("inner", "outer")}
    physics = check_keys("physics", data.get("physics", {}), {"centrifugal"})
    numerics = check_keys("numerics", data.get("numerics", {}), NUMERICS_KEYS)
    model = model_from_table(data["model"], material)
    r_inner = geom["r_inner"]
    speed = drive["wall_speed"] if "wall_speed" in drive else _number(
        "omega", drive["omega"]) * _number("r_inner", r_inner)
    scene = Couette(
        model, r_inner, geom["r_outer"], speed, material["diameter"], material["density"],
        fill=conf.get("fill"), pressure=conf.get("pressure"),
        inner=wall["inner"], outer=wall["outer"],
        outer_speed=drive.get("outer_speed", 0.0),
        centrifugal=physics.get("centrifugal", False),
        cells=numerics.get("cells", 128),
        radial_mobility=numerics.get("radial_mobility", 1.0),
    )
    options = {k: numerics[k] for k in ("tol", "max_iter", "order") if k in numerics}
    return scene, options


def _number(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        msg = f"{name} must be a number, got {value!r}"
        raise SceneError(msg)
    return float(value)


def scene_kind(data: dict) -> str:
    scene = data.get("scene")
    if not isinstance(scene, dict) or "kind" not in scene:
        msg = ("the scene file needs [scene] kind = \"simple_shear\", \"couette\", "
               "\"couette_depth\" or \"split_bottom\"")
        raise SceneError(msg)
    check_keys("scene", scene, {"kind", "name"})
    return scene["kind"]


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


def write_json(path: str | os.PathLike, data: dict) -> None:
    """Write ``data`` atomically (temporary file, then rename)."""
    text = json.dumps(_clean(data), indent=2)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
