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
from pde import FieldCollection, PolarSymGrid, ScalarField
from scipy.optimize import brentq

from .._pypde import GranularPDEBase
from ..scenes.couette import JJ_FACTOR, Couette, Wall
from . import couette_high_order as high
from .couette_kernel import FACE_ROWS, Kernel, geometry
from .spec import FieldSpec, SteadySpec

FIELDS = ("u_theta", "temperature", "nu")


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
        return self.kernel.compiled[1], self.kernel.args

    def high_order_kernel(self, order: int = 4):
        """``(rates, args)`` of the steady residual of ``order`` (4 or 6,
        :mod:`.couette_high_order`)."""
        return high.compile_high_order(self.scene, order)[1], self._high_args(order)

    def _high_args(self, order: int) -> tuple:
        if order not in self._memos:
            self._memos[order] = np.zeros(high.memo_size(self.scene.cells, order))
        r_c, r_f, par, _ = self.kernel.args
        return r_c, r_f, par, self._memos[order]

    @cached_property
    def _memos(self) -> dict:
        return {}

    def fluxes(self, data, faces, walls, order: int = 2):
        """Face rows, wall values and cell pressure of the discretisation of ``order``
        (see :class:`.couette_kernel.Kernel`)."""
        if order > 2:
            fluxes = high.compile_high_order(self.scene, order)[0]
            return fluxes(data, faces, walls, *self._high_args(order))[0]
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

    def initial_data(self, guess: str = "uniform") -> np.ndarray:
        """A first guess for the steady solver.

        ``"uniform"``: Newtonian velocity profile with the homogeneous-shear
        temperature and fraction. ``"band"``: the dense-limit shear band of
        physics.md §6.3, with sqrt(T) decaying over the length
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
        nu = s.fill if s.fill is not None else self._fraction_at_pressure(s.pressure, rate)
        temp = self._shear_temperature(nu, rate)
        if guess == "uniform" or s.model.restitution >= 1.0:
            return np.array([u, np.full_like(u, temp), np.full_like(u, nu)])
        if guess != "band":
            msg = f"unknown initial guess {guess!r}; known: uniform, band"
            raise ValueError(msg)
        return self._band_data(nu)

    def band_length(self, nu: float) -> float:
        """Dense-limit decay length of sqrt(T), d sqrt(2 F_kappa/F_gamma) [m]."""
        c = self.scene.model.coefficients(min(nu, 0.999 * self.scene.model.nu_max))
        return float(self.scene.diameter * np.sqrt(2.0 * c["F_kappa"] / c["F_gamma"]))

    def _band_data(self, nu_mean: float) -> np.ndarray:
        s = self.scene
        y = self.r - s.r_inner
        ell = self.band_length(nu_mean)
        ell_u = ell / 2.0  # the shear rate decays faster than sqrt(T)
        shape = np.exp(-y / ell_u)
        end = np.exp(-s.gap / ell_u)
        u = s.outer_speed + (s.wall_speed - s.outer_speed) * (shape - end) / (1.0 - end)
        temp = self._shear_temperature(nu_mean, s.speed_scale / ell_u) * np.exp(-2.0 * y / ell)
        if s.pressure is not None:
            nu = self._fraction_profile(temp, s.pressure)
        else:
            w = self.r / self.r.sum()
            lo, hi = 1e-12, 1e12
            for _ in range(200):  # bisection on the (log) pressure level for the fill
                mid = np.sqrt(lo * hi)
                nu = self._fraction_profile(temp, mid)
                lo, hi = (mid, hi) if w @ nu < s.fill else (lo, mid)
                if hi / lo < 1.0 + 1e-10:
                    break
        return np.array([u, temp, nu])

    def _fraction_profile(self, temp: np.ndarray, pressure: float) -> np.ndarray:
        """nu(r) with p(nu, T(r)) = pressure, by bisection (p increases with nu)."""
        s = self.scene
        nu_max = s.model.nu_max
        lo, hi = np.full_like(temp, 1e-9), np.full_like(temp, nu_max * (1.0 - 1e-12))
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            c = s.model.coefficients(mid)
            high = s.density * temp * c["F_p"] + c["p_f"] > pressure
            hi = np.where(high, mid, hi)
            lo = np.where(high, lo, mid)
        return 0.5 * (lo + hi)

    def _shear_temperature(self, nu, rate: float, c=None):
        """Homogeneous-shear temperature at fraction(s) ``nu`` (``c``: their coefficients)."""
        s = self.scene
        c = s.model.coefficients(nu) if c is None else c
        t_fixed = [w.value for w in (s.inner, s.outer) if w.temperature == "fixed"]
        fallback = t_fixed[0] if t_fixed else (s.diameter * rate) ** 2
        gamma = np.asarray(c["F_gamma"])
        ratio = np.asarray(c["F_mu"]) / np.where(gamma > 0, gamma, 1.0)
        temp = np.where(gamma > 0, (s.diameter * rate) ** 2 * ratio, fallback)
        return float(temp) if temp.ndim == 0 else temp

    def _fraction_at_pressure(self, pressure: float, rate: float) -> float:
        """Fraction of homogeneous shear at ``pressure`` on the dense branch."""
        s = self.scene

        def excess(nu):
            c = s.model.coefficients(nu)
            return (s.density * self._shear_temperature(nu, rate, c) * c["F_p"] + c["p_f"]
                    - pressure)

        grid = np.linspace(0.01, s.model.nu_max * (1.0 - 1e-6), 400)
        ex = excess(grid)
        up = np.nonzero((ex[:-1] < 0) & (ex[1:] >= 0))[0]
        if up.size:
            return brentq(excess, grid[up[-1]], grid[up[-1] + 1], xtol=1e-12)
        return float(grid[-1] if ex[-1] < 0 else grid[np.argmin(ex)])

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
            exact_block=(0, self.kernel.compiled[2]) if s.model.has_friction and order == 2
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
        """Face fluxes, wall values and cell pressure, as in the compiled kernel."""
        s, m = self.scene, self.scene.model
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
        faces["torque"][1:-1] = rf[1:-1] ** 2 * (mu * rate + tau_f)
        faces["heating"][1:-1] = mu * rate**2
        faces["friction_work"][1:-1] = tau_f * rate
        faces["shear_rate"][1:-1] = rate
        faces["heat_flux"][1:-1] = rf[1:-1] * rho * d * np.sqrt(tf) * cf["F_kappa"] * np.diff(
            temp) / h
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
            z = np.log(nu[[i0, i1]] / (nu_max - nu[[i0, i1]]))
            nw = nu_max / (1.0 + np.exp(-(1.5 * z[0] - 0.5 * z[1])))
            tw = wall.value if wall.temperature == "fixed" else temp[i0] ** 1.5 / temp[i1] ** 0.5
            cw = {key: float(v) for key, v in m.coefficients(nw).items()}
            mu_w = rho * d * math.sqrt(tw) * cw["F_mu"]
            k_jj = JJ_FACTOR * wall.specularity * rho * nw * cw["g0"] * math.sqrt(tw) / (6 * nu_max)
            wrate = self._wall_shear_rate(wall, k_jj, slip_arg, mu_w, cw["p_f"])
            u_slip = abs(slip_arg - 0.5 * h * wrate) if wall.slips else 0.0
            tau_f = float(self._frictional_stress(np.array([cw["p_f"]]), np.array([wrate]))[0])
            faces["torque"][k] = rf[k] ** 2 * (mu_w * wrate + tau_f)
            faces["heating"][k] = mu_w * wrate**2
            faces["friction_work"][k] = tau_f * wrate
            faces["shear_rate"][k] = wrate
            if wall.temperature == "fixed":
                kappa = rho * d * math.sqrt(tw) * cw["F_kappa"]
                faces["heat_flux"][k] = -sgn * rf[k] * kappa * 2.0 * (temp[i0] - tw) / h
            elif wall.temperature == "johnson_jackson":
                loss = JJ_FACTOR * (1 - wall.wall_restitution**2) * rho * nw * cw["g0"] * (
                    tw**1.5 / (4 * nu_max))
                faces["heat_flux"][k] = sgn * rf[k] * (k_jj * u_slip**2 - loss)
            walls[side] = {"slip_speed": u_slip, "temperature": tw, "nu": nw}
        if s.pressure is not None:
            mob = s.radial_mobility * d / np.sqrt(rho * 0.5 * (p[-1] + s.pressure))
            faces["solids_flux"][-1] = -rf[-1] * nu[-1] * mob * (
                2.0 * (s.pressure - p[-1]) / h - cen * rho * nu[-1] * u[-1] ** 2 / r[-1])
        return faces, walls, p

    def _frictional_stress(self, p_f, rate):
        m = self.scene.model
        if not m.has_friction:
            return np.zeros_like(rate)
        ch = m["frictional_viscosity"]
        return np.array([ch.closure.func(a, b, ch.array) * b for a, b in zip(p_f, rate,
                                                                             strict=True)])

    def _wall_shear_rate(self, wall: Wall, k_jj, s, mu, p_f):
        h = self.h
        if not wall.slips:
            return 2.0 * s / h
        guess = k_jj * s / (mu + 0.5 * k_jj * h)
        if not self.scene.model.has_friction or p_f == 0.0 or guess == 0.0:
            return guess

        def balance(x):
            tau_f = float(self._frictional_stress(np.array([p_f]), np.array([x]))[0])
            return mu * x + tau_f + 0.5 * k_jj * h * x - k_jj * s

        return brentq(balance, min(0.0, guess), max(0.0, guess), xtol=1e-300, rtol=1e-15)
