r"""The Couette cell of the nonlocal granular fluidity model as a py-pde PDE.

Fields ``u_theta`` [m/s] and the fluidity ``g`` [1/s] on cell centres of the gap,
at a uniform pressure p (pressure confinement, no gravity, no centrifugal term)
and the uniform packing fraction :math:`\phi` of the model. With the flow rule
:math:`\dot\gamma = g\mu` the shear stress is :math:`\tau = \mu p = p\dot\gamma/g`:

* torque flux on the faces :math:`G = r^2 p\,\dot\gamma/g_f`,
  :math:`\dot\gamma = r\,\partial_r(u/r)` (the mean of the two cells' g on an inner
  face, the wall cell's at a wall, where the fluidity flux vanishes);
* :math:`\rho_s\phi\,\partial_t u = \Delta G/(r^2 h)`;
* :math:`t_0\,\partial_t g = (A d)^2\nabla^2 g - m(\mu)\,(g - g_{loc}(\mu, p))`, the
  steady fluidity equation without its pole (:mod:`granpde.closures.nonlocal_fluidity`)
  relaxed over the inertial time :math:`t_0 = d/\sqrt{p/\rho_s}`, with the cell's stress
  ratio :math:`\mu = |\bar G|/(r^2 p)` (the mean torque of its faces) and zero
  fluidity flux at both walls.

The steady state is Henann & Kamrin's: the torque is the same on every face, so
:math:`\mu = \mu_w R_i^2/r^2`. The kernel is module-level and compiled once; the
numbers are run-time data (:func:`parameters`).
"""

from __future__ import annotations

import math
from functools import cached_property

import numpy as np
from numba import njit
from pde import FieldCollection, PolarSymGrid, ScalarField

from .. import core
from .._pypde import GranularPDEBase
from ..closures.runtime import compiled_on_use
from ..scenes.couette import Couette
from .couette_kernel import geometry
from .spec import RATES, FieldSpec, SteadySpec

FIELDS = ("u_theta", "fluidity")
#: the scene's entries of the parameter vector; the model vector follows
PARAMS = ("h", "rho", "d", "u_in", "u_out", "p", "phi")
MODEL = len(PARAMS)


def parameters(scene: Couette) -> np.ndarray:
    """The run-time parameter vector: :data:`PARAMS`, then the model vector."""
    return np.concatenate([[scene.gap / scene.cells, scene.density, scene.diameter,
                            scene.wall_speed, scene.outer_speed, scene.pressure,
                            scene.model.nu_max], scene.model.runtime[0]])


@njit(cache=True)
def fluxes(data, torque, rate, flux, r_c, r_f, par):
    """Face torque r^2 tau, shear rate and fluidity flux r (A d)^2 dg/dr (n + 1 faces)."""
    h, d, p = par[0], par[2], par[5]
    model = par[MODEL:]
    coop = (core.closure_parameters(model, core.NONLOCAL_FLUIDITY)[2] * d) ** 2
    u, g = data[0], data[1]
    n = u.size
    for k in range(n + 1):
        if k == 0:
            rate[k] = 2.0 * (r_f[0] * u[0] / r_c[0] - par[3]) / h
            g_f = g[0]
        elif k == n:
            rate[k] = 2.0 * (par[4] - r_f[n] * u[n - 1] / r_c[n - 1]) / h
            g_f = g[n - 1]
        else:
            rate[k] = r_f[k] * (u[k] / r_c[k] - u[k - 1] / r_c[k - 1]) / h
            g_f = 0.5 * (g[k - 1] + g[k])
        torque[k] = r_f[k] ** 2 * p * rate[k] / g_f
        flux[k] = 0.0 if k == 0 or k == n else r_f[k] * coop * (g[k] - g[k - 1]) / h


@njit(cache=True)
def _rates(data, out, r_c, r_f, par, work, fns):
    h, rho, d, p, phi = par[0], par[1], par[2], par[5], par[6]
    model = par[MODEL:]
    n = data.shape[1]
    g = data[1]
    torque, rate, flux = np.empty(n + 1), np.empty(n + 1), np.empty(n + 1)
    fluxes(data, torque, rate, flux, r_c, r_f, par)
    t0 = d / math.sqrt(p / rho)
    for i in range(n):
        mu = 0.5 * abs(torque[i] + torque[i + 1]) / (r_c[i] ** 2 * p)
        g_loc, m = core.fluidity(model, p, rho, d, mu)
        out[0, i] = (torque[i + 1] - torque[i]) / (r_c[i] ** 2 * h * rho * phi)
        out[1, i] = ((flux[i + 1] - flux[i]) / (r_c[i] * h) - m * (g[i] - g_loc)) / t0


@compiled_on_use(RATES)
def rates(data, out, r_c, r_f, par, work, fns):
    """The PDE's right-hand side (a :data:`~granpde.pdes.spec.RATES` function; NaN rates
    where it fails)."""
    try:
        _rates(data, out, r_c, r_f, par, work, fns)
    except Exception:
        out[:] = np.nan


