"""Sweep benchmark: the cost of the sweep machinery, the local executor, Dask, scaling.

``python -m granpde.bench.sweeps [--quick] [--out DIR]`` measures, on a KTGF Couette
cell with a fill × wall-speed product (chains along the wall speed):

* **overhead**: the serial executor (scene building, result extraction, the store,
  the progress bar) against the bare warm solves of the same points in one process
  (scenes built beforehand, only ``solve_couette(scene, initial=previous)`` timed) and
  against the loop a user writes to keep the results; alternated, median of the
  repeats, in CPU time of the process (the machine may be shared); once with chains
  along the wall speed (the rescaled warm start is exact for a scale-free kinetic model:
  each solve is one residual evaluation) and once along the fill (Newton steps);
* **10^4 solves** (100 × 100 points, 256 cells) with the local executor on 2 worker
  processes, end to end (worker start and kernel compilation included) and from the
  first record on;
* **scaling** of the local executor from 1 to 2 workers on the 10^4 solves (time per
  point while the store went from 25 % to 95 % of them: worker start-up and the last
  chains left out);
* **Dask**: a LocalCluster of 2 worker processes against the local executor on solves
  of ≥ 50 ms (4096 cells, chains along the fill), each timed from its first record on,
  alternated twice (the faster of each); the cluster does a warm-up sweep first. On a
  shared machine the wall times move with the load; the share of the workers' time spent
  inside the solver (the solver's own clock, recorded in the store as ``seconds``) does
  not, and the ratio of the shares is the executor's overhead.

Each run writes a fresh store; times come from the driver's look at the store
(every :data:`~granpde.sweep.executors.POLL` s).
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

SCENE = """
[base.scene]
kind = "couette"
[base.geometry]
r_inner = 0.05
r_outer = 0.07
[base.drive]
wall_speed = 1.0
[base.material]
diameter = 1e-3
density = 2500.0
[base.confinement]
fill = 0.5
[base.model]
family = "ktgf"
[base.numerics]
cells = {cells}
"""


def product(fills: int, speeds: int, cells: int = 256, chain: str = "drive.wall_speed"):
    """A fill × wall-speed sweep (fill 0.3-0.6, wall speed 0.1-10 m/s, log)."""
    from ..sweep import spec

    text = f'chain = "{chain}"\n' + SCENE.format(cells=cells) + f"""
[[axis]]
key = "confinement.fill"
range = [0.6, 0.3, {fills}]
[[axis]]
key = "drive.wall_speed"
range = [0.1, 10.0, {speeds}]
spacing = "log"
"""
    return spec.parse(text)


def bare(sweep_spec, *, loop: bool = False) -> float:
    """CPU seconds of the warm chain solves alone (scenes built beforehand), or with ``loop``
    of the loop a user writes to keep the results (``Couette.with_``, the solve and
    ``to_dict`` of each point)."""
    from ..analysis import solve_couette
    from ..sweep.chains import PointSolver, chains
    from ..sweep.spec import FIELDS

    solver = PointSolver(sweep_spec)
    total = 0.0
    key = sweep_spec.chain_key
    for chain in chains(sweep_spec):
        points = [solver.point(i) for i in chain]
        scenes = [solver.scene(p)[0] for p in points]
        sol = solve_couette(scenes[0])
        start = time.process_time()
        for point, scene in zip(points[1:], scenes[1:], strict=True):
            if loop:
                scene = scenes[0].with_(**{FIELDS[key]: point[key]})
            sol = solve_couette(scene, initial=sol)
            if loop:
                sol.to_dict()
        total += time.process_time() - start
    return total


class _Clock:
    """A driver's watch that notes when the store grew, and by how much."""

    def __init__(self, path):
        from ..sweep.store import Tail

        self.tail, self.samples, self.count = Tail(path), [], 0
        self.first = self.last = None

    def __call__(self):
        new = len(self.tail.new())
        if new:
            now = time.perf_counter()
            self.first = self.first or now
            self.last, self.count = now, self.count + new
            self.samples.append((now, self.count))

    def steady(self, low: float = 0.25, high: float = 0.95) -> float:
        """Seconds per point while the count went from ``low`` to ``high`` of the total
        (worker start-up and the last chains left out)."""
        t = [s[0] for s in self.samples]
        n = [s[1] for s in self.samples]
        i = next(k for k, v in enumerate(n) if v >= low * self.count)
        j = next(k for k, v in enumerate(n) if v >= high * self.count)
        return (t[j] - t[i]) / max(n[j] - n[i], 1)


