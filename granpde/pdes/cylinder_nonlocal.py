r"""The nonlocal fluidity family in an (r, z) cell: compiled kernel, numpy twin, PDE class.

Unknowns per cell: :math:`u_\theta` and the granular fluidity :math:`g` [1/s]. The
pressure is hydrostatic, :math:`p = p_{top} + \phi\rho_s g (H - z)` (the scene's
constant fraction :math:`\phi`, :func:`granpde.core.hydrostatic_pressure`). With the flow
rule :math:`\dot\gamma = g\mu` the viscosity is :math:`p/g`, so each face carries the
stress :math:`\tau_n = p\,\dot\gamma_n/g_f` of its own rate (:math:`r\partial_r(u/r)` on
r-faces, :math:`\partial_z u` on z-faces) and needs no transverse rate; :math:`g_f` is the
mean of the two cells' fluidities, the wall cell's at a wall.

* Momentum in torque-flux form (:mod:`.cylinder_common`): :math:`G = r^2\tau_{r\theta}`,
  :math:`F = \tau_{\theta z}`, :math:`\rho_s\phi\,\partial_t u = \Delta_r G/(r^2h_r) +
  \Delta_z F/h_z`; walls no slip, frictionless, or the axis.
* Stress ratio of a cell: :math:`\mu = (\tau_{r\theta}^2 + \tau_{\theta z}^2)^{1/2}/p`,
  :math:`\tau_{r\theta}` the mean of its r-faces' :math:`G/r_c^2`, :math:`\tau_{\theta z}`
  the mean of its z-faces' F.
* Fluidity, the steady equation without its pole (:mod:`granpde.closures.nonlocal_fluidity`)
  relaxed over the local inertial time :math:`t_0 = d/\sqrt{p/\rho_s}`:
  :math:`t_0\,\partial_t g = (A d)^2[\Delta_r(r\partial_r g)/(r h_r) + \Delta_z(\partial_z g)
  /h_z] - m(\mu)(g - g_{loc}(\mu, p))`. At each wall face the fluidity condition of its
  patch: ``zero_flux`` (the default, Henann and Kamrin's) or ``local`` (the wall value is
  the local fluidity of the wall cell, :math:`g_w = g_{loc}(\mu, p)`, imposed half a cell
  away).

On a z-uniform state without gravity, with frictionless floor and lid, every layer is the
radial cell of :mod:`granpde.pdes.nonlocal_couette`. The kernel is module-level and
compiled once; the scene reaches it as run-time data (``a``, ``b`` of
:mod:`.cylinder_common`; ``c`` its wall table followed by one fluidity code per boundary
face, in the same order).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import core
from ..closures.runtime import compiled_on_use
from ..scenes.cylinder import FLUIDITY_CONDITIONS, Cylinder
from .cylinder import CylinderPDE
from .cylinder_common import (
    AXIS,
    MODEL,
    NC,
    PARAMS,
    boundary_faces,
    cell_rates,
    momentum_rates,
    r_face_rate,
    unpack,
    wall_row,
    wall_table,
    z_face_rate,
)
from .spec import RATES, FieldSpec, SteadySpec

FIELDS = ("u_theta", "fluidity")
#: rows of the r-face and z-face arrays the kernel fills
ROWS = ("torque", "shear_rate", "viscosity", "fluidity_flux")
#: codes of the wall fluidity conditions, in the order of FLUIDITY_CONDITIONS
ZERO_FLUX, LOCAL = range(len(FLUIDITY_CONDITIONS))
#: the fluidity of the rigid zones, of the flow rule's floor g_min: the fluidity equation
#: relaxes to g_loc + REST g_min, so where g_loc = 0 the fluidity decays over xi to about
#: REST g_min (far below g_min, where it no longer changes the flow) instead of to 1e-30
#: and less, which the solver's steps, bounded in log g, would have to walk down to
REST = 1e-6
#: the first guess's fluidity floor, of the drive's shear rate V / gap
GUESS_FLOOR = 1e-6
#: relative finite-difference step of the Jacobian: in a rigid zone the viscosity is
#: p / g_min, so the default step (1.5e-8 of V) would move the stress ratio there by
#: ~1e-3, across the kink of the fluidity equation at mu_s
DIFFERENCE_STEP = 1e-10
#: diagonal pivot threshold of the sparse direct solve: in a rigid zone a cell's fluidity
#: equation depends on its neighbours' velocities (through the stress ratio) up to ~1e6
#: times more strongly than on its own fluidity, and partial pivoting leaves the
#: fill-reducing order (measured on 128 x 64 near the solution: 4.9x the fill of the
#: order); diagonal pivots unless one is 1e-8 of its row's largest entry solve that
#: system as accurately as partial pivoting (2e-9 relative residual: its conditioning)
PIVOT_THRESHOLD = 1e-8
#: :attr:`NonlocalCylinderPDE.residual_floor` in units of its estimate
FLOOR_FACTOR = 100.0


def fluidity_codes(scene: Cylinder) -> np.ndarray:
    """One fluidity-condition code per boundary face (inner, outer, bottom, top; the axis's
    faces zero flux)."""
    codes = []
    for _, index in boundary_faces(scene):
        codes.extend(ZERO_FLUX if k < 0 else
                     FLUIDITY_CONDITIONS.index(scene.patches[k].wall.fluidity) for k in index)
    return np.array(codes, dtype=float)


def kernel_walls(scene: Cylinder) -> np.ndarray:
    """``c`` of the kernel: the wall table, then the fluidity codes."""
    return np.concatenate([wall_table(scene), fluidity_codes(scene)])


@njit(cache=True)
def _face_code(c, side, k, nr, nz):
    start = side * nz if side < 2 else 2 * nz + (side - 2) * nr
    return int(c[NC * 2 * (nr + nz) + start + k])


@njit(cache=True)
def _momentum(u, g, fr, fz, a, b, c):
    """Rows torque, shear rate and viscosity of every face."""
    nr, nz, hr, hz, r_c, r_f = unpack(a, b)
    rho, frac, grav, p_top, floor, height = b[4], b[9], b[6], b[7], b[11], b[12]
    z_c, z_f = a[2 * nr + 1:2 * nr + 1 + nz], a[2 * nr + 1 + nz:]
    for i in range(nr + 1):
        for j in range(nz):
            rate = r_face_rate(u, c, r_c, r_f, hr, i, j)
            g_f = 0.5 * (g[i - 1, j] + g[i, j]) if 0 < i < nr else g[min(i, nr - 1), j]
            eta = core.hydrostatic_pressure(p_top, rho, frac, grav, height - z_c[j]) / (
                g_f + floor)
            fr[0, i, j] = r_f[i] ** 2 * eta * rate
            fr[1, i, j], fr[2, i, j] = rate, eta
    for i in range(nr):
        for j in range(nz + 1):
            rate = z_face_rate(u, c, r_c, r_f, hz, i, j)
            g_f = 0.5 * (g[i, j - 1] + g[i, j]) if 0 < j < nz else g[i, min(j, nz - 1)]
            eta = core.hydrostatic_pressure(p_top, rho, frac, grav, height - z_f[j]) / (
                g_f + floor)
            fz[0, i, j] = eta * rate
            fz[1, i, j], fz[2, i, j] = rate, eta


@njit(cache=True)
def stress_ratios(fr, fz, a, b, mu, p):
    """The cells' stress ratio ``mu`` and pressure ``p`` (N_r, N_z) from the face rows."""
    nr, nz, _, _, r_c, _ = unpack(a, b)
    rho, frac, grav, p_top, height = b[4], b[9], b[6], b[7], b[12]
    z_c = a[2 * nr + 1:2 * nr + 1 + nz]
    for i in range(nr):
        for j in range(nz):
            p[i, j] = core.hydrostatic_pressure(p_top, rho, frac, grav, height - z_c[j])
            t_r = 0.5 * (fr[0, i, j] + fr[0, i + 1, j]) / r_c[i] ** 2
            t_z = 0.5 * (fz[0, i, j] + fz[0, i, j + 1])
            mu[i, j] = math.sqrt(t_r * t_r + t_z * t_z) / p[i, j]


