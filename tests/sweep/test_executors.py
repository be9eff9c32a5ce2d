"""Executors give identical results; a sweep killed with SIGKILL loses only its solve in
flight and resumes bit for bit; the gallery sweep runs from the command line.

The subprocess checks run on conftest's background worker from collection on.
"""

from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from granpde.sweep import spec as sweep_spec
from granpde.sweep import store
from granpde.sweep.dataset import open_store
from granpde.sweep.run import sweep

from ._common import SWEEP, assert_same_results, write

ROOT = Path(__file__).resolve().parents[2]
GALLERY_SWEEP = ROOT / "gallery" / "sweeps" / "ktgf_speed_fill.toml"
#: a longer sweep (2 x 200 points of 1 ms) so that the kill lands mid-run
# long enough (about a second per chain on this machine) that a worker is still running when
# the test kills it
LONG = SWEEP.replace("[0.5, 4.0, 4]", "[0.5, 4.0, 400]").replace("cells = 16", "cells = 256")
POINTS = sweep_spec.parse(LONG).size
TRACED = """
import sys
from granpde.sweep import chains
trace = open(sys.argv[1], "a", buffering=1)
solve = chains.PointSolver._solve
def traced(self, flat, *args):
    trace.write(f"{flat}\\n")  # reaches the OS before the solve starts
    return solve(self, flat, *args)
chains.PointSolver._solve = traced
from granpde.cli import main
sys.exit(main(sys.argv[2:]))
"""
DASK = """
import json, sys
from distributed import Client, LocalCluster
from granpde.cli import main
from granpde.sweep import spec, chains

def compiled():
    # loads from and compiles into numba's disk cache of granpde's cached functions
    from numba.core.registry import CPUDispatcher
    hits = misses = 0
    for name, mod in list(sys.modules.items()):
        for obj in vars(mod).values() if name.startswith("granpde.") else ():
            if isinstance(obj, CPUDispatcher) and type(obj._cache).__name__ != "NullCache":
                hits += sum(obj.stats.cache_hits.values())
                misses += sum(obj.stats.cache_misses.values())
    return hits, misses

solver = chains.PointSolver(spec.load(sys.argv[1]))  # fills the disk cache, if empty
list(solver.records(chains.chains(solver.spec)[0][:2], {}))
with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                  dashboard_address=None) as cluster:
    code = main(["sweep", sys.argv[1], "--out", sys.argv[2], "--scheduler",
                 cluster.scheduler_address, "--no-progress"])
    with Client(cluster) as client:
        print(json.dumps(list(client.run(compiled).values())))
sys.exit(code)
"""
_JOBS: dict = {}


def _granpde(*args, cwd=None, timeout=240):
    code = "import sys; from granpde.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout, check=False)


def _count(path) -> int:
    try:
        return len(store.records(path))
    except store.StoreError:
        return 0


def _kill_when(path, proc, at_least: int, timeout=120.0) -> int:
    """SIGKILL ``proc`` once the store holds ``at_least`` records; the count seen then."""
    end = time.monotonic() + timeout
    while time.monotonic() < end and proc.poll() is None:
        seen = _count(path)
        if seen >= at_least:
            proc.send_signal(signal.SIGKILL)
            proc.wait()
            return seen
        time.sleep(0.005)
    proc.kill()
    raise AssertionError(f"no {at_least} records before the end: {proc.communicate()}")


