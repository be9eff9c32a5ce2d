"""The ``granpde`` command.

Exit status: 0 success, 2 bad input (one line on stderr), 3 solver failure.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from . import io, models
from .bench import add_parser as add_bench_parser
from .scenes.simple_shear import SimpleShear, solve_simple_shear
from .sweep.cli import add_sweep_parsers

EXIT_BAD_INPUT = 2
EXIT_SOLVER = 3


class SolverFailure(RuntimeError):
    """Raised by solvers that cannot converge; carries diagnostics in its message."""


def _fmt(value) -> str:
    return "-" if value is None else f"{value:.4g}"


def _solve_simple_shear(data: dict, args) -> dict:
    scene = io.simple_shear_from_dict(data)
    result = solve_simple_shear(scene)
    rows = [
        ("temperature", result.temperature, "m^2/s^2"),
        ("shear_stress", result.shear_stress, "Pa"),
        ("pressure", result.pressure, "Pa"),
        ("mu_eff", result.mu_eff, "-"),
        ("inertial_number", result.inertial_number, "-"),
        ("T/(d gamma_dot)^2", result.temperature_scaled, "-"),
        ("tau/(rho d^2 gamma_dot^2)", result.shear_stress_scaled, "-"),
        ("p/(rho d^2 gamma_dot^2)", result.pressure_scaled, "-"),
    ]
    if result.crossover_shear_rate is not None:
        rows.append(("crossover_shear_rate", result.crossover_shear_rate, "1/s"))
    print(f"homogeneous simple shear, {scene.model.family} model")
    for name, value, unit in rows:
        print(f"  {name:<28s} {_fmt(value):>12s}  {unit}")
    return {**result.as_dict(), "scene": scene.describe()}


def _solve_couette(data: dict, args) -> dict:
    from .analysis.couette import solve_couette
    from .solvers.mu_i_couette import MuICouetteError
    from .solvers.steady import SteadyStateError

    scene, options = io.couette_from_dict(data)
    try:
        sol = solve_couette(scene, **options)
    except (SteadyStateError, MuICouetteError) as err:
        raise SolverFailure(str(err)) from None
    v = scene.speed_scale
    out = sol.to_dict()
    print(f"Couette cell, {scene.model.family} model, {scene.cells} cells, "
          f"V = {v:g} m/s, gap = {scene.gap_in_diameters():.1f} d")
    rows = [
        ("shear_stress_inner", out["shear_stress_inner"], "Pa"),
        ("torque_per_height", out["torque_per_height"], "N"),
        ("u/V at mid-gap", float(np.interp(0.5 * scene.gap, sol.r - scene.r_inner,
                                           sol.u_theta)) / v, "-"),
        ("T at inner wall cell", None if sol.temperature is None else
         float(sol.temperature[0]), "m^2/s^2"),
        ("nu range", f"{sol.nu.min():.4f} .. {sol.nu.max():.4f}", "-"),
        ("mean fill", out["mean_fill"], "-"),
        ("residual", out["residual"], "-"),
        ("iterations", out["iterations"], ""),
        ("seconds", out["seconds"], "s"),
    ]
    for name, value, unit in rows:
        text = value if isinstance(value, str) else _fmt(value)
        print(f"  {name:<24s} {text:>16s}  {unit}")
    if args.plot:
        sol.plot(args.plot)
        print(f"wrote {args.plot}")
    return out


SOLVERS = {"simple_shear": _solve_simple_shear, "couette": _solve_couette}


def cmd_solve(args) -> int:
    data = io.load_toml(args.scene)
    kind = io.scene_kind(data)
    if kind not in SOLVERS:
        msg = f"unknown scene kind {kind!r}; known: {', '.join(SOLVERS)}"
        raise io.SceneError(msg)
    if kind != "couette" and args.plot:
        msg = "--plot is only available for couette scenes"
        raise io.SceneError(msg)
    out = SOLVERS[kind](data, args)
    if args.json:
        io.write_json(args.json, out)
        print(f"wrote {args.json}")
    return 0


def cmd_table(args) -> int:
    """Homogeneous-shear table of the model families."""
    rate, d, rho = args.shear_rate, args.diameter, args.density
    print(f"homogeneous simple shear: shear rate {rate:g} 1/s, d = {d:g} m, rho_s = {rho:g} kg/m^3")
    header = f"{'family':<14s} {'fill':>5s} {'T [m2/s2]':>11s} {'tau [Pa]':>11s} " \
             f"{'p [Pa]':>11s} {'mu_eff':>7s} {'I':>8s}"
    print(header)
    rows = []
    for family in models.FAMILIES:
        model = models.build(family)
        for fill in args.fill:
            r = solve_simple_shear(SimpleShear(model, fill, rate, d, rho))
            print(f"{family:<14s} {fill:5.2f} {_fmt(r.temperature):>11s} "
                  f"{_fmt(r.shear_stress):>11s} {_fmt(r.pressure):>11s} {r.mu_eff:7.3f} "
                  f"{r.inertial_number:8.3g}")
            rows.append({"family": family, "fill": fill, **r.as_dict()})
    if args.json:
        io.write_json(args.json, {"shear_rate": rate, "diameter": d, "density": rho, "rows": rows})
        print(f"wrote {args.json}")
    return 0


def cmd_compare(args) -> int:
    """The paper's comparison: all families in the default Couette cell, figures and tables."""
    from .analysis.comparison import ComparisonSetup, run_comparison
    from .analysis.report import summary_text, write_report

    setup = ComparisonSetup.quick() if args.quick else ComparisonSetup()
    g = setup.describe()
    print(f"comparison cell: gap {g['gap_in_diameters']:g} d (d = {setup.diameter:g} m), "
          f"fill {setup.fill:g} or pressure {setup.pressure:g} Pa, "
          f"{len(setup.speeds)} wall speeds {min(setup.speeds):g}..{max(setup.speeds):g} m/s, "
          f"{setup.cells} cells")
    result = run_comparison(setup, progress=not args.no_progress)
    print(summary_text(result))
    for path in write_report(result, args.out):
        print(f"wrote {path}")
    return 0


