r"""What "error" means for a planned solve, and its estimate from the solver's own solutions.

**Error.** Two numbers, both bounded by the tolerance a plan is made for:

* the *stress error*, :math:`|\tau_i - \tau_i^*| / |\tau_i^*|`, of the inner-wall shear
  stress (the torque the cell needs);
* the *profile error*, the largest over the fields u, T and nu of
  :math:`\max_i |f(r_i) - f^*(r_i)| / S_f` at the solution's cell centres, each field
  against its scale: :math:`S_u` the speed difference of the walls, :math:`S_T` and
  :math:`S_\nu` the largest T and nu of the comparison solution.

``*`` is the exact solution of the discrete model's continuum limit (the benchmark: a
fine reference), or, in an estimate, the finer solution of a pair.

**Estimates** (:func:`pair_estimate`) come from two solutions of one order p on N/2 and
N cells (the grid sequence the solver runs anyway): the error of the finer one is
:math:`F\,|q_N - q_{N/2}| / (2^p - 1)` for the stress and, field by field and point by
point, for the profiles, with the safety factor F of Roache's grid-convergence index:
:data:`SAFETY_TWO_GRIDS` with two grids, :data:`SAFETY_THREE_GRIDS` when a third grid
shows the observed order within :data:`ORDER_WINDOW` of p, never below the round-off of
the states (:data:`NOISE`, :data:`STALL_NOISE`). The finer profile is
resampled to the coarser grid's centres by local Lagrange interpolation of degree
:data:`RESAMPLE_POINTS` - 1 in the solver's unknowns (u, log T, logit nu/nu_max), far
more accurate than either solution. An estimate says why it is *unreliable* where it
cannot bound the error: a third grid that shows no convergence at the order (an
under-resolved grid), or an estimate so large that the grids are far from their
asymptotic range; a tolerance below ten times its floor cannot be told from round-off
(:func:`granpde.planner.solve.execute` says so).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import pairwise

import numpy as np

#: points of the resampling stencils (degree 7: exact beyond the sixth order's error)
RESAMPLE_POINTS = 8
#: Roache's safety factors of the grid-convergence index: two grids at the formal order ...
SAFETY_TWO_GRIDS = 3.0
#: ... and three grids whose observed order confirms it
SAFETY_THREE_GRIDS = 1.25
#: an observed order within this of the formal one confirms the asymptotic range
ORDER_WINDOW = 1.0
#: differences below this (relative) are round-off of the state (the steady solver's
#: residual tolerance 1e-8 leaves ~1e-10 in the fields): the order they show is noise, and
#: no estimate is reported below it
NOISE = 1e-10
#: the floor of an estimate made with a solve the steady solver accepted at its round-off
#: floor (a region jammed to within round-off of nu_max): it accepts one only where the
#: plain Newton correction is below 1e-9 in the unknowns (log T, logit nu), which leaves
#: up to ~1e-9 in the fields and, through a viscosity diverging like (nu_max - nu)^-beta,
#: a few 1e-9 in the stress
STALL_NOISE = 1e-8
#: an estimate above this is far outside any asymptotic range: the grids under-resolve the
#: solution and the estimate is an order of magnitude, not a bound
UNRESOLVED = 0.05
#: tolerances a plan accepts: below 1e-8 the steady states' own error (~1e-10 at the
#: solver's residual tolerance) and the estimates' floors (NOISE, STALL_NOISE) leave no
#: room; above UNRESOLVED the grids that meet it are too coarse for an estimate to be in its
#: asymptotic range
RTOL_RANGE = (1e-8, UNRESOLVED)
FIELDS = ("u_theta", "temperature", "nu")


@dataclass(frozen=True)
class Error:
    """The stress error and the profile error (see the module docstring), and the field
    whose profile error is the largest."""

    stress: float
    profiles: float
    worst_field: str = ""

    @property
    def value(self) -> float:
        """The larger of the two: what a tolerance bounds."""
        return max(self.stress, self.profiles)

    def __add__(self, other: Error) -> Error:
        worst = self.worst_field if self.profiles >= other.profiles else other.worst_field
        return Error(self.stress + other.stress, self.profiles + other.profiles, worst)

    def as_dict(self) -> dict:
        return {"stress": self.stress, "profiles": self.profiles,
                "worst_field": self.worst_field}


ZERO = Error(0.0, 0.0)


@dataclass(frozen=True)
class Estimate:
    """An error estimate of one solution: its :class:`Error`, how it was made and whether
    it can be trusted to bound the error (``reliable``, else ``why``)."""

    error: Error
    method: str
    reliable: bool = True
    why: str = ""
    observed_order: float = float("nan")
    grids: tuple[int, ...] = field(default_factory=tuple)
    #: the smallest error it can tell (NOISE, or STALL_NOISE with a stalled solve)
    floor: float = NOISE

    def as_dict(self) -> dict:
        order = self.observed_order
        return {**self.error.as_dict(), "method": self.method, "reliable": self.reliable,
                "why": self.why, "observed_order": None if math.isnan(order) else order,
                "grids": list(self.grids)}


# -- profiles ----------------------------------------------------------------------------
def unknowns(data: np.ndarray, nu_max: float) -> np.ndarray:
    """u, log T and logit(nu/nu_max) of field data (rows u, T, nu; T may be absent)."""
    out = np.array(data, dtype=float)
    if out.shape[0] == 3:
        out[1] = np.log(out[1])
    nu = np.clip(out[-1], _TINY * nu_max, nu_max * (1.0 - _TINY))  # mu(I): nu_max when static
    out[-1] = np.log(nu / (nu_max - nu))
    return out


_TINY = 1e-15


def fields(y: np.ndarray, nu_max: float) -> np.ndarray:
    """The inverse of :func:`unknowns`."""
    out = np.array(y, dtype=float)
    if out.shape[0] == 3:
        out[1] = np.exp(out[1])
    out[-1] = nu_max / (1.0 + np.exp(-out[-1]))
    return out


def resample(r: np.ndarray, values: np.ndarray, at: np.ndarray,
             points: int = RESAMPLE_POINTS) -> np.ndarray:
    """Rows of ``values`` given at the increasing radii ``r``, at the radii ``at`` (inside
    ``[r[0], r[-1]]`` or within half a spacing of it), by Lagrange interpolation through
    the ``points`` nearest radii (shifted inwards at the ends)."""
    idx, weights = _stencil(np.asarray(r, dtype=float), np.asarray(at, dtype=float), points)
    return np.einsum("pm,fpm->fp", weights, np.atleast_2d(values)[:, idx])


def _stencil(r: np.ndarray, at: np.ndarray, points: int):
    """Indices (len(at), m) and Lagrange weights of :func:`resample`; cell centres of one
    gap on two grids (the estimates' case) reuse the weights of the grid pair."""
    key = (r.size, at.size, points)
    uniform = r.size > 1 and at.size > 1 and _centres(r) and _centres(at) and abs(
        (r[0] - 0.5 * (r[1] - r[0])) - (at[0] - 0.5 * (at[1] - at[0]))) <= 1e-9 * abs(r[-1])
    if uniform and key in _STENCILS:
        return _STENCILS[key]
    m = min(points, r.size)
    start = np.clip(np.searchsorted(r, at) - m // 2, 0, r.size - m)
    idx = start[:, None] + np.arange(m)[None, :]  # (len(at), m)
    h = r[1] - r[0] if r.size > 1 else 1.0
    nodes = (r[idx] - r[0]) / h  # in spacings: the weights depend on the pattern only
    x = (at - r[0])[:, None] / h
    weights = np.ones_like(nodes)
    for j in range(m):  # Lagrange basis: prod_{k != j} (x - x_k) / (x_j - x_k)
        for k in range(m):
            if k != j:
                weights[:, j] *= (x[:, 0] - nodes[:, k]) / (nodes[:, j] - nodes[:, k])
    if uniform and len(_STENCILS) < 64:
        _STENCILS[key] = (idx, weights)
    return idx, weights


def _centres(r: np.ndarray) -> bool:
    """Equally spaced points (to round-off)."""
    d = np.diff(r)
    return bool(np.all(np.abs(d - d[0]) <= 1e-9 * abs(d[0])))


_STENCILS: dict[tuple, tuple] = {}


@dataclass(frozen=True)
class Profiles:
    """A solution's inner-wall stress and cell-centre fields (rows u, T, nu; T absent for
    mu(I)), with what the profile error scales by."""

    stress: float
    r: np.ndarray
    data: np.ndarray
    nu_max: float
    speed_scale: float

    @classmethod
    def of(cls, sol) -> Profiles:
        rows = [sol.u_theta, sol.nu] if sol.temperature is None else [
            sol.u_theta, sol.temperature, sol.nu]
        return cls(float(sol.shear_stress_inner), np.asarray(sol.r, dtype=float),
                   np.array(rows, dtype=float), sol.scene.model.nu_max, sol.scene.speed_scale)

    @property
    def names(self) -> tuple[str, ...]:
        return FIELDS if self.data.shape[0] == 3 else (FIELDS[0], FIELDS[2])

    def at(self, r: np.ndarray) -> np.ndarray:
        """The fields at the radii ``r`` (resampled in the solver's unknowns)."""
        if r.size == self.r.size and np.allclose(r, self.r, rtol=0.0,
                                                 atol=1e-12 * abs(self.r[-1])):
            return self.data
        y = unknowns(self.data, self.nu_max)
        return fields(resample(self.r, y, r), self.nu_max)

    def scales(self) -> np.ndarray:
        """S_u, S_T, S_nu (see the module docstring)."""
        return np.array([self.speed_scale, *np.max(np.abs(self.data[1:]), axis=1)])


def difference(sol: Profiles, ref: Profiles) -> Error:
    """The :class:`Error` of ``sol`` against ``ref`` (at ``sol``'s cell centres)."""
    stress = abs(sol.stress - ref.stress) / abs(ref.stress)
    return _profile_error(sol.data - ref.at(sol.r), ref.scales(), ref.names, stress)


def _profile_error(delta: np.ndarray, scales: np.ndarray, names, stress: float) -> Error:
    per_field = np.max(np.abs(delta), axis=1) / scales
    worst = int(np.argmax(per_field))
    return Error(float(stress), float(per_field[worst]), names[worst])


# -- estimates ---------------------------------------------------------------------------
def pair_estimate(grids: list[Profiles], order: int, *, stalled: bool = False) -> Estimate:
    """The error estimate of the last (finest) of two or three solutions of ``order`` on
    grids doubling in cells (see the module docstring); ``stalled``: one of them was
    accepted at the steady solver's round-off floor (the estimate's floor is then
    :data:`STALL_NOISE`)."""
    if len(grids) not in (2, 3):
        msg = f"an estimate needs two or three grids, got {len(grids)}"
        raise ValueError(msg)
    cells = tuple(g.r.size for g in grids)
    if any(b != 2 * a for a, b in pairwise(cells)):
        msg = f"the grids of an estimate must double in cells, got {cells}"
        raise ValueError(msg)
    diffs = [difference(coarse, fine) for coarse, fine in pairwise(grids)]
    last = diffs[-1]
    factor, observed, safety, reliable = richardson(diffs, order)
    why = "" if reliable else (f"the grids {cells[0]}, {cells[1]}, {cells[2]} converge at "
                               f"order {observed:.2g}, not {order}: not yet in the "
                               "asymptotic range")
    floor = STALL_NOISE if stalled else NOISE
    error = Error(max(factor * last.stress, floor), max(factor * last.profiles, floor),
                  last.worst_field)
    if reliable and error.value > UNRESOLVED:
        reliable = False
        why = (f"estimated error {error.value:.2g} on {cells[-1]} cells: the grids "
               "under-resolve the solution")
    method = (f"order {order} on {', '.join(map(str, cells))} cells, factor {safety:g}"
              + (f", a stalled solve: floor {floor:g}" if stalled else ""))
    return Estimate(error, method, reliable, why, observed, cells, floor)


def richardson(diffs: list[Error], order: int) -> tuple[float, float, float, bool]:
    """What the last of the differences between successive grids (one or two) is
    multiplied by to estimate the finest grid's error: ``(factor, observed order,
    safety, reliable)``. Two differences that show the order (within
    :data:`ORDER_WINDOW`) take :data:`SAFETY_THREE_GRIDS`; slower than the order, the
    estimate is made at the observed rate and is not reliable; NaN (round-off on both) or
    faster, and one difference alone, take :data:`SAFETY_TWO_GRIDS`."""
    observed, reliable = float("nan"), True
    safety, rate = SAFETY_TWO_GRIDS, float(order)
    if len(diffs) == 2:
        observed = _observed_order(diffs[0], diffs[-1])
        if abs(observed - order) <= ORDER_WINDOW:
            safety = SAFETY_THREE_GRIDS
        elif observed < order:
            reliable, rate = False, max(observed, 0.5)
    return safety / (2.0**rate - 1.0), observed, safety, reliable


def _observed_order(coarse: Error, fine: Error) -> float:
    """log2 of the ratio of successive differences (of whichever of stress and profiles is
    the larger on the finer pair); NaN where the differences are round-off."""
    if fine.value <= NOISE:
        return float("nan")
    a, b = (coarse.stress, fine.stress) if fine.stress >= fine.profiles else (
        coarse.profiles, fine.profiles)
    return math.log2(max(a, NOISE) / b) if b > 0 else float("nan")
