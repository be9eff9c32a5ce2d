"""Steady (r, z) cells: solutions, derived fields and the torque balance (SI units)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .. import core, models
from ..pdes.cylinder import CylinderPDE
from ..pdes.cylinder_nonlocal import NonlocalCylinderPDE
from ..scenes.cylinder import CellWall, Cylinder, Patch
from ..solvers.continuation import NEWTON_DTAU, WARM_DTAU, homotopy
from ..solvers.sequencing import interpolate_grid, refine_grid
from ..solvers.steady import SteadyResult, SteadyStateError, solve_steady
from ..solvers.transforms import Transforms
from .cylinder_diagnosis import jammed

#: coarsest grid (cells per direction) of the grid sequencing of cold solves
COARSEST = 8
#: steps of the regularisation homotopies (mu(I), friction) per decade
HOMOTOPY_FACTOR = 10.0
#: default residual threshold: the torque balance of the patches then closes to < 1e-10
TOL = 1e-10
#: the steady solver's default residual below which a stalled solve is accepted
FLOOR_TOL = solve_steady.__kwdefaults__["floor_tol"]


def cylinder_pde(scene: Cylinder) -> CylinderPDE:
    """The PDE of a scene's family: :class:`NonlocalCylinderPDE` for the nonlocal family,
    else :class:`CylinderPDE`."""
    return NonlocalCylinderPDE(scene) if scene.model.family == "nonlocal" else CylinderPDE(scene)


@dataclass(frozen=True)
class CylinderSolution:
    """A steady state of a :class:`~granpde.scenes.cylinder.Cylinder` scene; fields are
    (N_r, N_z) arrays at the cell centres."""

    scene: Cylinder
    pde: CylinderPDE
    result: SteadyResult

    @property
    def r(self) -> np.ndarray:
        return self.pde.r

    @property
    def z(self) -> np.ndarray:
        return self.pde.z

    def _field(self, k: int) -> np.ndarray:
        return self.result.data.reshape(len(self.pde.fields), *self.scene.shape)[k]

    @property
    def u_theta(self) -> np.ndarray:
        return self._field(0)

    @property
    def omega(self) -> np.ndarray:
        """Angular velocity u_theta / r [rad/s]."""
        return self.u_theta / self.r[:, None]

    @property
    def temperature(self) -> np.ndarray | None:
        return self._field(1) if self.pde.kinetic else None

    @property
    def fluidity(self) -> np.ndarray | None:
        """The nonlocal family's fluidity g [1/s] (None for the other families)."""
        return self._field(1) if self.pde.fields[1:] == ("fluidity",) else None

    @cached_property
    def _fluxes(self) -> dict:
        return self.pde.fluxes(self.result.data)

    @property
    def pressure(self) -> np.ndarray:
        """Kinetic: p(nu, T) of the column balance; mu(I), Newtonian: hydrostatic [Pa]."""
        return self._fluxes["pressure"]

    @property
    def shear_rate(self) -> np.ndarray:
        """|gamma_dot| = (gamma_r theta^2 + gamma_z theta^2)^(1/2), each the mean of the
        cell's two faces [1/s]."""
        fr, fz = self._fluxes["r"]["shear_rate"], self._fluxes["z"]["shear_rate"]
        return np.hypot(0.5 * (fr[1:] + fr[:-1]), 0.5 * (fz[:, 1:] + fz[:, :-1]))

    @property
    def inertial_number(self) -> np.ndarray:
        s = self.scene
        return core.inertial_number(self.shear_rate, s.diameter, s.density, self.pressure)

    @property
    def nu(self) -> np.ndarray:
        """Kinetic: the solids fraction solved for; mu(I): the dilatancy law
        nu_max - a I at the solution's I (a diagnostic, not fed back into p); Newtonian:
        the constant fraction of the hydrostatic pressure."""
        s = self.scene
        if self.pde.kinetic:
            return self._field(2)
        if s.model.family == "mu_i":
            return s.model.nu_max - s.model.dilatancy * self.inertial_number
        return np.full(s.shape, s.hydrostatic_fraction)

    @cached_property
    def torque(self) -> dict[str, float]:
        """Torque of the material on each patch [N m], positive when it drags the patch
        forward."""
        return self.pde.torques(self.result.data)

    @property
    def torque_imbalance(self) -> float:
        """Sum of the patch torques over the largest one (0 at an exact steady state)."""
        values = np.array(list(self.torque.values()))
        big = np.max(np.abs(values))
        return float(np.sum(values) / big) if big > 0 else 0.0

    def surface(self, field: str = "omega") -> np.ndarray:
        """A field in the top row of cells (the surface profile)."""
        return getattr(self, field)[:, -1]

    def to_dict(self) -> dict:
        """The JSON contract: r, z, fields [N_r][N_z], torques, solver record, scene."""
        return {
            "r": self.r, "z": self.z,
            "u_theta": self.u_theta, "omega": self.omega, "nu": self.nu,
            "pressure": self.pressure, "temperature": self.temperature,
            "fluidity": self.fluidity, "shear_rate": self.shear_rate,
            "inertial_number": self.inertial_number,
            "torque": self.torque, "torque_imbalance": self.torque_imbalance,
            "residual": self.result.residual, "stalled": self.result.stalled,
            "iterations": self.result.iterations, "seconds": self.result.seconds,
            "scene": self.scene.describe(),
        }

    def plot(self, path=None):
        from .cylinder_plots import plot_cylinder

        return plot_cylinder(self, path)


