"""The (r, z) cells as py-pde PDEs on a :class:`~pde.CylindricalSymGrid`.

Fields: ``u_theta`` [m/s], and for the kinetic families ``temperature`` [m^2/s^2] and
``nu`` [-]. The compiled paths are :mod:`.cylinder_kinetic` and :mod:`.cylinder_viscous`;
:meth:`CylinderPDE.evolution_rate` is the same discretisation in numpy
(:mod:`.cylinder_twin`) for reading and for the consistency check.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
from numba import njit
from pde import CylindricalSymGrid, FieldCollection, ScalarField

from .. import core
from .._pypde import GranularPDEBase
from ..scenes.cylinder import SIDES, Cylinder
from . import cylinder_kinetic as kinetic
from . import cylinder_twin as twin
from . import cylinder_viscous as viscous
from .cylinder_common import geometry, patch_torques, scene_parameters, wall_table
from .spec import FieldSpec, SteadySpec

KINETIC_FIELDS = ("u_theta", "temperature", "nu")
VISCOUS_FIELDS = ("u_theta",)
#: the shear rate below which the first guess of T does not follow the shear (of V / gap)
RATE_FLOOR = 1e-3


class CylinderPDE(GranularPDEBase):
    """Azimuthal flow u_theta(r, z) of any family in an (r, z) cell."""

    def __init__(self, scene: Cylinder):
        super().__init__()
        self.scene = scene
        self.grid = CylindricalSymGrid((scene.r_inner, scene.r_outer), (0.0, scene.height),
                                       scene.shape)
        self.fields = KINETIC_FIELDS if scene.model.is_kinetic else VISCOUS_FIELDS
        self.r, self.z = scene.centres()
        self.a = geometry(scene)
        self.b = scene_parameters(scene)
        self.c = wall_table(scene)
        self._work = None  # a viscous cell's carried-over dual variable (inherit)

    @property
    def kinetic(self) -> bool:
        return self.scene.model.is_kinetic

    # compiled path -------------------------------------------------------------------
    @cached_property
    def kernel(self) -> kinetic.KineticKernel | None:
        """The kinetic kernel bound to this scene (None for the viscous families)."""
        if not self.kinetic:
            return None
        return kinetic.KineticKernel(self.a, self.b, self.c, *self.scene.shape,
                                     self.scene.model.runtime[1])

    def rate_kernel(self):
        fns = self.scene.model.runtime[1]
        if self.kinetic:
            return kinetic.rates.get(), self.kernel.args, fns
        w = viscous.work(self.scene.shape) if self._work is None else self._work.copy()
        return viscous.rates.get(), (self.a, self.b, self.c, w), fns

    def inherit(self, coarse: CylinderPDE, data: np.ndarray) -> None:
        """Carry solver state from the steady state ``data`` of this cell on a coarser
        grid (grid sequencing): a viscous cell's dual variable (:mod:`.cylinder_viscous`)."""
        if not self.kinetic and coarse.scene.model.family == "mu_i":
            self._work = viscous.dual_work((coarse.a, coarse.b, coarse.c, coarse.scene.shape),
                                           data, (self.a, self.b, self.c, self.scene.shape))

    def rates(self, data: np.ndarray) -> np.ndarray:
        """The compiled right-hand side of ``data`` (fields [+ packing gap], cells)."""
        data = np.ascontiguousarray(data, dtype=float)
        out = np.empty((len(self.fields), data.shape[1]))
        fns = self.scene.model.runtime[1]
        if self.kinetic:
            kinetic._rates(data, out, *self.kernel.args, fns)
        else:
            viscous._rates(data, out, self.a, self.b, self.c, fns)
        return out

    def fluxes(self, data: np.ndarray) -> dict:
        """Face fluxes of ``data`` (fields, cells): ``r`` and ``z`` (dicts of face rows,
        shaped (N_r + 1, N_z) and (N_r, N_z + 1)), ``walls`` (kinetic: slip speed,
        temperature, nu, gap per boundary face), ``pressure`` (N_r, N_z)."""
        data = np.ascontiguousarray(data, dtype=float).reshape(len(self.fields), -1)
        if self.kinetic:
            fr, fz, walls, p = self.kernel.fluxes(data)
            return {"r": fr, "z": fz, "walls": walls, "pressure": p}
        nr, nz = self.scene.shape
        fr = np.empty((len(viscous.ROWS), nr + 1, nz))
        fz = np.empty((len(viscous.ROWS), nr, nz + 1))
        viscous.fluxes(data, fr, fz, self.a, self.b, self.c, self.scene.model.runtime[1])
        return {"r": dict(zip(viscous.ROWS, fr, strict=True)),
                "z": dict(zip(viscous.ROWS, fz, strict=True)), "walls": None,
                "pressure": self.hydrostatic_pressure()}

    def torques(self, data: np.ndarray) -> dict[str, float]:
        """Torque of the material on each patch [N m] (positive: dragged forward)."""
        f = self.fluxes(data)
        stress = f["z"]["stress"] if self.kinetic else f["z"]["torque"]
        return patch_torques(self.scene, f["r"]["torque"], stress)

    def hydrostatic_pressure(self) -> np.ndarray:
        """p_top + rho_s phi g (H - z) at the cells (N_r, N_z) [Pa]."""
        s = self.scene
        p = core.hydrostatic_pressure(s.p_top, s.density, s.hydrostatic_fraction, s.gravity,
                                      s.height - self.z)
        return np.broadcast_to(p, s.shape).copy()

    # states --------------------------------------------------------------------------
    def state_from_arrays(self, *arrays) -> FieldCollection:
        """A state from one array per field, each (N_r, N_z) or flattened."""
        shape = self.scene.shape
        fields = [ScalarField(self.grid, np.asarray(a, dtype=float).reshape(shape), label=n)
                  for n, a in zip(self.fields, arrays, strict=True)]
        return FieldCollection(fields)

    def initial_state(self) -> FieldCollection:
        return self.state_from_arrays(*self.initial_data())

    def initial_data(self, u: np.ndarray | None = None) -> np.ndarray:
        """A first guess (fields, cells): ``u`` (default: the angular velocity of the
        boundary faces interpolated by inverse squared distance), and for the kinetic
        families the homogeneous-shear temperature at u's shear rate (at least
        :data:`RATE_FLOOR` V / gap) and nu from the column balance at that temperature."""
        s = self.scene
        if u is None:
            u = self._interpolated_speed()
        u = np.asarray(u, dtype=float).reshape(s.shape)
        if not self.kinetic:
            return u.reshape(1, -1).copy()
        rate = np.hypot(*twin.cell_rates(u, self.r, s.gap / s.cells_r, s.height / s.cells_z))
        rate = np.maximum(rate, RATE_FLOOR * s.speed_scale / s.gap)
        temp, nu = np.empty(s.shape), np.empty(s.shape)
        _column_guess(*s.model.runtime, s.density, s.diameter, s.gravity, s.p_top,
                      s.height / s.cells_z, self._fixed_temperature(), rate, temp, nu)
        return np.array([u.ravel(), temp.ravel(), nu.ravel()])

    def _fixed_temperature(self) -> float:
        fixed = [p.wall.value for p in self.scene.patches if p.wall.temperature == "fixed"]
        return fixed[0] if fixed else 0.0

    def _interpolated_speed(self) -> np.ndarray:
        s = self.scene
        rr, zz = np.meshgrid(self.r, self.z, indexing="ij")
        num, den = np.zeros(s.shape), np.zeros(s.shape)
        table = self.c.reshape(-1, 6)
        start = 0
        for side in SIDES:
            radius = s.wall_radius(side)
            along = self.z if side in ("inner", "outer") else self.r
            for k in range(along.size):
                row = table[start + k]
                if side in ("inner", "outer"):
                    if radius[k] == 0.0:
                        continue
                    dist2 = (rr - radius[k]) ** 2 + (zz - along[k]) ** 2
                else:
                    dist2 = (rr - along[k]) ** 2 + (zz - (0.0 if side == "bottom" else
                                                          s.height)) ** 2
                weight = 1.0 / dist2
                num += weight * row[0] / radius[k]
                den += weight
            start += along.size
        return rr * num / den

    # steady-solver description -------------------------------------------------------
    @property
    def time_scale(self) -> float:
        """The residual's time scale [s]: gap / V (kinetic), else the time in which the
        cell's typical stress moves the material at speed V."""
        s = self.scene
        v = s.speed_scale
        if self.kinetic:
            return s.gap / v
        if s.model.family == "newtonian":
            stress = s.model.viscosity * v / s.gap
        else:
            mu_s = s.model["mu_i"].par[0]
            stress = mu_s * float(np.mean(self.hydrostatic_pressure()))
        return s.density * s.hydrostatic_fraction * s.gap * v / stress

    def steady_spec(self) -> SteadySpec:
        s = self.scene
        v = s.speed_scale
        rate_dependent = s.model.has_friction or s.model.family == "mu_i"
        if not self.kinetic:
            if not rate_dependent:  # linear: the finite differences are exact
                return SteadySpec(fields=(FieldSpec("u_theta", scale=v),),
                                  time_scale=self.time_scale, cross=True)
            return SteadySpec(fields=(FieldSpec("u_theta", scale=v),),
                              time_scale=self.time_scale, exact_jacobian=viscous.jacobian)
        return SteadySpec(
            fields=(FieldSpec("u_theta", scale=v), FieldSpec("temperature", transform="log"),
                    FieldSpec("nu", transform="logit", upper=s.model.nu_max)),
            time_scale=self.time_scale, cross=not rate_dependent, complements=True)

    # readable numpy version of the kernels -------------------------------------------
    def evolution_rate(self, state, t=0):
        data = [np.asarray(f.data, dtype=float) for f in state]
        rates = twin.kinetic_rates(self, *data) if self.kinetic else (
            twin.viscous_rates(self, data[0]),)
        return FieldCollection([ScalarField(self.grid, a, label=n)
                                for n, a in zip(self.fields, rates, strict=True)])


