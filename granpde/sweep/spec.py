"""Sweep files: a base Couette scene and the axes that vary it.

A sweep file holds ``[base]`` (a whole scene, the sections of a scene file) or
``base = "scene.toml"`` (relative to the sweep file), and one ``[[axis]]`` table
per dimension::

    [[axis]]
    key = "confinement.fill"           # a dotted scene key
    values = [0.5, 0.55, 0.6]

    [[axis]]
    key = "drive.wall_speed"
    range = [0.1, 10.0, 21]            # low, high, count
    spacing = "log"                    # or "linear" (default)

The axes span a product, the last one varying fastest. An axis with
``[[axis.zip]]`` tables varies further keys with it, value for value (a zip:
one dimension, several coordinates). Continuation chains run along the last
axis, or along ``chain = "key"``, from its first value, or from ``start = value`` (one
of the chain axis's values) to the end and then from it back to the beginning (the
robust middle of a range first). Every problem is reported as a
:class:`~granpde.io.SceneError` naming the key.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import io

TOP_KEYS = {"base", "axis", "chain", "start", "executor", "workers", "scheduler",
            "max_halvings", "arclength"}
AXIS_KEYS = {"key", "values", "range", "spacing", "zip"}
ZIP_KEYS = {"key", "values", "range", "spacing"}
EXECUTORS = ("local", "dask", "serial")
SPACINGS = ("linear", "log")
#: keys that replace each other: setting one removes the others of its group
EXCLUSIVE = ({"confinement.fill", "confinement.pressure"}, {"drive.wall_speed", "drive.omega"})
#: scene keys that map onto one field of :class:`~granpde.scenes.couette.Couette`
#: (points that vary only these are built with ``Couette.with_``, without a new model)
FIELDS = {
    "drive.wall_speed": "wall_speed", "drive.outer_speed": "outer_speed",
    "confinement.fill": "fill", "confinement.pressure": "pressure",
    "geometry.r_inner": "r_inner", "geometry.r_outer": "r_outer",
    "material.diameter": "diameter", "material.density": "density",
    "numerics.cells": "cells", "numerics.radial_mobility": "radial_mobility",
}


@dataclass(frozen=True)
class Axis:
    """One dimension: its key, its values, and zipped keys that vary with it."""

    key: str
    values: tuple
    zipped: tuple[tuple[str, tuple], ...] = ()
    spacing: str = "linear"

    @property
    def keys(self) -> tuple[str, ...]:
        return (self.key, *(k for k, _ in self.zipped))

    def assignment(self, i: int) -> dict:
        """The scene keys and values of this axis's ``i``-th point."""
        return {self.key: self.values[i], **{k: v[i] for k, v in self.zipped}}


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep file."""

    base: dict
    axes: tuple[Axis, ...]
    chain: int
    executor: str = "local"
    workers: int | None = None
    scheduler: str | None = None
    max_halvings: int = 4
    arclength: dict = field(default_factory=lambda: {"enabled": True, "steps": 200,
                                                     "step": 0.05})
    #: index on the chain axis where every chain starts (then runs outward both ways)
    start: int = 0
    text: str = ""
    base_text: str = ""

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a.values) for a in self.axes)

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(a.key for a in self.axes)

    @property
    def chain_key(self) -> str:
        return self.axes[self.chain].key

    def assignment(self, index: tuple[int, ...]) -> dict:
        out = {}
        for axis, i in zip(self.axes, index, strict=True):
            out.update(axis.assignment(i))
        return out

    def scene_dict(self, index: tuple[int, ...]) -> dict:
        """The scene file contents of one point."""
        return with_keys(self.base, self.assignment(index))


def _check_keys(where: str, table, allowed: set[str], required: set[str] = frozenset()) -> dict:
    """``table`` if it is a table with only ``allowed`` keys and all ``required`` ones."""
    if not isinstance(table, dict):
        msg = f"[{where}] must be a table, got {table!r}"
        raise io.SceneError(msg)
    unknown = set(table) - allowed
    if unknown:
        msg = (f"unknown key(s) {', '.join(sorted(unknown))} in [{where}]; "
               f"valid: {', '.join(sorted(allowed))}")
        raise io.SceneError(msg)
    missing = required - set(table)
    if missing:
        msg = f"missing key(s) {', '.join(sorted(missing))} in [{where}]"
        raise io.SceneError(msg)
    return table


def with_keys(base: dict, assignment: dict) -> dict:
    """A deep copy of a scene dict with dotted keys set (and their exclusive partners removed)."""
    data = copy.deepcopy(base)
    for key, value in assignment.items():
        *path, leaf = key.split(".")
        table = data
        for part in path:
            table = table.setdefault(part, {})
            if not isinstance(table, dict):
                msg = f"axis key {key!r}: {part!r} is not a table in the base scene"
                raise io.SceneError(msg)
        for group in EXCLUSIVE:
            if key in group:
                for other in group - {key}:
                    table.pop(other.rsplit(".", 1)[1], None)
        table[leaf] = value
    return data


def load(path: str | Path) -> SweepSpec:
    """Parse and check a sweep file (:class:`~granpde.io.SceneError` on bad input)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        msg = f"sweep file {str(path)!r} does not exist"
        raise io.SceneError(msg) from None
    return parse(text, where=path.parent, name=str(path))


