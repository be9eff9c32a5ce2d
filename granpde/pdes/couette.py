"""The Couette cell as a py-pde PDE on a hollow :class:`~pde.PolarSymGrid`.

Fields (in this order): ``u_theta`` [m/s], ``temperature`` [m^2/s^2] and
``nu`` [-]. The compiled path is :mod:`.couette_kernel`; :meth:`CouettePDE.evolution_rate`
is the same discretisation written with numpy for reading and for the
consistency check.
"""

from __future__ import annotations

import math
from functools import cached_property

import numpy as np
from numba import njit
from pde import FieldCollection, PolarSymGrid, ScalarField
from scipy.optimize import brentq

from .. import core
from .._pypde import GranularPDEBase
from ..scenes.couette import Couette
from . import couette_high_order as high
from . import couette_kernel as second
from .couette_kernel import FACE_ROWS, Kernel, geometry
from .spec import FieldSpec, SteadySpec

FIELDS = ("u_theta", "temperature", "nu")
#: the band guess's temperature falls at most this many decades across the gap
BAND_DECADES = 250.0
#: a projected velocity (:meth:`CouettePDE.improve_guess`) faster than this times the
#: fastest wall (at the outer radius) is no improvement: the steady angular velocity lies
#: between the walls'
WALL_SPEED_BOUND = 2.0