class NonlocalCouettePDE(GranularPDEBase):
    """Axisymmetric Couette flow of the nonlocal fluidity model (pressure confinement)."""

    def __init__(self, scene: Couette):
        super().__init__()
        if scene.model.family != "nonlocal" or scene.pressure is None:
            msg = "NonlocalCouettePDE needs a nonlocal model and a pressure confinement"
            raise ValueError(msg)
        if not scene.model["nonlocal_fluidity"].par[2] > 0.0:
            msg = ("A = 0 is the local limit, where the fluidity vanishes in static zones: "
                   "use the mu_i family (or A > 0)")
            raise ValueError(msg)
        self.scene = scene
        self.grid = PolarSymGrid((scene.r_inner, scene.r_outer), scene.cells)
        self.r, self.r_faces, self.h = geometry(scene)
        self.par = parameters(scene)

    def rate_kernel(self):
        return rates.get(), (self.r, self.r_faces, self.par, np.zeros(1)), \
            self.scene.model.runtime[1]

    @cached_property
    def time_scale(self) -> float:
        """The inertial time d / sqrt(p / rho_s) [s]."""
        s = self.scene
        return s.diameter / math.sqrt(s.pressure / s.density)

    def state_from_arrays(self, u, fluidity) -> FieldCollection:
        return FieldCollection([ScalarField(self.grid, np.asarray(a, dtype=float), label=name)
                                for name, a in zip(FIELDS, (u, fluidity), strict=True)])

    def initial_data(self) -> np.ndarray:
        """The Newtonian velocity profile, with the fluidity its shear rate asks for at the
        static stress ratio (g = |shear rate| / mu_s)."""
        s = self.scene
        r_i, r_o = s.r_inner, s.r_outer
        om_i, om_o = s.wall_speed / r_i, s.outer_speed / r_o
        b = (om_i - om_o) * r_i**2 * r_o**2 / (r_o**2 - r_i**2)
        a = (om_o * r_o**2 - om_i * r_i**2) / (r_o**2 - r_i**2)
        rate = np.abs(-2.0 * b / self.r**2)
        mu_s = s.model["nonlocal_fluidity"].par[0]
        return np.array([a * self.r + b / self.r, rate / mu_s])

    def initial_state(self) -> FieldCollection:
        return self.state_from_arrays(*self.initial_data())

    def steady_spec(self) -> SteadySpec:
        """u scaled by the wall speed, g by its logarithm; the residuals are rates times the
        inertial time (the fluidity's own; the gap's transit time of a quasi-static flow
        would scale the momentum's round-off up to the tolerance)."""
        return SteadySpec(fields=(FieldSpec("u_theta", scale=self.scene.speed_scale),
                                  FieldSpec("fluidity", transform="log")),
                          time_scale=self.time_scale)

    def evolution_rate(self, state, t=0):
        """The kernel's discretisation in numpy (the pointwise physics from the core)."""
        s = self.scene
        u, g = (np.asarray(f.data, dtype=float) for f in state)
        r, rf, h = self.r, self.r_faces, self.h
        p, rho, d = s.pressure, s.density, s.diameter
        g_f = np.concatenate([[g[0]], 0.5 * (g[1:] + g[:-1]), [g[-1]]])
        rate = np.empty(s.cells + 1)
        rate[1:-1] = rf[1:-1] * np.diff(u / r) / h
        rate[0] = 2.0 * (rf[0] * u[0] / r[0] - s.wall_speed) / h
        rate[-1] = 2.0 * (s.outer_speed - rf[-1] * u[-1] / r[-1]) / h
        torque = rf**2 * p * rate / g_f
        coop = (s.model["nonlocal_fluidity"].par[2] * d) ** 2
        flux = np.zeros(s.cells + 1)
        flux[1:-1] = rf[1:-1] * coop * np.diff(g) / h
        mu = 0.5 * np.abs(torque[1:] + torque[:-1]) / (r**2 * p)
        model = s.model.runtime[0]
        g_loc, m = np.array([core.fluidity(model, p, rho, d, x) for x in mu]).T
        du = np.diff(torque) / (r**2 * h * rho * s.model.nu_max)
        dg = (np.diff(flux) / (r * h) - m * (g - g_loc)) / self.time_scale
        return FieldCollection([ScalarField(self.grid, a, label=n)
                                for n, a in zip(FIELDS, (du, dg), strict=True)])

    def faces(self, data) -> dict[str, np.ndarray]:
        """Face torque r^2 tau [N/m], shear rate [1/s] and fluidity flux of ``data``."""
        n = self.scene.cells + 1
        torque, rate, flux = np.empty(n), np.empty(n), np.empty(n)
        fluxes(np.ascontiguousarray(data, dtype=float), torque, rate, flux, self.r,
               self.r_faces, self.par)
        return {"torque": torque, "shear_rate": rate, "fluidity_flux": flux}
