"""The commands of ``granpde`` (:mod:`granpde.cli` runs them): solve, schema, compare,
bench, table.

Output paths are checked before any work and every file is written atomically
(:mod:`granpde._output`); a Couette result is checked before it is reported
(:mod:`granpde.analysis.verify`).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _output, io, models, schema
from .bench import add_parser as add_bench_parser
from .cli import EXIT_BAD_INPUT
from .scenes.simple_shear import SimpleShear, solve_simple_shear
from .schema import limits
from .sweep.cli import add_sweep_parsers

EXIT_TEXT = """\
exit status: 0 solved (and the result checked), 1 output pipe closed (| head), 2 bad input
(one line on stderr), 3 solver failure or a result that fails its own checks (one line:
"granpde: solver failed: CLASS: evidence", CLASS one of no_steady_state, outside_validity,
round_off_floor, failed_check, not_converged), 130 interrupted (Ctrl-C), 143 terminated
(SIGTERM). Output paths are checked before any work; files are written atomically, so an
interrupted run leaves no partial or temporary file."""
#: print the estimated cost of a solve above this many seconds
NOTICE_SECONDS = 10.0


class SolverFailure(RuntimeError):
    """Raised by solvers that cannot converge; carries diagnostics in its message and the
    class of the failure in ``reason`` (a :data:`granpde.solvers.steady.REASONS` key, or
    ``failed_check`` for a result that fails its own checks), which leads the message."""

    def __init__(self, message: str, reason: str = "not_converged"):
        super().__init__(f"{reason}: {message}")
        self.reason = reason


@dataclass
class Report:
    """What a solve prints, writes as JSON and (Couette) plots."""

    lines: list[str]
    data: dict
    figure: object = field(default=None)


def _fmt(value) -> str:
    return "-" if value is None else f"{value:.4g}"


def _table(rows, width: int) -> list[str]:
    out = []
    for name, value, unit in rows:
        text = value if isinstance(value, str) else _fmt(value)
        out.append(f"  {name:<{width}s} {text:>16s}  {unit}")
    return out


def _solve_simple_shear(scene: SimpleShear, options: dict, args) -> Report:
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
    lines = [f"homogeneous simple shear, {scene.model.family} model, shear rate "
             f"{scene.shear_rate:g} 1/s", *_table(rows, 28)]
    return Report(lines, {**result.as_dict(), "scene": scene.describe()})


def _preflight(scene, order: int) -> list[str]:
    """Refuse a solve that cannot fit in memory; say what a long one will cost."""
    nbytes, seconds = limits.estimate(scene.cells, order, scene.model.has_friction)
    available = limits.available_memory()
    if available is not None and nbytes > 0.5 * available:
        msg = (f"{scene.cells} cells at order {order} need about "
               f"{limits.size_text(nbytes)} of memory, more than half of the "
               f"{limits.size_text(available)} available: use fewer cells")
        raise io.SceneError(msg)
    if seconds > NOTICE_SECONDS:
        return [f"estimated {seconds:.0f} s and {limits.size_text(nbytes)} for "
                f"{scene.cells} cells at order {order} (after compilation)"]
    return []


def solve_checked(scene, options: dict):
    """A Couette scene solved and its result checked, as ``granpde solve`` reports it: the
    solution, or :class:`SolverFailure` with the class of the failure."""
    from .analysis.couette import solve_couette
    from .solvers.mu_i_couette import MuICouetteError
    from .solvers.steady import SteadyStateError

    try:
        sol = solve_couette(scene, **options)
    except (SteadyStateError, MuICouetteError) as err:
        raise SolverFailure(str(err), err.reason) from None
    return _checked(sol, options)


def _checked(sol, options: dict):
    """``sol`` if it passes its checks (:func:`granpde.analysis.verify.verify_couette`),
    else :class:`SolverFailure` with the class of the failure."""
    from .analysis.verify import verify_couette
    from .solvers.steady import TOL

    check = verify_couette(sol, tol=options.get("tol", TOL))
    if not check.passed:
        raise SolverFailure(check.summary(), _check_reason(check, sol))
    return sol


def _solve_couette(scene, options: dict, args) -> Report:
    rtol = options.pop("rtol", None)
    rtol = args.rtol if args.rtol is not None else rtol
    if rtol is not None:
        return _solve_planned(scene, rtol, options, args)
    if args.explain:
        msg = "--explain explains a planned solve: give --rtol (or [numerics] rtol)"
        raise io.SceneError(msg)
    notes = _preflight(scene, options.get("order", 2))
    for line in notes:  # before the solve, which it is about
        print(line, flush=True)
    return _couette_report(solve_checked(scene, options), options, args)


def _solve_planned(scene, rtol: float, options: dict, args) -> Report:
    """A planned solve (:mod:`granpde.planner`): the plan's solution and its verdict (the
    planner chooses the order and the cells; [numerics] order and cells are not used)."""
    from .planner import plan
    from .solvers.mu_i_couette import MuICouetteError
    from .solvers.steady import SteadyStateError

    options = {k: v for k, v in options.items() if k != "order"}  # the planner's choice
    try:
        made = plan(scene, rtol)
    except ValueError as err:
        raise io.SceneError(f"--rtol / [numerics] rtol: {err}") from None
    try:
        planned = made.solve(**options)
    except (SteadyStateError, MuICouetteError) as err:
        raise SolverFailure(str(err), err.reason) from None
    from .planner.twod import PlannedCylinder

    if isinstance(planned, PlannedCylinder):  # an (r, z) cell that depends on z
        return _planned_cylinder_report(planned, args)
    report = _couette_report(_checked(planned.solution, options), options, args)
    report.data["plan"] = planned.to_dict()
    solved = planned.solution.scene.model.family
    if solved != scene.model.family:  # the kinetic core of a frictional model
        report.lines[0] = report.lines[0].replace(
            f"{solved} model", f"{scene.model.family} model (solved as {solved})", 1)
    if made.given is not None:
        torque = (2 * np.pi * scene.r_inner**2 * scene.height
                  * planned.solution.shear_stress_inner)
        report.lines.insert(0, f"{scene.kind} cell uniform in z, solved as its radial "
                            f"cross-section: inner-cylinder torque {torque:.6g} N m "
                            "(2 pi r_i^2 H x the wall stress)")
    if args.explain:
        report.lines.append(planned.explain())
    else:
        err, sol = planned.error, planned.solution
        verdict = "met" if planned.met else f"NOT MET: {planned.why}"
        reduced = ", ".join(f"{d.topic}: {d.choice}" for d in planned.plan.reductions)
        report.lines.append(
            f"planned for rtol {rtol:g}: order {planned.plan.order or 'exact'} on "
            f"{sol.scene.cells} cells" + (f" ({reduced})" if reduced else "")
            + f"; estimated error: stress {err.stress:.2g}, profiles {err.profiles:.2g}: "
            f"{verdict} (--explain: the plan and its numbers)")
    return report


def _couette_report(sol, options: dict, args) -> Report:
    """The table of a checked solution (:func:`_checked`)."""
    scene = sol.scene
    out = sol.to_dict()
    speeds = f"inner wall {scene.wall_speed:g} m/s"
    if scene.outer_speed:
        speeds += f", outer wall {scene.outer_speed:g} m/s"
    mid = 0.5 * (scene.r_inner + scene.r_outer)
    rows = [
        ("shear_stress_inner", out["shear_stress_inner"], "Pa"),
        ("torque_per_height", out["torque_per_height"], "N"),
        ("u_theta at mid-gap", float(np.interp(mid, sol.r, sol.u_theta)), "m/s"),
        ("T at inner wall cell", None if sol.temperature is None else
         float(sol.temperature[0]), "m^2/s^2"),
        ("nu range", f"{sol.nu.min():.4f} .. {sol.nu.max():.4f}", "-"),
        ("mean fill", out["mean_fill"], "-"),
        ("residual", out["residual"], "-"),
        ("iterations", out["iterations"], ""),
        ("seconds", out["seconds"], "s"),
    ]
    lines = [f"Couette cell, {scene.model.family} model, {scene.cells} cells, {speeds}, "
             f"gap {scene.gap_in_diameters():.1f} d", *_table(rows, 24)]
    return Report(lines, out, sol.plot() if args.plot else None)


def _check_reason(check, sol) -> str:
    """The class of a result that fails its checks: round_off_floor where the solver
    accepted it at its round-off floor and only its residual or torque fail there (the
    floor's level is in the summary), else failed_check."""
    stalled = getattr(getattr(sol, "result", None), "stalled", False)
    at_floor = {c.name for c in check.failures} <= {"residual", "torque"}
    return "round_off_floor" if stalled and at_floor else "failed_check"


def _solve_cylinder(scene, options: dict, args) -> Report:
    from .analysis.cylinder import solve_cylinder
    from .solvers.steady import SteadyStateError

    rtol = options.pop("rtol", None)
    rtol = args.rtol if args.rtol is not None else rtol
    if rtol is not None:  # planned: as its radial cross-section where uniform in z
        return _solve_planned(scene, rtol, options, args)
    if args.explain:
        msg = "--explain explains a planned solve: give --rtol (or [numerics] rtol)"
        raise io.SceneError(msg)
    try:
        sol = solve_cylinder(scene, **options)
    except SteadyStateError as err:
        raise SolverFailure(str(err), err.reason) from None
    return _cylinder_report(sol, args)


def _planned_cylinder_report(planned, args) -> Report:
    """An (r, z) cell planned in (r, z) (:mod:`granpde.planner.twod`): its table and the
    verdict (``--explain``: the plan and its numbers)."""
    report = _cylinder_report(planned.solution, args)
    report.data["plan"] = planned.to_dict()
    if args.explain:
        report.lines.append(planned.explain())
    else:
        err, shape = planned.error, planned.solution.scene.shape
        verdict = "met" if planned.met else f"NOT MET: {planned.why}"
        report.lines.append(
            f"planned for rtol {planned.plan.rtol:g}: order 2 on {shape[0]} x {shape[1]} "
            f"cells; estimated error: stress {err.stress:.2g}, profiles {err.profiles:.2g}: "
            f"{verdict} (--explain: the plan and its numbers)")
    return report


def _cylinder_report(sol, args) -> Report:
    """The (r, z) solution's table."""
    scene = sol.scene
    out = sol.to_dict()
    if not np.all(np.isfinite(sol.u_theta)):
        raise SolverFailure("the steady state has non-finite velocities")
    lid = scene.lid_validity()
    rows = [(f"torque {name}", value, "N m") for name, value in sol.torque.items()]
    rows += [("torque_imbalance", out["torque_imbalance"], "-"),
             ("residual", out["residual"], "-"), ("iterations", out["iterations"], ""),
             ("seconds", out["seconds"], "s")]
    lines = [f"{scene.kind}, {scene.model.family} model, {scene.cells_r} x {scene.cells_z} "
             f"cells, Fr = {lid['froude']:.2g}, surface rise {lid['rise_in_diameters']:.2g} d",
             *_table(rows, 24)]
    return Report(lines, out, sol.plot() if args.plot else None)


#: scene kind -> solver (every kind of granpde.schema.KINDS has one)
SOLVERS = {"simple_shear": _solve_simple_shear, "couette": _solve_couette,
           "couette_depth": _solve_cylinder, "split_bottom": _solve_cylinder,
           "bowl": _solve_cylinder}
#: kinds whose results --plot draws
PLOTTED = ("couette", "couette_depth", "split_bottom", "bowl")
#: kinds the planner solves (--rtol, --explain; the (r, z) kinds where uniform in z)
PLANNED = ("couette", "couette_depth", "split_bottom")


def cmd_solve(args) -> int:
    kind, scene, options = io.load_scene(args.scene)
    if args.plot and kind not in PLOTTED:
        msg = f"--plot is available for {', '.join(PLOTTED)} scenes"
        raise io.SceneError(msg)
    for flag, given in (("--rtol", args.rtol is not None), ("--explain", args.explain)):
        if given and kind not in PLANNED:
            msg = f"{flag} is only available for {', '.join(PLANNED)} scenes"
            raise io.SceneError(msg)
    _check_outputs([args.json, args.plot], protect=[args.scene])
    report = SOLVERS[kind](scene, options, args)
    written = []
    if args.json:
        written.append(io.write_json(args.json, report.data))
    if report.figure is not None:
        written.append(_output.save_figure(report.figure, args.plot, dpi=120))
        _close(report.figure)
    print("\n".join([*report.lines, *(f"wrote {p}" for p in written)]))
    return 0


def _check_outputs(paths, protect=()) -> None:
    given = [p for p in paths if p is not None]
    _output.check_distinct(*given)
    for path in given:
        _output.check_target(path, protect=protect)


def _close(fig) -> None:
    import matplotlib.pyplot as plt

    plt.close(fig)


def cmd_table(args) -> int:
    """Homogeneous-shear table of the model families."""
    _check_outputs([args.json])
    rate, d, rho = args.shear_rate, args.diameter, args.density
    lines = [f"homogeneous simple shear: shear rate {rate:g} 1/s, d = {d:g} m, "
             f"rho_s = {rho:g} kg/m^3",
             f"{'family':<14s} {'fill':>5s} {'T [m2/s2]':>11s} {'tau [Pa]':>11s} "
             f"{'p [Pa]':>11s} {'mu_eff':>7s} {'I':>8s}"]
    rows = []
    for family in schema.KINDS["simple_shear"].families:
        model = models.build(family)
        for fill in args.fill:
            r = solve_simple_shear(SimpleShear(model, fill, rate, d, rho))
            lines.append(f"{family:<14s} {fill:5.2f} {_fmt(r.temperature):>11s} "
                         f"{_fmt(r.shear_stress):>11s} {_fmt(r.pressure):>11s} "
                         f"{r.mu_eff:7.3f} {r.inertial_number:8.3g}")
            rows.append({"family": family, "fill": fill, **r.as_dict()})
    if args.json:
        path = io.write_json(args.json, {"shear_rate": rate, "diameter": d, "density": rho,
                                         "rows": rows})
        lines.append(f"wrote {path}")
    print("\n".join(lines))
    return 0


def cmd_compare(args) -> int:
    """The paper's comparison: all families in the default Couette cell, figures and tables
    (the solves in sweep stores under ``OUT/sweeps``)."""
    from .analysis.comparison import ComparisonSetup, run_comparison
    from .analysis.report import summary_text, write_report

    if args.scene == "split_bottom":
        return _compare_split_bottom(args)
    _output.prepare_folder(args.out)
    setup = ComparisonSetup.quick() if args.quick else ComparisonSetup()
    g = setup.describe()
    print(f"comparison cell: gap {g['gap_in_diameters']:g} d (d = {setup.diameter:g} m), "
          f"fill {setup.fill:g} or pressure {setup.pressure:g} Pa, "
          f"{len(setup.speeds)} wall speeds {min(setup.speeds):g}..{max(setup.speeds):g} m/s, "
          f"{setup.cells} cells", flush=True)
    result = run_comparison(setup, progress=not args.no_progress, stores=args.out / "sweeps",
                            resume=args.resume)
    print(summary_text(result))
    for path in write_report(result, args.out):
        print(f"wrote {path}")
    return 0


def _compare_split_bottom(args) -> int:
    """``granpde compare --scene split_bottom``: every family in Fenistein's split-bottom
    cell at the reference fills (:mod:`granpde.analysis.split_bottom_comparison`)."""
    from .analysis.split_bottom_comparison import SplitBottomSetup, run_split_bottom
    from .analysis.split_bottom_report import summary_text, write_report

    if args.resume:
        msg = "--resume finishes the sweep stores of the Couette comparison only"
        raise io.SceneError(msg)
    _output.prepare_folder(args.out)
    setup = SplitBottomSetup.quick() if args.quick else SplitBottomSetup()
    print(f"split-bottom comparison: {', '.join(setup.families)} at fills "
          f"{', '.join(f'{1e3 * h:g}' for h in setup.fills)} mm, {setup.cells_r} x "
          f"{setup.cells_z} cells, Omega x {', '.join(f'{f:g}' for f in setup.rate_factors)} "
          f"at {1e3 * setup.rate_fill:g} mm", flush=True)
    result = run_split_bottom(setup, progress=not args.no_progress)
    print(summary_text(result))
    for path in write_report(result, args.out):
        print(f"wrote {path}")
    return 0


def cmd_schema(args) -> int:
    """The sections and keys of the scene files."""
    if args.as_rst:
        print(schema.to_rst(), end="")
    elif args.example:
        if args.kind is None:
            msg = "--example needs a scene kind (granpde schema KIND --example)"
            raise io.SceneError(msg)
        data = schema.example_data(args.kind, args.family or schema.FAMILIES[0])
        print(io.dump_toml(data), end="")
    else:
        print(schema.describe(args.kind, args.family), end="")
    return 0


class _Parser(argparse.ArgumentParser):
    """Usage errors as one line on stderr, exit status 2."""

    def error(self, message):
        self.exit(EXIT_BAD_INPUT, f"granpde: {message} (see granpde --help)\n")


def cmd_compile(args) -> int:
    """Compile or load every built-in kernel (:func:`granpde.compile.warm`)."""
    from .compile import warm

    result = warm()
    print(f"granpde kernels ready in {result['seconds']:.1f} s "
          f"({result['compiled']} functions compiled, the rest loaded from the cache)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    raw = argparse.RawDescriptionHelpFormatter
    parser = _Parser(
        prog="granpde", formatter_class=raw,
        description="granpde: continuum models of dense granular flow on py-pde.\nSolve "
                    "a scene file, compare the model families in a Couette cell, benchmark.",
        epilog=EXIT_TEXT)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    solve = sub.add_parser("solve", help="solve a scene file", formatter_class=raw,
                           description="Solve one scene file and check the result.",
                           epilog=schema.epilog() + "\n\n" + EXIT_TEXT)
    solve.add_argument("scene", type=Path, help="TOML scene file")
    solve.add_argument("--json", type=Path, help="write the result as JSON")
    solve.add_argument("--plot", type=Path, help="write the profiles (Couette) or the (r, z) "
                       "maps as PNG")
    solve.add_argument("--rtol", type=float,
                       help="planned solve (Couette; an (r, z) cell as its radial cross-section "
                       "where uniform in z, else its cells_r x cells_z): the physics, order "
                       "and cells chosen "
                       "for this relative tolerance of the inner-wall stress and the "
                       "profiles, and proven (overrides [numerics] rtol)")
    solve.add_argument("--explain", action="store_true",
                       help="with a planned solve: the plan, the numbers behind each "
                       "choice, the estimates and what was re-done")
    solve.set_defaults(func=cmd_solve)
    info = sub.add_parser("schema", help="the sections and keys of scene files",
                          description="Every section and key of the scene files of a kind: "
                                      "type, unit, default, allowed values, use.")
    info.add_argument("kind", nargs="?", choices=list(schema.KINDS), help="scene kind")
    info.add_argument("--family", choices=list(schema.FAMILIES),
                      help="list the [model] keys of this family")
    info.add_argument("--example", action="store_true",
                      help="a minimal valid scene file of KIND (and --family) as TOML")
    info.add_argument("--rst", dest="as_rst", action="store_true",
                      help="the whole schema as reStructuredText tables")
    info.set_defaults(func=cmd_schema)
    compare = sub.add_parser("compare", help="the paper's comparison of the model families in "
                             "a Couette cell or a split-bottom cell (figures, CSV, JSON)")
    compare.add_argument("--out", type=Path, default=Path("granpde-output"),
                         help="output folder (default: granpde-output)")
    compare.add_argument("--scene", choices=("couette", "split_bottom"), default="couette",
                         help="couette (default): the Couette cell; split_bottom: every "
                         "family in Fenistein's split-bottom cell at the reference fills")
    compare.add_argument("--quick", action="store_true", help="4 speeds, 60 cells (split "
                         "bottom: mu_i and ktgf_friction, 3 fills, 16 x 8 cells)")
    compare.add_argument("--resume", action="store_true",
                         help="finish the sweep stores of an earlier run in OUT/sweeps (with "
                         "the same options) instead of solving anew; a finished run is "
                         "redrawn from them")
    compare.add_argument("--no-progress", action="store_true", help="no progress bar")
    compare.set_defaults(func=cmd_compare)
    add_bench_parser(sub)
    add_sweep_parsers(sub)
    warm = sub.add_parser("compile", help="compile every built-in kernel once, after installing",
                          description="Compile (or load from numba's disk cache) every "
                          "built-in kernel, so that the first solve of a notebook, a script "
                          "or a sweep worker does not pay the compilation (about a minute on "
                          "two cores, once per installation and after editing granpde's "
                          "kernels).")
    warm.set_defaults(func=cmd_compile)
    table = sub.add_parser("table", help="homogeneous-shear table of the model families")
    table.add_argument("--shear-rate", type=float, default=10.0, help="1/s")
    table.add_argument("--diameter", type=float, default=1e-3, help="m")
    table.add_argument("--density", type=float, default=2500.0, help="kg/m^3")
    table.add_argument("--fill", type=float, nargs="+", default=[0.3, 0.5, 0.55, 0.6])
    table.add_argument("--json", type=Path, help="write the table as JSON")
    table.set_defaults(func=cmd_table)
    return parser