def parse(text: str, *, where: str | Path = ".", name: str = "sweep") -> SweepSpec:
    """Parse sweep-file text; a ``base = "file"`` is read relative to ``where``."""
    import tomllib

    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        msg = f"sweep file {name!r} is not valid TOML: {err}"
        raise io.SceneError(msg) from None
    _check_keys("sweep file", data, TOP_KEYS, {"base", "axis"})
    base, base_text = _base(data["base"], Path(where))
    kind = io.scene_kind(base)
    if kind != "couette":
        msg = f"sweeps run couette scenes; the base scene has kind {kind!r}"
        raise io.SceneError(msg)
    io.couette_from_dict(base)
    if not isinstance(data["axis"], list) or not data["axis"]:
        msg = "a sweep needs at least one [[axis]] table"
        raise io.SceneError(msg)
    axes = tuple(_axis(t, n) for n, t in enumerate(data["axis"], start=1))
    keys = [k for a in axes for k in a.keys]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        msg = f"axis key {twice[0]!r} appears on more than one axis"
        raise io.SceneError(msg)
    chain = _chain(data, axes)
    spec = SweepSpec(base, axes, chain, *_run_options(data), arclength=_arclength(data),
                     start=_start(data, axes[chain]), text=text, base_text=base_text)
    _check_points(spec)
    return spec


def _base(value, where: Path) -> tuple[dict, str]:
    if isinstance(value, str):
        path = where / value
        try:
            return io.load_toml(path), path.read_text(encoding="utf-8")
        except io.SceneError as err:
            msg = f"base: {err}"
            raise io.SceneError(msg) from None
    if not isinstance(value, dict):
        msg = f"base must be a table (a whole scene) or a scene file name, got {value!r}"
        raise io.SceneError(msg)
    return value, ""


def _values(where: str, table: dict) -> tuple[tuple, str]:
    if ("values" in table) == ("range" in table):
        msg = f"{where}: give exactly one of values = [...] or range = [low, high, count]"
        raise io.SceneError(msg)
    spacing = table.get("spacing", "linear")
    if spacing not in SPACINGS:
        msg = f"{where}: spacing must be one of {', '.join(SPACINGS)}, got {spacing!r}"
        raise io.SceneError(msg)
    if "values" in table:
        values = table["values"]
        if "spacing" in table:
            msg = f"{where}: spacing applies to range, not to values"
            raise io.SceneError(msg)
        if not isinstance(values, list) or not values:
            msg = f"{where}: values must be a non-empty list, got {values!r}"
            raise io.SceneError(msg)
        kinds = {type(v) if not isinstance(v, int | float) or isinstance(v, bool) else float
                 for v in values}
        if len(kinds) > 1:
            msg = f"{where}: values must all be numbers or all strings, got {values!r}"
            raise io.SceneError(msg)
        if len(set(values)) != len(values):
            msg = f"{where}: values repeat: {values!r}"
            raise io.SceneError(msg)
        return tuple(values), spacing
    return _range(where, table["range"], spacing), spacing


def _range(where: str, value, spacing: str) -> tuple[float, ...]:
    ok = (isinstance(value, list) and len(value) == 3
          and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
          and all(math.isfinite(v) for v in value[:2]))
    if not ok:
        msg = f"{where}: range must be [low, high, count] (numbers), got {value!r}"
        raise io.SceneError(msg)
    low, high, count = value
    if not isinstance(count, int) or count < 1:
        msg = f"{where}: range count must be an integer >= 1, got {count!r}"
        raise io.SceneError(msg)
    if count > 1 and low == high:
        msg = f"{where}: range low and high are equal ({low!r}) but count is {count}"
        raise io.SceneError(msg)
    if spacing == "log":
        if not (low > 0 and high > 0):
            msg = f"{where}: a log range needs low and high > 0, got {value!r}"
            raise io.SceneError(msg)
        return tuple(float(v) for v in np.geomspace(low, high, count))
    return tuple(float(v) for v in np.linspace(low, high, count))


def _axis(table, n: int) -> Axis:
    where = f"axis {n}"
    if not isinstance(table, dict) or not isinstance(table.get("key"), str):
        msg = f"{where} needs key = \"section.name\" (a dotted scene key)"
        raise io.SceneError(msg)
    _check_keys(f"axis {n} ({table['key']})", table, AXIS_KEYS, {"key"})
    where = f"axis {n} ({table['key']})"
    _check_key(where, table["key"])
    values, spacing = _values(where, table)
    zipped = []
    for z in table.get("zip", []):
        if not isinstance(z, dict) or not isinstance(z.get("key"), str):
            msg = f"{where}: each [[axis.zip]] needs key = \"section.name\""
            raise io.SceneError(msg)
        zwhere = f"{where}, zip {z['key']}"
        _check_keys(zwhere, z, ZIP_KEYS, {"key"})
        _check_key(zwhere, z["key"])
        zvalues, _ = _values(zwhere, z)
        if len(zvalues) != len(values):
            msg = f"{zwhere}: {len(zvalues)} values, the axis has {len(values)}"
            raise io.SceneError(msg)
        zipped.append((z["key"], zvalues))
    return Axis(table["key"], values, tuple(zipped), spacing)


