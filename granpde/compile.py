"""Compile every built-in kernel once, after installation (``granpde compile``).

granpde's kernels are compiled once per installation and kept in numba's disk
cache; every model, parameter value and wall condition reuses them. The first
solve after installing (or after editing granpde's compiled modules) pays the
compilation, a minute or so on two cores; :func:`warm` pays it up front, so
that the first solve of a notebook or a sweep worker is fast. It solves one
small scene of each kind the kernels serve and reports how many functions
numba had to compile (0 when the cache was warm already).
"""

from __future__ import annotations

import time
from contextlib import contextmanager

import numpy as np
from numba.core import event


class _CompileCounter(event.Listener):
    def __init__(self):
        self.count = 0

    def on_start(self, ev):
        self.count += 1

    def on_end(self, ev):
        pass


@contextmanager
def counting_compilations():
    """Count the functions numba compiles (cache misses) inside the block:
    ``with counting_compilations() as c: ...; c.count``."""
    counter = _CompileCounter()
    with event.install_listener("numba:compile", counter):
        yield counter


def _scenes():
    """One small scene per kernel path: second order with each family, wall condition and
    confinement kind; the high orders; friction (its exact momentum block)."""
    from .models import divergence, ktgf, ktgf_friction, nonlocal_fluidity
    from .scenes.couette import Couette, Wall

    jj = Wall("johnson_jackson", "johnson_jackson")
    base = Couette(ktgf(), r_inner=0.05, r_outer=0.06, wall_speed=1.0, diameter=1e-3,
                   density=2500.0, fill=0.55, cells=32)
    return [
        (base, {"order": 2}), (base, {"order": 4}), (base, {"order": 6}),
        (base.with_(model=divergence(), fill=None, pressure=500.0, inner=jj,
                    outer=Wall("no_slip", "fixed", value=1e-4), centrifugal=True), {}),
        (base.with_(model=ktgf_friction(), fill=0.58), {}),
        (base.with_(model=nonlocal_fluidity(), fill=None, pressure=100.0, wall_speed=2e-4),
         {}),
    ]


def warm() -> dict:
    """Compile or load every built-in kernel: ``{"seconds", "compiled"}``."""
    from .analysis.couette import solve_couette
    from .analysis.cylinder import solve_cylinder
    from .models import FACTORIES
    from .scenes.cylinder import couette_depth
    from .scenes.simple_shear import SimpleShear, solve_simple_shear
    from .schema.keys import KINDS

    sheared = KINDS["simple_shear"].families  # the families with a homogeneous-shear state
    start = time.perf_counter()
    with counting_compilations() as counter:
        for scene, options in _scenes():
            sol = solve_couette(scene, **options)
            sol.to_dict()
            sol.pde.evolution_rate(sol.state)
        for family in sheared:
            model = FACTORIES[family]()
            solve_simple_shear(SimpleShear(model, 0.55, 10.0, 1e-3, 2500.0))
            if model.is_kinetic:
                model.coefficients(np.array([0.3, 0.55]))
        for family in ("ktgf", "ktgf_friction", "mu_i", "newtonian", "nonlocal"):  # (r, z)
            solve_cylinder(couette_depth(FACTORIES[family](), omega=0.5, cells_r=8, cells_z=8))
    return {"seconds": time.perf_counter() - start, "compiled": counter.count}
