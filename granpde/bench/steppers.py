"""Time steppers run to a steady state with py-pde's :class:`~pde.SteadyStateTracker`.

Each run starts from the steady solver's own first guess
(:meth:`CouettePDE.initial_state`) and stops when the scaled rates fall below
``tol``: the tracker gets ``evolution_rate`` = the rates times the cell's time
scale ``W/V``, divided by the field magnitude (V for u, T for T, nu_max for
nu), with ``atol = tol, rtol = 0`` -- the residual that
:func:`~granpde.solvers.steady.solve_steady` tests. The tracker and the
wall-clock cap (:class:`SolverTimeCap`: solver time, counted from the first
tracker call, i.e. after py-pde compiled the stepper) check at geometric
interrupts ``0.1 W/V * 1.25^k`` (so ``ScipySolver`` restarts solve_ivp about 40
times up to 1e3 W/V); the cap is checked only there, so a run may overshoot it
by up to 25 % of the elapsed time, and a SIGALRM backstop (``1.5 cap + 1`` s)
stops steppers that crawl between two checks (the state of the last check is
reported).

Solvers: ``"granpde-implicit"`` (:class:`~granpde.solvers.stiff.NewtonImplicitSolver`),
py-pde's adaptive explicit ``"euler"``, and ``"scipy"`` (solve_ivp BDF) with a
dense finite-difference Jacobian (py-pde's default) or with ``jac_sparsity``
set to the block-tridiagonal pattern.
"""

from __future__ import annotations

import contextlib
import signal
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from ..analysis.couette import CouetteSolution
from ..pdes.couette import CouettePDE
from ..scenes.couette import Couette
from ..solvers import stiff  # noqa: F401  (registers "granpde-implicit" with py-pde)
from ..solvers.steady import SteadyResult

#: the run stops at this multiple of the cell time scale W/V if not steady
T_MAX = 1e4

SOLVERS = ("granpde-implicit", "euler", "scipy-bdf", "scipy-bdf-sparse")


@dataclass
class StepperResult:
    """Where a time stepper got to."""

    solver: str
    steady: bool
    stop_reason: str
    seconds: float  # wall time of pde.solve
    solver_seconds: float  # py-pde profiler: solver part
    compile_seconds: float  # py-pde profiler: compilation part
    t_final: float  # in units of W/V
    steps: int
    residual: float
    solution: CouetteSolution | None = field(default=None, repr=False)

    @property
    def tau_inner(self) -> float:
        return self.solution.shear_stress_inner if self.solution is not None else float("nan")


class HardCap(Exception):
    """Raised by the SIGALRM backstop when a run overruns its cap between two checks."""


#: the backstop alarm fires this long after the cap (plus 1 s)
HARD_CAP_FACTOR = 1.5


def _cap_tracker(cap: float, interrupts):
    from pde.trackers.base import FinishedSimulation, TrackerBase

    class SolverTimeCap(TrackerBase):
        """Stop once ``cap`` seconds have passed since the first tracker call.

        py-pde's MaxRuntimeTracker starts its clock before the stepper is compiled,
        so a cap shorter than the compilation would stop a run before its first step.
        The tracker keeps the last state it saw; on the first call it arms a SIGALRM
        backstop (``HARD_CAP_FACTOR * cap + 1`` s, main thread only) for steppers that
        spend far longer than the cap between two interrupts.
        """

        def __init__(self):
            super().__init__(interrupts=interrupts)
            self.start = None
            self.last = None
            self.t_last = 0.0

        def handle(self, field, t):
            now = time.perf_counter()
            self.last, self.t_last = field.copy(), t
            if self.start is None:
                self.start = now
                _arm(HARD_CAP_FACTOR * cap + 1.0)
            elif now - self.start > cap:
                msg = f"Reached the solver-time cap of {cap:g} s"
                raise FinishedSimulation(msg)

    return SolverTimeCap()


def _alarm(signum, frame):
    raise HardCap


def _arm(seconds: float) -> None:
    if threading.current_thread() is threading.main_thread() and hasattr(signal, "setitimer"):
        signal.setitimer(signal.ITIMER_REAL, seconds)


def _disarm() -> None:
    if threading.current_thread() is threading.main_thread() and hasattr(signal, "setitimer"):
        signal.setitimer(signal.ITIMER_REAL, 0.0)


