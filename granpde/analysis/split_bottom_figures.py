"""Figures of the split-bottom comparison (:mod:`granpde.analysis.split_bottom_comparison`).

Every panel names what failed (a fill without a solution is listed in it), and the guides
say what they are: the recollected laws ([M]) are drawn grey and dashed and labelled
"recollected", the minimum-dissipation centre is this package's own computation of the
local rate-independent limit. Lengths are in mm.
"""

from __future__ import annotations

import numpy as np
from scipy.special import erf

from ..experiments import split_bottom as facts
from .figures import COLOURS as _COUETTE_COLOURS
from .figures import LABELS as _COUETTE_LABELS
from .figures import _plt, _save
from .split_bottom_comparison import SplitBottomResult

COLOURS = {**_COUETTE_COLOURS, "nonlocal": "C4"}
LABELS = {**_COUETTE_LABELS, "nonlocal": "nonlocal fluidity"}
MM = 1e3


def _panels(n: int, width: float = 4.0, height: float = 3.2):
    cols = min(n, 3)
    rows = -(-n // cols)
    fig, axes = _plt().subplots(rows, cols, figsize=(width * cols, height * rows),
                                squeeze=False, layout="constrained")
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, list(axes.flat[:n])


def _geometry(result: SplitBottomResult) -> dict:
    return result.setup.describe()


def _failed_note(ax, items) -> None:
    failed = [x for x in items if x.failure is not None]
    if failed:
        text = "no solution:\n" + "\n".join(
            f"h = {MM * x.fill:g} mm" + ("" if x.factor == 1 else f", Omega x {x.factor:g}")
            for x in failed)
        ax.text(0.03, 0.97, text, transform=ax.transAxes, va="top", fontsize=7, color="red")


def _legend(ax) -> None:
    if ax.get_legend_handles_labels()[0]:  # a family without a solution has no lines
        ax.legend(fontsize=7, loc="lower right")


def _marks(ax, g: dict) -> None:
    ax.set_xlim(MM * g["r_inner"], MM * g["r_outer"])
    for r, name in ((g["r_inner"], "$R_i$"), (g["r_split"], "$R_s$")):
        ax.axvline(MM * r, color="0.6", lw=0.8, ls=":")
        ax.text(MM * r, 0.5, f" {name}", ha="left", va="center", fontsize=7, color="0.4",
                transform=ax.get_xaxis_transform())


def plot_surface_profiles(result: SplitBottomResult, path) -> None:
    """omega/Omega(r) at the surface, one panel per family and a line per fill, the erf fit
    dashed; the last panel: every clear fill against (r - R_c)/W with the erf."""
    g = _geometry(result)
    fams = list(result.families.values())
    fig, axes = _panels(len(fams) + 1)
    cmap = _plt().get_cmap("viridis")
    fills = result.setup.fills
    for ax, fam in zip(axes, fams, strict=False):
        for k, x in enumerate(fam.fills):
            if x.solution is None:
                continue
            colour = cmap(k / max(len(fills) - 1, 1))
            r = x.solution.r
            ax.plot(MM * r, x.ratio[:, -1], color=colour, label=f"h = {MM * x.fill:g} mm")
            band = fam.bands[x.fill]
            if np.isfinite(band["centre"]):
                ax.plot(MM * r, 0.5 + 0.5 * erf((r - band["centre"]) / band["width"]),
                        color=colour, ls="--", lw=0.8)
        _marks(ax, g)
        _failed_note(ax, fam.fills)
        ax.set(title=LABELS[fam.family], xlabel="r [mm]", ylabel=r"$\omega/\Omega$ at the surface",
               ylim=(-0.05, 1.05))
        _legend(ax)
    ax = axes[-1]
    lam = np.linspace(-3, 3, 200)
    ax.plot(lam, 0.5 + 0.5 * erf(lam), color="k", lw=2, alpha=0.3,
            label=r"$\frac{1}{2}+\frac{1}{2}\,\mathrm{erf}\,\lambda$")
    for fam in fams:
        for h, band in fam.bands.items():
            x = fam.solved(h)
            if band["clear"] and np.isfinite(band["centre"]):
                ax.plot((x.solution.r - band["centre"]) / band["width"], x.ratio[:, -1], ".",
                        ms=3, color=COLOURS[fam.family])
        if fam.bands:
            ax.plot([], [], ".", color=COLOURS[fam.family], label=LABELS[fam.family])
    ax.set(title="collapse (fills clear of the inner cylinder)",
           xlabel=r"$\lambda = (r - R_c)/W$", ylabel=r"$\omega/\Omega$", xlim=(-3, 3))
    ax.legend(fontsize=7)
    fig.suptitle("surface profiles: dashed, the error-function fit of each fill", fontsize=10)
    _save(fig, path)


def _series(fam, fills, key):
    return np.array([fam.bands.get(h, {}).get(key, np.nan) for h in fills], dtype=float)


def plot_centre_width(result: SplitBottomResult, path, local_centres=None) -> None:
    """R_c(h) (the surface 1/2 crossing) and W(h) (erf fit, log-log) per family, beside the
    recollected laws (grey, dashed, labelled), the 50 d line and the radial cell size.
    ``local_centres``: the minimum-dissipation centre per fill [m], where computed."""
    g = _geometry(result)
    fills = np.array(result.setup.fills)
    fig, (left, right) = _plt().subplots(1, 2, figsize=(10, 4), layout="constrained")
    hh = np.linspace(fills[0], fills[-1], 100)
    law = facts.GUIDES_BY_ID["centre_law"]
    left.plot(MM * hh, MM * facts.recollected_centre(hh, g["r_split"]), color="0.5", ls="--",
              label=f"recollected [M]: {law.law}")
    if local_centres is not None:
        left.plot(MM * fills, MM * np.asarray(local_centres), "k+-", lw=0.8,
                  label="minimum dissipation (local limit, computed)")
    left.axhline(MM * g["r_inner"], color="0.6", lw=0.8, ls=":")
    left.axhline(MM * g["r_split"], color="0.6", lw=0.8, ls=":")
    widths = []
    for fam in result.families.values():
        colour = COLOURS[fam.family]
        if not fam.bands:
            left.plot([], [], color=colour, label=f"{LABELS[fam.family]}: no solution")
            continue
        clear = np.array([fam.bands.get(h, {}).get("clear", False) for h in fills])
        rc = _series(fam, fills, "crossing")
        left.plot(MM * fills, MM * rc, "-", color=colour, label=LABELS[fam.family])
        left.plot(MM * fills[clear], MM * rc[clear], "o", color=colour)
        left.plot(MM * fills[~clear], MM * rc[~clear], "o", mfc="none", color=colour)
        w = _series(fam, fills, "width")
        ok = clear & np.isfinite(w)
        widths += list(w[ok])
        alpha = fam.width_exponent
        text = f" (alpha = {alpha:.2f})" if np.isfinite(alpha) else ""
        right.plot(MM * fills[ok], MM * w[ok], "o-", color=colour,
                   label=LABELS[fam.family] + text)
    left.set(xlabel="fill h [mm]", ylabel="$R_c$ [mm] (surface, $\\omega/\\Omega = 1/2$)",
             title="band centre (open: band at the inner cylinder)")
    left.legend(fontsize=7)
    d, cell = g["diameter"], g["cell_in_diameters"] * g["diameter"]
    right.axhline(MM * 50 * d, color="k", lw=0.8, label="50 d (fact 5)")
    right.axhline(MM * cell, color="0.6", lw=0.8, ls=":", label="radial cell")
    if widths:
        guide = facts.GUIDES_BY_ID["width_law"]
        anchor = float(np.median(widths))
        mid = float(np.sqrt(fills[0] * fills[-1]))
        right.plot(MM * hh, MM * anchor * (hh / mid) ** guide.exponent, color="0.5", ls="--",
                   label=f"recollected [M]: {guide.law} (slope only)")
    right.set(xscale="log", yscale="log", xlabel="fill h [mm]", ylabel="W [mm] (erf fit)",
              title="zone width (fills clear of the inner cylinder)")
    right.legend(fontsize=7, loc="lower right")
    _save(fig, path)


def plot_band(result: SplitBottomResult, path) -> None:
    """omega/Omega in the (r, z) plane at the rate fill, one panel per family, with the
    0.1, 0.5 and 0.9 contours and the path of the largest strain rate."""
    from . import split_bottom as zones

    g = _geometry(result)
    fill = result.setup.rate_fill
    fams = list(result.families.values())
    fig, axes = _panels(len(fams), width=4.0, height=2.6)
    mesh = None
    for ax, fam in zip(axes, fams, strict=True):
        x = fam.solved(fill)
        ax.set(title=f"{LABELS[fam.family]}, h = {MM * fill:g} mm", xlabel="r [mm]",
               ylabel="z [mm]")
        if x is None:
            _failed_note(ax, [y for y in fam.fills if y.fill == fill])
            ax.set(xlim=(MM * g["r_inner"], MM * g["r_outer"]), ylim=(0, MM * fill))
            continue
        r, z, ratio = x.solution.r, x.solution.z, x.ratio
        mesh = ax.pcolormesh(MM * r, MM * z, ratio.T, vmin=0, vmax=1, cmap="RdBu_r",
                             shading="nearest")
        ax.contour(MM * r, MM * z, ratio.T, levels=[0.1, 0.5, 0.9], colors="k",
                   linewidths=[0.6, 1.2, 0.6])
        ax.plot(MM * zones.strain_rate_path(r, ratio), MM * z, "w.", ms=3)
        ax.axvline(MM * g["r_split"], color="0.3", lw=0.8, ls=":")
    if mesh is not None:
        fig.colorbar(mesh, ax=axes, label=r"$\omega/\Omega$", shrink=0.8)
    fig.suptitle("the band in the (r, z) plane: contours 0.1, 0.5, 0.9; dots: largest strain "
                 "rate in each layer; dotted: the split", fontsize=9)
    _save(fig, path)


def plot_rate(result: SplitBottomResult, path) -> None:
    """The surface omega/Omega at the rate fill under each driving rate, per family."""
    g = _geometry(result)
    fams = list(result.families.values())
    fig, axes = _panels(len(fams))
    for ax, fam in zip(axes, fams, strict=True):
        runs = [x for x in [fam.solved(result.setup.rate_fill), *fam.rates]
                if x is not None and x.solution is not None]
        for x, ls in zip(sorted(runs, key=lambda y: y.factor), ("-.", "-", "--"),
                         strict=False):
            ax.plot(MM * x.solution.r, x.ratio[:, -1], ls, color=COLOURS[fam.family],
                    label=f"Omega x {x.factor:g}")
        changes = [v for v in fam.rate_changes.values() if np.isfinite(v)]
        worst = f"largest change {max(changes):.3g}" if changes else "no second rate"
        _marks(ax, g)
        _failed_note(ax, [*fam.rates, *[y for y in fam.fills
                                        if y.fill == result.setup.rate_fill]])
        ax.set(title=f"{LABELS[fam.family]}: {worst}", xlabel="r [mm]",
               ylabel=r"$\omega/\Omega$ at the surface", ylim=(-0.05, 1.05))
        _legend(ax)
    fig.suptitle(f"rate dependence at h = {MM * result.setup.rate_fill:g} mm "
                 f"(Omega = {result.setup.omega:g} rad/s)", fontsize=10)
    _save(fig, path)
