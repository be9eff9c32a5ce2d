"""Figures of the comparison (:mod:`granpde.analysis.comparison`).

Every figure says what it fits and what failed: a speed without a solution is
marked (a symbol at the bottom of the stress panels, a hatched row in the
regime map) and counted; guides and bands say what they are anchored to; the
fitted tails and exponents the verdicts use are drawn. All figures go through
:func:`_save`. How to read them: :ref:`user-compare`.
"""

from __future__ import annotations

import numpy as np

from .. import experiments
from .._output import save_figure
from . import regimes
from .comparison import CONFINEMENTS, WALLS, ComparisonResult

COLOURS = {"ktgf": "C0", "ktgf_friction": "C1", "divergence": "C2", "mu_i": "C3"}
LABELS = {"ktgf": "KTGF", "ktgf_friction": "KTGF + friction", "divergence": "viscosity divergence",
          "mu_i": r"$\mu(I)$"}
WALL_TEXT = {"no_slip": "no slip", "johnson_jackson": "Johnson-Jackson (JJ) inner"}
WALL_SHORT = {"no_slip": "no slip", "johnson_jackson": "JJ"}
#: marker of a speed without a solution, by :class:`~.comparison.Failure` kind
FAILURE_MARKERS = {"failed": "x", "refused": "D"}
FAILURE_HATCH = {"failed": "///", "refused": "xx"}
FAILURE_TEXT = {"failed": "no steady state found (solver failed)",
                "refused": "no state of the model (refused)"}
#: cells whose |shear rate| is below this many times a frictional model's
#: regularisation rate are drawn as its plug (their rate is set by the regularisation)
PLUG_FACTOR = 10.0
#: lowest u/V drawn on the log axis of the profiles
VELOCITY_FLOOR = 1e-6


def _plt():
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path) -> None:
    """Write ``fig`` to ``path`` (a path or a binary file object) and close it."""
    save_figure(fig, path, dpi=120)
    _plt().close(fig)


def _regularisation(sol) -> float | None:
    """The Schaeffer regularisation rate [1/s] of a frictional model, else ``None``."""
    model = sol.scene.model
    if not model.has_friction:
        return None
    choice = model["frictional_viscosity"]
    return dict(zip(choice.closure.params, choice.par, strict=True)).get("shear_rate_reg")


def _fit_label(family: str, fit, symbol: str) -> str:
    if fit.ok:
        return f"{LABELS[family]}: {symbol} = {fit.value:.3g} d ($R^2$ = {fit.r_squared:.3g})"
    if fit.failure == "short_window":
        return f"{LABELS[family]}: no {symbol} (tail shorter than the fit needs)"
    return f"{LABELS[family]}: no {symbol} ({fit.failure})"


def _draw_tail(ax, fit, scale: float) -> None:
    """The fitted exponential exp(a - y/l)/scale over its window, dashed."""
    if not fit.ok or fit.window is None:
        return
    y = np.linspace(*fit.window, 20)
    ax.plot(y, np.exp(fit.intercept - y / fit.value) / scale, "--", color="k", lw=1.0)


def plot_profiles(result: ComparisonResult, path):
    """u/V, sqrt(T)/V (log) and nu against distance [d] at the reference speed (fill, no
    slip), with the exponential tails that decide facts 1 and 3 drawn over their windows."""
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(14, 5.4), constrained_layout=True)
    for family in result.setup.families:
        sol = result.reference(family)
        if sol is None:
            continue
        v = sol.scene.speed_scale
        analysis = regimes.analyze(sol)
        lu, lt = analysis.decays["velocity"], analysis.decays["fluctuation"]
        colour = COLOURS[family]
        axes[0].plot(sol.distance, np.maximum(sol.u_theta / v, VELOCITY_FLOOR), color=colour,
                     label=_fit_label(family, lu, r"$\ell_u$"))
        _draw_tail(axes[0], lu, 1.0)
        if sol.temperature is not None:
            axes[1].plot(sol.distance, np.sqrt(sol.temperature) / v, color=colour,
                         label=_fit_label(family, lt, r"$\ell_T$"))
            _draw_tail(axes[1], lt, v)
        axes[2].plot(sol.distance, sol.nu, color=colour, label=LABELS[family])
    for ax in axes[:2]:
        ax.plot([], [], "k--", lw=1.0, label="fitted exponential tail, over its window")
    for ax, label in zip(axes, (r"$u_\theta/V$", r"$\sqrt{T}/V$", r"$\nu$"), strict=True):
        ax.set_xlabel("distance from the moving wall [d]")
        ax.set_ylabel(label)
    axes[0].set_yscale("log")
    axes[0].set_ylim(VELOCITY_FLOOR / 2, 2.0)
    axes[1].set_yscale("log")
    for ax in axes:
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16))
    axes[0].set_title(f"velocity (values below {VELOCITY_FLOOR:g} drawn at it)", fontsize=9)
    axes[1].set_title("velocity fluctuations", fontsize=9)
    axes[2].set_title("solids fraction", fontsize=9)
    s = result.setup
    fig.suptitle(f"Couette cell, fill {s.fill:g}, no-slip adiabatic walls, "
                 f"V = {s.reference_speed:g} m/s")
    _save(fig, path)


