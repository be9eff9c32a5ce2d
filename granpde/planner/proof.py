r"""The a posteriori proof of a reduction: the full model at the reduced solution.

A reduced solution :math:`y_r` (a term dropped, the local energy balance, the kinetic
core of a frictional model) is put into the full model's steady residual :math:`R`, on
the same grid and at the same order. Where :math:`R(y_r)` is at the solver's tolerance
the full model holds there as well as its own solution would (the kinetic core where nu
stays below the friction onset in every cell, face and wall: its frictional stress is
exactly zero). Otherwise one Newton step of the full model,
:math:`J\,\delta = -R(y_r)`, with the finite-difference Jacobian of the steady solver and
its constraint row (the inventory of a fill-confined cell), gives the full solution to
first order, :math:`y_r + \delta`; the :class:`~granpde.planner.errors.Error` between the
two solutions is the reduction's error. A Newton step larger than :data:`LINEAR` in the
solver's unknowns is outside the linear range: the reduction is then far off.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_banded

from ..pdes.couette import CouettePDE
from ..pdes.couette_kernel import FACE_ROWS
from ..scenes.couette import Couette
from ..solvers.steady import TOL, SteadyProblem
from .errors import ZERO, Error, Profiles, difference

#: a full residual within this factor of the solver's tolerance is the full model holding
HOLDS = 10.0
#: largest Newton step (in log T, logit nu, u / V) whose first-order estimate is trusted
LINEAR = 0.1


@dataclass(frozen=True)
class Proof:
    """The full model at a reduced solution: its residual, and the estimated error of the
    reduction (``error``; ``linear`` False where the Newton step left the linear range)."""

    residual: float
    error: Error
    newton: bool
    linear: bool = True

    def as_dict(self) -> dict:
        return {"residual": self.residual, **self.error.as_dict(), "newton": self.newton,
                "linear": self.linear}


def prove(full: Couette, sol, tol: float = TOL) -> Proof:
    """The full scene ``full`` (at the solution's cells) against the reduced solution
    ``sol`` (a :class:`~granpde.analysis.couette.CouetteSolution` of order 2, 4 or 6)."""
    pde = CouettePDE(full.with_(cells=sol.scene.cells))
    problem = SteadyProblem(pde, order=sol.order)
    data = np.ascontiguousarray(sol.result.data)
    y = problem.transforms.to_y(data)
    res = problem.residual(y)
    norm = float(np.max(np.abs(problem.scaled)))
    if not np.isfinite(norm):
        return Proof(norm, Error(np.inf, np.inf, "residual"), False, False)
    if norm <= HOLDS * max(tol, float(sol.result.residual)):
        return Proof(norm, ZERO, False)
    step = _newton_step(problem, y, res)
    corrected = problem.transforms.to_x(y + step)[0]
    faces = np.empty((len(FACE_ROWS), sol.scene.cells + 1))
    pde.fluxes(np.ascontiguousarray(corrected), faces, np.empty(8), sol.order)
    stress = abs(float(faces[FACE_ROWS.index("torque"), 0])) / full.r_inner**2
    before = Profiles.of(sol)
    after = Profiles(stress, before.r, corrected, before.nu_max, before.speed_scale)
    linear = bool(np.max(np.abs(step)) <= LINEAR)
    return Proof(norm, difference(before, after), True, linear)


def _newton_step(problem: SteadyProblem, y: np.ndarray, res: np.ndarray) -> np.ndarray:
    """The Newton correction of the steady residual at ``y`` (fields x cells)."""
    band = problem.jacobian(y, res)
    bw = problem.bw
    rhs = -problem.interleave(res)
    n = rhs.size
    if problem.cfield < 0:
        return problem.deinterleave(solve_banded((bw, bw), band, rhs))
    # the constraint's dense row replaces the last one: the band with a unit last row,
    # plus a rank-one update (Sherman-Morrison)
    for j in range(max(0, n - 1 - bw), n):
        band[bw + n - 1 - j, j] = 0.0
    band[bw, n - 1] = 1.0
    dxdy = problem.transforms.to_x(y)[1]
    row = np.zeros(n)
    nf = problem.shape[0]
    row[nf - 1::nf] = problem.weights * dxdy[problem.cfield] / problem.target
    row[n - 1] -= 1.0
    unit = np.zeros(n)
    unit[n - 1] = 1.0
    z, w = solve_banded((bw, bw), band, np.column_stack([rhs, unit])).T
    return problem.deinterleave(z - w * (row @ z) / (1.0 + row @ w))