def newtonian_twin(scene: Cylinder) -> Cylinder:
    """The scene with a Newtonian fluid (viscosity 1 Pa s) and its walls made no-slip or
    frictionless and adiabatic: its solution is a first guess of u for any family."""
    patches = tuple(Patch(p.side, p.start, p.stop, p.omega,
                          CellWall("frictionless" if p.wall.slip == "frictionless"
                                   else "no_slip"), p.name) for p in scene.patches)
    return scene.with_(model=models.newtonian(nu_max=scene.model.nu_max), patches=patches,
                       p_top=max(scene.p_top, 1.0), shear_rate_reg=None)


def _newtonian_solve(scene: Cylinder, **options) -> SteadyResult:
    """A linear problem: Newton from the start."""
    return solve_steady(CylinderPDE(scene), **{**options, "dtau": NEWTON_DTAU})


def first_guess(scene: Cylinder) -> np.ndarray:
    """The first guess of a scene's unknowns: u of its Newtonian twin, then
    :meth:`CylinderPDE.initial_data` for T and nu."""
    twin = _newtonian_solve(newtonian_twin(scene))
    return cylinder_pde(scene).initial_data(u=twin.data[0])


def _cold(scene: Cylinder, options: dict) -> SteadyResult:
    """A cold solve on the scene's grid: regularisations reached by homotopy."""
    m = scene.model
    if m.family == "newtonian":
        return _newtonian_solve(scene, **options)
    guess = first_guess(scene)
    pde = cylinder_pde(scene)
    if m.family == "mu_i":  # primal-dual Newton from the start; a homotopy if it fails
        try:
            return solve_steady(pde, pde.state_from_arrays(*guess),
                                **{**options, "dtau": NEWTON_DTAU})
        except SteadyStateError:
            pass
        start = scene.speed_scale / scene.gap

        def make(reg):
            return CylinderPDE(scene.with_(shear_rate_reg=reg))

        init = make(start).state_from_arrays(*guess)
        return homotopy(make, start, scene.regularisation, factor=HOMOTOPY_FACTOR,
                        initial=init, **options)
    if m.has_friction:
        target = m["frictional_viscosity"].par[1]
        start = max(scene.speed_scale / scene.gap, target)

        def make(reg):
            return CylinderPDE(scene.with_(model=m.vary(shear_rate_reg=reg)))

        return homotopy(make, start, target, factor=HOMOTOPY_FACTOR,
                        initial=pde.state_from_arrays(*guess), **options)
    return solve_steady(pde, pde.state_from_arrays(*guess), **options)


