"""The points of a sweep store as solution-like objects, for the analysis functions.

:func:`stored_points` reads a store into one :class:`StoredPoint` per point (its axis
values, status and reason); a solved point carries a :class:`StoredSolution`: the
scene of that point, rebuilt from the store's base scene and the point's axis values,
with the recorded profiles and scalars. A stored solution has the attributes that
:mod:`granpde.analysis.regimes`, :mod:`granpde.experiments` and the comparison figures
read from a :class:`~granpde.analysis.couette.CouetteSolution` (``r``, ``u_theta``,
``temperature``, ``nu``, ``pressure``, ``shear_rate``, ``shear_stress_inner``,
``scene``, ...), so whatever analyses a solution analyses a store without solving again.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from .. import io
from . import store
from .spec import with_keys

#: the profiles a stored solution exposes: the store's (None where the store holds none
#: or only NaN: mu(I) has no temperature)
PROFILES = store.PROFILES


@dataclass(frozen=True, eq=False)
class StoredSolution:
    """One solved point of a store, read like a solution (see the module docstring)."""

    scene: object
    r: np.ndarray
    profiles: dict
    scalars: dict

    u_theta = property(lambda self: self.profiles.get("u_theta"))
    temperature = property(lambda self: self.profiles.get("temperature"))
    nu = property(lambda self: self.profiles.get("nu"))
    pressure = property(lambda self: self.profiles.get("pressure"))
    shear_rate = property(lambda self: self.profiles.get("shear_rate"))
    inertial_number = property(lambda self: self.profiles.get("inertial_number"))
    shear_stress_inner = property(lambda self: self.scalars.get("shear_stress_inner"))
    torque_per_height = property(lambda self: self.scalars.get("torque_per_height"))

    @property
    def distance(self) -> np.ndarray:
        """Distance from the inner wall in grain diameters."""
        return (self.r - self.scene.r_inner) / self.scene.diameter

    def inventory(self) -> float:
        """Mean solids fraction of the cell, as recorded."""
        return float(self.scalars["mean_fill"])


@dataclass(frozen=True)
class StoredPoint:
    """A point of a store: its axis values, status (``solved``, ``failed``, ``refused``
    or ``pending``), reason, and its solution when solved."""

    index: int
    assignment: dict
    status: str
    reason: str
    solution: StoredSolution | None


def stored_points(path: str | os.PathLike) -> list[StoredPoint]:
    """Every point of the store at ``path``, in flat (C) order of its axes."""
    meta = store.manifest(path)
    records = store.records(path)
    shape = tuple(meta["shape"])
    out = []
    for flat in range(math.prod(shape)):
        index = np.unravel_index(flat, shape)
        assignment = {}
        for axis, i in zip(meta["axes"], index, strict=True):
            assignment[axis["key"]] = axis["values"][i]
            for key, values in axis["zip"]:
                assignment[key] = values[i]
        rec = records.get(flat)
        if rec is None:
            out.append(StoredPoint(flat, assignment, "pending", "", None))
            continue
        solution = None
        if rec.status == "solved":
            solution = _solution(meta["base"], assignment, rec)
        out.append(StoredPoint(flat, assignment, rec.status, rec.reason, solution))
    return out


def _solution(base: dict, assignment: dict, rec: store.Record) -> StoredSolution:
    scene, _ = io.couette_from_dict(with_keys(base, assignment))
    profiles = {k: v for k, v in (rec.profiles or {}).items()
                if k in PROFILES and not np.all(np.isnan(v))}
    return StoredSolution(scene, np.asarray(rec.profiles["r"]), profiles, dict(rec.scalars))
