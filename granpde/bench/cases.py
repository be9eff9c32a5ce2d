"""A named catalogue of hard Couette cases (the stability suite of the benchmark).

Each case is a function ``cells -> Couette`` with a one-line description. The
base cell is a 10-grain gap (r = 50..70 mm, d = 2 mm, rho_s = 2500 kg/m^3)
sheared at 1 m/s with fill 0.55 and no-slip adiabatic walls; each case
changes one thing. ``fast`` marks the CI subset (tests/bench); ``expect`` is
``"converge"``, ``"converge_or_stop"`` (the solver may stop with a clear
:class:`~granpde.solvers.steady.SteadyStateError`, a documented limitation) or
``"stop"`` (no steady state exists: the solver must say so).

Use::

    from granpde.bench import cases
    scene = cases.get("near_jamming").scene(128)
    [c.name for c in cases.fast()]
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .. import models
from ..scenes.couette import Couette, Wall
from . import exact

#: base cell (SI units)
BASE = dict(r_inner=0.05, r_outer=0.07, wall_speed=1.0, diameter=2e-3, density=2500.0,
            fill=0.55)


def base(model: models.Model | None = None, cells: int = 64, **changes) -> Couette:
    """The base cell with some fields changed (``model`` default: ktgf)."""
    args = {**BASE, **changes}
    return Couette(model or models.ktgf(), cells=cells, **args)


def _jj(specularity: float) -> Wall:
    return Wall("johnson_jackson", "johnson_jackson", specularity=specularity)


@dataclass(frozen=True)
class Case:
    """One hard case.

    Attributes:
        name: catalogue key.
        description: one line.
        scene: ``cells -> Couette``.
        fast: in the CI subset.
        expect: ``"converge"``, ``"converge_or_stop"`` or ``"stop"``.
        transient: a time-dependent case (solved with ``solver="granpde-implicit"``).
        cells: the coarsest grid of the three-refinement convergence test.
        order: whether an observed order ~2 is expected at ``cells, 2 cells, 4 cells``.
        tau_exact: ``() -> exact inner-wall stress [Pa]`` where the case has an exact
            solution (a converged state is then checked against it).
    """

    name: str
    description: str
    scene: Callable[[int], Couette]
    fast: bool = False
    expect: str = "converge"
    transient: bool = False
    cells: int = 32
    order: bool = True
    tau_exact: Callable[[], float] | None = None

    @property
    def family(self) -> str:
        return self.scene(8).model.family


def _friction(**kw) -> models.Model:
    return models.ktgf_friction(**kw)


_CASES = [
    Case("near_jamming", "ktgf, fill 0.62 with nu_max 0.63 (jams to within 1e-3 of packing)",
         lambda n: base(cells=n, fill=0.62), fast=True),
    Case("near_jamming_divergence", "divergence (beta 1.75), fill 0.62 with nu_max 0.63",
         lambda n: base(models.divergence(), cells=n, fill=0.62), fast=True, cells=256),
    Case("near_jamming_friction", "ktgf_friction, fill 0.62 with nu_max 0.63 (p_f ~ 1e7 Pa)",
         lambda n: base(_friction(), cells=n, fill=0.62), cells=64),
    Case("inelastic", "ktgf, strongly inelastic e = 0.5 (T falls 4 decades across the gap)",
         lambda n: base(models.ktgf(restitution=0.5), cells=n), fast=True, cells=128),
    Case("nearly_elastic", "ktgf, nearly elastic e = 0.99 (nearly uniform T)",
         lambda n: base(models.ktgf(restitution=0.99), cells=n), fast=True),
    Case("speed_1e-3", "ktgf_friction, wall speed 1e-3 m/s (frictional, quasi-static)",
         lambda n: base(_friction(), cells=n, wall_speed=1e-3), fast=True, cells=64),
    Case("speed_1e-1", "ktgf_friction, wall speed 1e-1 m/s",
         lambda n: base(_friction(), cells=n, wall_speed=1e-1), cells=64),
    Case("speed_1e1", "ktgf_friction, wall speed 1e1 m/s",
         lambda n: base(_friction(), cells=n, wall_speed=1e1), cells=64),
    Case("speed_1e2", "ktgf_friction, wall speed 1e2 m/s (collisional, Bagnold)",
         lambda n: base(_friction(), cells=n, wall_speed=1e2), fast=True, cells=128),
    Case("narrow_gap", "ktgf, narrow gap of 5 d (r = 50..60 mm)",
         lambda n: base(cells=n, r_outer=0.06), fast=True, cells=128),
    Case("wide_gap", "ktgf, wide gap R_out/R_in = 3 (r = 20..60 mm, 20 d)",
         lambda n: base(cells=n, r_inner=0.02, r_outer=0.06), fast=True, cells=64),
    Case("friction_onset", "ktgf_friction, fill 0.5: nu crosses the onset nu_min = 0.5 "
         "inside the gap (p_f has a kink there: the observed order wanders 1.7..2.6 with "
         "the grid)", lambda n: base(_friction(), cells=n, fill=0.5), fast=True),
    Case("jj_specularity_1e-3", "ktgf, Johnson-Jackson walls with specularity 1e-3 "
         "(nearly free slip)", lambda n: base(cells=n, inner=_jj(1e-3), outer=_jj(1e-3)),
         fast=True),
    Case("jj_specularity_1", "ktgf, Johnson-Jackson walls with specularity 1",
         lambda n: base(cells=n, inner=_jj(1.0), outer=_jj(1.0)), fast=True, cells=128),
    Case("divergence_beta_2.5", "divergence model with beta = 2.5",
         lambda n: base(models.divergence(beta=2.5), cells=n), fast=True, cells=128),
    Case("pressure_dilute", "ktgf, pressure confinement 30 Pa (near-dilute gas, "
         "nu = 0.13..0.27)", lambda n: base(cells=n, fill=None, pressure=30.0), fast=True),
    Case("pressure_below_minimum", "ktgf, pressure 10 Pa: below the minimum pressure of "
         "sheared KTGF gas (~0.6 rho d^2 (V/W)^2 = 15 Pa) no steady state exists; the "
         "solver must stop", lambda n: base(cells=n, fill=None, pressure=10.0), fast=True,
         expect="stop", order=False),
    Case("pressure_dense", "ktgf, pressure confinement 1e3 Pa",
         lambda n: base(cells=n, fill=None, pressure=1e3), cells=128),
    Case("pressure_jammed", "ktgf, pressure confinement 1e5 Pa (jammed packing, "
         "nu_max - nu < 3e-3); two error terms cancel near 256 cells, so no clean "
         "observed order on feasible grids", lambda n: base(cells=n, fill=None, pressure=1e5),
         fast=True, order=False),
    Case("pressure_jammed_divergence", "divergence, pressure confinement 1e5 Pa",
         lambda n: base(models.divergence(), cells=n, fill=None, pressure=1e5), cells=128),
    Case("divergence_wide_jam", "divergence, fill 0.55 in a 30 d gap: jams far from the "
         "wall to within ~1e-9 of nu_max (known limitation: may stop)",
         lambda n: base(models.divergence(), cells=n, r_outer=0.11),
         expect="converge_or_stop", cells=64, order=False),
    Case("dense_limit_wide", "exact planar dense limit (docs/physics/exact.rst) in a 6 ell gap: T "
         "falls 5 decades, nu_max - nu to 2e-6 (checked against the exact tau_i)",
         lambda n: exact.dense_limit(lengths=6.0).scene(n), fast=True,
         expect="converge_or_stop", cells=64, order=False,
         tau_exact=lambda: exact.dense_limit(lengths=6.0).tau_inner),
    Case("dense_limit", "exact planar dense limit (docs/physics/exact.rst) in a 4 ell gap",
         lambda n: exact.dense_limit().scene(n), cells=128,
         tau_exact=lambda: exact.dense_limit().tau_inner),
    Case("spin_up", "ktgf, spin-up from rest: transient with solver='granpde-implicit' "
         "to the steady state", lambda n: base(cells=n), fast=True, transient=True,
         order=False),
]

CASES: dict[str, Case] = {c.name: c for c in _CASES}


def get(name: str) -> Case:
    """The case called ``name``."""
    try:
        return CASES[name]
    except KeyError:
        msg = f"unknown hard case {name!r}; known: {', '.join(CASES)}"
        raise ValueError(msg) from None


def fast() -> list[Case]:
    """The fast CI subset."""
    return [c for c in _CASES if c.fast]


def describe() -> list[dict]:
    """Name, description, family and flags of every case (for reports)."""
    return [{"name": c.name, "description": c.description, "family": c.family,
             "fast": c.fast, "expect": c.expect, "transient": c.transient,
             "exact": c.tau_exact is not None} for c in _CASES]