def _serial_kill(folder):
    sweep_file = write(folder, LONG)
    path, trace = folder / "killed.sweep", folder / "trace.txt"
    proc = subprocess.Popen([sys.executable, "-c", TRACED, str(trace), "sweep",
                             str(sweep_file), "--out", str(path), "--executor", "serial",
                             "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    seen = _kill_when(path, proc, 20)
    started = [int(v) for v in trace.read_text().split()]
    return sweep_file, path, seen, started


def _local_kill(folder):
    """The driver of the local executor killed: its worker stops too (no orphan writing)."""
    sweep_file = write(folder, LONG)
    path = folder / "local.sweep"
    proc = subprocess.Popen([sys.executable, "-c", TRACED, str(folder / "t.txt"), "sweep",
                             str(sweep_file), "--out", str(path), "--workers", "1",
                             "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    _kill_when(path, proc, 5)
    time.sleep(1.0)
    settled = _count(path)
    time.sleep(1.0)
    logs = list((path / store.RECORDS).glob("*.log"))
    pids = {int(log.name.split("-")[-2]) for log in logs}
    return settled, _count(path), pids


def _lost_worker(folder):
    """A local worker killed mid-run: the driver starts a new one for the unfinished chains."""
    sweep_file = write(folder, LONG)
    path = folder / "lost.sweep"
    proc = subprocess.Popen([sys.executable, "-c", TRACED, str(folder / "t.txt"), "sweep",
                             str(sweep_file), "--out", str(path), "--workers", "1",
                             "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    end = time.monotonic() + 120
    while _count(path) < 5 and time.monotonic() < end and proc.poll() is None:
        time.sleep(0.005)
    log = next((path / store.RECORDS).glob("*.log"))
    victim = int(log.name.split("-")[-2])
    os.kill(victim, signal.SIGKILL)
    out, err = proc.communicate(timeout=240)
    return proc.returncode, out, err, sweep_file, path, victim


def _dask(folder):
    """The small sweep on a LocalCluster of two worker processes, given by its address."""
    sweep_file, path = write(folder, SWEEP), folder / "dask.sweep"
    run = subprocess.run([sys.executable, "-c", DASK, str(sweep_file), str(path)],
                         capture_output=True, text=True, timeout=300, check=False)
    return run, sweep_file, path


def _gallery(folder):
    path, png = folder / "ktgf.sweep", folder / "map.png"
    run = _granpde("sweep", GALLERY_SWEEP, "--out", path, "--no-progress", cwd=folder)
    drawn = _granpde("map", path, "--out", png, cwd=folder)
    return run, drawn, path, png


def start_background(submit):
    _JOBS["serial_kill"] = submit("serial_kill", _serial_kill)
    _JOBS["local_kill"] = submit("local_kill", _local_kill)
    _JOBS["gallery"] = submit("gallery", _gallery)
    _JOBS["lost_worker"] = submit("lost_worker", _lost_worker)
    if importlib.util.find_spec("distributed") is not None:
        _JOBS["dask"] = submit("dask", _dask)


def _job(name, tmp_path):
    if name not in _JOBS:  # run on its own (collection without conftest's hook)
        folder = tmp_path / name
        folder.mkdir()
        return {"serial_kill": _serial_kill, "local_kill": _local_kill,
                "gallery": _gallery, "dask": _dask, "lost_worker": _lost_worker}[name](folder)
    return _JOBS[name].result()


def test_sigkill_loses_at_most_the_solve_in_flight_and_resume_is_identical(tmp_path):
    sweep_file, path, seen, started = _job("serial_kill", tmp_path)
    kept = store.records(path)  # a torn last record, if any, is dropped here
    assert seen <= len(kept) < POINTS, "a kill mid-run keeps every record written before it"
    lost = len(set(started) - set(kept))
    assert lost <= 1, f"{lost} solves lost; one solve was in flight (serial)"
    spec = sweep_spec.load(sweep_file)
    resumed = sweep(spec, path, resume=True, executor="serial", progress=False)
    after = store.records(path)
    new_logs = len(after) - len(kept)
    assert new_logs == POINTS - len(kept), "resume solves exactly the points not recorded"
    reference = sweep(spec, tmp_path / "reference.sweep", executor="serial", progress=False)
    assert_same_results(reference, resumed)
    assert (resumed.status.values == "solved").all()


def test_killing_the_local_driver_stops_its_workers(tmp_path):
    settled, later, pids = _job("local_kill", tmp_path)
    assert settled == later < POINTS, "no worker goes on writing once its driver is gone"
    for pid in pids:
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)


def test_a_lost_local_worker_is_replaced_and_the_results_are_identical(tmp_path):
    code, out, err, sweep_file, path, victim = _job("lost_worker", tmp_path)
    assert code == 0, err[-2000:]
    assert f"{POINTS} solved, 0 failed, 0 refused" in out
    ran = open_store(path)
    writers = {log.name.split("-")[-2] for log in (path / store.RECORDS).glob("*.log")}
    assert str(victim) in writers
    assert len(writers) >= 2  # a new worker took over the unfinished chains
    reference = sweep(sweep_file, tmp_path / "reference.sweep", executor="serial",
                      progress=False)
    assert_same_results(reference, ran)


def test_dask_cluster_gives_the_results_of_the_local_run(tmp_path):
    pytest.importorskip("distributed")
    run, sweep_file, path = _job("dask", tmp_path)
    assert run.returncode == 0, run.stderr[-3000:]
    reference = sweep(sweep_file, tmp_path / "serial.sweep", executor="serial", progress=False)
    assert_same_results(reference, open_store(path))
    logs = list((path / store.RECORDS).glob("*.log"))
    assert len({log.name.split("-")[-2] for log in logs}) == 2  # both workers ran chains
    per_worker = json.loads(run.stdout.strip().splitlines()[-1])
    assert len(per_worker) == 2
    for hits, misses in per_worker:  # the kernels come from numba's disk cache: no compiling
        assert hits > 0
        assert misses == 0


def test_gallery_sweep_runs_and_maps(tmp_path):
    run, drawn, path, png = _job("gallery", tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "25 solved, 0 failed, 0 refused" in run.stdout
    assert drawn.returncode == 0, drawn.stderr[-2000:]
    assert png.stat().st_size > 10_000
    ds = open_store(path)
    # pure KTGF has no stress scale: tau ~ V^2 exactly at every fill (Bagnold), and the
    # regime fractions do not depend on V
    tau, v = ds.shear_stress_inner.values, ds["drive.wall_speed"].values
    scaled = tau / v**2
    np.testing.assert_allclose(scaled, np.broadcast_to(scaled[:, :1], scaled.shape), rtol=1e-6)
    from granpde.sweep.maps import regime_fields
    fields = regime_fields(ds)
    np.testing.assert_allclose(fields.stress_exponent.values, 2.0, atol=1e-6)
    for name in ("quasi_static", "dense_liquid", "gas_like"):
        f = fields[name].values
        np.testing.assert_allclose(f, np.broadcast_to(f[:, :1], f.shape), atol=1e-9)