@njit(cache=True)
def _wall_flux(c, side, k, nr, nz, g_cell, mu, p, rho, d, model, coop, h):
    """The fluidity flux (A d)^2 dg/dn into the material through a wall face."""
    if _face_code(c, side, k, nr, nz) != LOCAL or int(wall_row(c, side, k, nr, nz)[1]) == AXIS:
        return 0.0
    g_wall = core.fluidity(model, p, rho, d, mu)[0]
    return coop * 2.0 * (g_wall - g_cell) / h


@njit(cache=True)
def fluxes(data, fr, fz, mu, p, a, b, c):
    """Fill the face rows :data:`ROWS` (r-faces ``fr`` (4, N_r + 1, N_z), z-faces ``fz``
    (4, N_r, N_z + 1); the fluidity flux r (A d)^2 dg/dr and (A d)^2 dg/dz, positive along
    +r and +z) and the cells' stress ratio ``mu`` and pressure ``p``."""
    nr, nz, hr, hz, _, r_f = unpack(a, b)
    rho, d = b[4], b[5]
    model = b[MODEL:]
    coop = (core.closure_parameters(model, core.NONLOCAL_FLUIDITY)[2] * d) ** 2
    u, g = data[0].reshape((nr, nz)), data[1].reshape((nr, nz))
    _momentum(u, g, fr, fz, a, b, c)
    stress_ratios(fr, fz, a, b, mu, p)
    for j in range(nz):
        for i in range(1, nr):
            fr[3, i, j] = r_f[i] * coop * (g[i, j] - g[i - 1, j]) / hr
        fr[3, 0, j] = -r_f[0] * _wall_flux(c, 0, j, nr, nz, g[0, j], mu[0, j], p[0, j], rho,
                                           d, model, coop, hr)
        fr[3, nr, j] = r_f[nr] * _wall_flux(c, 1, j, nr, nz, g[nr - 1, j], mu[nr - 1, j],
                                            p[nr - 1, j], rho, d, model, coop, hr)
    for i in range(nr):
        for j in range(1, nz):
            fz[3, i, j] = coop * (g[i, j] - g[i, j - 1]) / hz
        fz[3, i, 0] = -_wall_flux(c, 2, i, nr, nz, g[i, 0], mu[i, 0], p[i, 0], rho, d, model,
                                  coop, hz)
        fz[3, i, nz] = _wall_flux(c, 3, i, nr, nz, g[i, nz - 1], mu[i, nz - 1], p[i, nz - 1],
                                  rho, d, model, coop, hz)


