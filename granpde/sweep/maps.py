"""Regime maps of a sweep store over two of its axes.

:func:`regime_fields` computes, at every solved point, the regime fractions
and the shear-band width (the e-folding length of u/V from the sheared wall)
with :func:`granpde.analysis.analyze`, and the local stress exponent
n = d ln τ / d ln V from three neighbouring wall speeds with
:func:`granpde.analysis.stress_exponent` (where the wall speed is one of the
two axes). :func:`regime_map` draws them; failed and refused points are marked
on every panel, and points that are solved but have no band (the velocity
does not decay within the gap) are hatched, so no blank is ambiguous.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..analysis import regimes

SPEED = "drive.wall_speed"
_TITLES = {"quasi_static": "quasi-static", "dense_liquid": "dense-liquid",
           "gas_like": "gas-like"}
_MARKS = {"failed": ("x", "tab:red"), "refused": ("o", "tab:orange"),
          "pending": (".", "0.5")}


def _profile(point) -> regimes.Profile:
    temp = point["temperature"].values if "temperature" in point else None
    if temp is not None and np.all(np.isnan(temp)):
        temp = None
    r = point["r"].values
    return regimes.Profile(
        r, point["u_theta"].values, temp, point["shear_rate"].values,
        diameter=float(point["scene_diameter"]), density=float(point["scene_density"]),
        speed=float(point["scene_speed"]), nu=point["nu"].values,
        pressure=point["pressure"].values, wall=float(point["scene_r_inner"]),
        far_wall=float(point["scene_r_outer"]))


def plane(ds, x: str | None = None, y: str | None = None, select: dict | None = None):
    """The 2-D slice of ``ds`` over axes ``x`` and ``y`` (others fixed by ``select``)."""
    dims = [d for d in ds.status.dims]
    x = x or ds.attrs.get("chain") or dims[-1]
    if y is None:
        others = [d for d in dims if d != x]
        if not others:
            msg = f"a regime map needs two axes; the store has only {x!r}"
            raise ValueError(msg)
        y = others[0]
    for key in (x, y):
        if key not in dims:
            msg = f"{key!r} is not an axis of the store; axes: {', '.join(dims)}"
            raise ValueError(msg)
    if x == y:
        msg = f"x and y must be different axes, both are {x!r}"
        raise ValueError(msg)
    select = dict(select or {})
    rest = [d for d in dims if d not in (x, y)]
    missing = [d for d in rest if d not in select]
    if missing:
        msg = f"fix the other axes with --at KEY=VALUE: {', '.join(missing)}"
        raise ValueError(msg)
    unknown = sorted(set(select) - set(rest))
    if unknown:
        msg = f"--at {unknown[0]!r} is not a further axis of the store; axes: {', '.join(rest)}"
        raise ValueError(msg)
    cut = ds.sel(select, method="nearest") if select else ds
    return cut.transpose(y, x, ...), x, y


def regime_fields(ds, x=None, y=None, select=None, thresholds=None):
    """Regime fractions, band width [d] and stress exponent over two axes.

    Returns:
        An :class:`xarray.Dataset` over (y, x) with ``quasi_static``,
        ``dense_liquid``, ``gas_like``, ``band_width``, ``stress_exponent`` (NaN
        where not available) and the ``status`` of each point.
    """
    import xarray as xr

    cut, x, y = plane(ds, x, y, select)
    shape = cut.status.shape
    out = {name: np.full(shape, np.nan) for name in (*regimes.REGIMES, "band_width")}
    for i, j in np.ndindex(shape):
        point = cut.isel({y: i, x: j})
        if str(point.status.values) != "solved":
            continue
        result = regimes.analyze(_profile(point), thresholds=thresholds)
        for name in regimes.REGIMES:
            out[name][i, j] = result.fractions[name]
        fit = result.decays["velocity"]
        if fit.ok:
            out["band_width"][i, j] = fit.value
    out["stress_exponent"] = _local_exponent(cut, x, y)
    data = {k: ((y, x), v) for k, v in out.items()}
    data["status"] = ((y, x), cut.status.values)
    return xr.Dataset(data, coords={x: cut[x].values, y: cut[y].values})


def _local_exponent(cut, x, y) -> np.ndarray:
    """n of τ ~ V^n from each point and its neighbours along the wall-speed axis."""
    shape = cut.status.shape
    out = np.full(shape, np.nan)
    if SPEED not in (x, y) or "shear_stress_inner" not in cut:
        return out
    tau = cut.shear_stress_inner.values
    speed = cut[SPEED].values
    along = 1 if x == SPEED else 0
    tau = tau if along == 1 else tau.T
    grid = out if along == 1 else out.T
    for i in range(tau.shape[0]):
        for j in range(tau.shape[1]):
            window = slice(max(j - 1, 0), min(j + 2, tau.shape[1]))
            sub_v, sub_t = speed[window], tau[i, window]
            keep = np.isfinite(sub_t)
            if np.isfinite(tau[i, j]) and keep.sum() >= 2:
                fit = regimes.stress_exponent(sub_v[keep], sub_t[keep])
                grid[i, j] = fit.value if fit.value is not None else np.nan
    return out


def _edges(values: np.ndarray, log: bool) -> np.ndarray:
    v = np.log(values) if log else values.astype(float)
    if v.size == 1:
        e = np.array([v[0] - 0.5, v[0] + 0.5])
    else:
        mid = 0.5 * (v[1:] + v[:-1])
        e = np.concatenate(([v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]))
    return np.exp(e) if log else e


def _is_log(values: np.ndarray) -> bool:
    return values.dtype.kind == "f" and np.all(values > 0) and values.max() > 20 * values.min()


def regime_map(store_path: str | os.PathLike, *, x=None, y=None, out=None, select=None,
               thresholds=None) -> Path:
    """Draw the regime map of a store over axes ``x`` and ``y`` into a PNG; its path."""
    import matplotlib.pyplot as plt

    from .dataset import open_store

    ds = open_store(store_path)
    fields = regime_fields(ds, x, y, select, thresholds)
    y, x = fields.status.dims
    xv, yv = fields[x].values, fields[y].values
    panels = [(name, f"{_TITLES[name]} fraction", "viridis", (0.0, 1.0))
              for name in regimes.REGIMES]
    panels.append(("band_width", "shear band width ℓ(u/V) [d]", "magma", None))
    n = fields.stress_exponent.values
    if np.any(np.isfinite(n)):
        panels.append(("stress_exponent", "stress exponent n (τ ~ V^n)", "cividis",
                       (min(-0.5, np.nanmin(n)), max(2.0, np.nanmax(n)))))
    fig, axes = plt.subplots(1, len(panels), figsize=(3.6 * len(panels), 3.6),
                             constrained_layout=True, squeeze=False)
    xe, ye = _edges(xv, _is_log(xv)), _edges(yv, _is_log(yv))
    status = fields.status.values
    for ax, (name, label, cmap, limits) in zip(axes[0], panels, strict=True):
        values = np.ma.masked_invalid(fields[name].values)
        mesh = ax.pcolormesh(xe, ye, values, cmap=cmap, shading="flat",
                             vmin=None if limits is None else limits[0],
                             vmax=None if limits is None else limits[1])
        if np.any(np.isfinite(fields[name].values)):
            fig.colorbar(mesh, ax=ax, shrink=0.85)
        else:
            ax.text(0.5, 0.5, "no value at any\nsolved point", transform=ax.transAxes,
                    ha="center", va="center", fontsize=9,
                    bbox={"facecolor": "white", "edgecolor": "0.6"})
        solved_nan = (status == "solved") & ~np.isfinite(fields[name].values)
        for i, j in zip(*np.nonzero(solved_nan), strict=True):
            ax.fill_between([xe[j], xe[j + 1]], ye[i], ye[i + 1], facecolor="none",
                            edgecolor="0.6", hatch="///", linewidth=0)
        for kind, (marker, color) in _MARKS.items():
            i, j = np.nonzero(status == kind)
            if i.size:
                ax.scatter(xv[j], yv[i], marker=marker, color=color, s=40, zorder=3,
                           label=f"{kind} ({i.size})")
        ax.set_xscale("log" if _is_log(xv) else "linear")
        ax.set_yscale("log" if _is_log(yv) else "linear")
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        ax.set_title(label, fontsize=10)
    handles, labels = axes[0][0].get_legend_handles_labels()
    hatch = plt.Rectangle((0, 0), 1, 1, facecolor="none", edgecolor="0.6", hatch="///")
    fig.legend([*handles, hatch], [*labels, "solved, no value (no fit)"],
               loc="outside lower center", ncol=len(handles) + 1, fontsize=8, frameon=False)
    where = ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                      for k, v in (select or {}).items())
    fig.suptitle(f"{Path(store_path).name}: regimes over {x} and {y}"
                 + (f" at {where}" if where else ""), fontsize=11)
    out = Path(out) if out is not None else Path(str(store_path).rstrip("/") + ".png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