class _Parser(argparse.ArgumentParser):
    """Usage errors as one line on stderr, exit status 2."""

    def error(self, message):
        self.exit(EXIT_BAD_INPUT, f"granpde: {message} (see granpde --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="granpde", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    solve = sub.add_parser("solve", help="solve a scene file")
    solve.add_argument("scene", type=Path, help="TOML scene file")
    solve.add_argument("--json", type=Path, help="write the result as JSON")
    solve.add_argument("--plot", type=Path, help="write the profiles as PNG (Couette)")
    solve.set_defaults(func=cmd_solve)
    compare = sub.add_parser("compare", help="the paper's comparison of the model families in "
                             "a Couette cell (figures, CSV, JSON)")
    compare.add_argument("--out", type=Path, default=Path("granpde-output"),
                         help="output folder (default: granpde-output)")
    compare.add_argument("--quick", action="store_true", help="4 speeds, 60 cells")
    compare.add_argument("--no-progress", action="store_true", help="no progress bar")
    compare.set_defaults(func=cmd_compare)
    add_bench_parser(sub)
    add_sweep_parsers(sub)
    table = sub.add_parser("table", help="homogeneous-shear table of the model families")
    table.add_argument("--shear-rate", type=float, default=10.0, help="1/s")
    table.add_argument("--diameter", type=float, default=1e-3, help="m")
    table.add_argument("--density", type=float, default=2500.0, help="kg/m^3")
    table.add_argument("--fill", type=float, nargs="+", default=[0.3, 0.5, 0.55, 0.6])
    table.add_argument("--json", type=Path, help="write the table as JSON")
    table.set_defaults(func=cmd_table)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except SolverFailure as err:
        print(f"granpde: solver failed: {err}", file=sys.stderr)
        return EXIT_SOLVER
    except (ValueError, OSError) as err:
        print(f"granpde: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
