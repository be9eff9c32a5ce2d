"""Every Couette result checked against what it was solved for, before it is reported.

:func:`verify_couette` holds a steady solution (a
:class:`~granpde.analysis.couette.CouetteSolution` or
:class:`~granpde.analysis.couette.MuICouetteSolution`, read through their public
attributes only) against its own scene and the tolerance it was solved to:

* ``finite``: every field and face flux is a finite number;
* ``fraction``: 0 < nu < nu_max (nonlocal fluidity: the model's uniform packing;
  mu(I): nu = nu_max only in static cells, where the
  shear rate is zero: the dilatancy law at I = 0), temperature > 0;
* ``fill`` or ``pressure``: the constraint it was solved for, the mean solids fraction
  (within ``max(FILL_TOL, tol)``) or the outer-wall pressure (within ``PRESSURE_RTOL``
  plus the pressure change across the last cell, the resolution of the wall value);
* ``torque``: the torque r^2 tau of the steady momentum balance is the same through
  every face, within ``max(TORQUE_FLOOR, TORQUE_PER_TOL * tol)`` of its mean
  (mu(I): the inertial number of the shear rate and pressure equals that of the
  dilatancy law);
* ``residual``: at most ``tol`` (or, for a state the solver accepted at its round-off
  floor, at most that floor), and never above the loosest tolerance a file may ask,
  ``MAX_TOL``.

A result that fails any check is not an answer: the CLI reports it as a solver
failure (exit 3) with :meth:`Verification.summary`.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass

import numpy as np

from .._checks import MAX_TOL
from ..solvers.steady import TOL, solve_steady

#: mean-fill tolerance: the bordered solve holds the fill to round-off (1e-15 measured on
#: the hard-case catalogue; 1e-7 at tol 1e-3)
FILL_TOL = 1e-9
#: outer-wall pressure tolerance, relative, on top of the last cell's pressure change
PRESSURE_RTOL = 1e-8
#: torque spread (max |r^2 tau - mean| / |mean| over the faces) allowed at any tolerance,
#: and per unit of tol: measured on the hard-case catalogue up to 3e-7 at tol 1e-8 and
#: 1e-3 at tol 1e-5 (Johnson-Jackson walls of specularity 1e-3), 48 % at tol 1e-3
TORQUE_FLOOR, TORQUE_PER_TOL = 1e-6, 100.0
#: a residual the steady solver accepts at its round-off floor stays below this
STALL_LIMIT = inspect.signature(solve_steady).parameters["floor_tol"].default
#: mu(I): agreement of the inertial number of the shear rate with the dilatancy law
INERTIAL_RTOL = 1e-8


@dataclass(frozen=True)
class Check:
    """One check: ``value`` against ``limit`` (a failure when ``passed`` is False)."""

    name: str
    passed: bool
    value: float
    limit: float
    detail: str = ""

    def __str__(self) -> str:
        state = "ok" if self.passed else "FAILED"
        return f"{self.name} {state}: {self.detail or f'{self.value:.3g} (limit {self.limit:.3g})'}"


@dataclass(frozen=True)
class Verification:
    """The checks of one solution."""

    checks: tuple[Check, ...]

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def failures(self) -> tuple[Check, ...]:
        return tuple(c for c in self.checks if not c.passed)

    def summary(self) -> str:
        """One line: the failed checks (or that all passed)."""
        if self.passed:
            return "all checks passed: " + ", ".join(c.name for c in self.checks)
        return "the result fails its checks: " + "; ".join(str(c) for c in self.failures)


def _check(name: str, value: float, limit: float, detail: str = "") -> Check:
    value = float(value)
    return Check(name, bool(np.isfinite(value) and value <= limit), value, float(limit), detail)


def verify_couette(sol, *, tol: float = TOL) -> Verification:
    """Check a steady Couette solution against its scene and ``tol`` (the tolerance it was
    solved to)."""
    arrays = {"u_theta": sol.u_theta, "nu": sol.nu, "pressure": sol.pressure}
    faces = getattr(sol, "faces", None)
    if sol.temperature is not None:
        arrays["temperature"] = sol.temperature
    if faces is not None:
        arrays.update({f"face {k}": v for k, v in faces.items()})
    bad = [k for k, v in arrays.items() if not np.all(np.isfinite(v))]
    checks = [Check("finite", not bad, float(len(bad)), 0.0,
                    f"not finite: {', '.join(bad)}" if bad else "every field finite")]
    if bad:
        return Verification(tuple(checks))
    checks.append(_fraction(sol))
    checks.append(_confinement(sol, tol))
    if faces is not None:
        torque = faces["torque"]
        mean = float(np.mean(torque))
        spread = float(np.max(np.abs(torque - mean)) / abs(mean)) if mean else np.inf
        checks.append(_check("torque", spread, max(TORQUE_FLOOR, TORQUE_PER_TOL * tol),
                             f"r^2 tau varies by {spread:.3g} of its mean across the gap "
                             f"(limit {max(TORQUE_FLOOR, TORQUE_PER_TOL * tol):.3g})"))
        result = sol.result
        limit = min(STALL_LIMIT if result.stalled else tol, MAX_TOL)
        checks.append(_check("residual", result.residual, limit,
                             f"residual {result.residual:.3g} against {limit:.3g}"
                             + (" (accepted at its round-off floor)" if result.stalled else "")))
    else:
        checks.append(_dilatancy(sol))
    return Verification(tuple(checks))


def _fraction(sol) -> Check:
    nu, nu_max = sol.nu, sol.scene.model.nu_max
    if sol.scene.model.family == "nonlocal":  # its packing is uniform, the model's own
        ok = nu == nu_max
        return Check("fraction", bool(ok.all()), float(np.sum(~ok)), 0.0,
                     f"uniform packing {nu_max:g}" if ok.all() else "packing not uniform")
    static = sol.temperature is None and np.asarray(sol.shear_rate) == 0.0
    ok = (nu > 0) & ((nu < nu_max) | (static & (nu == nu_max)))
    hot = sol.temperature is None or bool(np.all(sol.temperature > 0))
    worst = int(np.argmin(ok)) if not ok.all() else -1
    detail = (f"nu in [{nu.min():.6g}, {nu.max():.17g}] within (0, nu_max = {nu_max:g})"
              + ("" if hot else "; temperature not > 0")
              + (f"; first bad cell {worst}" if worst >= 0 else ""))
    return Check("fraction", bool(ok.all()) and hot, float(np.sum(~ok)), 0.0, detail)


def _confinement(sol, tol: float) -> Check:
    scene = sol.scene
    if scene.fill is not None:
        error = abs(sol.inventory() - scene.fill)
        limit = max(FILL_TOL, tol)
        return _check("fill", error, limit, f"mean fill {sol.inventory():.12g} against "
                      f"{scene.fill:.12g} asked (limit {limit:.3g})")
    p = np.asarray(sol.pressure, dtype=float)
    step = abs(p[-1] - p[-2]) if p.size > 1 else 0.0
    limit = PRESSURE_RTOL * scene.pressure + step
    return _check("pressure", abs(p[-1] - scene.pressure), limit,
                  f"outer-cell pressure {p[-1]:.12g} Pa against {scene.pressure:.12g} Pa "
                  f"asked (limit {limit:.3g} Pa)")


def _dilatancy(sol) -> Check:
    """mu(I): I from the shear rate and pressure against I of the dilatancy law."""
    s, m = sol.scene, sol.scene.model
    p = np.asarray(sol.pressure, dtype=float)
    from_rate = np.abs(sol.shear_rate) * s.diameter / np.sqrt(p / s.density)
    from_nu = (m.nu_max - sol.nu) / m.dilatancy
    error = float(np.max(np.abs(from_rate - from_nu)) / max(float(np.max(from_nu)), 1e-300))
    return _check("dilatancy", error, INERTIAL_RTOL,
                  f"inertial numbers of the shear rate and of the dilatancy law differ by "
                  f"{error:.3g} (limit {INERTIAL_RTOL:g})")
