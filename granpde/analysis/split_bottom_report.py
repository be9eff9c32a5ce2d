"""Tables and files of the split-bottom comparison
(:mod:`granpde.analysis.split_bottom_comparison`).

:func:`summary_text` is what ``granpde compare --scene split_bottom`` prints;
:func:`write_report` writes it (``summary.txt``) with ``summary.csv`` (one row per
family: each fact's answer, deciding number and reason), ``bands.csv`` (one row per family
and fill), ``summary.json`` (all of it, the facts, the guides and every failure) and the
figures of :mod:`granpde.analysis.split_bottom_figures`. Every file is written atomically.
"""

from __future__ import annotations

import csv
import io as _io
import math
from pathlib import Path

from .._output import atomic_open, prepare_folder, write_text
from ..experiments import split_bottom as facts
from ..io import write_json
from .report import _cell as _couette_cell
from .split_bottom_comparison import SplitBottomResult
from .split_bottom_figures import plot_band, plot_centre_width, plot_rate, plot_surface_profiles

FACT_IDS = tuple(f.id for f in facts.FACTS)
MM = 1e3


def _number(value):
    """A float for JSON and CSV (None for NaN)."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return None
    return value


def band_rows(result: SplitBottomResult) -> list[dict]:
    """One row per family and fill: how it was solved and the numbers of its band."""
    rows = []
    for fam in result.families.values():
        for x in fam.fills:
            band = fam.bands.get(x.fill, {})
            row = {"family": fam.family, "fill_mm": MM * x.fill,
                   "status": "solved" if x.solution is not None else x.failure.kind,
                   "start": x.start if x.solution is not None else None,
                   "seconds": x.seconds,
                   "iterations": None if x.solution is None else x.solution.result.iterations,
                   "torque_imbalance": None if x.solution is None
                   else x.solution.torque_imbalance}
            for key in ("crossing", "centre", "centre_error", "width", "width_error",
                        "zone_10_90"):
                value = band.get(key)
                row[f"{key}_mm"] = None if value is None else _number(MM * value)
            row["width_in_diameters"] = _number(band.get("width_in_diameters"))
            row["rms"] = _number(band.get("rms"))
            row["clear"] = band.get("clear")
            row["message"] = (x.failure.message if x.failure is not None
                              else band.get("fit_error"))
            rows.append(row)
    return rows


def summary_rows(result: SplitBottomResult) -> list[dict]:
    """One row per family: the width exponent, the rate changes and each fact's answer,
    deciding number and reason."""
    rows = []
    for fam in result.families.values():
        row = {"family": fam.family, "width_exponent": _number(fam.width_exponent)}
        for factor, change in fam.rate_changes.items():
            row[f"rate_change_x{factor:g}"] = _number(change)
        row["failed_solves"] = len(fam.failures)
        for fact in FACT_IDS:
            v = fam.verdicts[fact]
            row[fact] = v["answer"]
            row[f"{fact}_value"] = _number(v["value"])
            row[f"{fact}_reason"] = v["reason"]
        rows.append(row)
    return rows


def _cell(value) -> str:
    """A table cell as :mod:`granpde.analysis.report` writes it, NaN as "-"."""
    return _couette_cell(_number(value))


def _write_bands(out, result: SplitBottomResult) -> None:
    heads = ("family", "h [mm]", "R_c [mm]", "R_c fit", "W [mm]", "W/d", "10-90 [mm]", "rms",
             "clear", "start", "time [s]")
    out.write("".join(f"{h:>14s}" if i == 0 else f"{h:>11s}" for i, h in enumerate(heads))
              + "\n")
    for row in band_rows(result):
        if row["status"] != "solved":
            out.write(f"{row['family']:>14s}{_cell(row['fill_mm']):>11s}   "
                      f"{row['status']}: see the failures below\n")
            continue
        cells = [row["fill_mm"], row["crossing_mm"], row["centre_mm"], row["width_mm"],
                 row["width_in_diameters"], row["zone_10_90_mm"], row["rms"], row["clear"],
                 row["start"], row["seconds"]]
        out.write(f"{row['family']:>14s}" + "".join(f"{_cell(c):>11s}" for c in cells) + "\n")


def summary_text(result: SplitBottomResult) -> str:
    """The summary tables as aligned text."""
    s = result.setup.describe()
    out = _io.StringIO()
    out.write(f"split-bottom cell: R_i = {MM * s['r_inner']:g} mm, R_o = {MM * s['r_outer']:g} "
              f"mm, R_s = {MM * s['r_split']:g} mm, d = {MM * s['diameter']:g} mm, Omega = "
              f"{s['omega']:g} rad/s, {s['cells_r']} x {s['cells_z']} cells (radial cell "
              f"{s['cell_in_diameters']:.2g} d); {result.seconds:.0f} s\n")
    out.write("R_c: where the surface omega/Omega crosses 1/2; R_c fit, W: the erf fit; "
              "clear: omega/Omega < 0.1 at the inner cylinder\n")
    _write_bands(out, result)
    out.write("\nwidth exponent alpha (W ~ h^alpha, clear fills) and rate change (largest "
              f"|change of omega/Omega| at h = {MM * result.setup.rate_fill:g} mm):\n")
    for row in summary_rows(result):
        rates = ", ".join(f"{k.removeprefix('rate_change_')}: {_cell(v)}"
                          for k, v in row.items() if k.startswith("rate_change_"))
        out.write(f"  {row['family']:>14s}  alpha = {_cell(row['width_exponent']):>6s}  "
                  f"{rates}\n")
    out.write("\nexperimental facts (answer, with the number that decides it in brackets):\n")
    for fact in facts.FACTS:
        out.write(f"  {fact.number}. {fact.statement} {fact.provenance}\n")
    rows = summary_rows(result)
    out.write(f"{'':>16s}" + "".join(f"{'fact ' + str(f.number):>20s}" for f in facts.FACTS)
              + "\n")
    for row in rows:
        cells = [f"{row[f]} ({_cell(row[f + '_value'])})" for f in FACT_IDS]
        out.write(f"{row['family']:>16s}" + "".join(f"{c:>20s}" for c in cells) + "\n")
    out.write("  (values: 1 largest rms, 2 largest R_c step [m], 3 alpha, 4 largest rate "
              "change, 5 largest W [d])\n\nwhy not yes:\n")
    for row in rows:
        for fact in facts.FACTS:
            if row[f"{fact.id}_reason"]:
                out.write(f"  {row['family']}, fact {fact.number}, {row[fact.id]}: "
                          f"{row[fact.id + '_reason']}\n")
    out.write("\nguides drawn, never used to decide:\n")
    for guide in facts.GUIDES:
        out.write(f"  {guide.law} {guide.provenance}: {guide.note}\n")
    failures = [x for fam in result.families.values() for x in fam.failures]
    out.write(f"\nfailed solves: {len(failures)}\n")
    for x in failures:
        out.write(f"  {x.family}, h = {MM * x.fill:g} mm, Omega x {x.factor:g} "
                  f"({x.failure.kind}): {x.failure.message}\n")
    return out.getvalue()


def _write_csv(path: Path, rows: list[dict]) -> None:
    fields = list(dict.fromkeys(k for r in rows for k in r))
    with atomic_open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=fields)
        writer.writeheader()
        writer.writerows([{k: ("" if v is None else v) for k, v in r.items()} for r in rows])


def _failures(result: SplitBottomResult) -> list[dict]:
    return [{"family": x.family, "fill": x.fill, "factor": x.factor, **x.failure.as_dict()}
            for fam in result.families.values() for x in fam.failures]


def _local_centres(result: SplitBottomResult) -> list[float]:
    """The minimum-dissipation band centre at each fill (the local rate-independent limit,
    computed without the flow solver)."""
    from .min_dissipation import SplitBottomCell, minimum_dissipation_surface

    out = []
    for h in result.setup.fills:
        scene = result.setup.scene("mu_i", h)  # the local limit: mu(I)'s lid
        weight = scene.hydrostatic_fraction * scene.density * scene.gravity
        cell = SplitBottomCell(fill=h, split_radius=result.setup.describe()["r_split"],
                               inner_radius=scene.r_inner, outer_radius=scene.r_outer,
                               lid_depth=scene.p_top / weight)
        out.append(minimum_dissipation_surface(cell, segments=64).centre)
    return out


def write_report(result: SplitBottomResult, out_dir) -> list[Path]:
    """Write the figures, summary.csv, bands.csv, summary.json and summary.txt."""
    out = prepare_folder(out_dir)
    local = _local_centres(result)
    plots = {"surface_profiles.png": plot_surface_profiles,
             "centre_width.png": lambda r, p: plot_centre_width(r, p, local),
             "band_rz.png": plot_band, "rate_dependence.png": plot_rate}
    written = []
    for name, plot in plots.items():
        plot(result, out / name)
        written.append(out / name)
    _write_csv(out / "summary.csv", summary_rows(result))
    _write_csv(out / "bands.csv", band_rows(result))
    write_json(out / "summary.json", {
        "setup": result.setup.describe(),
        "seconds": result.seconds,
        "facts": [f.as_dict() for f in facts.FACTS],
        "guides": [g.as_dict() for g in facts.GUIDES],
        "minimum_dissipation_centre": dict(zip(map(str, result.setup.fills), local,
                                               strict=True)),
        "families": {f.family: {"summary": row, "verdicts": f.verdicts,
                                "bands": [b for b in band_rows(result) if b["family"] == f.family]}
                     for f, row in zip(result.families.values(), summary_rows(result),
                                       strict=True)},
        "failures": _failures(result),
    })
    written += [out / "summary.csv", out / "bands.csv", out / "summary.json"]
    write_text(out / "summary.txt", summary_text(result))
    written.append(out / "summary.txt")
    return written