def timed(sweep_spec, folder: Path, kind: str, workers: int = 2, address=None,
          skip_first_points: bool = False) -> dict:
    """Run ``sweep_spec`` into a fresh store; wall time and the time from the first record."""
    from ..sweep import executors, store
    from ..sweep.chains import chains
    from ..sweep.dataset import open_store

    path = folder / f"{kind}-{workers}-{time.monotonic_ns()}.sweep"
    store.create(path, sweep_spec)
    clock = _Clock(path)
    todo = list(range(len(chains(sweep_spec))))
    start, cpu = time.perf_counter(), time.process_time()
    if kind == "serial":
        executors.run_serial(sweep_spec, path, todo, clock)
    elif kind == "local":
        executors.run_local(sweep_spec, path, todo, clock, workers)
    else:
        executors.run_dask(sweep_spec, path, todo, clock, address=address, workers=workers)
    end, cpu = time.perf_counter(), time.process_time() - cpu
    clock()
    solver = float(np.nansum(open_store(path).seconds.values))
    shutil.rmtree(path)
    n = clock.count
    return {"points": n, "wall": end - start, "cpu": cpu, "from_first": clock.last - clock.first,
            "per_point_from_first": (clock.last - clock.first) / max(n - 1, 1),
            "per_point_steady": clock.steady() if kind != "serial" else None,
            "solver_seconds": solver,
            "solver_share": solver / (workers * (clock.last - clock.first))}


def overhead(repeats: int = 5, fills: int = 10, speeds: int = 100, folder=None,
             chain: str = "drive.wall_speed") -> dict:
    from ..sweep.chains import chains

    spec = product(fills, speeds, chain=chain)
    bare(product(3, 3, chain=chain))  # compile in this process first
    rows = {"bare": [], "loop": [], "serial": []}
    for _ in range(repeats):
        rows["bare"].append(bare(spec))
        rows["loop"].append(bare(spec, loop=True))
        rows["serial"].append(timed(spec, folder, "serial")["cpu"])
    # bare times the warm steps only; the serial executor also solves the first point of
    # each chain cold: that cold solve is measured apart and taken off
    cold = _cold_seconds(spec)
    warm = spec.size - len(chains(spec))
    b = statistics.median(rows["bare"]) / warm
    user = statistics.median(rows["loop"]) / warm
    s = (statistics.median(rows["serial"]) - cold) / warm
    return {"points": spec.size, "warm_solves": warm, "repeats": repeats,
            "bare_per_solve": b, "loop_per_solve": user, "serial_per_solve": s,
            "overhead": s / b - 1.0, "overhead_vs_loop": s / user - 1.0,
            "cold_seconds": cold, "raw": rows}


def _cold_seconds(sweep_spec) -> float:
    from ..analysis import solve_couette
    from ..sweep.chains import PointSolver, chains

    solver = PointSolver(sweep_spec)
    start = time.process_time()
    for chain in chains(sweep_spec):
        solve_couette(solver.scene(solver.point(chain[0]))[0])
    return time.process_time() - start


def run(quick: bool = False, out=None, log=print) -> dict:
    from . import machine

    folder = Path(tempfile.mkdtemp(prefix="granpde-sweep-bench-"))
    report = {"machine": machine.info()}
    try:
        log("[sweeps] overhead of the machinery (serial executor against bare solves)")
        report["overhead"] = overhead(repeats=3 if quick else 5, folder=folder)
        log("[sweeps] the same, chains along the fill (warm solves that iterate)")
        report["overhead_fill"] = overhead(repeats=3 if quick else 5, fills=20, speeds=20,
                                           folder=folder, chain="confinement.fill")
        big = product(20, 100) if quick else product(100, 100)
        log(f"[sweeps] {big.size} solves, local executor, 2 workers")
        report["local_2"] = timed(big, folder, "local", 2)
        log("[sweeps] scaling 1 -> 2 workers")
        report["scaling"] = {1: timed(big, folder, "local", 1), 2: report["local_2"]}
        report["dask"] = _dask(folder, quick, log)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "sweeps.json").write_text(json.dumps(report, indent=1, default=str))
        (out / "sweeps.md").write_text(markdown(report))
    return report