@njit(cache=True)
def _column_guess(model, fns, rho, d, g, p_top, hz, t_fixed, rate, temp, nu):
    """T and nu of homogeneous shear at each cell's rate under the column pressure, from
    the lid down (p grows by rho g nu hz per cell); three sweeps for the nu in the weight."""
    nr, nz = rate.shape
    nu[:] = 0.5 * model[1]
    for _ in range(3):
        for i in range(nr):
            p = p_top
            for j in range(nz - 1, -1, -1):
                p += rho * g * nu[i, j] * (0.5 * hz if j == nz - 1 else hz)
                temp[i, j], nu[i, j] = _sheared_state(model, fns, rho, d * rate[i, j],
                                                      t_fixed, p)


@njit(cache=True)
def _sheared_state(model, fns, rho, dr, t_fixed, target):
    """(T, nu) of homogeneous shear at d times the shear rate ``dr`` under the pressure
    ``target``: T = dr^2 F_mu / F_gamma (``t_fixed`` without dissipation) and rho T F_p +
    p_f = target, both at nu, by bisection on logit(nu / nu_max) over the dense half
    (nu >= nu_max / 2, where p grows with nu). Both together, not in turns: where the
    viscosity diverges faster than the pressure (the divergence model) T grows with nu
    and taking them in turns converges slowly, with T off by decades after a few sweeps."""
    nu_max = model[1]
    lo, hi = 0.0, 40.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        nu, gap = core.logistic(mid, nu_max)
        c = core.local(model, fns, nu, gap)
        t = _sheared_temperature(c, dr, t_fixed)
        if core.kinetic_pressure(rho, t, c[1], c[5]) > target:
            hi = mid
        else:
            lo = mid
        if hi - lo < 1e-13 * max(1.0, abs(mid)):
            break
    nu, gap = core.logistic(0.5 * (lo + hi), nu_max)
    return _sheared_temperature(core.local(model, fns, nu, gap), dr, t_fixed), nu


@njit(cache=True)
def _sheared_temperature(c, dr, t_fixed):
    """T = dr^2 F_mu / F_gamma of the coefficients ``c`` of :func:`granpde.core.local`
    (``t_fixed`` where that is not positive)."""
    t = dr * dr * c[2] / c[4] if c[4] > 0.0 else 0.0
    return t if t > 0.0 else t_fixed
