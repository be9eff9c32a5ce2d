"""Tables and files of the comparison (:mod:`granpde.analysis.comparison`).

:func:`summary_text` is what ``granpde compare`` prints; :func:`write_report`
writes it with the figures of :mod:`granpde.analysis.figures`, ``summary.csv``
and ``summary.json``. Every verdict that is not a yes carries its reason, and
every number says which confinement and walls it comes from.
"""

from __future__ import annotations

import csv
import io as _io
from pathlib import Path

from .. import experiments
from .._output import atomic_open, prepare_folder, write_text
from ..io import write_json
from . import regimes
from .comparison import CONFINEMENTS, ComparisonResult
from .figures import (
    COLOURS,
    LABELS,
    plot_fluctuations,
    plot_profiles,
    plot_regimes,
    plot_stress,
    plot_walls,
)

__all__ = [
    "COLOURS",
    "FACT_COLUMNS",
    "LABELS",
    "plot_fluctuations",
    "plot_profiles",
    "plot_regimes",
    "plot_stress",
    "plot_walls",
    "summary_rows",
    "summary_text",
    "write_report",
]

FACT_COLUMNS = ("shear_band", "rate_independent_profile", "exponential_fluctuations",
                "fluctuation_power_law", "rate_independent_stress",
                "rate_independent_stress_pressure")
#: column titles of :data:`FACT_COLUMNS`
FACT_TITLES = ("fact 1", "fact 2", "fact 3", "fact 4", "fact 5", "5 (pressure)")


def summary_rows(result: ComparisonResult) -> list[dict]:
    """One flat row per family: the numbers of the summary table, each fact's answer
    (``"yes"``, ``"no"``, ``"not decided"``), the value that decides it and its reason."""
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
            row[fact] = None if v is None else v["answer"]
            row[f"{fact}_value"] = None if v is None else v["value"]
            row[f"{fact}_reason"] = None if v is None else v["reason"]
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


def _where(result: ComparisonResult) -> str:
    s = result.setup
    return (f"closed cell (mean fill {s.fill:g}), no-slip adiabatic walls, "
            f"V = {s.reference_speed:g} m/s")


def _regime_cell(fit: dict | None) -> str:
    if fit is None:
        return "-"
    if fit["value"] is None:
        return f"{fit['points']} speed: no fit"
    lo, hi = fit["window"]
    return f"{fit['value']:.3g} ({lo:.3g} to {hi:.3g} m/s, {fit['points']})"


def _write_regime_exponents(out, result: ComparisonResult) -> None:
    out.write("\nstress-rate exponent n of tau ~ V^n (no-slip walls): one fit over all solved "
              "speeds,\nand one per regime of the cell at the moving wall (speed range, number "
              "of speeds):\n")
    names = regimes.REGIMES
    out.write(f"{'family':>16s} {'confinement':>11s} {'all speeds':>10s}"
              + "".join(f"  {regimes.REGIME_LABELS[n]:>32s}" for n in names) + "\n")
    for family, s in result.summaries.items():
        for conf in CONFINEMENTS:
            fits = s.regime_exponents.get(conf, {})
            note = "  (one regime: the single fit stands)" if len(fits) == 1 else ""
            out.write(f"{family:>16s} {conf:>11s} {_cell(s.stress_exponent.get(conf)):>10s}"
                      + "".join(f"  {_regime_cell(fits.get(n)):>32s}" for n in names)
                      + note + "\n")


def _write_verdicts(out, result: ComparisonResult, rows: list[dict]) -> None:
    out.write("\nexperimental facts (answer, with the number that decides it in brackets):\n")
    for fact in experiments.FACTS:
        out.write(f"  {fact.number}. {fact.statement}\n")
    out.write(f"  facts 1-4 and the fractions above: {_where(result)}; fact 2 and fact 5 over "
              "the speed sweep;\n  '5 (pressure)': fact 5 with the pressure imposed at the "
              f"outer wall ({result.setup.pressure:g} Pa)\n")
    out.write(f"{'':>16s}" + "".join(f"{t:>19s}" for t in FACT_TITLES) + "\n")
    for row in rows:
        cells = [f"{_cell(row[f])} ({_cell(row[f + '_value'])})" for f in FACT_COLUMNS]
        out.write(f"{row['family']:>16s}" + "".join(f"{c:>19s}" for c in cells) + "\n")
    out.write("\nwhy not yes:\n")
    for row in rows:
        for fact, title in zip(FACT_COLUMNS, FACT_TITLES, strict=True):
            if row[f"{fact}_reason"]:
                out.write(f"  {row['family']}, {title}, {row[fact]}: {row[fact + '_reason']}\n")