def _dask(folder, quick, log) -> dict:
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        return {"skipped": "distributed is not installed"}
    heavy = product(4, 6 if quick else 13, cells=4096, chain="confinement.fill")
    log(f"[sweeps] Dask LocalCluster against the local executor, {heavy.size} solves "
        "of 4096 cells")
    rows = {"local": [], "dask": []}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster, Client(cluster):
        timed(product(2, 2, cells=4096), folder, "dask", address=cluster.scheduler_address)
        for _ in range(2):  # alternated: the load of a shared machine drifts
            rows["local"].append(timed(heavy, folder, "local", 2))
            rows["dask"].append(timed(heavy, folder, "dask", address=cluster.scheduler_address))
    out = {k: min(v, key=lambda r: r["from_first"]) for k, v in rows.items()}
    out["runs"] = rows
    out["overhead"] = out["dask"]["from_first"] / out["local"]["from_first"] - 1.0
    # the share of the workers' time spent in the solver (its own clock, in the store) does
    # not move with the machine's load as the wall time does
    share = {k: statistics.median(r["solver_share"] for r in v) for k, v in rows.items()}
    out["solver_share"] = share
    out["overhead_by_share"] = share["local"] / share["dask"] - 1.0
    return out


def markdown(report: dict) -> str:
    from . import machine

    big, sc, d = (report[k] for k in ("local_2", "scaling", "dask"))
    one, two = sc[1]["per_point_steady"], sc[2]["per_point_steady"]
    lines = [
        "# Sweep benchmark", "", f"Machine: {machine.describe(report['machine'])}.", "",
        "Chains along the wall speed start each point from the previous one rescaled "
        "(u ~ V, T ~ V^2), which is exact for the scale-free kinetic models: the warm "
        "solve is one residual evaluation. Chains along the fill take Newton steps.", "",
        "| measure | value |", "|---|---|",
    ]
    for key, chain in (("overhead", "wall speed"), ("overhead_fill", "fill")):
        o = report.get(key)
        if o is None:
            continue
        lines += [
            f"| chains along the {chain}: bare warm solve, 256 cells (median of "
            f"{o['repeats']}) | {1e3 * o['bare_per_solve']:.3f} ms |",
            f"| ... a user's loop keeping the results (with_, solve, to_dict) | "
            f"{1e3 * o['loop_per_solve']:.3f} ms |",
            f"| ... the same through the sweep (serial executor) | "
            f"{1e3 * o['serial_per_solve']:.3f} ms |",
            f"| ... sweep overhead per solve, against the bare solve | "
            f"{100 * o['overhead']:.1f} % |",
            f"| ... sweep overhead per solve, against the user's loop | "
            f"{100 * o['overhead_vs_loop']:.1f} % |",
        ]
    lines += [
        f"| {big['points']} solves, local executor, 2 workers, end to end | "
        f"{big['wall']:.1f} s |",
        f"| the same from the first record on | {big['from_first']:.1f} s "
        f"({1e3 * big['per_point_from_first']:.3f} ms per point) |",
        f"| scaling 1 -> 2 workers ({sc[1]['points']} solves, 25-95 % of the points) | "
        f"{one / two:.2f}x ({1e3 * one:.3f} -> {1e3 * two:.3f} ms per point) |",
    ]
    if "skipped" not in d:
        sh = d["solver_share"]
        lines.append(f"| share of the workers' time in the solver, local / Dask (median of 2) | "
                     f"{100 * sh['local']:.0f} % / {100 * sh['dask']:.0f} %: Dask overhead "
                     f"{100 * d['overhead_by_share']:+.1f} % |")
        lines.append(f"| Dask LocalCluster (2 workers) against local, {d['local']['points']} "
                     f"solves of {1e3 * 2 * d['local']['per_point_from_first']:.0f} ms, "
                     f"faster of two alternated runs from the first record | "
                     f"{100 * d['overhead']:+.1f} % ({d['local']['from_first']:.2f} s -> "
                     f"{d['dask']['from_first']:.2f} s) |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m granpde.bench.sweeps")
    parser.add_argument("--quick", action="store_true", help="smaller sweeps")
    parser.add_argument("--out", type=Path, default=Path("bench-out"))
    args = parser.parse_args(argv)
    report = run(args.quick, args.out)
    print(markdown(report))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