@njit(cache=True)
def _rates(data, out, a, b, c):
    nr, nz, hr, hz, r_c, _ = unpack(a, b)
    rho, d = b[4], b[5]
    model = b[MODEL:]
    fr = np.empty((len(ROWS), nr + 1, nz))
    fz = np.empty((len(ROWS), nr, nz + 1))
    mu, p = np.empty((nr, nz)), np.empty((nr, nz))
    fluxes(data, fr, fz, mu, p, a, b, c)
    momentum_rates(fr[0], fz[0], r_c, hr, hz, np.full((nr, nz), rho * b[9]),
                   out[0].reshape((nr, nz)))
    g = data[1].reshape((nr, nz))
    dg = out[1].reshape((nr, nz))
    rest = REST * b[11]
    for i in range(nr):
        for j in range(nz):
            g_loc, m = core.fluidity(model, p[i, j], rho, d, mu[i, j])
            g_loc += rest
            lap = ((fr[3, i + 1, j] - fr[3, i, j]) / (r_c[i] * hr)
                   + (fz[3, i, j + 1] - fz[3, i, j]) / hz)
            dg[i, j] = (lap - m * (g[i, j] - g_loc)) * math.sqrt(p[i, j] / rho) / d


@compiled_on_use(RATES)
def rates(data, out, a, b, c, w, fns):
    """The nonlocal (r, z) cell's right-hand side (a :data:`~granpde.pdes.spec.RATES`
    function; NaN rates where it fails)."""
    try:
        _rates(data, out, a, b, c)
    except Exception:
        out[:] = np.nan


