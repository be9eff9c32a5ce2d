"""What :func:`~granpde.analysis.couette.solve_couette` does when its first path fails.

The first path (grid sequencing from the uniform first guess, continuation in the
friction regularisation) solves the cells it solves fastest; these attempts follow, each
a complete cold solve, and the first that converges is the answer:

1. local pseudo time steps (``local_dtau``): the stiff cells of a jammed or a cold zone
   no longer hold the pseudo time step of the whole cell down;
2. the dense-limit band first guess (:meth:`CouettePDE.initial_data` ``"band"``, packing
   gaps to full precision, u made steady for it), with local steps: for gaps much wider
   than the band, where the uniform guess is far from the state;
3. continuation from an easy neighbour (:func:`easy_neighbour`: restitution at least 0.9,
   a gap of at most 10 d, a fill of at most 0.55 or an inertial number of at least 0.05,
   specularities of at least 0.1, wall restitutions of at least 0.9, fixed wall
   temperatures near the shear scale) to the scene, every hard parameter at once along
   one path (:func:`along`), its steps halved where a step fails.

When all fail, :func:`granpde.analysis.diagnosis.diagnose` classifies the failure from the
state where the attempt that went furthest stopped, and the
:class:`~granpde.solvers.steady.SteadyStateError` raised carries that class as its
``reason`` and the evidence in its message.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from ..pdes.couette import CouettePDE
from ..scenes.couette import Couette
from ..solvers.continuation import combined, refine, sweep
from ..solvers.steady import SteadyResult, SteadyStateError, solve_steady
from ..solvers.transforms import Transforms
from .diagnosis import diagnose


def band_unknowns(pde: CouettePDE) -> np.ndarray:
    """The solver's unknowns of the band first guess, packing gaps kept and u steady for
    it (where the momentum projection finds a finite profile: not in a cell so cold and
    jammed that its viscosities overflow)."""
    data = np.ascontiguousarray(pde.initial_data("band", gaps=True))
    steady = pde.project_momentum(data)
    return Transforms(pde.steady_spec()).to_y(steady if np.all(np.isfinite(steady)) else data)


#: the easy neighbour's bounds (see the module's description)
EASY = {"restitution": 0.9, "gap_diameters": 10.0, "fill": 0.55, "inertial": 0.05,
        "specularity": 0.1, "wall_restitution": 0.9, "wall_temperature": 0.3}
#: most halvings of a continuation step
HALVINGS = 8


def easy_neighbour(scene: Couette) -> dict:
    """The easy end of the continuation path to ``scene``: the values its hard
    parameters start from (:data:`EASY`)."""
    gap = min(scene.gap, EASY["gap_diameters"] * scene.diameter)
    rate = scene.speed_scale / gap
    out = {"restitution": max(scene.model.restitution, EASY["restitution"]),
           "r_outer": scene.r_inner + gap}
    if scene.fill is not None:
        out["fill"] = min(scene.fill, EASY["fill"])
    else:
        easy = scene.density * (rate * scene.diameter / EASY["inertial"]) ** 2
        out["pressure"] = min(scene.pressure, easy)
    for side in ("inner", "outer"):
        wall = getattr(scene, side)
        out[side] = {"specularity": max(wall.specularity, EASY["specularity"]),
                     "wall_restitution": max(wall.wall_restitution, EASY["wall_restitution"]),
                     "value": EASY["wall_temperature"] * (scene.diameter * rate) ** 2}
    return out


def along(scene: Couette, easy: dict, t: float) -> Couette:
    """The scene at ``t`` of the path from ``easy`` (t = 0) to ``scene`` (t = 1): linear in
    the restitutions, the outer radius and the fill, geometric in the pressure, the
    specularities and the fixed wall temperatures."""
    if t >= 1.0:
        return scene

    def lin(a, b):
        return a + (b - a) * t

    def geo(a, b):
        return a * (b / a) ** t

    changes = {"model": scene.model.vary(restitution=lin(easy["restitution"],
                                                         scene.model.restitution)),
               "r_outer": lin(easy["r_outer"], scene.r_outer)}
    if scene.fill is not None:
        changes["fill"] = lin(easy["fill"], scene.fill)
    else:
        changes["pressure"] = geo(easy["pressure"], scene.pressure)
    for side in ("inner", "outer"):
        wall, e = getattr(scene, side), easy[side]
        changes[side] = replace(
            wall, specularity=geo(e["specularity"], wall.specularity),
            wall_restitution=lin(e["wall_restitution"], wall.wall_restitution),
            value=geo(e["value"], wall.value) if wall.value is not None else None)
    return scene.with_(**changes)


def continuation(scene: Couette, first_path: Callable, options: dict) -> SteadyResult:
    """The steady state reached from the easy neighbour (solved by ``first_path(scene,
    options)``) along :func:`along`, on the scene's grid."""
    easy = easy_neighbour(scene)
    start = first_path(along(scene, easy, 0.0), options)
    path = sweep(lambda t: CouettePDE(along(scene, easy, t)), [1.0],
                 initial=start, start=0.0, max_halvings=HALVINGS, geometric=False,
                 **{**options, "local_dtau": True})
    return combined([start, *(res for _, res in path)])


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


def rescue(scene: Couette, first: SteadyStateError, cold: Callable, first_path: Callable,
           coarsest: int | None, options: dict) -> SteadyResult:
    """The steady state by the attempts after ``first`` failed (``cold(cells,
    **options)`` the first path's cold solve on a grid, ``first_path(scene, options)`` its
    whole solve of a scene), or a classified :class:`SteadyStateError`."""
    failures = [first]

    def make(n):
        return CouettePDE(scene.with_(cells=n))

    for attempt in attempts(scene, cold, options):
        try:
            if coarsest is None:
                return attempt(scene.cells)
            return refine(make, scene.cells, coarsest=coarsest, first=attempt,
                          finer_first=False, **{**options, "local_dtau": True})
        except SteadyStateError as err:
            failures.append(err)
    try:
        return continuation(scene, first_path, options)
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