def solve_cylinder(scene: Cylinder, initial: CylinderSolution | None = None, *,
                   coarsest: int | None = COARSEST, **solver_options) -> CylinderSolution:
    """Steady state of an (r, z) scene.

    A cold start goes through coarser grids first (:func:`~granpde.solvers.sequencing.
    refine_grid`, halving each direction down to ``coarsest`` cells; ``None``: the
    scene's grid only), from the solution of the scene's Newtonian twin
    (:func:`newtonian_twin`); the mu(I) regularisation and a frictional viscosity's
    regularisation are reached by homotopy on the coarsest grid. ``initial``, a previous
    solution (any grid, any speed: u rescaled by the speed ratio, T by its square), is a
    warm start on the scene's grid. The residual threshold ``tol`` defaults to
    :data:`TOL`; a PDE with a ``residual_floor`` (the round-off floor of the nonlocal
    family's rigid zones) raises the residual at which a stalled solve is accepted
    (``floor_tol``) to that floor: such a solve is reported ``stalled``. A cold solve of a
    kinetic family without friction that stops in a state packed beyond what double
    precision resolves raises a ``SteadyStateError`` of reason ``outside_validity`` with
    the evidence (:func:`~.cylinder_diagnosis.jammed`).
    """
    pde = cylinder_pde(scene)
    solver_options = {"tol": TOL, **solver_options}
    floor = getattr(pde, "residual_floor", 0.0)
    if floor > 0.0:
        solver_options["floor_tol"] = max(solver_options.get("floor_tol", FLOOR_TOL), floor)
    if initial is not None:
        y = _warm_unknowns(initial, pde)
        return CylinderSolution(scene, pde, solve_steady(
            pde, unknowns=y, **{"dtau": WARM_DTAU, **solver_options}))
    try:
        result = _sequenced(scene, pde, coarsest, solver_options)
    except SteadyStateError as err:
        refusal = jammed(scene, pde.steady_spec(), err, coarsest)
        if refusal is None:
            raise
        raise refusal from err
    return CylinderSolution(scene, pde, result)


def _sequenced(scene: Cylinder, pde: CylinderPDE, coarsest: int | None,
               solver_options: dict) -> SteadyResult:
    """The cold solve of :func:`solve_cylinder`: grid sequencing unless ``coarsest`` is
    None."""
    if coarsest is None or scene.model.family == "newtonian":
        return _cold(scene, solver_options)

    def make(shape):
        return pde if shape == scene.shape else cylinder_pde(scene.with_(
            cells_r=shape[0], cells_z=shape[1]))

    def cold(shape):
        return _cold(scene.with_(cells_r=shape[0], cells_z=shape[1]), solver_options)

    # warm starts go straight to Newton (kinetic: its factors reused as chords, measured 3x
    # faster on 64 x 64 than a ramp from WARM_DTAU; mu(I): primal-dual Newton steps); the
    # nonlocal cell ramps up from WARM_DTAU (measured on 128 x 64: 1.5x fewer Jacobians)
    warm = WARM_DTAU if scene.model.family == "nonlocal" else NEWTON_DTAU
    return refine_grid(make, scene.shape, coarsest=coarsest, first=cold, warm_dtau=warm,
                       **solver_options)


def _warm_unknowns(initial: CylinderSolution, pde: CylinderPDE) -> np.ndarray:
    """The unknowns of a previous solution, rescaled to this scene's speed and put on its
    grid."""
    ratio = pde.scene.speed_scale / initial.scene.speed_scale
    x = np.array(initial.result.data, dtype=float).reshape(len(pde.fields), -1)
    x[0] *= ratio
    if pde.kinetic:
        x[1] *= ratio**2
    elif initial.fluidity is not None:
        x[1] *= ratio  # g = shear rate / mu
    prob_y = Transforms(pde.steady_spec()).to_y(x)  # this scene's speed scale
    if initial.scene.shape == pde.scene.shape:
        return prob_y
    return interpolate_grid(prob_y, (initial.r, initial.z), (pde.r, pde.z))


__all__ = ["CylinderSolution", "cylinder_pde", "first_guess", "newtonian_twin",
           "solve_cylinder"]