def _write_walls(out, result: ComparisonResult) -> None:
    out.write("\nwall conditions and fact 5 (stress-rate exponent n over the solved speeds, "
              "reproduced if |n| < 0.2):\n")
    for r in result.wall_table:
        total = r["solved_speeds"] + r["failed_speeds"]
        out.write(f"  {r['family']:>14s} {r['confinement']:>9s} {r['walls']:>16s}  "
                  f"n = {_cell(r['stress_exponent']):>7s}  {r['answer']:>11s}"
                  f"  ({r['solved_speeds']} of {total} speeds solved)\n")
        for speed, failure in sorted(r["failures"].items(), key=lambda kv: float(kv[0])):
            message = failure["message"].split("; history")[0]
            out.write(f"  {'':>14s}   no solution at V = {float(speed):.3g} m/s "
                      f"({failure['kind']}): {message}\n")


def summary_text(result: ComparisonResult) -> str:
    """The summary tables as aligned text (what ``granpde compare`` prints)."""
    out = _io.StringIO()
    cols = [("family", "family"), ("l_u [d]", "velocity_length_d"),
            ("l_T [d]", "temperature_length_d"), ("dV~g^n", "fluctuation_exponent"),
            ("n fill", "stress_exponent_fill"), ("n press", "stress_exponent_pressure"),
            ("static", "fraction_quasi_static"), ("liquid", "fraction_dense_liquid"),
            ("gas", "fraction_gas_like")]
    rows = summary_rows(result)
    out.write(f"lengths, dV exponent and regime fractions: {_where(result)};\n"
              "n fill, n press: stress-rate exponents over the speed sweep, closed cell and "
              f"pressure {result.setup.pressure:g} Pa (no-slip walls)\n")
    out.write("  ".join(f"{h:>14s}" if i == 0 else f"{h:>9s}" for i, (h, _) in enumerate(cols))
              + "\n")
    for row in rows:
        out.write("  ".join(f"{_cell(row[k]):>14s}" if i == 0 else f"{_cell(row[k]):>9s}"
                            for i, (_, k) in enumerate(cols)) + "\n")
    _write_regime_exponents(out, result)
    _write_verdicts(out, result, rows)
    _write_walls(out, result)
    return out.getvalue()


def _write_csv(path: Path, rows: list[dict]) -> None:
    with atomic_open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows([{k: ("" if v is None else v) for k, v in r.items()} for r in rows])


def write_report(result: ComparisonResult, out_dir) -> list[Path]:
    """Write the figures, summary.csv, summary.json and summary.txt into ``out_dir``."""
    out = prepare_folder(out_dir)
    plots = {
        "profiles.png": plot_profiles, "stress_vs_speed.png": plot_stress,
        "fluctuations.png": plot_fluctuations, "regime_map.png": plot_regimes,
        "walls.png": plot_walls,
    }
    written = []
    for name, plot in plots.items():
        plot(result, out / name)
        written.append(out / name)
    rows = summary_rows(result)
    _write_csv(out / "summary.csv", rows)
    failures = {"/".join(k): {str(v): f.as_dict() for v, f in s.failures.items()}
                for k, s in result.sweeps.items() if s.failures}
    write_json(out / "summary.json", {
        "setup": result.setup.describe(),
        "facts": [{"id": f.id, "number": f.number, "statement": f.statement,
                   "citation": f.citation, "provenance": f.provenance} for f in experiments.FACTS],
        "families": {f: {"summary": r, "verdicts": result.summaries[f].verdicts,
                         "regime_exponents": result.summaries[f].regime_exponents,
                         "analysis": result.summaries[f].analysis}
                     for f, r in zip(result.summaries, rows, strict=True)},
        "walls": result.wall_table,
        "failures": failures,
    })
    written += [out / "summary.csv", out / "summary.json"]
    write_text(out / "summary.txt", summary_text(result))
    written.append(out / "summary.txt")
    return written
