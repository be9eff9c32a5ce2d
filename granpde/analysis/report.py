"""Figures and tables of the comparison (:mod:`granpde.analysis.comparison`)."""

from __future__ import annotations

import csv
import io as _io
from pathlib import Path

import numpy as np

from .. import experiments
from .._output import atomic_open, prepare_folder, save_figure, write_text
from ..io import write_json
from . import regimes
from .comparison import CONFINEMENTS, ComparisonResult

COLOURS = {"ktgf": "C0", "ktgf_friction": "C1", "divergence": "C2", "mu_i": "C3"}
LABELS = {"ktgf": "KTGF", "ktgf_friction": "KTGF + friction", "divergence": "viscosity divergence",
          "mu_i": r"$\mu(I)$"}
FACT_COLUMNS = ("shear_band", "rate_independent_profile", "exponential_fluctuations",
                "fluctuation_power_law", "rate_independent_stress",
                "rate_independent_stress_pressure")


def _plt():
    import matplotlib.pyplot as plt

    return plt


def plot_profiles(result: ComparisonResult, path):
    """u/V, sqrt(T)/V and nu against distance [d] at the reference speed (fill, no slip)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8), constrained_layout=True)
    for family in result.setup.families:
        sol = result.reference(family)
        if sol is None:
            continue
        v = sol.scene.speed_scale
        kw = {"color": COLOURS[family], "label": LABELS[family]}
        axes[0].plot(sol.distance, sol.u_theta / v, **kw)
        if sol.temperature is not None:
            axes[1].plot(sol.distance, np.sqrt(sol.temperature) / v, **kw)
        axes[2].plot(sol.distance, sol.nu, **kw)
    for ax, label in zip(axes, (r"$u_\theta/V$", r"$\sqrt{T}/V$", r"$\nu$"), strict=True):
        ax.set_xlabel("distance from the moving wall [d]")
        ax.set_ylabel(label)
    axes[1].set_yscale("log")
    axes[0].legend(fontsize=8)
    s = result.setup
    fig.suptitle(f"Couette cell, fill {s.fill:g}, no-slip adiabatic walls, "
                 f"V = {s.reference_speed:g} m/s")
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def plot_stress(result: ComparisonResult, path):
    """Inner-wall shear stress against wall speed (log-log) for fill and pressure confinement."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for ax, conf in zip(axes, CONFINEMENTS, strict=True):
        ref_tau = []
        for family in result.setup.families:
            for walls, style in (("no_slip", "-o"), ("johnson_jackson", "--s")):
                sweep = result.sweeps.get((family, conf, walls))
                if sweep is None or len(sweep.solutions) < 1:
                    continue
                v, tau = sweep.stresses()
                ax.loglog(v, tau, style, color=COLOURS[family], ms=4,
                          label=f"{LABELS[family]}, {walls.replace('_', ' ')}")
                ref_tau.append(tau[np.argmin(np.abs(np.log(v)))])
        speeds = np.array(sorted(result.setup.speeds))
        if ref_tau:
            mid = float(np.exp(np.mean(np.log(ref_tau))))
            ax.loglog(speeds, mid * speeds**2, ":", color="grey", label="Bagnold, slope 2")
            ax.loglog(speeds, mid * np.ones_like(speeds), "-.", color="grey",
                      label="rate independent, slope 0")
        ax.set_xlabel("inner wall speed V [m/s]")
        ax.set_ylabel(r"shear stress at the inner wall $|\tau_{r\theta}|$ [Pa]")
        what = (f"fill {result.setup.fill:g}" if conf == "fill"
                else f"pressure {result.setup.pressure:g} Pa")
        ax.set_title(f"{conf} confinement ({what})")
    axes[1].legend(fontsize=7, loc="best")
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def plot_fluctuations(result: ComparisonResult, path):
    """delta V = sqrt(T) against the local shear rate (log-log), with the measured exponent."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.8, 4.4), constrained_layout=True)
    anchor = None
    for family in result.setup.families:
        sol = result.reference(family)
        if sol is None or sol.temperature is None:
            continue
        rate, dv = np.abs(sol.shear_rate), np.sqrt(sol.temperature)
        keep = rate > 0
        ax.loglog(rate[keep], dv[keep], ".", ms=4, color=COLOURS[family], label=LABELS[family])
        if anchor is None or family == "divergence":  # the band passes through the model
            anchor = (float(np.median(rate[keep])), float(np.median(dv[keep])))
    if anchor is not None:
        x = np.geomspace(*ax.get_xlim(), 50)
        m = experiments.FACTS_BY_ID["fluctuation_power_law"].measured
        lo = anchor[1] * (x / anchor[0]) ** (m.value - m.uncertainty)
        hi = anchor[1] * (x / anchor[0]) ** (m.value + m.uncertainty)
        ax.fill_between(x, np.minimum(lo, hi), np.maximum(lo, hi), color="grey", alpha=0.25,
                        label=rf"measured exponent {m.value:g} $\pm$ {m.uncertainty:g}")
    ax.set_xlabel(r"local shear rate $|\dot\gamma|$ [1/s]")
    ax.set_ylabel(r"$\delta V = \sqrt{T}$ [m/s]")
    ax.set_title(f"fluctuations vs shear rate, V = {result.setup.reference_speed:g} m/s")
    ax.legend(fontsize=8)
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def plot_regimes(result: ComparisonResult, path, confinement: str = "pressure"):
    """Regime of every cell against wall speed, one panel per family."""
    plt = _plt()
    from matplotlib.colors import ListedColormap

    families = result.setup.families
    fig, axes = plt.subplots(1, len(families), figsize=(3.4 * len(families), 3.8),
                             constrained_layout=True, sharey=True)
    cmap = ListedColormap(["#4c72b0", "#55a868", "#c44e52"])
    mesh = None
    for ax, family in zip(np.atleast_1d(axes), families, strict=True):
        sweep = result.sweeps[(family, confinement, "no_slip")]
        ax.set_title(LABELS[family])
        ax.set_xlabel("distance from the moving wall [d]")
        if len(sweep.solutions) < 1:
            continue
        speeds = sweep.speeds
        codes = []
        for v in speeds:
            prof = regimes.as_profile(sweep.solutions[v])
            codes.append(regimes.classify(prof.inertial_number(), prof.nu))
        x = regimes.as_profile(sweep.solutions[speeds[0]]).distance
        edges_v = np.sqrt(np.array(speeds[:-1]) * np.array(speeds[1:])) if len(speeds) > 1 else []
        v_edges = np.concatenate([[speeds[0] / 1.8], edges_v, [speeds[-1] * 1.8]])
        dx = x[1] - x[0]
        x_edges = np.concatenate([x - dx / 2, [x[-1] + dx / 2]])
        mesh = ax.pcolormesh(x_edges, v_edges, np.array(codes), cmap=cmap, vmin=-0.5, vmax=2.5)
        ax.set_yscale("log")
    np.atleast_1d(axes)[0].set_ylabel("inner wall speed V [m/s]")
    if mesh is not None:
        bar = fig.colorbar(mesh, ax=axes, ticks=[0, 1, 2])
        bar.ax.set_yticklabels([r.replace("_", " ") for r in regimes.REGIMES])
    th = regimes.RegimeThresholds()
    fig.suptitle(f"regimes ({confinement} confinement): quasi-static I < {th.quasi_static:g}, "
                 f"gas-like I >= {th.gas:g} or nu < {th.nu_dilute:g}")
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def plot_walls(result: ComparisonResult, path):
    """Stress-rate exponent per family for each wall condition and confinement (fact 5)."""
    plt = _plt()
    rows = [r for r in result.wall_table if r["stress_exponent"] is not None]
    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    labels = [f"{LABELS[r['family']]}\n{r['confinement']}, {r['walls'].replace('_', ' ')}"
              for r in rows]
    values = [r["stress_exponent"] for r in rows]
    ax.barh(range(len(rows)), values, color=[COLOURS[r["family"]] for r in rows])
    ax.set_yticks(range(len(rows)), labels, fontsize=6)
    cut = experiments.check_rate_independent_stress(speeds=[1, 2], stresses=[1, 1]).criterion
    for x, style in ((0.0, "-"), (2.0, ":")):
        ax.axvline(x, color="grey", ls=style)
    ax.axvspan(-0.2, 0.2, color="grey", alpha=0.2, label=f"fact 5 reproduced ({cut})")
    ax.set_xlabel(r"stress-rate exponent n, $\tau \propto V^n$")
    ax.legend(fontsize=7, loc="lower right")
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def summary_rows(result: ComparisonResult) -> list[dict]:
    rows = []
    for family, s in result.summaries.items():
        row = {
            "family": family,
            "velocity_length_d": s.velocity_length,
            "temperature_length_d": s.temperature_length,
            "fluctuation_exponent": s.fluctuation_exponent,
            "stress_exponent_fill": s.stress_exponent.get("fill"),
            "stress_exponent_pressure": s.stress_exponent.get("pressure"),
        }
        for name in regimes.REGIMES:
            row[f"fraction_{name}"] = None if s.fractions is None else s.fractions.get(name)
        for fact in FACT_COLUMNS:
            v = s.verdicts.get(fact)
            row[f"{fact}"] = None if v is None else v["reproduced"]
            row[f"{fact}_value"] = None if v is None else v["value"]
        rows.append(row)
    return rows


def _cell(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value)


def summary_text(result: ComparisonResult) -> str:
    """The summary table as aligned text (what ``granpde compare`` prints)."""
    out = _io.StringIO()
    cols = [("family", "family"), ("l_u [d]", "velocity_length_d"),
            ("l_T [d]", "temperature_length_d"), ("dV~g^n", "fluctuation_exponent"),
            ("n fill", "stress_exponent_fill"), ("n press", "stress_exponent_pressure"),
            ("static", "fraction_quasi_static"), ("liquid", "fraction_dense_liquid"),
            ("gas", "fraction_gas_like")]
    rows = summary_rows(result)
    out.write("  ".join(f"{h:>14s}" if i == 0 else f"{h:>9s}" for i, (h, _) in enumerate(cols))
              + "\n")
    for row in rows:
        out.write("  ".join(f"{_cell(row[k]):>14s}" if i == 0 else f"{_cell(row[k]):>9s}"
                            for i, (_, k) in enumerate(cols)) + "\n")
    out.write("\nexperimental facts (value that decides in brackets):\n")
    for fact in experiments.FACTS:
        out.write(f"  {fact.number}. {fact.statement}\n")
    facts = FACT_COLUMNS
    out.write(f"{'':>16s}" + "".join(f"{'fact ' + str(i + 1):>17s}" for i in range(5))
              + f"{'5 (pressure)':>17s}\n")
    for row in rows:
        cells = [f"{_cell(row[f])} ({_cell(row[f + '_value'])})" for f in facts]
        out.write(f"{row['family']:>16s}" + "".join(f"{c:>17s}" for c in cells) + "\n")
    out.write("\nwall conditions and fact 5 (stress-rate exponent n, reproduced if |n| < 0.2):\n")
    for r in result.wall_table:
        out.write(f"  {r['family']:>14s} {r['confinement']:>9s} {r['walls']:>16s}  "
                  f"n = {_cell(r['stress_exponent']):>7s}  {_cell(r['reproduces_fact_5']):>3s}"
                  f"  ({r['solved_speeds']} speeds solved, {r['failed_speeds']} failed)\n")
    return out.getvalue()


def write_report(result: ComparisonResult, out_dir) -> list[Path]:
    """Write the figures, summary.csv and summary.json into ``out_dir``."""
    out = prepare_folder(out_dir)
    paths = {
        "profiles.png": plot_profiles, "stress_vs_speed.png": plot_stress,
        "fluctuations.png": plot_fluctuations, "regime_map.png": plot_regimes,
        "walls.png": plot_walls,
    }
    written = []
    for name, plot in paths.items():
        plot(result, out / name)
        written.append(out / name)
    rows = summary_rows(result)
    with atomic_open(out / "summary.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows([{k: ("" if v is None else v) for k, v in r.items()} for r in rows])
    failures = {"/".join(k): {str(v): e for v, e in s.failures.items()}
                for k, s in result.sweeps.items() if s.failures}
    write_json(out / "summary.json", {
        "setup": result.setup.describe(),
        "facts": [{"id": f.id, "number": f.number, "statement": f.statement,
                   "citation": f.citation, "provenance": f.provenance} for f in experiments.FACTS],
        "families": {f: {"summary": r, "verdicts": result.summaries[f].verdicts,
                         "analysis": result.summaries[f].analysis}
                     for f, r in zip(result.summaries, rows, strict=True)},
        "walls": result.wall_table,
        "failures": failures,
    })
    written += [out / "summary.csv", out / "summary.json"]
    write_text(out / "summary.txt", summary_text(result))
    written.append(out / "summary.txt")
    return written
