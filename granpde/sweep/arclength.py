r"""Pseudo-arclength continuation: follow a branch of F(x, μ) = 0 around folds.

Natural-parameter continuation (fix μ, solve for x) breaks down at a fold,
where dμ/ds changes sign and the Jacobian F_x is singular. Keller's
pseudo-arclength method takes the arclength s along the branch as the
parameter instead: from a point z = (x, μ) and its unit tangent t it predicts
z + Δs t and corrects with Newton on

.. math:: F(x, \mu) = 0, \qquad t \cdot (z - z_0) - \Delta s = 0,

whose bordered Jacobian stays regular through a simple fold. A fold is where
the μ-component of the tangent changes sign; its position is refined by a
parabola through the three points around the turn.

The problem is given as callables on plain arrays, so the same code follows
a test problem with a known fold and the Couette cell (:mod:`.couette_fold`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Branch:
    """Points (μ, x) of a followed branch and the folds passed on the way."""

    mu: list[float] = field(default_factory=list)
    x: list[np.ndarray] = field(default_factory=list)
    #: arclength of each point from the first
    s: list[float] = field(default_factory=list)
    folds: list[float] = field(default_factory=list)
    #: why the continuation stopped: "target", "fold", "steps", "step too small"
    stop: str = ""


def _newton(f, jac, z, t, z0, ds, tol, max_iter):
    """Corrector: Newton on (F, t.(z - z0) - ds); the corrected z or None."""
    for _ in range(max_iter):
        res = np.append(f(z), t @ (z - z0) - ds)
        if not np.all(np.isfinite(res)):
            return None
        a = np.vstack([jac(z), t])
        try:
            dz = np.linalg.solve(a, -res)
        except np.linalg.LinAlgError:
            return None
        z = z + dz
        if np.max(np.abs(dz)) < tol and np.max(np.abs(res[:-1])) < 1e3 * tol:
            return z
    return None


def follow(
    residual: Callable[[np.ndarray, float], np.ndarray],
    jacobian: Callable[[np.ndarray, float], np.ndarray],
    start: tuple[float, np.ndarray],
    second: tuple[float, np.ndarray],
    *,
    target: float | None = None,
    ds: float = 0.05,
    ds_min: float = 1e-6,
    ds_max: float = 0.5,
    steps: int = 200,
    tol: float = 1e-10,
    max_iter: int = 12,
    stop_at_fold: bool = False,
) -> Branch:
    """Follow the branch through ``start`` and ``second`` (both (μ, x) solutions).

    Args:
        residual: F(x, μ), an array of the size of x.
        jacobian: the matrix [F_x | F_μ] (n by n + 1) at (x, μ).
        start, second: two nearby solutions; the branch is followed from
            ``second`` away from ``start``.
        target: stop once μ passes it (in either direction), with the last
            point beyond it; None: follow for ``steps`` steps.
        ds, ds_min, ds_max: first, smallest and largest step in arclength
            (the Euclidean norm of (x, μ)).
        steps: most continuation steps.
        tol: Newton tolerance on the update of z.
        stop_at_fold: stop at the first fold (``stop = "fold"``).

    Returns:
        A :class:`Branch` from ``second`` on, with the folds passed.
    """
    z_prev = np.append(start[1], start[0])
    z = np.append(second[1], second[0])
    branch = Branch([second[0]], [np.asarray(second[1], dtype=float)], [0.0])

    def f(zz):
        return residual(zz[:-1], zz[-1])

    def jac(zz):
        return jacobian(zz[:-1], zz[-1])

    tangent = (z - z_prev) / np.linalg.norm(z - z_prev)
    for _ in range(steps):
        new = _newton(f, jac, z + ds * tangent, tangent, z, ds, tol, max_iter)
        if new is None:
            ds *= 0.5
            if ds < ds_min:
                branch.stop = "step too small"
                return branch
            continue
        turn = np.sign(new[-1] - z[-1]) != np.sign(tangent[-1])
        length = np.linalg.norm(new - z)
        tangent = (new - z) / length
        z = new
        branch.mu.append(float(z[-1]))
        branch.x.append(z[:-1].copy())
        branch.s.append(branch.s[-1] + float(length))
        if turn and len(branch.mu) >= 3:
            points = [np.append(x, m) for x, m in zip(branch.x[-3:], branch.mu[-3:],
                                                       strict=True)]
            branch.folds.append(_fold(f, jac, points, branch.s[-3:], tol, max_iter))
            if stop_at_fold:
                branch.stop = "fold"
                return branch
        if target is not None and _passed(branch.mu, target):
            branch.stop = "target"
            return branch
        ds = min(2.0 * ds, ds_max)
    branch.stop = "steps"
    return branch


def _passed(mu: list[float], target: float) -> bool:
    return len(mu) >= 2 and (mu[-2] - target) * (mu[-1] - target) <= 0


def _fold(f, jac, points, s, tol, max_iter, rounds: int = 3) -> float:
    """μ at a fold passed between ``points[0]`` and ``points[2]``: the turn is followed
    again ``rounds`` times with steps 8 times shorter, from the last point before it."""
    mu = [p[-1] for p in points]
    for _ in range(rounds):
        z, step = points[0], (s[2] - s[0]) / 8.0
        t = (points[1] - z) / np.linalg.norm(points[1] - z)
        trail, trail_s = [z], [0.0]
        for _ in range(32):
            new = _newton(f, jac, z + step * t, t, z, step, tol, max_iter)
            if new is None:
                return _vertex(s, mu)
            turned = np.sign(new[-1] - z[-1]) != np.sign(t[-1])
            length = np.linalg.norm(new - z)
            t, z = (new - z) / length, new
            trail.append(z)
            trail_s.append(trail_s[-1] + float(length))
            if turned and len(trail) >= 3:
                break
        else:
            return _vertex(s, mu)
        points, s = trail[-3:], trail_s[-3:]
        mu = [p[-1] for p in points]
    return _vertex(s, mu)


def _vertex(s: list[float], mu: list[float]) -> float:
    """Extreme μ of the parabola μ(s) through three points (the middle μ if degenerate)."""
    a, b, c = np.polyfit(s, mu, 2)
    if a == 0.0:
        return mu[1]
    return float(c - b * b / (4.0 * a))


def fd_jacobian(residual: Callable[[np.ndarray, float], np.ndarray], x: np.ndarray, mu: float,
                *, step: float = 1e-7) -> np.ndarray:
    """[F_x | F_μ] by forward differences (a dense reference for small problems)."""
    f0 = residual(x, mu)
    cols = []
    for j in range(x.size + 1):
        z = np.append(x, mu)
        h = step * max(1.0, abs(z[j]))
        z[j] += h
        cols.append((residual(z[:-1], z[-1]) - f0) / h)
    return np.array(cols).T
