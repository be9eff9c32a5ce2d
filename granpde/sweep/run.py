"""Running a sweep: the store, the unfinished chains, the executor and the progress bar."""

from __future__ import annotations

import os
from collections import Counter
from pathlib import Path

from . import executors, store
from . import spec as spec_mod
from .chains import chains


class Progress:
    """A tqdm bar over the points: count, failures, refusals and an ETA."""

    def __init__(self, out: Path, total: int, recorded: dict, enabled: bool):
        from tqdm.auto import tqdm

        self.tail = store.Tail(out)
        self.counts = Counter(rec.status for rec in recorded.values())
        self.tail.seen.update(recorded)
        self.bar = tqdm(total=total, initial=len(recorded), unit="pt", desc="sweep",
                        disable=not enabled, smoothing=0.1, dynamic_ncols=True)
        self._postfix()

    def _postfix(self):
        self.bar.set_postfix(failed=self.counts["failed"], refused=self.counts["refused"],
                             refresh=False)

    def __call__(self) -> None:
        new = self.tail.new()
        if new:
            self.counts.update(status for _, status in new)
            self._postfix()
            self.bar.update(len(new))

    def close(self) -> None:
        self.bar.close()


def sweep(sweep_file, out, *, resume: bool = False, scheduler: str | None = None,
          executor: str | None = None, workers: int | None = None, progress: bool = True):
    """Run a sweep into the store ``out`` and return it as an :class:`xarray.Dataset`.

    Args:
        sweep_file: a sweep file path or a parsed :class:`~granpde.sweep.spec.SweepSpec`.
        out: the store folder (new, or the same sweep's store with ``resume``).
        resume: finish the store's sweep, solving only the points it has not recorded.
        scheduler: address of a Dask scheduler (implies ``executor="dask"``).
        executor: ``"local"`` (processes), ``"dask"`` or ``"serial"``; default the file's.
        workers: processes (local; Dask LocalCluster); default the file's, or the cores.
        progress: show a progress bar.
    """
    from .dataset import open_store

    spec = sweep_file if isinstance(sweep_file, spec_mod.SweepSpec) else spec_mod.load(
        sweep_file)
    out = Path(out).resolve()
    if resume:
        store.check_same_sweep(out, spec)
    else:
        store.create(out, spec)
    recorded = store.records(out)
    todo = [n for n, chain in enumerate(chains(spec)) if any(i not in recorded for i in chain)]
    kind = "dask" if scheduler else executor or spec.executor
    scheduler = scheduler or spec.scheduler
    count = workers or spec.workers or os.cpu_count() or 1
    bar = Progress(out, spec.size, recorded, progress)
    try:
        if kind == "serial":
            executors.run_serial(spec, out, todo, bar)
        elif kind == "dask":
            executors.run_dask(spec, out, todo, bar, address=scheduler, workers=count)
        else:
            executors.run_local(spec, out, todo, bar, count)
    finally:
        bar()
        bar.close()
    return open_store(out)
