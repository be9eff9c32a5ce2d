"""What :func:`~granpde.analysis.couette.solve_couette` does when its first path fails.

The first path (grid sequencing from the uniform first guess, continuation in the
friction regularisation) solves the cells it solves fastest; these attempts follow, each
a complete cold solve, and the first that converges is the answer:

1. local pseudo time steps (``local_dtau``): the stiff cells of a jammed or a cold zone
   no longer hold the pseudo time step of the whole cell down;
2. the dense-limit band first guess (:meth:`CouettePDE.initial_data` ``"band"``, packing
   gaps to full precision, u made steady for it), with local steps: for gaps much wider
   than the band, where the uniform guess is far from the state.

When all fail, :func:`granpde.analysis.diagnosis.diagnose` classifies the failure from the
state where the attempt that went furthest stopped, and the
:class:`~granpde.solvers.steady.SteadyStateError` raised carries that class as its
``reason`` and the evidence in its message.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..pdes.couette import CouettePDE
from ..scenes.couette import Couette
from ..solvers.continuation import refine
from ..solvers.steady import SteadyResult, SteadyStateError, solve_steady
from ..solvers.transforms import Transforms
from .diagnosis import diagnose


def band_unknowns(pde: CouettePDE) -> np.ndarray:
    """The solver's unknowns of the band first guess, packing gaps kept and u steady."""
    data = pde.project_momentum(np.ascontiguousarray(pde.initial_data("band", gaps=True)))
    return Transforms(pde.steady_spec()).to_y(data)


def attempts(scene: Couette, cold: Callable, options: dict) -> list[Callable]:
    """The attempts after the first path, each ``cells -> SteadyResult`` (a cold solve on
    that grid); ``cold(cells, **options)`` is the first path's cold solve."""
    local = {**options, "local_dtau": True}
    out = [lambda n: cold(n, **local)]
    if scene.model.restitution < 1.0 and not scene.model.has_friction:
        def band(n):
            pde = CouettePDE(scene.with_(cells=n))
            return solve_steady(pde, unknowns=band_unknowns(pde), improve=False, **local)

        out.append(band)
    return out


def rescue(scene: Couette, first: SteadyStateError, cold: Callable, coarsest: int | None,
           options: dict) -> SteadyResult:
    """The steady state by the attempts after ``first`` failed, or a classified
    :class:`SteadyStateError`."""
    failures = [first]

    def make(n):
        return CouettePDE(scene.with_(cells=n))

    for attempt in attempts(scene, cold, options):
        try:
            if coarsest is None:
                return attempt(scene.cells)
            return refine(make, scene.cells, coarsest=coarsest, first=attempt,
                          **{**options, "local_dtau": True})
        except SteadyStateError as err:
            failures.append(err)
    raise classified(scene, failures)


def classified(scene: Couette, failures: list[SteadyStateError]) -> SteadyStateError:
    """The error to report: the failure whose path went furthest, classified."""
    with_state = [e for e in failures if e.unknowns is not None]
    furthest = max(with_state, key=lambda e: len(e.history)) if with_state else failures[-1]
    found = diagnose(scene, furthest)
    msg = f"{found.evidence} (the solver: {furthest})"
    return SteadyStateError(msg, furthest.history, furthest.worst, reason=found.reason,
                            unknowns=furthest.unknowns, floor=furthest.floor)
