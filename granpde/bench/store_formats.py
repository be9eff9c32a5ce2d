"""Why the sweep store is an append-only log: per-point write cost and what a kill leaves.

``python -m granpde.bench.store_formats [--kills N]`` writes sweep-sized points (6 profiles
of 256 cells, 15 scalars, a status) one at a time, as a sweep writes them, in three layouts:

* ``log``: granpde's store (:class:`granpde.sweep.store.Record`, one ``write`` per point);
* ``zarr``: a Zarr group with one chunk per point and variable, the status written last
  as the point's commit mark;
* ``netcdf``: one NetCDF-4 (HDF5) file kept open, flushed after every point.

It reports the CPU and wall time per point, then SIGKILLs a writer N times at spread-out
moments (0.3 s to 1.5 s after it created its file) and tries to read what it left. Zarr
and h5netcdf are not dependencies of granpde: a layout whose library is missing is skipped.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

CELLS, PROFILES, SCALARS = 256, 6, 15
KINDS = ("log", "zarr", "netcdf")


def write(kind: str, path: str, points: int) -> None:
    rng = np.random.default_rng(0)
    if kind == "log":
        from ..sweep.store import Record

        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        for i in range(points):
            rec = Record(i, "solved", "warm", {f"s{k}": float(k) for k in range(SCALARS)},
                         {f"p{k}": rng.random(CELLS) for k in range(PROFILES)})
            os.write(fd, rec.encode())
        os.close(fd)
    elif kind == "zarr":
        import zarr

        g = zarr.open_group(path, mode="w")
        prof = [g.create_array(f"p{k}", shape=(points, CELLS), chunks=(1, CELLS), dtype="f8",
                               fill_value=np.nan) for k in range(PROFILES)]
        scal = [g.create_array(f"s{k}", shape=(points,), chunks=(1,), dtype="f8",
                               fill_value=np.nan) for k in range(SCALARS)]
        status = g.create_array("status", shape=(points,), chunks=(1,), dtype="i1",
                                fill_value=0)
        for i in range(points):
            for a in prof:
                a[i] = rng.random(CELLS)
            for a in scal:
                a[i] = 1.0
            status[i] = 1
    else:
        import h5netcdf

        with h5netcdf.File(path, "w") as f:
            f.dimensions = {"point": points, "r": CELLS}
            prof = [f.create_variable(f"p{k}", ("point", "r"), float) for k in range(PROFILES)]
            scal = [f.create_variable(f"s{k}", ("point",), float) for k in range(SCALARS)]
            status = f.create_variable("status", ("point",), "i1")
            for i in range(points):
                for v in prof:
                    v[i, :] = rng.random(CELLS)
                for v in scal:
                    v[i] = 1.0
                status[i] = 1
                f.flush()


def read(kind: str, path: str) -> int:
    """Points a reader finds committed (raises when the layout is unreadable)."""
    if kind == "log":
        from ..sweep.store import read_log

        return len(list(read_log(Path(path))))
    if kind == "zarr":
        import zarr

        return int(np.asarray(zarr.open_group(path, mode="r")["status"][:]).sum())
    import h5netcdf

    with h5netcdf.File(path, "r") as f:
        return int(np.asarray(f.variables["status"][:]).sum())


def _available(kind: str) -> bool:
    import importlib.util

    return kind == "log" or importlib.util.find_spec(
        "zarr" if kind == "zarr" else "h5netcdf") is not None


def measure(points: int = 300, kills: int = 5, log=print) -> dict:
    base = Path(tempfile.mkdtemp(prefix="granpde-formats-"))
    out = {}
    try:
        for kind in KINDS:
            if not _available(kind):
                out[kind] = {"skipped": "library not installed"}
                continue
            path = str(base / kind)
            write(kind, str(base / f"{kind}-warm-up"), 2)  # imports out of the timing
            start, cpu = time.perf_counter(), time.process_time()
            write(kind, path, points)
            row = {"wall_ms": 1e3 * (time.perf_counter() - start) / points,
                   "cpu_ms": 1e3 * (time.process_time() - cpu) / points, "unreadable": 0,
                   "kills": kills, "errors": []}
            for k in range(kills):
                target = str(base / f"{kind}-killed-{k}")
                proc = subprocess.Popen([sys.executable, "-m", "granpde.bench.store_formats",
                                         "--write", kind, target])
                end = time.monotonic() + 60
                while not os.path.exists(target) and time.monotonic() < end:
                    time.sleep(0.01)  # past the interpreter's start and the imports
                time.sleep(0.3 + 0.29 * k)
                proc.send_signal(signal.SIGKILL)
                proc.wait()
                try:
                    row.setdefault("committed", []).append(read(kind, target))
                except Exception as err:  # what a reader meets is the measurement
                    row["unreadable"] += 1
                    row["errors"].append(f"{type(err).__name__}: {str(err)[:120]}")
            out[kind] = row
            log(f"{kind}: {row['cpu_ms']:.3f} ms CPU ({row['wall_ms']:.3f} ms wall) per point; "
                f"unreadable after {row['unreadable']} of {kills} kills"
                + (f" ({row['errors'][0]})" if row["errors"] else ""))
    finally:
        shutil.rmtree(base, ignore_errors=True)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m granpde.bench.store_formats")
    parser.add_argument("--kills", type=int, default=5)
    parser.add_argument("--write", nargs=2, metavar=("KIND", "PATH"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.write:
        write(args.write[0], args.write[1], 20_000)  # longer than the wait before the kill
        return 0
    measure(kills=args.kills)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
