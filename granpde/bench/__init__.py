"""Benchmarks: speed against error, and a stability suite of hard cases.

* :mod:`.cases`: the named catalogue of hard Couette cases (``fast`` marks the CI subset);
* :mod:`.suite`: run a case on three grids (observed order, conservation, range);
* :mod:`.conservation`: torque, inventory and energy balances of any CouetteSolution;
* :mod:`.exact`: scenes with exact solutions (Newtonian, homogeneous shear, dense limit);
* :mod:`.bvp`: the same cell as an ODE boundary-value problem for ``solve_bvp``;
* :mod:`.steppers`: granpde's and py-pde's time steppers run to a steady state;
* :mod:`.workprecision`: the work-precision report (PNG, JSON, Markdown);
* :mod:`.regularisation`: sensitivity to every regularisation parameter;
* :mod:`.cylinder`, :mod:`.exact_cylinder`: the (r, z) cells' speed against error, and the
  exact Newtonian split-bottom series;
* :mod:`.split_bottom`: the split-bottom cell at Fenistein's fills, nonlocal against mu(I);
* :mod:`.startup`: what compiling once buys (fresh processes, first solves, new numbers);
* :mod:`.planner` (with :mod:`.planner_catalogue`): planned solves of a catalogue of scenes
  against fine references, the cheapest choice an exhaustive search finds and the default
  solve; it measures the planner's cost model afresh;
* :mod:`.robustness`: a fixed-seed sample of valid scene files (:mod:`.valid_scenes`)
  through the CLI's code path, every outcome classified (full report).

Run everything with :func:`run` or ``granpde bench [--quick] [--out DIR]``
(``python -m granpde.bench`` works too); ``granpde bench --planner`` runs the planner's
benchmark alone. Heavy modules load on use.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from .. import _output

__all__ = ["add_parser", "main", "run", "run_planner"]

DEFAULT_OUT = "bench-out"


def run(quick: bool = True, out_dir: str | Path = DEFAULT_OUT, *, log=print,
        suite: bool | None = None, planner: bool | None = None,
        robustness: bool | None = None) -> dict[str, Path]:
    """Write the work-precision, regularisation, hard-case, planner and robustness reports
    into ``out_dir``.

    Args:
        quick: the quick configuration (about a minute on 2 cores) instead of the full
            one (12-13 minutes; see benchmarks/README.md).
        out_dir: output folder (created).
        log: progress printer.
        suite: run the hard-case suite too (default: only in the full report).
        planner: run the planner's benchmark too (default: only in the full report).
        robustness: run the robustness sample too (default: only in the full report;
            about 8 minutes on 2 cores: 80 of its scenes took 94 s).

    Returns:
        The written files by kind.
    """
    from . import regularisation, workprecision

    start = time.perf_counter()
    out = _output.prepare_folder(out_dir)
    report = workprecision.run_report(quick, log=log)
    paths = workprecision.write(report, out)
    reg = regularisation.report(quick, log=log)
    _write(paths, out, "regularisation", workprecision._jsonable(reg),
           regularisation.markdown(reg))
    from . import cylinder

    twod = cylinder.report(quick, log=log)
    _write(paths, out, "cylinder", workprecision._jsonable(twod), cylinder.markdown(twod))
    from . import split_bottom

    split = split_bottom.report(quick, log=log)
    _write(paths, out, "split_bottom", workprecision._jsonable(split),
           split_bottom.markdown(split))
    from . import startup

    started = startup.report(quick, log=log)
    _write(paths, out, "startup", started, startup.markdown(started))
    if suite if suite is not None else not quick:
        rows = run_suite(log=log)
        _write(paths, out, "hard_cases", workprecision._jsonable(rows), suite_markdown(rows))
    if planner if planner is not None else not quick:
        paths.update(run_planner(quick, out, log=log))
    if robustness if robustness is not None else not quick:
        from . import robustness as sample

        found = sample.run(log=log)
        _write(paths, out, "robustness", workprecision._jsonable(found), sample.markdown(found))
    log(f"granpde bench: {'quick' if quick else 'full'} report in "
        f"{time.perf_counter() - start:.0f} s")
    return paths


def _write(paths: dict, out: Path, name: str, data, markdown: str) -> None:
    """``name``.json (``data``) and ``name``.md (``markdown``) into ``out``, recorded in
    ``paths`` as ``name_json`` and ``name_md``."""
    paths[f"{name}_json"], paths[f"{name}_md"] = out / f"{name}.json", out / f"{name}.md"
    _output.write_json(paths[f"{name}_json"], data, indent=1)
    _output.write_text(paths[f"{name}_md"], markdown)


def run_planner(quick: bool, out_dir: str | Path = DEFAULT_OUT, *, log=print) -> dict:
    """The planner's benchmark (:mod:`.planner`; ``quick``: its CI subset) into
    ``out_dir``."""
    from . import planner

    return planner.write(planner.run(quick=quick, log=log), out_dir)


def run_suite(names=None, log=print) -> list[dict]:
    """Every hard case (or ``names``) through :func:`.suite.run_case`."""
    from . import cases, suite

    rows = []
    for case in cases.CASES.values():
        if names is not None and case.name not in names:
            continue
        log(f"[hard cases] {case.name}")
        start = time.perf_counter()
        res = suite.run_case(case)
        row = res.as_dict()
        row.update(description=case.description, expect=case.expect, fast=case.fast,
                   family=case.family, seconds_total=time.perf_counter() - start,
                   all_physical=res.all_physical,
                   **{f"order_{o}": suite.run_high_order(case, o) for o in (4, 6)})
        rows.append(row)
    return rows


def suite_markdown(rows: list[dict]) -> str:
    """The hard-case table."""
    lines = ["# Hard cases", "",
             "Three grids (N, 2N, 4N), steady tol 1e-10; order = log2 of the ratio of "
             "successive differences of tau_i; balances: largest relative error over the "
             "grids (torque spread, inventory, global energy). *4th*, *6th*: the fourth- "
             "and sixth-order discretisations (`order=4`, `order=6`, kinetic models without "
             "friction): status, observed order, torque spread, physical; the fourth order "
             "on the same grids, the sixth on N/4, N/2, N (at least 16 cells: on finer "
             "grids its differences are round-off).", "",
             "| case | family | fast | expect | status | grids | order | torque | inventory | "
             "energy | physical | time [s] | 4th: status | 4th: order | 4th: torque | "
             "4th: physical | 6th: status | 6th: order | 6th: torque | 6th: physical | "
             "message |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
             "---|"]
    for r in rows:
        bal = {k: max((b.get(k) or 0.0) for b in r["balances"]) if r["balances"] else None
               for k in ("torque", "inventory", "energy")}
        msg = (r["message"] or "").replace("|", "/")
        if len(msg) > 140:
            msg = msg[:137] + "..."
        order = r["order"]
        high = []
        for o in (4, 6):
            f = r.get(f"order_{o}") or {"status": "n/a"}
            oo = f.get("order")
            high.append(f"{f['status']} | "
                        f"{'-' if oo is None or oo != oo else format(oo, '.2f')} | "
                        f"{format(f['torque'], '.0e') if 'torque' in f else '-'} | "
                        f"{f.get('physical', '-')}")
            if f.get("message"):
                msg = (msg + f" {o}th: " + f["message"].replace("|", "/"))[:140]
        lines.append(
            f"| {r['name']} | {r['family']} | {'yes' if r['fast'] else ''} | {r['expect']} | "
            f"{r['status']} | {r['cells']} | "
            f"{'-' if order is None or order != order else format(order, '.2f')} | "
            + " | ".join("-" if v is None else f"{v:.0e}" for v in bal.values())
            + f" | {r['all_physical']} | {r['seconds_total']:.2f} | {' | '.join(high)} | "
            f"{msg} |")
    return "\n".join(lines) + "\n"


def _cmd(args) -> int:
    if args.planner:
        paths = run_planner(args.quick, args.out)
    else:
        paths = run(quick=args.quick, out_dir=args.out)
    for kind, path in paths.items():
        print(f"wrote {path} ({kind})")
    return 0


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``granpde bench [--quick] [--out DIR]`` on an argparse subparsers object."""
    bench = subparsers.add_parser(
        "bench", help="work-precision report, regularisation sensitivity and hard cases")
    bench.add_argument("--quick", action="store_true",
                       help="the quick configuration (under two minutes on 2 cores)")
    bench.add_argument("--out", type=Path, default=Path(DEFAULT_OUT),
                       help=f"output folder (default {DEFAULT_OUT})")
    bench.add_argument("--planner", action="store_true",
                       help="only the planner's benchmark (its catalogue; with --quick its "
                       "CI subset) and a fresh cost model")
    bench.set_defaults(func=_cmd)
    return bench


def main(argv: list[str] | None = None) -> int:
    """``python -m granpde.bench [--quick] [--out DIR]``."""
    parser = argparse.ArgumentParser(prog="granpde bench")
    sub = parser.add_subparsers(dest="command")
    add_parser(sub)
    args = parser.parse_args(["bench", *(argv if argv is not None else
                                         __import__("sys").argv[1:])])
    return args.func(args)