@contextlib.contextmanager
def backstop():
    """The SIGALRM handler of :func:`_cap_tracker`'s backstop for the block (it raises
    :class:`HardCap`), and the alarm disarmed and the handler restored after it (without
    them a run's armed alarm kills the process after it ends)."""
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGALRM, _alarm) if main else None
    try:
        yield
    finally:
        if main:
            _disarm()
            signal.signal(signal.SIGALRM, previous)


def scaled_rates(pde: CouettePDE):
    """``f(data, t)``: the rates times W/V over the field magnitudes (steady-solver residual)."""
    s = pde.scene
    ts = s.gap / s.speed_scale
    out = np.empty((3, s.cells))

    def rate(data, t=0.0):
        pde.kernel.rates(np.ascontiguousarray(data), out)
        res = out * ts
        res[0] /= s.speed_scale
        res[1] /= np.abs(data[1])
        res[2] /= s.model.nu_max
        return res

    return rate


def _sparsity(cells: int):
    from scipy.sparse import csr_matrix

    band = np.eye(cells) + np.eye(cells, k=1) + np.eye(cells, k=-1)
    return csr_matrix(np.kron(np.ones((3, 3)), band))


def run_to_steady(scene: Couette, solver: str, *, tol: float = 1e-8, cap: float = 60.0,
                  dt: float | None = None) -> StepperResult:
    """Run ``solver`` on ``scene`` from the first guess until steady (``tol``) or ``cap`` [s].

    ``solver`` is one of :data:`SOLVERS`. Exceptions of the stepper (NaN, step
    collapse) end the run; they are reported in ``stop_reason``.
    """
    from pde import SteadyStateTracker
    from pde.trackers.interrupts import GeometricInterrupts

    if solver not in SOLVERS:
        msg = f"unknown solver {solver!r}; known: {', '.join(SOLVERS)}"
        raise ValueError(msg)
    pde = CouettePDE(scene)
    ts = scene.gap / scene.speed_scale
    state = pde.initial_state()
    rate = scaled_rates(pde)
    trackers = [
        SteadyStateTracker(GeometricInterrupts(0.1 * ts, 1.25), atol=tol, rtol=0.0,
                           evolution_rate=rate),
        _cap_tracker(cap, GeometricInterrupts(0.1 * ts, 1.25)),
    ]
    kwargs: dict = {}
    name = solver
    if solver == "euler":
        kwargs = {"adaptive": True}
    elif solver.startswith("scipy"):
        name = "scipy"
        kwargs = {"method": "BDF"}
        if solver == "scipy-bdf-sparse":
            kwargs["jac_sparsity"] = _sparsity(scene.cells)
    start = time.perf_counter()
    final, info, reason, t_final = state, {}, "", float("nan")
    try:
        with backstop():
            final, info = pde.solve(state, t_range=T_MAX * ts, dt=dt or 1e-6 * ts,
                                    solver=name, tracker=trackers, ret_info=True, **kwargs)
        reason = str(info.get("controller", {}).get("stop_reason", ""))
    except HardCap:
        cap_tracker = trackers[1]
        reason = (f"Overran the solver-time cap of {cap:g} s between two checks (stopped by "
                  f"the {HARD_CAP_FACTOR * cap + 1:g} s backstop); state of the last check")
        final, t_final = cap_tracker.last, cap_tracker.t_last
    except Exception as err:  # any stepper failure is a result here
        reason = f"{type(err).__name__}: {err}"
        final = None
    seconds = time.perf_counter() - start
    ctrl = info.get("controller", {}) if info else {"t_final": t_final}
    prof = ctrl.get("profiler", {})
    steps = int(info.get("solver", {}).get("steps", 0)) if info else 0
    sol, residual = None, float("nan")
    if final is not None and np.all(np.isfinite(final.data)):
        residual = float(np.max(np.abs(rate(final.data))))
        sol = CouetteSolution(scene, pde, SteadyResult(final, residual, steps, seconds))
    return StepperResult(
        solver, reason == "Reached stationary state", reason, seconds,
        float(prof.get("solver", np.nan)), float(prof.get("compilation", np.nan)),
        float(ctrl.get("t_final", np.nan)) / ts, steps, residual, sol)