def _check_key(where: str, key: str) -> None:
    parts = key.split(".")
    if len(parts) < 2 or not all(parts) or parts[0] == "scene":
        msg = (f"{where}: bad axis key {key!r}; a dotted scene key such as "
               "\"drive.wall_speed\", \"confinement.fill\" or \"model.beta\"")
        raise io.SceneError(msg)


def _chain(data: dict, axes: tuple[Axis, ...]) -> int:
    if "chain" not in data:
        return len(axes) - 1
    keys = [a.key for a in axes]
    if data["chain"] not in keys:
        msg = f"chain must be the key of an axis ({', '.join(keys)}), got {data['chain']!r}"
        raise io.SceneError(msg)
    return keys.index(data["chain"])


def _start(data: dict, axis: Axis) -> int:
    """Index of ``start`` on the chain axis (a value of it, to 1e-9 relative)."""
    if "start" not in data:
        return 0
    value = data["start"]
    for i, v in enumerate(axis.values):
        if v == value or (_number(v) and _number(value)
                          and math.isclose(v, value, rel_tol=1e-9, abs_tol=0.0)):
            return i
    shown = ", ".join(f"{v:g}" if _number(v) else repr(v) for v in axis.values)
    msg = f"start must be a value of the chain axis {axis.key} ({shown}), got {value!r}"
    raise io.SceneError(msg)


def _number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _run_options(data: dict) -> tuple:
    executor = data.get("executor", "local")
    if executor not in EXECUTORS:
        msg = f"executor must be one of {', '.join(EXECUTORS)}, got {executor!r}"
        raise io.SceneError(msg)
    workers = data.get("workers")
    if workers is not None and (not isinstance(workers, int) or isinstance(workers, bool)
                                or workers < 1):
        msg = f"workers must be an integer >= 1, got {workers!r}"
        raise io.SceneError(msg)
    scheduler = data.get("scheduler")
    if scheduler is not None and not isinstance(scheduler, str):
        msg = f"scheduler must be an address such as \"tcp://host:8786\", got {scheduler!r}"
        raise io.SceneError(msg)
    if scheduler is not None:  # an address implies Dask, as --scheduler does
        if "executor" in data and executor != "dask":
            msg = (f"scheduler is the address of a Dask cluster: it needs executor = \"dask\" "
                   f"(got executor = {executor!r}; drop one of the two)")
            raise io.SceneError(msg)
        executor = "dask"
    halvings = data.get("max_halvings", 4)
    if not isinstance(halvings, int) or isinstance(halvings, bool) or not 0 <= halvings <= 12:
        msg = f"max_halvings must be an integer in [0, 12], got {halvings!r}"
        raise io.SceneError(msg)
    return executor, workers, scheduler, halvings


ARCLENGTH_KEYS = {"enabled", "steps", "step"}


def _arclength(data: dict) -> dict:
    """``[arclength]``: how folds are followed in the chain key (on by default)."""
    table = _check_keys("arclength", data.get("arclength", {}), ARCLENGTH_KEYS)
    enabled = table.get("enabled", True)
    if not isinstance(enabled, bool):
        msg = f"[arclength] enabled must be true or false, got {enabled!r}"
        raise io.SceneError(msg)
    steps = table.get("steps", 200)
    if not isinstance(steps, int) or isinstance(steps, bool) or steps < 1:
        msg = f"[arclength] steps must be an integer >= 1, got {steps!r}"
        raise io.SceneError(msg)
    step = table.get("step", 0.05)
    if not isinstance(step, int | float) or isinstance(step, bool) or not 0 < step <= 1:
        msg = f"[arclength] step must be a number in (0, 1], got {step!r}"
        raise io.SceneError(msg)
    return {"enabled": enabled, "steps": steps, "step": float(step)}


def _check_points(spec: SweepSpec) -> None:
    """Check the scene at every value of every axis (the others at their first): a bad
    value names its key."""
    for n, axis in enumerate(spec.axes):  # each axis's keys alone on the base scene first
        try:
            io.couette_from_dict(with_keys(spec.base, axis.assignment(0)))
        except (io.SceneError, ValueError) as err:
            msg = f"axis {n + 1} ({axis.key}): {err}"
            raise io.SceneError(msg) from None
    first = tuple(0 for _ in spec.axes)
    for n, axis in enumerate(spec.axes):
        for i in range(len(axis.values)):
            index = (*first[:n], i, *first[n + 1:])
            try:
                io.couette_from_dict(spec.scene_dict(index))
            except (io.SceneError, ValueError) as err:
                where = ", ".join(f"{k} = {v!r}" for k, v in axis.assignment(i).items())
                msg = f"axis {n + 1} at {where}: {err}"
                raise io.SceneError(msg) from None
