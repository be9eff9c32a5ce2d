"""Continuation chains: the points along the chain axis, each warm-started from the last.

A chain is the unit of work of every executor. Along it, each point starts
from the previous solution, carried over by
:func:`~granpde.analysis.couette.solve_couette` (rescaled to the wall speed,
u ~ V and T ~ V^2, or kept with friction);
a step that fails is retried through up to ``max_halvings`` bisections of the
step; a step that still fails after two solved points is followed by
pseudo-arclength continuation (:mod:`.arclength`; up to :data:`ARCLENGTH_CELLS` cells),
which either reaches the
point (the step only needed a better predictor) or finds that the branch folds
back first: the point fails with the fold's position in its reason and in
``fold``, and so does every later point past the fold. Anything else falls
back to a cold solve.

The warm start of a point is the *recorded* fields of the previous one, so a
chain resumed from the store continues bit for bit as it would have.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from .. import io
from ..analysis.couette import CouetteSolution, solve_couette
from ..solvers.mu_i_couette import MuICouetteError
from ..solvers.steady import SteadyResult, SteadyStateError
from . import arclength
from .spec import FIELDS, SweepSpec, with_keys
from .store import Record

FAILURES = (SteadyStateError, MuICouetteError)
#: most cells for which a failed step is followed by arclength continuation (its corrector
#: solves the bordered system densely)
ARCLENGTH_CELLS = 512
#: the fields of a solution a chain passes on (the rows of its steady solve)
WARM_FIELDS = ("u_theta", "temperature", "nu")
_SKIPPED = ("scene",)


def chains(spec: SweepSpec) -> list[list[int]]:
    """Flat point indices, one list per chain (the other axes in C order)."""
    grid = np.arange(spec.size).reshape(spec.shape)
    lines = np.moveaxis(grid, spec.chain, -1).reshape(-1, spec.shape[spec.chain])
    return [list(map(int, line)) for line in lines]


class _Start:
    """A warm start given as fields (``solve_couette`` reads ``initial.data``)."""

    def __init__(self, data: np.ndarray):
        self.data = data


def previous_solution(scene, data: np.ndarray) -> CouetteSolution:
    """A solution of ``scene`` with the fields ``data`` (u, T, nu rows), as a warm start:
    ``solve_couette`` carries it over to the next scene by its own rule (rescaled to the
    wall speed, or kept with friction)."""
    result = SteadyResult(_Start(np.asarray(data)), residual=0.0, iterations=0, seconds=0.0)
    return CouetteSolution(scene, None, result)


class PointSolver:
    """Builds and solves the points of one sweep (one per worker process)."""

    def __init__(self, spec: SweepSpec):
        self.spec = spec
        self.base, self.options = io.couette_from_dict(spec.base)
        self.fast = all(k in FIELDS for k in spec.assignment((0,) * len(spec.axes)))
        self._chain_keys = spec.axes[spec.chain].keys

    def scene(self, assignment: dict):
        """Scene and solver options of one assignment of scene keys."""
        if not self.fast:
            return io.couette_from_dict(with_keys(self.spec.base, assignment))
        changes = {FIELDS[k]: v for k, v in assignment.items()}
        if "fill" in changes:
            changes["pressure"] = None
        if "pressure" in changes:
            changes.setdefault("fill", None)
        return self.base.with_(**changes), self.options

    def point(self, flat: int) -> dict:
        return self.spec.assignment(np.unravel_index(flat, self.spec.shape))

    def records(self, chain: list[int], done: dict[int, Record]) -> Iterator[Record]:
        """The records of the points of ``chain`` not in ``done`` (whose solved records
        warm-start their successors): from the spec's start to the end of the chain, then
        from the start back to its beginning."""
        k = self.spec.start
        first = yield from self._leg(chain[k:], done, [])
        yield from self._leg(chain[:k][::-1], done, first)

    def _leg(self, points: list[int], done: dict[int, Record], history: list):
        """Records of one leg, each point warm-started from the last solved ones (the
        ``history`` of (assignment, scene, fields)); returns the history of its first
        point (where the other leg starts)."""
        fold, first = None, []
        for n, flat in enumerate(points):
            assignment = self.point(flat)
            if flat in done:
                rec = done[flat]
                if rec.status == "solved" and all(k in rec.profiles for k in WARM_FIELDS):
                    scene, _ = self.scene(assignment)
                    fields = np.array([rec.profiles[k] for k in WARM_FIELDS])
                    history = [*history[-1:], (assignment, scene, fields)]
            else:
                rec, solved = self._solve(flat, assignment, history, fold)
                if solved is not None:
                    history = [*history[-1:], solved]
                yield rec
            fold = (rec.scalars or {}).get("fold", fold)
            if n == 0 and rec.status == "solved":
                first = history[-1:]
        return first

    def _solve(self, flat, assignment, history, fold):
        try:
            scene, options = self.scene(assignment)
        except (io.SceneError, ValueError) as err:
            return Record(flat, "refused", str(err)), None
        key = self.spec.chain_key
        if fold is not None and history and _beyond(history[-1][0][key], assignment[key], fold):
            return self._fold_record(flat, fold), None
        try:
            sol, how, fold_at = self._advance(scene, options, assignment, history)
        except MuICouetteError as err:  # the model has no steady state here
            return Record(flat, "refused", str(err)), None
        except FAILURES as err:
            return Record(flat, "failed", str(err)), None
        except ValueError as err:  # options the scene does not allow (e.g. order 4 with friction)
            return Record(flat, "refused", str(err)), None
        except (ArithmeticError, RuntimeError, np.linalg.LinAlgError) as err:
            # one point's breakdown is data, not the end of a weekend's sweep
            return Record(flat, "failed", f"{type(err).__name__}: {err}"), None
        if sol is None:
            return self._fold_record(flat, fold_at), None
        out = sol.to_dict()
        profiles = {k: v for k, v in out.items() if isinstance(v, np.ndarray)}
        scalars = {k: v for k, v in out.items()
                   if k not in profiles and k not in _SKIPPED and v is not None}
        scalars.update(scene_diameter=scene.diameter, scene_density=scene.density,
                       scene_r_inner=scene.r_inner, scene_r_outer=scene.r_outer,
                       scene_speed=scene.speed_scale)
        solved = None
        if all(k in profiles for k in WARM_FIELDS):
            solved = (assignment, scene, np.asarray(sol.result.data))
        return Record(flat, "solved", how, scalars, profiles), solved

    def _fold_record(self, flat, fold):
        key = self.spec.chain_key
        msg = (f"no steady state on the followed branch: it folds back at {key} = {fold:.6g} "
               "(pseudo-arclength continuation)")
        return Record(flat, "failed", msg, {"fold": fold})

    def _advance(self, scene, options, assignment, history):
        """(solution, how, None), or (None, None, fold) past a fold; raises on failure."""
        if not history or history[-1][1].cells != scene.cells or not scene.model.is_kinetic:
            return solve_couette(scene, **options), "cold", None
        try:
            sol, halvings = self._halving(scene, options, assignment, history[-1])
            return sol, f"warm, {halvings} bisections" if halvings else "warm", None
        except SteadyStateError as err:
            failure = err
        except ValueError:  # the previous solution is not admissible (nu above a lower nu_max)
            return solve_couette(scene, **options), "cold (the previous solution does not " \
                "fit this scene)", None
        if (len(history) == 2 and self.spec.arclength["enabled"]
                and scene.cells <= ARCLENGTH_CELLS):
            out = self._arclength(scene, options, assignment, history)
            if out is not None:
                return out
        try:
            return solve_couette(scene, **options), f"cold (the warm step failed: {failure})", \
                None
        except FAILURES:
            raise failure from None

    def _halving(self, scene, options, assignment, last):
        """Warm step to ``scene``, bisected up to ``max_halvings`` times on failure."""
        prev_assignment, prev_scene, fields = last
        done, pending, halvings = 0.0, [1.0], 0
        current = (prev_scene, fields)
        while pending:
            frac = pending[-1]
            target = scene if frac == 1.0 else self.scene(
                _between(prev_assignment, assignment, self._chain_keys, frac))[0]
            try:
                sol = solve_couette(target, initial=previous_solution(*current), **options)
            except SteadyStateError:
                if halvings >= self.spec.max_halvings or not _numeric(
                        [assignment[k] for k in self._chain_keys]):
                    raise
                halvings += 1
                pending.append(0.5 * (done + frac))
                continue
            pending.pop()
            done, current = frac, (target, np.asarray(sol.result.data))
        return sol, halvings

    def _arclength(self, scene, options, assignment, history):
        from .couette_fold import CouetteFamily

        key = self.spec.chain_key
        (a0, _, f0), (a1, _s1, f1) = history
        values = (a0[key], a1[key], assignment[key])
        if len(self._chain_keys) > 1 or not _numeric(values):
            return None
        log = all(v > 0 for v in values)
        family = CouetteFamily(lambda v: self.scene({**assignment, key: v})[0], log=log)
        m0, m1, target = (family.mu(v) for v in values)
        x0, x1 = family.unknowns(m0, f0), family.unknowns(m1, f1)
        settings = self.spec.arclength
        branch = arclength.follow(family.residual, family.jacobian, (m0, x0), (m1, x1),
                                  target=target, ds=settings["step"],
                                  steps=settings["steps"], tol=1e-9, stop_at_fold=True)
        if branch.folds:
            return None, None, family.value(branch.folds[0])
        if branch.stop != "target":
            return None
        w = (target - branch.mu[-2]) / (branch.mu[-1] - branch.mu[-2])
        guess = (1 - w) * branch.x[-2] + w * branch.x[-1]
        start = _Start(family.fields(target, guess))
        return solve_couette(scene, initial=start, **options), "arc-length", None


def _beyond(previous, value, fold) -> bool:
    """True when ``value`` lies past ``fold`` seen from ``previous``."""
    return isinstance(value, int | float) and (value - fold) * (previous - fold) < 0


def _numeric(values) -> bool:
    return all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)


def _between(a: dict, b: dict, keys, frac: float) -> dict:
    """``b`` with ``keys`` ``frac`` of the way from ``a`` (geometric between positive values)."""
    out = dict(b)
    for key in keys:
        low, high = a[key], b[key]
        if isinstance(high, int) and not isinstance(high, bool) and isinstance(low, int):
            out[key] = round(low + frac * (high - low))
        elif low > 0 and high > 0:
            out[key] = float(math.exp((1 - frac) * math.log(low) + frac * math.log(high)))
        else:
            out[key] = float(low + frac * (high - low))
    return out