class CouettePDE(GranularPDEBase):
    """Axisymmetric Couette flow of a kinetic-theory model (ktgf, ktgf_friction, divergence)."""

    def __init__(self, scene: Couette):
        super().__init__()
        self.scene = scene
        self.grid = PolarSymGrid((scene.r_inner, scene.r_outer), scene.cells)
        self.r, self.r_faces, self.h = geometry(scene)

    # compiled path -------------------------------------------------------------------
    @cached_property
    def kernel(self) -> Kernel:
        """The compiled kernels, bound to this scene (shared by scenes of one structure)."""
        return Kernel(self.scene)

    def rate_kernel(self):
        return second.rates.get(), self.kernel.args, self.kernel.fns

    def high_order_kernel(self, order: int = 4):
        """``(rates, args, fns)`` of the steady residual of ``order`` (4 or 6,
        :mod:`.couette_high_order`)."""
        return high.rates.get(), self._high_args(order), self.kernel.fns

    def _high_args(self, order: int) -> tuple:
        if order not in self._high:
            self._high[order] = high.arguments(self.scene, order, self.kernel.par)
        return self._high[order]

    @cached_property
    def _high(self) -> dict:
        return {}

    def fluxes(self, data, faces, walls, order: int = 2):
        """Face rows, wall values and cell pressure of the discretisation of ``order``
        (see :class:`.couette_kernel.Kernel`)."""
        if order > 2:
            return high.fluxes(data, faces, walls, *self._high_args(order),
                               self.kernel.fns)[0]
        return self.kernel.fluxes(data, faces, walls)

    # states --------------------------------------------------------------------------
    def state_from_arrays(self, u, temperature, nu) -> FieldCollection:
        fields = [
            ScalarField(self.grid, np.asarray(a, dtype=float), label=name)
            for name, a in zip(FIELDS, (u, temperature, nu), strict=True)
        ]
        return FieldCollection(fields)

    def initial_state(self, guess: str = "uniform") -> FieldCollection:
        """The first guess :meth:`initial_data` as a state."""
        return self.state_from_arrays(*self.initial_data(guess))

    def initial_data(self, guess: str = "uniform", *, gaps: bool = False) -> np.ndarray:
        """A first guess for the steady solver (``gaps``: with a fourth row, the packing
        gap nu_max - nu to full precision).

        ``"uniform"``: Newtonian velocity profile with the homogeneous-shear
        temperature and fraction. ``"band"``: the dense-limit shear band of
        :ref:`physics-dense-limit`, with sqrt(T) decaying over the length
        ``l = d sqrt(2 F_kappa / F_gamma)`` from the moving wall, the velocity
        decaying like the shear heating allows, and nu from a uniform pressure
        matching the confinement; far better for gaps much wider than ``l``.
        """
        s = self.scene
        r_i, r_o = s.r_inner, s.r_outer
        om_i, om_o = s.wall_speed / r_i, s.outer_speed / r_o
        a = (om_o * r_o**2 - om_i * r_i**2) / (r_o**2 - r_i**2)
        b = (om_i - om_o) * r_i**2 * r_o**2 / (r_o**2 - r_i**2)
        u = a * self.r + b / self.r
        rate = s.speed_scale / s.gap
        if s.fill is not None:
            nu, gap = s.fill, s.model.nu_max - s.fill
        else:
            nu, gap = self._fraction_at_pressure(s.pressure, rate)
        if guess not in ("uniform", "band"):
            msg = f"unknown initial guess {guess!r}; known: uniform, band"
            raise ValueError(msg)
        if guess == "band" and s.model.restitution < 1.0:
            out = self._band_data(nu, gap)
        else:
            temp = self._shear_temperature(nu, rate, gap=gap)
            out = np.array([u, np.full_like(u, temp), np.full_like(u, nu), np.full_like(u, gap)])
        return out if gaps else out[:3]

    def band_length(self, nu: float) -> float:
        """Dense-limit decay length of sqrt(T), d sqrt(2 F_kappa/F_gamma) [m]."""
        c = self.scene.model.coefficients(min(nu, 0.999 * self.scene.model.nu_max))
        return float(self.scene.diameter * np.sqrt(2.0 * c["F_kappa"] / c["F_gamma"]))

    def _band_data(self, nu_mean: float, gap_mean: float) -> np.ndarray:
        s = self.scene
        y = self.r - s.r_inner
        ell = self.band_length(nu_mean)
        ell_u = ell / 2.0  # the shear rate decays faster than sqrt(T)
        shape = np.exp(-y / ell_u)
        end = np.exp(-s.gap / ell_u)
        u = s.outer_speed + (s.wall_speed - s.outer_speed) * (shape - end) / (1.0 - end)
        decay = np.exp(np.maximum(-2.0 * y / ell, -BAND_DECADES * np.log(10.0)))
        temp = self._shear_temperature(nu_mean, s.speed_scale / ell_u, gap=gap_mean) * decay
        if s.pressure is not None:
            nu, gap = self._fraction_profile(temp, s.pressure)
        else:
            w = self.r / self.r.sum()
            lo, hi = 1e-12, 1e12
            for _ in range(200):  # bisection on the (log) pressure level for the fill
                mid = np.sqrt(lo * hi)
                nu, gap = self._fraction_profile(temp, mid)
                lo, hi = (mid, hi) if w @ nu < s.fill else (lo, mid)
                if hi / lo < 1.0 + 1e-10:
                    break
        return np.array([u, temp, nu, gap])

    def _fraction_profile(self, temp: np.ndarray, pressure: float) -> tuple:
        """nu(r) and nu_max - nu(r) with p(nu, T(r)) = pressure
        (:func:`granpde.core.fraction_at_pressure`)."""
        out, gap = np.empty_like(temp), np.empty_like(temp)
        _fractions(*self.scene.model.runtime, self.scene.density, temp, pressure, out, gap)
        return out, gap

    def _shear_temperature(self, nu, rate: float, c=None, gap=None):
        """Homogeneous-shear temperature at fraction(s) ``nu`` (``c``: their coefficients;
        ``gap``: the packing gap of a scalar ``nu``, to full precision)."""
        s = self.scene
        if gap is not None:
            c = dict(zip(("g0", "F_p", "F_mu", "F_kappa", "F_gamma", "p_f"),
                         core.local(*s.model.runtime, nu, gap), strict=True))
        c = s.model.coefficients(nu) if c is None else c
        fallback = self._fallback_temperature(rate)
        gamma = np.asarray(c["F_gamma"])
        ratio = np.asarray(c["F_mu"]) / np.where(gamma > 0, gamma, 1.0)
        temp = np.where(gamma > 0, (s.diameter * rate) ** 2 * ratio, fallback)
        return float(temp) if temp.ndim == 0 else temp

    def _fallback_temperature(self, rate: float) -> float:
        """The temperature of a guess without dissipation: a fixed wall's, else (d rate)^2."""
        s = self.scene
        t_fixed = [w.value for w in (s.inner, s.outer) if w.temperature == "fixed"]
        return t_fixed[0] if t_fixed else (s.diameter * rate) ** 2

    def _fraction_at_pressure(self, pressure: float, rate: float) -> tuple[float, float]:
        """Fraction and packing gap of homogeneous shear at ``pressure`` on the dense
        branch (closer to packing than the grid below resolves: by bisection in
        logit(nu / nu_max), the gap to full precision)."""
        s = self.scene

        def excess(nu):
            c = s.model.coefficients(nu)
            return (s.density * self._shear_temperature(nu, rate, c) * c["F_p"] + c["p_f"]
                    - pressure)

        nu_max = s.model.nu_max
        grid = np.linspace(0.01, nu_max * (1.0 - 1e-6), 400)
        ex = excess(grid)
        up = np.nonzero((ex[:-1] < 0) & (ex[1:] >= 0))[0]
        if ex[-1] < 0:
            z = core.logit(grid[-1], nu_max - grid[-1])
            return _dense_fraction(*s.model.runtime, s.density, (s.diameter * rate) ** 2,
                                   self._fallback_temperature(rate), pressure, z)
        nu = (brentq(excess, grid[up[-1]], grid[up[-1] + 1], xtol=1e-12) if up.size else
              float(grid[np.argmin(ex)]))
        return nu, nu_max - nu

    def improve_guess(self, data: np.ndarray) -> np.ndarray | None:
        """A first guess for the steady solver with u made steady for its T and nu (the
        momentum equations solved exactly: :func:`.couette_kernel.project_momentum`), for
        models with friction, whose plug's rates follow the regularisation; None for
        the others (nothing to improve); None too where the projected u is not finite or
        leaves the range the walls bound (|u| above :data:`WALL_SPEED_BOUND` times the
        fastest wall's speed at the outer radius): an absurd projection, as a fill deep in
        a steep frictional pressure gives (u of 1e12 m/s), is a worse start than none."""
        if not self.scene.model.has_friction:
            return None
        out = self.project_momentum(data)
        s = self.scene
        bound = WALL_SPEED_BOUND * max(abs(s.wall_speed), abs(s.outer_speed)) * (
            s.r_outer / s.r_inner)
        return out if np.all(np.isfinite(out[0])) and np.max(np.abs(out[0])) <= bound else None

    def project_momentum(self, data: np.ndarray) -> np.ndarray:
        """A copy of ``data`` (u, T, nu and optionally the packing gaps) with u steady for
        its T and nu (:func:`.couette_kernel.project_momentum`), for any model."""
        out = np.array(data, dtype=float)
        self.kernel.project_momentum(out)
        return out

    # steady-solver description -------------------------------------------------------
    def steady_spec(self, order: int = 2) -> SteadySpec:
        """The unknowns for the steady solver; ``order`` 4 or 6: those of the residual of
        that order (its stencils, its inventory :func:`.couette_high_order.fill_weights`)."""
        s = self.scene
        v = s.speed_scale
        constraint = None
        if s.fill is not None:
            w = high.fill_weights(s, order) if order > 2 else self.r * self.h / np.sum(
                self.r * self.h)
            constraint = (2, w, s.fill)
        return SteadySpec(
            fields=(
                FieldSpec("u_theta", scale=v),
                FieldSpec("temperature", transform="log"),
                FieldSpec("nu", transform="logit", upper=s.model.nu_max),
            ),
            time_scale=s.gap / v,
            stencil=order // 2,
            reach=high.stencils(order).reach if order > 2 else 1,
            constraint=constraint,
            exact_block=(0, second.momentum_jacobian) if s.model.has_friction and order == 2
            else None,
            complements=True,
        )

    # readable numpy version of the kernel --------------------------------------------
    def evolution_rate(self, state, t=0):
        u, temp, nu = (np.asarray(f.data, dtype=float) for f in state)
        faces, _, _ = self.numpy_fluxes(u, temp, nu)
        s, r, rf, h = self.scene, self.r, self.r_faces, self.h
        c = s.model.coefficients(nu)
        heat = 0.5 * (faces["heating"][:-1] * rf[:-1] + faces["heating"][1:] * rf[1:]) / r
        loss = s.density * temp**1.5 * c["F_gamma"] / s.diameter
        rho_nu = s.density * nu
        du = np.diff(faces["torque"]) / (r**2 * h * rho_nu)
        dtemp = (np.diff(faces["heat_flux"]) / (r * h) + heat - loss) / (1.5 * rho_nu)
        dnu = -np.diff(faces["solids_flux"]) / (r * h)
        return FieldCollection(
            [ScalarField(self.grid, a, label=n) for n, a in zip(FIELDS, (du, dtemp, dnu),
                                                                   strict=True)]
        )

    def numpy_fluxes(self, u, temp, nu):
        """Face fluxes, wall values and cell pressure: the kernel's discretisation in numpy,
        the pointwise physics from :mod:`granpde.core`."""
        s, m = self.scene, self.scene.model
        model, fns = m.runtime
        rho, d, nu_max, h = s.density, s.diameter, m.nu_max, self.h
        r, rf = self.r, self.r_faces
        cc = m.coefficients(nu)
        p = rho * temp * cc["F_p"] + cc["p_f"]
        nf = 0.5 * (nu[1:] + nu[:-1])
        tf = 0.5 * (temp[1:] + temp[:-1])
        cf = m.coefficients(nf)
        rate = rf[1:-1] * np.diff(u / r) / h
        mu = rho * d * np.sqrt(tf) * cf["F_mu"]
        tau_f = self._frictional_stress(cf["p_f"], rate)
        faces = {k: np.zeros(s.cells + 1) for k in FACE_ROWS}
        heats = core.frictional_heating(model)
        faces["torque"][1:-1] = rf[1:-1] ** 2 * (mu * rate + tau_f)
        faces["heating"][1:-1] = (mu * rate + heats * tau_f) * rate
        faces["friction_work"][1:-1] = tau_f * rate
        faces["shear_rate"][1:-1] = rate
        faces["heat_flux"][1:-1] = rf[1:-1] * rho * d * np.sqrt(tf) * cf["F_kappa"] * np.diff(
            temp) / h * float(s.conduction)
        uf = 0.5 * (u[1:] + u[:-1])
        mob = s.radial_mobility * d / np.sqrt(rho * 0.5 * (p[1:] + p[:-1]))
        cen = 1.0 if s.centrifugal else 0.0
        faces["solids_flux"][1:-1] = -rf[1:-1] * nf * mob * (
            np.diff(p) / h - cen * rho * nf * uf**2 / rf[1:-1])
        walls = {}
        for side, wall, k, i0, i1, sgn in (("inner", s.inner, 0, 0, 1, -1.0),
                                           ("outer", s.outer, -1, -1, -2, 1.0)):
            if side == "inner":
                slip_arg = rf[0] * u[0] / r[0] - s.wall_speed
            else:
                slip_arg = s.outer_speed - rf[-1] * u[-1] / r[-1]
            nw, _ = core.logit_extrapolate(nu[i0], nu_max - nu[i0], nu[i1], nu_max - nu[i1],
                                           nu_max)
            tw = wall.value if wall.temperature == "fixed" else core.log_extrapolate(
                temp[i0], temp[i1])
            cw = {key: float(v) for key, v in m.coefficients(nw).items()}
            mu_w = rho * d * math.sqrt(tw) * cw["F_mu"]
            k_jj = core.jj_slip_coefficient(wall.specularity, rho, nw, cw["g0"], math.sqrt(tw),
                                            nu_max)
            wrate = second.wall_rate(wall.slips, k_jj, slip_arg, mu_w, cw["p_f"], h, model, fns)
            u_slip = abs(slip_arg - 0.5 * h * wrate) if wall.slips else 0.0
            tau_f = float(self._frictional_stress(np.array([cw["p_f"]]), np.array([wrate]))[0])
            faces["torque"][k] = rf[k] ** 2 * (mu_w * wrate + tau_f)
            faces["heating"][k] = (mu_w * wrate + heats * tau_f) * wrate
            faces["friction_work"][k] = tau_f * wrate
            faces["shear_rate"][k] = wrate
            if not s.conduction:
                pass  # the local energy balance: no heat crosses the walls either
            elif wall.temperature == "fixed":
                kappa = rho * d * math.sqrt(tw) * cw["F_kappa"]
                faces["heat_flux"][k] = -sgn * rf[k] * kappa * 2.0 * (temp[i0] - tw) / h
            elif wall.temperature == "johnson_jackson":
                faces["heat_flux"][k] = sgn * rf[k] * core.jj_heat_flux(
                    wall.specularity, 1.0 - wall.wall_restitution**2, rho, nw, cw["g0"], tw,
                    nu_max, u_slip)
            walls[side] = {"slip_speed": u_slip, "temperature": tw, "nu": nw}
        if s.pressure is not None:
            mob = s.radial_mobility * d / np.sqrt(rho * 0.5 * (p[-1] + s.pressure))
            faces["solids_flux"][-1] = -rf[-1] * nu[-1] * mob * (
                2.0 * (s.pressure - p[-1]) / h - cen * rho * nu[-1] * u[-1] ** 2 / r[-1])
        return faces, walls, p

    def _frictional_stress(self, p_f, rate):
        """tau_f = mu_f(p_f, rate) rate at each face."""
        model, fns = self.scene.model.runtime
        return np.array([core.frictional_viscosity(model, fns, a, b)[0] * b
                         for a, b in zip(p_f, rate, strict=True)])


@njit(cache=True)
def _dense_fraction(model, fns, rho, d_rate_sq, t_fallback, pressure, z_low):
    """``(nu, nu_max - nu)`` of homogeneous shear at ``pressure`` above logit ``z_low``,
    by bisection in logit(nu / nu_max) (the pressure grows towards packing there)."""
    nu_max = model[1]
    lo, hi = z_low, 40.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        nu, gap = core.logistic(mid, nu_max)
        c = core.local(model, fns, nu, gap)
        temp = d_rate_sq * c[2] / c[4] if c[4] > 0.0 else t_fallback
        if rho * temp * c[1] + c[5] > pressure:
            hi = mid
        else:
            lo = mid
        if hi - lo < 1e-13 * max(1.0, abs(mid)):
            break
    return core.logistic(0.5 * (lo + hi), nu_max)


@njit(cache=True)
def _fractions(model, fns, rho, temp, pressure, out, gap):
    for i in range(temp.size):
        out[i], gap[i] = core.fraction_at_pressure(model, fns, rho, temp[i], pressure)