def _failure_legend(ax, kinds) -> None:
    for kind in FAILURE_MARKERS:
        if kind in kinds:
            ax.plot([], [], FAILURE_MARKERS[kind], color="k", ms=6, mew=2, mfc="none",
                    label=f"{FAILURE_TEXT[kind]}: at the bottom, in the case's colour")


def plot_stress(result: ComparisonResult, path):
    """Inner-wall shear stress against wall speed (log-log) for fill and pressure confinement;
    every speed without a solution is marked at the bottom of its panel."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(13, 6.4), constrained_layout=True)
    ref_v = result.setup.reference_speed
    kinds = set()
    for ax, conf in zip(axes, CONFINEMENTS, strict=True):
        counts, total, row = dict.fromkeys(FAILURE_MARKERS, 0), 0, 0
        ref_tau, lows, highs = [], [], []
        for family in result.setup.families:
            for walls, style in (("no_slip", "-o"), ("johnson_jackson", "--s")):
                sweep = result.sweeps.get((family, conf, walls))
                if sweep is None:
                    continue
                total += len(sweep.solutions) + len(sweep.failures)
                label = f"{LABELS[family]}, {WALL_TEXT[walls]} wall"
                if sweep.solutions:
                    v, tau = sweep.stresses()
                    ax.loglog(v, tau, style, color=COLOURS[family], ms=4,
                              label=label if conf == CONFINEMENTS[0] else None)
                    lows.append(tau.min())
                    highs.append(tau.max())
                    if ref_v in sweep.solutions:
                        ref_tau.append(sweep.solutions[ref_v].shear_stress_inner)
                for k, (speed, failure) in enumerate(sorted(sweep.failures.items())):
                    counts[failure.kind] += 1
                    kinds.add(failure.kind)
                    at = (speed, 0.03 + 0.04 * row)
                    ax.plot(*at, FAILURE_MARKERS[failure.kind], color=COLOURS[family], ms=7,
                            mew=2, mfc="none", transform=ax.get_xaxis_transform())
                    if k == 0:  # one label per case, at its slowest failed speed
                        last = speed == max(result.setup.speeds)
                        ax.annotate(WALL_SHORT[walls], at, xycoords=ax.get_xaxis_transform(),
                                    xytext=(-7 if last else 7, -3), textcoords="offset points",
                                    ha="right" if last else "left", fontsize=7,
                                    color=COLOURS[family])
                row += 1 if sweep.failures else 0
        speeds = np.array(sorted(result.setup.speeds))
        first = conf == CONFINEMENTS[0]
        if ref_tau:
            mid = float(np.exp(np.mean(np.log(ref_tau))))
            anchor = f"through the geometric mean of each panel's stresses at {ref_v:g} m/s"
            ax.loglog(speeds, mid * (speeds / ref_v) ** 2, ":", color="grey",
                      label=f"Bagnold, slope 2, {anchor}" if first else None)
            ax.loglog(speeds, mid * np.ones_like(speeds), "-.", color="grey",
                      label="rate independent, slope 0, same anchor" if first else None)
        if lows:
            ax.set_ylim(min(lows) / 8.0, max(highs) * 4.0)
        ax.set_xlabel("inner wall speed V [m/s]")
        ax.set_ylabel(r"shear stress at the inner wall $|\tau_{r\theta}|$ [Pa]")
        what = (f"mean fill {result.setup.fill:g}" if conf == "fill"
                else f"{result.setup.pressure:g} Pa at the outer wall")
        missing = sum(counts.values())
        ax.set_title(f"{conf} confinement ({what})\n{total - missing} of {total} solves, "
                     f"{missing} without a solution", fontsize=10)
    _failure_legend(axes[0], kinds)
    fig.legend(fontsize=8, loc="outside lower center", ncols=3)
    _save(fig, path)


def plot_fluctuations(result: ComparisonResult, path):
    """delta V = sqrt(T) against the local shear rate (log-log) at the reference speed, with
    each family's fitted exponent and the measured one as a band through the divergence model."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.2, 5.2), constrained_layout=True)
    anchor = None
    for family in result.setup.families:
        sol = result.reference(family)
        if sol is None or sol.temperature is None:
            continue
        rate, dv = np.abs(sol.shear_rate), np.sqrt(sol.temperature)
        fit = regimes.fluctuation_exponent(sol)
        fitted = f"fitted n = {fit.value:.3g}" if fit.ok else "no fit"
        keep = rate > 0
        reg = _regularisation(sol)
        plug = keep & (rate < PLUG_FACTOR * reg) if reg is not None else np.zeros_like(keep)
        free = keep & ~plug
        ax.loglog(rate[free], dv[free], ".", ms=4, color=COLOURS[family],
                  label=f"{LABELS[family]} ({fitted}, all cells)")
        if plug.any():
            ax.loglog(rate[plug], dv[plug], "o", ms=4, mfc="none", color=COLOURS[family],
                      label=(f"{LABELS[family]}: {int(plug.sum())} plug cells, "
                             rf"$|\dot\gamma|$ < {PLUG_FACTOR:g} x the regularisation rate"))
            ax.axvline(reg, color=COLOURS[family], ls=":", lw=1)
            ax.annotate(f"regularisation rate\n{reg:g} 1/s (shear_rate_reg)", (reg, 0.02),
                        xycoords=("data", "axes fraction"), xytext=(4, 0),
                        textcoords="offset points", fontsize=7, color=COLOURS[family])
        if anchor is None or family == "divergence":
            anchor = (float(np.median(rate[free])), float(np.median(dv[free])), family)
    if anchor is not None:
        x = np.geomspace(*ax.get_xlim(), 50)
        m = experiments.FACTS_BY_ID["fluctuation_power_law"].measured
        lo = anchor[1] * (x / anchor[0]) ** (m.value - m.uncertainty)
        hi = anchor[1] * (x / anchor[0]) ** (m.value + m.uncertainty)
        ax.fill_between(x, np.minimum(lo, hi), np.maximum(lo, hi), color="grey", alpha=0.25,
                        label=(rf"measured exponent {m.value:g} $\pm$ {m.uncertainty:g} "
                               "(Losert et al. 2000): the slope only;"
                               f"\ndrawn through the median point (+) of {LABELS[anchor[2]]}"))
        ax.plot(*anchor[:2], "k+", ms=10)
    ax.set_xlabel(r"local shear rate $|\dot\gamma|$ [1/s]")
    ax.set_ylabel(r"$\delta V = \sqrt{T}$ [m/s]")
    s = result.setup
    ax.set_title(f"fluctuations vs shear rate: fill {s.fill:g}, no slip, "
                 f"V = {s.reference_speed:g} m/s", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    _save(fig, path)


def _speed_edges(speeds: list[float]) -> np.ndarray:
    """Row edges on a log axis: geometric midpoints, the ends a half step out."""
    v = np.array(sorted(speeds), dtype=float)
    if v.size == 1:
        return np.array([v[0] / 1.8, v[0] * 1.8])
    mid = np.sqrt(v[:-1] * v[1:])
    return np.concatenate([[v[0] ** 2 / mid[0]], mid, [v[-1] ** 2 / mid[-1]]])


def plot_regimes(result: ComparisonResult, path, confinement: str = "pressure"):
    """Regime of every cell against wall speed, one panel per family; a speed without a
    solution is a hatched row that says why."""
    plt = _plt()
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    families = result.setup.families
    fig, axes = plt.subplots(1, len(families), figsize=(3.6 * len(families), 4.4),
                             constrained_layout=True, sharey=True)
    axes = np.atleast_1d(axes)
    cmap = ListedColormap(["#4c72b0", "#55a868", "#c44e52"])
    speeds = sorted(result.setup.speeds)
    edges = _speed_edges(speeds)
    mesh, kinds, missing = None, set(), 0
    for ax, family in zip(axes, families, strict=True):
        sweep = result.sweeps[(family, confinement, "no_slip")]
        ax.set_xlabel("distance from the moving wall [d]")
        for k, v in enumerate(speeds):
            lo, hi = edges[k], edges[k + 1]
            if v in sweep.solutions:
                prof = regimes.as_profile(sweep.solutions[v])
                x = prof.faces / prof.diameter - prof.faces[0] / prof.diameter
                codes = regimes.classify(prof.inertial_number(), prof.nu)
                mesh = ax.pcolormesh(x, [lo, hi], codes[None, :], cmap=cmap, vmin=-0.5,
                                     vmax=2.5)
            elif v in sweep.failures:
                kind = sweep.failures[v].kind
                kinds.add(kind)
                missing += 1
                ax.axhspan(lo, hi, facecolor="0.92", edgecolor="0.5", hatch=FAILURE_HATCH[kind],
                           lw=0)
                ax.text(0.5, np.sqrt(lo * hi), f"V = {v:.3g} m/s:\n{FAILURE_TEXT[kind]}",
                        transform=ax.get_yaxis_transform(), ha="center", va="center",
                        fontsize=7, bbox={"facecolor": "white", "edgecolor": "none",
                                          "alpha": 0.8})
        total = len(sweep.solutions) + len(sweep.failures)
        ax.set_title(f"{LABELS[family]}: {len(sweep.solutions)} of {total} speeds solved",
                     fontsize=9)
        ax.set_yscale("log")
        ax.set_ylim(edges[0], edges[-1])
    axes[0].set_ylabel("inner wall speed V [m/s]")
    if mesh is not None:
        bar = fig.colorbar(mesh, ax=axes, ticks=[0, 1, 2])
        bar.ax.set_yticklabels([regimes.REGIME_LABELS[r] for r in regimes.REGIMES])
    if kinds:
        handles = [Patch(facecolor="0.92", edgecolor="0.5", hatch=FAILURE_HATCH[k],
                         label=f"hatched: {FAILURE_TEXT[k]}") for k in sorted(kinds)]
        fig.legend(handles=handles, loc="outside lower center", fontsize=8,
                   ncols=len(handles))
    th = regimes.RegimeThresholds()
    what = (f"mean fill {result.setup.fill:g}" if confinement == "fill"
            else f"{result.setup.pressure:g} Pa at the outer wall")
    fig.suptitle(f"regimes ({confinement} confinement, {what}, no-slip walls): "
                 f"quasi-static I < {th.quasi_static:g}, gas-like I >= {th.gas:g} or "
                 f"nu < {th.nu_dilute:g}; speeds without a solution: {missing}", fontsize=10)
    _save(fig, path)


REGIME_MARKERS = {"quasi_static": "s", "dense_liquid": "o", "gas_like": "^"}


def plot_walls(result: ComparisonResult, path):
    """Stress-rate exponent per family for each wall condition and confinement (fact 5): the
    bar is one power law over the solved speeds, the markers the fit per wall regime."""
    plt = _plt()
    order = {f: i for i, f in enumerate(result.setup.families)}
    rows = sorted(result.wall_table, key=lambda r: (order.get(r["family"], 99),
                                                    CONFINEMENTS.index(r["confinement"]),
                                                    WALLS.index(r["walls"])))[::-1]
    fig, ax = plt.subplots(figsize=(9, 0.42 * len(rows) + 2.2), constrained_layout=True)
    labels, y = [], np.arange(len(rows))
    cut = experiments.check_rate_independent_stress(speeds=[1, 2], stresses=[1, 1]).criterion
    ax.axvspan(-0.2, 0.2, color="grey", alpha=0.2, label=f"fact 5 reproduced ({cut})")
    ax.axvline(0.0, color="grey", ls="-", lw=1)
    ax.axvline(2.0, color="grey", ls=":", lw=1.5)
    ax.text(0.0, 1.0, "rate independent\nn = 0", transform=ax.get_xaxis_transform(),
            ha="center", va="bottom", fontsize=8)
    ax.text(2.0, 1.0, "Bagnold\nn = 2", transform=ax.get_xaxis_transform(), ha="center",
            va="bottom", fontsize=8)
    seen = set()
    for k, r in enumerate(rows):
        total = r["solved_speeds"] + r["failed_speeds"]
        labels.append(f"{LABELS[r['family']]}, {r['confinement']}, "
                      f"{WALL_TEXT[r['walls']]} ({r['solved_speeds']}/{total} speeds)")
        if r["stress_exponent"] is None:
            ax.text(0.02, k, f"no fit: {r['reason']}", va="center", fontsize=7,
                    transform=ax.get_yaxis_transform())
            continue
        ax.barh(k, r["stress_exponent"], color=COLOURS[r["family"]], height=0.6)
        for name, value in r["regime_exponents"].items():
            if value is None:
                continue
            label = None if name in seen else (
                f"fit over the speeds with a {regimes.REGIME_LABELS[name]} wall cell")
            seen.add(name)
            ax.plot(value, k, REGIME_MARKERS[name], color="k", mfc="white", ms=6, label=label)
    ax.set_yticks(y, labels, fontsize=8)
    ax.tick_params(axis="x", labelsize=9)
    ax.set_ylim(-0.7, len(rows) - 0.3)
    ax.set_xlabel(r"stress-rate exponent n of $\tau \propto V^n$ (bar: one fit over all "
                  "solved speeds)", fontsize=9)
    fig.legend(fontsize=8, loc="outside lower center", ncols=2)
    ax.set_title("wall conditions and fact 5", fontsize=10, pad=28)
    _save(fig, path)