class NonlocalCylinderPDE(CylinderPDE):
    """Azimuthal flow u_theta(r, z) and fluidity g(r, z) of the nonlocal family."""

    def __init__(self, scene: Cylinder):
        if scene.model.family != "nonlocal":
            msg = f"NonlocalCylinderPDE needs a nonlocal model, got {scene.model.family!r}"
            raise ValueError(msg)
        if not scene.model["nonlocal_fluidity"].par[2] > 0.0:
            msg = ("A = 0 is the local limit, where the fluidity vanishes in static zones: "
                   "use the mu_i family (or A > 0)")
            raise ValueError(msg)
        super().__init__(scene)
        self.fields = FIELDS
        self.b[PARAMS.index("reg")] = scene.regularisation
        self.walls = kernel_walls(scene)

    @property
    def kernel(self):
        return None

    def rate_kernel(self):
        return rates.get(), (self.a, self.b, self.walls, np.zeros(0)), \
            self.scene.model.runtime[1]

    def rates(self, data: np.ndarray) -> np.ndarray:
        data = np.ascontiguousarray(data, dtype=float)
        out = np.empty((2, data.shape[1]))
        _rates(data, out, self.a, self.b, self.walls)
        return out

    def fluxes(self, data: np.ndarray) -> dict:
        """Face rows ``r``, ``z`` (dicts of :data:`ROWS`), the cells' ``pressure`` and
        ``stress_ratio`` (N_r, N_z); ``walls`` None."""
        data = np.ascontiguousarray(data, dtype=float).reshape(2, -1)
        nr, nz = self.scene.shape
        fr, fz = np.empty((len(ROWS), nr + 1, nz)), np.empty((len(ROWS), nr, nz + 1))
        mu, p = np.empty((nr, nz)), np.empty((nr, nz))
        fluxes(data, fr, fz, mu, p, self.a, self.b, self.walls)
        return {"r": dict(zip(ROWS, fr, strict=True)), "z": dict(zip(ROWS, fz, strict=True)),
                "walls": None, "pressure": p, "stress_ratio": mu}

    @property
    def time_scale(self) -> float:
        """The time in which the cell's typical stress mu_s p moves the material at the
        drive's speed V [s] (as for the viscous families)."""
        s = self.scene
        mu_s = s.model["nonlocal_fluidity"].par[0]
        stress = mu_s * float(np.mean(self.hydrostatic_pressure()))
        return s.density * s.hydrostatic_fraction * s.gap * s.speed_scale / stress

    @property
    def residual_floor(self) -> float:
        """The round-off floor of the momentum residual: in a rigid zone the stress is the
        viscosity p / g_min times a shear rate that is a difference of nearly equal
        angular velocities, so the residual cannot fall below about
        eps (V / g_min) gap / h^2 (h the smaller cell size; measured: solves of
        Fenistein's cell stall at up to 50 times that from 8 x 8 to 128 x 64, Henann's
        annular cell converges below it). Returns 100 times it: the residual below which
        :func:`~granpde.analysis.cylinder.solve_cylinder` accepts a stalled solve (if above
        the solver's default)."""
        s = self.scene
        h = min(s.gap / s.cells_r, s.height / s.cells_z)
        return FLOOR_FACTOR * np.finfo(float).eps * s.speed_scale / s.regularisation * s.gap \
            / h**2

    def steady_spec(self) -> SteadySpec:
        """u scaled by the drive's speed, g by its logarithm; a 5-point cross stencil."""
        return SteadySpec(fields=(FieldSpec("u_theta", scale=self.scene.speed_scale),
                                  FieldSpec("fluidity", transform="log")),
                          time_scale=self.time_scale, cross=True,
                          difference_step=DIFFERENCE_STEP, pivot_threshold=PIVOT_THRESHOLD)

    def initial_data(self, u: np.ndarray | None = None) -> np.ndarray:
        """``u`` (default: the boundary speeds interpolated) and the fluidity its shear rate
        asks for at the static stress ratio, g = |shear rate| / mu_s (at least
        :data:`GUESS_FLOOR` V / gap)."""
        s = self.scene
        u = self._interpolated_speed() if u is None else np.asarray(u, dtype=float)
        u = u.reshape(s.shape)
        rate_r, rate_z = np.zeros(s.shape), np.zeros(s.shape)
        cell_rates(u, self.r, s.gap / s.cells_r, s.height / s.cells_z, rate_r, rate_z)
        rate = np.maximum(np.hypot(rate_r, rate_z), GUESS_FLOOR * s.speed_scale / s.gap)
        mu_s = s.model["nonlocal_fluidity"].par[0]
        return np.array([u.ravel(), (rate / mu_s).ravel()])

    def improve_guess(self, data: np.ndarray) -> np.ndarray | None:
        """``data`` with velocity and fluidity made to fit each other, or None where that
        is no better (:func:`~.cylinder_nonlocal_guess.alternate`)."""
        from .cylinder_nonlocal_guess import alternate

        return alternate(self, data)

    def evolution_rate(self, state, t=0):
        from pde import FieldCollection, ScalarField

        from .cylinder_nonlocal_twin import nonlocal_rates

        u, g = (np.asarray(f.data, dtype=float) for f in state)
        return FieldCollection([ScalarField(self.grid, x, label=n)
                                for n, x in zip(self.fields, nonlocal_rates(self, u, g),
                                                strict=True)])
