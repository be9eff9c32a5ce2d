"""A sweep store as a labelled :class:`xarray.Dataset`.

One dimension per axis, named by its scene key (zipped keys are further
coordinates of that dimension); every scalar of a point's JSON result is a
variable (``shear_stress_inner``, ``torque_per_height``, ``mean_fill``, ...,
booleans and counts as floats), ``status`` is ``"solved"``, ``"refused"`` (the
scene is not valid there), ``"failed"`` (the solver did not converge) or
``"pending"`` (not recorded yet), ``reason`` says why, and the profiles run
along ``r`` (the cell centres; along ``cell``, with ``r`` a variable, when the
grid differs between points). Numbers are NaN exactly where a point is not
solved (or a profile does not exist: μ(I) has no temperature).
"""

from __future__ import annotations

import os

import numpy as np

from . import store

_SCENE_ATTRS = ("granpde_version", "sweep_id", "created", "chain", "sweep_text", "base_text")


def open_store(path: str | os.PathLike):
    """The store at ``path`` as an :class:`xarray.Dataset` (see the module docstring)."""
    import xarray as xr

    meta = store.manifest(path)
    recs = store.records(path)
    shape = tuple(meta["shape"])
    dims = tuple(meta["dims"])
    status = np.full(shape, "pending", dtype=object)
    reason = np.full(shape, "", dtype=object)
    columns: dict[str, tuple[list, list]] = {}  # scalar: (flat indices, values)
    profiles: dict[str, dict[int, np.ndarray]] = {}
    for i, rec in recs.items():
        status.flat[i], reason.flat[i] = rec.status, rec.reason
        for key, value in (rec.scalars or {}).items():
            at, values = columns.setdefault(key, ([], []))
            at.append(i)
            values.append(np.nan if value is None else float(value))
        for key, value in (rec.profiles or {}).items():
            profiles.setdefault(key, {})[i] = value
    scalars = {}
    for key, (at, values) in columns.items():
        scalars[key] = np.full(shape, np.nan)
        scalars[key].flat[at] = values
    coords = {}
    for axis in meta["axes"]:
        coords[axis["key"]] = (axis["key"], np.asarray(axis["values"]))
        for key, values in axis["zip"]:
            coords[key] = (axis["key"], np.asarray(values))
    data = {"status": (dims, status.astype(str)), "reason": (dims, reason.astype(str))}
    data.update({k: (dims, v) for k, v in sorted(scalars.items())})
    radii = profiles.pop("r", {})
    fixed = _common(radii)
    cells = max((v.size for v in radii.values()), default=0)
    rdim = "r" if fixed is not None else "cell"
    if fixed is not None:
        coords["r"] = ("r", fixed)
    elif radii:
        data["r"] = ((*dims, "cell"), _stack(radii, shape, cells))
    for key, values in profiles.items():
        data[key] = ((*dims, rdim), _stack(values, shape, cells))
    attrs = {k: meta.get(k, "") for k in _SCENE_ATTRS}
    attrs.update({f"{s}_points": int(np.sum(status == s)) for s in (*store.STATUSES, "pending")})
    attrs["store_format"] = f"{store.FORMAT} {store.FORMAT_VERSION}"
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _common(radii: dict[int, np.ndarray]) -> np.ndarray | None:
    """The radii every point shares, or None when they differ."""
    first = next(iter(radii.values()), None)
    if first is None or any(v.shape != first.shape or not np.array_equal(v, first)
                            for v in radii.values()):
        return None
    return np.array(first)


def _stack(values: dict[int, np.ndarray], shape: tuple, cells: int) -> np.ndarray:
    out = np.full((*shape, cells), np.nan)
    flat = out.reshape(-1, cells)
    for i, v in values.items():
        flat[i, :v.size] = v
    return out
