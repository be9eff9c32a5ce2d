"""Where chains run: in this process, in local worker processes, or on a Dask cluster.

Every executor runs :func:`run_chain` on each unfinished chain; the worker
writes the chain's records into the store itself, one log per run of a chain,
so nothing but a chain number travels and a lost worker loses only its solve
in flight (the chain, run again, skips what its earlier runs recorded). The
driver follows the store (:class:`~granpde.sweep.store.Tail`) for the progress bar.

* ``serial``: this process (debugging, notebooks, tests);
* ``local``: one process per core (``spawn``, safe from notebooks); the
  workers load granpde's compiled kernels from numba's disk cache (the first
  process of an installation compiles them once);
* ``dask``: a ``distributed`` cluster at ``--scheduler ADDRESS`` (or a
  :class:`~distributed.LocalCluster` of ``workers`` processes). The store must
  be on a filesystem the workers share; this is checked before any chain runs.
"""

from __future__ import annotations

import functools
import os
import threading
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

from . import store
from .chains import PointSolver, chains
from .spec import SweepSpec

#: seconds between two looks at the store for the progress bar
POLL = 0.2
_LOCAL = threading.local()  # per worker thread: the solver of the current sweep
_PARENT: list[int] = []  # the driver's pid, in local worker processes


def run_chain(spec: SweepSpec, out: str, chain: int) -> int:
    """Solve the unrecorded points of one chain into the store; the number solved now."""
    solver = getattr(_LOCAL, "solver", None)
    if solver is None or (solver.spec is not spec and solver.spec != spec):
        solver = _LOCAL.solver = PointSolver(spec)
    points = chains(spec)[chain]
    done = store.records(out, chain)
    count = 0
    # one BLAS thread per worker: the workers already fill the cores
    with store.Writer(out, chain) as writer, _blas().limit(limits=1, user_api="blas"):
        for rec in solver.records(points, done):
            if _PARENT and os.getppid() != _PARENT[0]:
                os._exit(1)  # the driver is gone (killed): stop, as its other workers do
            writer.append(rec)
            count += 1
    return count


@functools.cache
def _blas():
    """This process's thread-pool controller (finding the libraries takes milliseconds:
    once per process, not per chain)."""
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


def _init_local(parent: int) -> None:
    _PARENT[:] = [parent]


def run_serial(spec, out, todo, watch) -> None:
    for chain in todo:
        run_chain(spec, str(out), chain)
        watch()


def run_local(spec, out, todo, watch, workers: int) -> None:
    """Chains on ``workers`` processes; a pool broken by a lost worker is started again
    for the chains it had not finished."""
    import multiprocessing

    remaining = list(todo)
    while remaining:
        pool = ProcessPoolExecutor(min(workers, len(remaining)),
                                   mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_init_local, initargs=(os.getpid(),))
        try:
            futures = {c: pool.submit(run_chain, spec, str(out), c) for c in remaining}
            _wait(futures.values(), watch)
            broken = [c for c, f in futures.items() if isinstance(f.exception(),
                                                                  BrokenProcessPool)]
            for f in futures.values():
                if f.exception() is not None and not isinstance(f.exception(),
                                                                BrokenProcessPool):
                    raise f.exception()
            remaining = broken
        finally:
            _stop(pool)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Shut a pool down now, also on Ctrl-C (its workers are ended, not awaited)."""
    processes = list((pool._processes or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        if p.is_alive():
            p.terminate()
    for p in processes:
        p.join(5)


def run_dask(spec, out, todo, watch, *, address: str | None, workers: int) -> None:
    """Chains as tasks on a Dask cluster (a fresh LocalCluster without ``address``)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        msg = ("the dask executor needs dask.distributed: pip install 'granpde[dask]'")
        raise ValueError(msg) from None
    cluster = None
    if address is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None)
    try:
        with Client(address or cluster, set_as_default=False) as client:
            _check_shared(client, out)
            futures = [client.submit(run_chain, spec, str(out), c, pure=False,
                                     key=f"granpde-chain-{store.sweep_id(spec)}-{c}")
                       for c in todo]
            _wait(futures, watch)
            for f in futures:
                if f.status == "error":
                    f.result()
    finally:
        if cluster is not None:
            cluster.close()


def _wait(futures, watch: Callable[[], None]) -> None:
    futures = list(futures)
    while not all(f.done() for f in futures):
        time.sleep(POLL)
        watch()
    watch()


def _sees_store(out: str, sid: str) -> bool:
    try:
        return store.manifest(out).get("sweep_id") == sid
    except store.StoreError:
        return False


def _check_shared(client, out) -> None:
    sid = store.manifest(out)["sweep_id"]
    seen = client.run(_sees_store, str(Path(out).resolve()), sid)
    blind = sorted(w for w, ok in seen.items() if not ok)
    if blind:
        msg = (f"the store {str(out)!r} is not visible to the Dask workers {', '.join(blind)}: "
               "put it on a filesystem they share")
        raise ValueError(msg)
