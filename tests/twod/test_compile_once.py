"""A new number or a new patch structure compiles nothing: in a fresh process, a second
(r, z) scene that differs from the first in every number and in its patches (a split
floor, Johnson-Jackson and fixed-temperature walls instead of no-slip ones) adds no
compiled signature to any kernel or solver loop and misses no cache entry. The process
runs on conftest's background worker from collection on."""

from __future__ import annotations

import json
import subprocess
import sys

CHILD = r"""
import json, sys
from numba.core.registry import CPUDispatcher
import granpde.core, granpde.pdes.cylinder_common, granpde.pdes.cylinder_kinetic
import granpde.pdes.cylinder_viscous, granpde.solvers._compiled, granpde.solvers.sparse_jacobian
from granpde import models
from granpde.analysis.cylinder import solve_cylinder
from granpde.scenes.cylinder import CellWall, Patch, couette_depth

MODULES = [granpde.core, granpde.pdes.cylinder_common, granpde.pdes.cylinder_kinetic,
           granpde.pdes.cylinder_viscous, granpde.solvers._compiled,
           granpde.solvers.sparse_jacobian]

def counts():
    out = {}
    for m in MODULES:
        for name, f in vars(m).items():
            if isinstance(f, CPUDispatcher):
                misses = f.stats.cache_misses  # a count per signature in some numba versions
                misses = sum(misses.values()) if isinstance(misses, dict) else int(misses)
                out[f"{m.__name__}.{name}"] = (len(f.signatures), misses)
    return out

first = couette_depth(models.ktgf(), r_inner=0.05, r_outer=0.07, height=0.01, omega=20.0,
                      diameter=2e-3, density=2500.0, p_top=200.0, cells_r=8, cells_z=8)
solve_cylinder(first)
viscous = couette_depth(models.mu_i(), cells_r=8, cells_z=8, omega=0.5)
solve_cylinder(viscous)
before = counts()
jj = CellWall("johnson_jackson", "johnson_jackson", specularity=0.3)
hot = CellWall("no_slip", "fixed", value=2e-3)
patches = (Patch("inner", 0.0, 0.012, 30.0, jj), Patch("outer", 0.0, 0.006, 0.0, hot),
           Patch("outer", 0.006, 0.012, 5.0, CellWall("no_slip"), "outer_top"),
           Patch("bottom", 0.04, 0.05, 0.0, CellWall("no_slip"), "disc"),
           Patch("bottom", 0.05, 0.075, 10.0, jj, "ring"),
           Patch("top", 0.04, 0.075, 0.0, CellWall("frictionless")))
second = first.with_(r_inner=0.04, r_outer=0.075, height=0.012, diameter=1.5e-3,
                     density=2400.0, p_top=120.0, gravity=5.0, cells_r=12, cells_z=8,
                     patches=patches, model=models.ktgf(restitution=0.8))
solve_cylinder(second)
solve_cylinder(couette_depth(models.mu_i(mu_s=0.35), cells_r=12, cells_z=6, omega=0.8,
                             height=0.02, bottom=CellWall("no_slip")))
after = counts()
print(json.dumps({"before": before, "after": after}))
"""
_RUN: dict = {}


def _child(folder):
    return subprocess.run([sys.executable, "-c", CHILD], cwd=folder, capture_output=True,
                          text=True, timeout=600, check=False)


def start_background(submit):
    _RUN["proc"] = submit("compile_once", _child)


def test_second_scene_compiles_nothing():
    proc = _RUN["proc"].result()
    assert proc.returncode == 0, proc.stderr[-3000:]
    data = json.loads(proc.stdout.strip().splitlines()[-1])
    before, after = data["before"], data["after"]
    assert len(before) > 30, sorted(before)  # the kernels' and loops' dispatchers
    grown = {k: (before.get(k), v) for k, v in after.items() if before.get(k) != v}
    assert not grown, grown
