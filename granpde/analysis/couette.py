"""Steady Couette solutions: profiles and derived quantities (SI units)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .. import core
from .._checks import MIN_TOL
from .._output import save_figure
from ..pdes.couette import CouettePDE
from ..pdes.couette_high_order import fill_weights
from ..pdes.couette_kernel import FACE_ROWS
from ..scenes.couette import Couette
from ..solvers.continuation import NEWTON_DTAU, WARM_DTAU, combined, homotopy, interpolate, refine
from ..solvers.mu_i_couette import MuIProfile, solve_mu_i_couette
from ..solvers.steady import ORDERS, TOL, SteadyResult, SteadyStateError, solve_steady
from ..solvers.transforms import Transforms
from .rescue import classified, rescue
from .richardson import richardson

#: coarsest grid of the grid sequencing of cold solves
COARSEST = 32
#: scalar results that :meth:`CouetteSolution.extrapolated` extrapolates
EXTRAPOLATED = ("shear_stress_inner", "torque_per_height")
#: a high-order solve converges its residual this factor below ``tol`` (at ``tol`` the
#: state's own error, ~1e-10 at 1e-8, would swamp the discretisation's) ...
HIGH_ORDER_TOL = 1e-2
#: ... but not below this times cells^2, a few times the residual's round-off floor
ROUND_OFF = 2e-14
#: a solution whose torque is less constant than its residual promises is polished by
#: Newton steps to a residual this factor smaller
POLISH = 1e-3
#: first pseudo time step of a warm start with friction: its near-yield zone makes the first
#: Newton steps overshoot (9 Jacobians at 10 time scales, 15 at 1e3 on the bench's cell)
FRICTION_WARM_DTAU = 10.0


@dataclass(frozen=True)
class CouetteSolution:
    """A steady state of a :class:`~granpde.scenes.couette.Couette` scene."""

    scene: Couette
    pde: CouettePDE
    result: SteadyResult
    #: order of the discretisation solved: 2 (the PDE's finite volumes), 4 or 6
    order: int = 2

    @property
    def state(self):
        return self.result.state

    @property
    def r(self) -> np.ndarray:
        return self.pde.r

    @property
    def u_theta(self) -> np.ndarray:
        return self.result.data[0]

    @property
    def temperature(self) -> np.ndarray:
        return self.result.data[1]

    @property
    def nu(self) -> np.ndarray:
        return self.result.data[2]

    @cached_property
    def _fluxes(self):
        faces = np.empty((len(FACE_ROWS), self.scene.cells + 1))
        walls = np.empty(8)
        pressure = self.pde.fluxes(np.ascontiguousarray(self.result.kernel_data), faces, walls,
                                   self.order)
        return dict(zip(FACE_ROWS, faces, strict=True)), walls, pressure

    @property
    def faces(self) -> dict[str, np.ndarray]:
        """Face fluxes (torque r^2 tau, heating, heat flux, solids flux, shear rate, ...)."""
        return self._fluxes[0]

    @property
    def pressure(self) -> np.ndarray:
        return self._fluxes[2]

    @property
    def slip_speed(self) -> tuple[float, float]:
        """Slip speeds at the inner and outer wall [m/s]."""
        walls = self._fluxes[1]
        return float(walls[0]), float(walls[4])

    @property
    def shear_stress_inner(self) -> float:
        """|tau_r_theta| at the inner wall [Pa]."""
        return abs(float(self.faces["torque"][0])) / self.scene.r_inner**2

    @property
    def torque_per_height(self) -> float:
        """Torque on the inner cylinder per unit height, 2 pi R_i^2 |tau_i| [N]."""
        return 2.0 * math.pi * abs(float(self.faces["torque"][0]))

    def coarser(self) -> list[CouetteSolution]:
        """The solutions on the coarser grids of the grid sequence, coarsest first
        (empty for a warm start or without sequencing); of a high-order solution,
        the solutions of its order there (each solved now from the sequence's own)."""
        out = []
        for level in self.result.levels:
            scene = self.scene.with_(cells=level.unknowns.shape[1])
            if self.order > 2:
                level = solve_steady(level.problem.pde, unknowns=level.unknowns,
                                     order=self.order, dtau=NEWTON_DTAU,
                                     tol=high_order_tol(TOL, scene.cells))
            out.append(CouetteSolution(scene, level.problem.pde, level, self.order))
        return out

    def extrapolated(self, quantity: str = "shear_stress_inner") -> dict:
        """Richardson extrapolation of a scalar property (default the inner-wall shear
        stress) from this grid and up to two coarser grids of the grid sequence, at
        the solution's order
        (:func:`~granpde.analysis.richardson.richardson`: value, observed order,
        uncertainty)."""
        if quantity not in EXTRAPOLATED:
            msg = f"quantity must be one of {', '.join(EXTRAPOLATED)}, got {quantity!r}"
            raise ValueError(msg)
        grids = [*self.coarser()[-2:], self]
        if len(grids) < 2:
            msg = ("extrapolation needs the coarser grids of a grid sequence: solve cold "
                   "with cells = 2**k * coarsest")
            raise ValueError(msg)
        values = [getattr(sol, quantity) for sol in grids]
        return richardson(values, [sol.scene.cells for sol in grids], formal=self.order)

    @property
    def shear_rate(self) -> np.ndarray:
        """r d(u/r)/dr at cell centres (mean of the two faces) [1/s]."""
        g = self.faces["shear_rate"]
        return 0.5 * (g[1:] + g[:-1])

    @property
    def inertial_number(self) -> np.ndarray:
        """I = |shear rate| d / sqrt(p / rho_s) at cell centres."""
        s = self.scene
        return core.inertial_number(self.shear_rate, s.diameter, s.density, self.pressure)

    @property
    def distance(self) -> np.ndarray:
        """Distance from the inner wall in grain diameters."""
        return (self.r - self.scene.r_inner) / self.scene.diameter

    def inventory(self) -> float:
        """Mean solids fraction of the cell (the quadrature of the solution's order)."""
        if self.order > 2:
            return float(fill_weights(self.scene, self.order) @ self.nu)
        w = self.r * self.pde.h
        return float(w @ self.nu / w.sum())

    def to_dict(self) -> dict:
        return {
            "r": self.r,
            "u_theta": self.u_theta,
            "temperature": self.temperature,
            "nu": self.nu,
            "pressure": self.pressure,
            "shear_rate": self.shear_rate,
            "inertial_number": self.inertial_number,
            "shear_stress_inner": self.shear_stress_inner,
            "torque_per_height": self.torque_per_height,
            "slip_speed_inner": self.slip_speed[0],
            "slip_speed_outer": self.slip_speed[1],
            "mean_fill": self.inventory(),
            "residual": self.result.residual,
            "stalled": self.result.stalled,
            "iterations": self.result.iterations,
            "seconds": self.result.seconds,
            "order": self.order,
            "scene": self.scene.describe(),
        }

    def plot(self, path=None):
        return plot_solution(self, path)


@dataclass(frozen=True)
class MuICouetteSolution:
    """The exact mu(I) Couette state, with the interface of :class:`CouetteSolution`.

    There is no granular temperature in mu(I): ``temperature`` is None.
    """

    scene: Couette
    profile: MuIProfile

    r = property(lambda self: self.profile.r)
    u_theta = property(lambda self: self.profile.u_theta)
    nu = property(lambda self: self.profile.nu)
    shear_rate = property(lambda self: self.profile.shear_rate)
    temperature = None

    @property
    def pressure(self) -> np.ndarray:
        return np.full_like(self.profile.r, self.profile.pressure)

    @property
    def shear_stress_inner(self) -> float:
        return self.profile.stress_ratio_inner * self.profile.pressure

    @property
    def torque_per_height(self) -> float:
        return 2.0 * math.pi * self.scene.r_inner**2 * self.shear_stress_inner

    @property
    def distance(self) -> np.ndarray:
        return (self.r - self.scene.r_inner) / self.scene.diameter

    def inventory(self) -> float:
        return float(self.r @ self.nu / self.r.sum())

    def plot(self, path=None):
        return plot_solution(self, path)

    def to_dict(self) -> dict:
        return {
            "r": self.r, "u_theta": self.u_theta, "temperature": None, "nu": self.nu,
            "pressure": self.pressure, "shear_rate": self.shear_rate,
            "inertial_number": self.profile.inertial_number,
            "shear_stress_inner": self.shear_stress_inner,
            "torque_per_height": self.torque_per_height, "mean_fill": self.inventory(),
            "residual": 0.0, "iterations": 0, "seconds": self.profile.seconds,
            "scene": self.scene.describe(),
        }


#: a pressure profile within this relative spread of its mean is uniform to round-off
#: (fill confinement without the centrifugal term): :func:`plot_solution` then draws p/p̄ - 1
UNIFORM_PRESSURE = 1e-9


def plot_solution(sol, path=None):
    """Profiles of u/V, sqrt(T)/V (log), nu and p against distance from the inner wall in d.

    A pressure uniform to round-off (relative spread below :data:`UNIFORM_PRESSURE`) is
    drawn as p/p̄ - 1, with p̄ and "uniform to round-off" in the panel's title, so round-off
    is not mistaken for a profile. The figure goes through ``_save_figure`` when ``path`` is given.
    """
    import matplotlib.pyplot as plt

    v = sol.scene.speed_scale
    panels = [(sol.u_theta / v, r"$u_\theta/V$", "linear", "velocity")]
    if sol.temperature is not None:
        panels.append((np.sqrt(sol.temperature) / v, r"$\sqrt{T}/V$", "log", "fluctuations"))
    panels.append((sol.nu, r"$\nu$", "linear", "solids fraction"))
    p = np.asarray(sol.pressure, dtype=float)
    mean = float(np.mean(p))
    if mean > 0 and np.max(np.abs(p / mean - 1.0)) < UNIFORM_PRESSURE:
        panels.append((p / mean - 1.0, r"$p/\bar p - 1$ (round-off)", "linear",
                       f"pressure uniform to round-off:\n$\\bar p$ = {mean:.4g} Pa"))
    else:
        panels.append((p, r"$p$ [Pa]", "linear", "pressure"))
    fig, axes = plt.subplots(1, len(panels), figsize=(3.4 * len(panels), 3.7),
                             constrained_layout=True)
    for ax, (y, label, scale, title) in zip(axes, panels, strict=True):
        ax.plot(sol.distance, y)
        ax.set_xlabel("distance from inner wall [d]")
        ax.set_ylabel(label)
        ax.set_title(title, fontsize=9)
        ax.set_yscale(scale)
        if scale == "linear":
            ax.ticklabel_format(axis="y", useOffset=False)
    fig.suptitle(f"Couette cell, {sol.scene.model.family}, V = {v:g} m/s")
    if path is not None:
        _save_figure(fig, path)
    return fig


def _save_figure(fig, path) -> None:
    """Write a figure of this module (the one place it writes files), atomically."""
    save_figure(fig, path, dpi=120)


#: families whose Couette cell takes no order but 2, and why
ORDER_2_ONLY = {"mu_i": "an exact solution (no discretisation order)",
                "nonlocal": "a second-order discretisation only"}


def solve_couette(scene: Couette, initial=None, *, coarsest: int | None = COARSEST,
                  order: int = 2, **solver_options):
    """Steady state of a Couette scene; ``initial`` may be a previous solution (warm start,
    rescaled to this scene's wall speed) or a state.

    A cold start on a fine grid goes through coarser grids first (grid
    sequencing, :func:`~granpde.solvers.continuation.refine`, down to
    ``coarsest`` cells; ``None``: solve on the scene's grid only). A model with
    regularised friction is reached by continuation in its regularisation
    ``shear_rate_reg``, from the mean shear rate of the cell down to the
    model's value (the sharp Coulomb transition is too steep for Newton from
    a poor guess), on the coarsest grid. The mu(I) cell has an exact solution
    (:mod:`granpde.solvers.mu_i_couette`).

    When that fails, the attempts of :mod:`granpde.analysis.rescue` follow (local pseudo
    time steps, the dense-limit band first guess); when they fail too, the
    :class:`~granpde.solvers.steady.SteadyStateError` raised says why
    (:attr:`~granpde.solvers.steady.SteadyStateError.reason`, evidence from
    :mod:`granpde.analysis.diagnosis`).

    ``order`` 4 or 6 solves the discretisation of that order
    (:mod:`granpde.pdes.couette_high_order`) by Newton from the second-order
    solution of the grid sequence one level coarser (or of the scene's grid);
    kinetic models without friction only (:data:`ORDER_2_ONLY` refuses it plainly).
    """
    if order != 2 and scene.model.family in ORDER_2_ONLY:
        msg = (f"order={order!r}: the {scene.model.family} cell has "
               f"{ORDER_2_ONLY[scene.model.family]}; leave order at 2")
        raise ValueError(msg)
    if scene.model.family == "mu_i":
        return MuICouetteSolution(scene, solve_mu_i_couette(scene))
    if scene.model.family == "nonlocal":
        from .nonlocal_couette import solve_nonlocal_couette

        return solve_nonlocal_couette(scene, initial, coarsest=coarsest, **solver_options)
    if order not in ORDERS:
        msg = f"order must be one of {ORDERS}, got {order!r}"
        raise ValueError(msg)
    if order > 2:
        return _high_order(scene, order, initial, coarsest, solver_options)
    pde = CouettePDE(scene)

    def make(cells):
        return pde if cells == scene.cells else CouettePDE(scene.with_(cells=cells))

    if initial is not None:
        start = _rescaled(initial, scene)
        try:
            if scene.model.has_friction:
                return CouetteSolution(scene, pde, _friction_warm(
                    make, scene.cells, start, _radii(initial, scene), coarsest,
                    solver_options))
            return CouetteSolution(scene, pde, solve_steady(
                pde, start, **{"dtau": WARM_DTAU, **solver_options}))
        except SteadyStateError as err:
            raise classified(scene, [err]) from None

    def cold(cells, **options):
        return _cold(scene.with_(cells=cells) if cells != scene.cells else scene,
                     options or solver_options, pde if cells == scene.cells else None)

    try:
        result = _first_path(scene, pde, coarsest, solver_options)
    except SteadyStateError as err:
        result = rescue(scene, err, cold, lambda s, o: _first_path(s, None, coarsest, o),
                        coarsest, solver_options)
    return _polished(CouetteSolution(scene, pde, result), solver_options)


def torque_spread(sol: CouetteSolution) -> float:
    """max |r^2 tau - mean| / |mean| over the faces (0 in an exact steady state)."""
    torque = sol.faces["torque"]
    mean = float(np.mean(torque))
    return float(np.max(np.abs(torque - mean)) / abs(mean)) if mean else math.inf


def _polished(sol: CouetteSolution, options: dict) -> CouetteSolution:
    """``sol``, or, where its torque is less constant than the residual it was solved to
    promises (:data:`~granpde.analysis.verify.TORQUE_PER_TOL`), the solution of Newton
    steps from it to a residual :data:`POLISH` times smaller (never below
    :data:`~granpde._checks.MIN_TOL`)."""
    from .verify import TORQUE_FLOOR, TORQUE_PER_TOL

    tol = options.get("tol", TOL)
    if sol.result.stalled or torque_spread(sol) <= max(TORQUE_FLOOR, TORQUE_PER_TOL * tol):
        return sol
    try:
        res = solve_steady(sol.pde, unknowns=sol.result.unknowns, improve=False, **{
            **options, "dtau": NEWTON_DTAU, "tol": max(POLISH * tol, MIN_TOL)})
    except SteadyStateError:
        return sol
    polished = combined([sol.result, res])
    polished.levels = sol.result.levels
    return CouetteSolution(sol.scene, sol.pde, polished, sol.order)


def _cold(scene: Couette, options: dict, pde: CouettePDE | None = None) -> SteadyResult:
    """A cold solve on the scene's own grid (``pde``: its PDE, if built)."""
    if scene.model.has_friction:
        return _friction_homotopy(scene, **options)
    return solve_steady(pde or CouettePDE(scene), **options)


def _first_path(scene: Couette, pde: CouettePDE | None, coarsest: int | None,
                options: dict) -> SteadyResult:
    """The first path of :func:`solve_couette`: grid sequencing from ``coarsest`` cells (or
    the scene's grid only) of cold solves."""
    pde = pde or CouettePDE(scene)

    def make(cells):
        return pde if cells == scene.cells else CouettePDE(scene.with_(cells=cells))

    def cold(cells):
        return _cold(scene.with_(cells=cells) if cells != scene.cells else scene, options,
                     pde if cells == scene.cells else None)

    if coarsest is None:
        return cold(scene.cells)
    return refine(make, scene.cells, coarsest=coarsest, first=cold, **options)


def high_order_tol(tol: float, cells: int) -> float:
    """The residual threshold of a high-order solve asked for ``tol`` on ``cells`` cells."""
    return min(tol, max(HIGH_ORDER_TOL * tol, ROUND_OFF * cells**2))


def _high_order(scene: Couette, order: int, initial, coarsest, options) -> CouetteSolution:
    if scene.model.has_friction:
        msg = (f"order={order} is not available for models with frictional stress (the "
               "regularised Coulomb term is too steep for the high-order residual's "
               "finite-difference Jacobian); use order=2")
        raise ValueError(msg)
    pde = CouettePDE(scene)
    warm = {"dtau": WARM_DTAU, **options,
            "tol": high_order_tol(options.get("tol", TOL), scene.cells)}
    if initial is not None:
        try:
            return CouetteSolution(scene, pde, solve_steady(pde, _rescaled(initial, scene),
                                                            order=order, **warm), order)
        except SteadyStateError as err:
            raise classified(scene, [err]) from None
    half = scene.cells // 2
    stages = []
    if coarsest is not None and scene.cells % 2 == 0 and half >= coarsest:
        base = solve_couette(scene.with_(cells=half), coarsest=coarsest, **options).result
        coarse = base.problem.pde.grid.axes_coords[0]
        guess = interpolate(base.unknowns, coarse, pde.grid.axes_coords[0])
        try:  # Newton steps from the start: the guess is second-order accurate
            stages = [base, solve_steady(pde, unknowns=guess, order=order,
                                         **{**warm, "dtau": NEWTON_DTAU})]
        except SteadyStateError:
            stages = []
    if not stages:  # the scene's own grid at second order first, then pseudo time steps
        base = solve_couette(scene, coarsest=coarsest, **options).result
        try:
            stages = [base, solve_steady(pde, unknowns=base.unknowns, order=order, **warm)]
        except SteadyStateError as err:
            raise classified(scene, [err]) from None
    result = combined(stages)
    result.levels = [*base.levels, base] if base.unknowns.shape[1] < scene.cells else base.levels
    return CouetteSolution(scene, pde, result, order)


def _rescaled(initial, scene: Couette) -> np.ndarray:
    """Fields of a warm start; a previous solution at another wall speed is rescaled by
    the speed ratio (u ~ V, T ~ V^2: exact for the scale-free kinetic models). With
    friction, whose plug does not scale, T and nu are kept (the solver then makes u
    steady for them: :meth:`CouettePDE.improve_guess`)."""
    if not isinstance(initial, CouetteSolution):
        return np.asarray(initial.data)
    u, temp, nu = initial.result.data
    ratio = scene.speed_scale / initial.scene.speed_scale
    if scene.model.has_friction:
        return np.array([u, temp, nu])
    return np.array([u * ratio, temp * ratio**2, nu])


def _radii(initial, scene: Couette) -> np.ndarray | None:
    """Cell centres of a warm start; None where they are the scene's own."""
    if not isinstance(initial, CouetteSolution):
        return None
    s = initial.scene
    if (s.cells, s.r_inner, s.r_outer) == (scene.cells, scene.r_inner, scene.r_outer):
        return None
    return initial.r if initial.pde is not None else CouettePDE(s).r


def _friction_warm(make, cells: int, start: np.ndarray, radii, coarsest, options):
    """A warm start with friction, by grid sequencing from the start carried to the
    coarsest grid. On the fine grid the plug's rates sit near the regularisation rate and
    the pseudo time steps from a neighbouring state crawl (10-100 iterations of the 256-cell
    cell); on the coarsest grid they are cheap, and each finer grid takes a few Newton
    steps. Falls back to the fine grid alone when sequencing is impossible or fails."""
    pde = make(cells)
    fine = pde.grid.axes_coords[0]
    y = Transforms(pde.steady_spec()).to_y(start)
    radii = fine if radii is None else radii

    def first(n):
        grid = make(n)
        guess = interpolate(y, radii, grid.grid.axes_coords[0])
        return solve_steady(grid, unknowns=guess,
                            **{"dtau": FRICTION_WARM_DTAU, **options})

    if coarsest is not None and cells // 2 >= coarsest:
        try:
            return refine(make, cells, coarsest=coarsest, first=first, **options)
        except SteadyStateError:
            pass
    if radii is fine:
        return solve_steady(pde, start, **{"dtau": FRICTION_WARM_DTAU, **options})
    return first(cells)


def _friction_homotopy(scene: Couette, **options) -> SteadyResult:
    target = scene.model["frictional_viscosity"].par[1]
    start = scene.speed_scale / scene.gap

    def make(reg):
        return CouettePDE(scene.with_(model=scene.model.vary(shear_rate_reg=reg)))

    return homotopy(make, start, target, **options)
