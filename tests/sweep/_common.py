"""Small sweeps for the tests: a 16-cell KTGF cell, fill x wall speed."""

from __future__ import annotations

import numpy as np

from granpde.bench.sweeps import SCENE

BASE = SCENE.format(cells=16)  # the benchmark's KTGF cell, on 16 cells

AXES = """
[[axis]]
key = "confinement.fill"
values = [0.4, 0.55]

[[axis]]
key = "drive.wall_speed"
range = [0.5, 4.0, 4]
spacing = "log"
"""

SWEEP = BASE + AXES


def write(folder, text: str = SWEEP, name: str = "sweep.toml"):
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def assert_same_results(a, b) -> None:
    """Two stores hold the same results, bit for bit (all but the solve times)."""
    a, b = a.drop_vars("seconds", errors="ignore"), b.drop_vars("seconds", errors="ignore")
    assert sorted(a.data_vars) == sorted(b.data_vars)
    for name in a.data_vars:
        x, y = a[name].values, b[name].values
        if x.dtype.kind == "f":
            assert np.array_equal(x, y, equal_nan=True), name
        else:
            assert (x == y).all(), name
    assert a.coords.equals(b.coords)
