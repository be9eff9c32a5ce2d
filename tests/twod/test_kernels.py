"""The (r, z) kernels: compiled against the numpy twin, against the radial Couette kernel on
z-uniform states, and the truncation order of the momentum and energy operators."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from granpde import core, models
from granpde.pdes.couette import CouettePDE
from granpde.pdes.cylinder import CylinderPDE
from granpde.scenes.couette import Couette, Wall
from granpde.scenes.cylinder import CellWall, Patch

from . import HOT, JJ, SLIP, kinetic_cell

KINETIC = ("ktgf", "ktgf_friction", "divergence")
HEATED = models.ktgf_friction(frictional_heating=True)


def _perturbed(pde, seed):
    rng = np.random.default_rng(seed)
    x = pde.initial_data().copy()
    x[0] *= 1.0 + 0.3 * rng.standard_normal(x.shape[1])
    if pde.kinetic:
        x[1] *= np.exp(0.5 * rng.standard_normal(x.shape[1]))
        x[2] = pde.scene.model.nu_max / (1.0 + np.exp(-(np.log(x[2] / (pde.scene.model.nu_max
                                                                       - x[2]))
                                                        + 0.5 * rng.standard_normal(x.shape[1]))))
    return x


def _scenes():
    yield kinetic_cell("ktgf", inner=JJ, bottom=HOT)
    yield kinetic_cell("ktgf_friction", inner=JJ, outer=HOT, bottom=CellWall(), top=CellWall())
    yield kinetic_cell("ktgf_friction", inner=JJ, bottom=JJ, p_top=2000.0).with_(model=HEATED)
    yield kinetic_cell("divergence", bottom=JJ)
    yield kinetic_cell("mu_i", bottom=CellWall())
    yield kinetic_cell("newtonian", p_top=0.0)
    base = kinetic_cell("ktgf")
    full = (Patch("outer", 0.0, base.height, 10.0, HOT),
            Patch("bottom", 0.0, base.r_outer, 0.0, JJ), Patch("top", 0.0, base.r_outer, 0.0, SLIP))
    yield base.with_(r_inner=0.0, patches=full)  # a full cylinder: the axis


@pytest.mark.parametrize("scene", list(_scenes()), ids=lambda s: f"{s.model.family}-"
                         f"{'axis' if s.axis else 'annulus'}"
                         f"{'-heated' if s.model.options.get('frictional_heating') else ''}")
def test_kernel_equals_numpy_twin(scene):
    pde = CylinderPDE(scene)
    for seed in range(2):
        x = _perturbed(pde, seed)
        fast = pde.rates(x)
        slow = pde.evolution_rate(pde.state_from_arrays(*x)).data.reshape(fast.shape)
        scale = np.abs(slow).max(axis=1, keepdims=True)
        np.testing.assert_allclose(fast / scale, slow / scale, rtol=0, atol=1e-9)


@pytest.mark.parametrize("family", [*KINETIC, "heated"])
def test_z_uniform_rates_equal_the_radial_kernel(family):
    """Frictionless floor and lid, no gravity: every layer is the radial Couette cell. The
    u and T rates agree to round-off; the nu rates do not, by design: the radial cell's
    solids flow radially (its steady state the radial balance dp/dr = 0), the (r, z)
    cell's vertically (the column balance dp/dz = -rho nu g = 0), so on a z-uniform state
    the (r, z) nu rate is the lid outlet's alone, in the top row."""
    walls = {"inner": JJ, "outer": HOT}
    scene = kinetic_cell("ktgf_friction" if family == "heated" else family, gravity=0.0,
                         bottom=SLIP, cells_r=12, cells_z=4, **walls)
    if family == "heated":  # frictional work heats: both kernels, the same switch
        scene = scene.with_(model=HEATED)
    radial = Couette(scene.model, scene.r_inner, scene.r_outer, scene.speed_scale, scene.diameter,
                     scene.density, pressure=scene.p_top, cells=12,
                     inner=Wall("johnson_jackson", "johnson_jackson"),
                     outer=Wall(temperature="fixed", value=1e-3))
    one, two = CouettePDE(radial), CylinderPDE(scene)
    rng = np.random.default_rng(3)
    x1 = one.initial_data()
    x1 = x1 * np.array([[1.0], [1.0], [1.0]]) + np.array([0.05, 0.0, 0.0])[:, None] * \
        rng.standard_normal(x1.shape)
    x1[1] *= np.exp(0.3 * rng.standard_normal(12))
    out1 = np.empty_like(x1)
    one.kernel.rates(np.ascontiguousarray(x1), out1)
    x2 = np.repeat(x1, 4, axis=1)  # cells i * 4 + j
    out2 = two.rates(x2).reshape(3, 12, 4)
    for k in range(2):
        np.testing.assert_allclose(out2[k], np.repeat(out1[k][:, None], 4, axis=1),
                                   rtol=1e-12, atol=1e-12 * np.abs(out1[k]).max())
    assert np.all(out2[2, :, :3] == 0.0)
    assert np.all(out2[2, :, 3] != 0.0)


def _mms_rates(family, n):
    """Interior rates of smooth fields on an n x n grid, against the continuous operator
    (its fluxes differentiated by a fourth-order central difference)."""
    m = models.build(family)
    scene = kinetic_cell(family, cells_r=n, cells_z=n, gravity=9.81, bottom=CellWall(),
                         p_top=200.0 if family != "newtonian" else 0.0)
    pde = CylinderPDE(scene)
    rr, zz = np.meshgrid(pde.r, pde.z, indexing="ij")
    w = np.pi / scene.height

    def fields(r, z):
        u = 20.0 * r * (1.0 + 0.3 * np.sin(w * z)) * (1.0 - (r - 0.05) / 0.03)
        temp = 1e-3 * (1.5 + np.cos(60 * r) * np.sin(w * z))
        nu = 0.56 + 0.03 * np.sin(90 * r) * np.cos(w * z)  # above friction onset (0.5)
        return u, temp, nu

    x = np.array([a.ravel() for a in fields(rr, zz)])[:len(pde.fields)]
    rate = pde.rates(x).reshape(len(pde.fields), n, n)
    model, fns = m.runtime
    rho, d = scene.density, scene.diameter
    eps = 1e-5

    def local(r, z):
        _, temp, nu = fields(r, z)
        ur = (fields(r + eps, z)[0] / (r + eps) - fields(r - eps, z)[0] / (r - eps)) / (2 * eps)
        uz = (fields(r, z + eps)[0] - fields(r, z - eps)[0]) / (2 * eps)
        g_r, g_z = r * ur, uz
        mag = np.hypot(g_r, g_z)
        if family == "newtonian":
            eta = m.viscosity
        elif family == "mu_i":
            p = core.hydrostatic_pressure(scene.p_top, rho, scene.hydrostatic_fraction, 9.81,
                                          scene.height - z)
            eta = _pointwise(_mu_i_viscosity, model, fns, np.broadcast_to(p, mag.shape), mag,
                             d, rho, scene.regularisation)
        else:
            c = m.coefficients(nu)
            mu = rho * d * np.sqrt(temp) * c["F_mu"]
            eta = mu + _pointwise(_frictional_viscosity, model, fns, c["p_f"], mag, 0.0, 0.0,
                                  0.0)
            kappa = rho * d * np.sqrt(temp) * c["F_kappa"]
            return eta * g_r, eta * g_z, mu * mag**2, kappa, c["F_gamma"], temp, nu
        return eta * g_r, eta * g_z

    def d_dr(f, r, z, k):
        return (-f(r + 2 * eps, z)[k] + 8 * f(r + eps, z)[k] - 8 * f(r - eps, z)[k]
                + f(r - 2 * eps, z)[k]) / (12 * eps)

    def d_dz(f, r, z, k):
        return (-f(r, z + 2 * eps)[k] + 8 * f(r, z + eps)[k] - 8 * f(r, z - eps)[k]
                + f(r, z - 2 * eps)[k]) / (12 * eps)

    def torque(r, z):
        out = local(r, z)
        return (r**2 * out[0], out[1])

    inertia = rho * (fields(rr, zz)[2] if pde.kinetic else scene.hydrostatic_fraction)
    exact = [(d_dr(torque, rr, zz, 0) / rr**2 + d_dz(torque, rr, zz, 1)) / inertia]
    if pde.kinetic:
        def heat(r, z):
            out = local(r, z)
            t = fields(r, z)[1]
            tr = (fields(r + eps, z)[1] - fields(r - eps, z)[1]) / (2 * eps)
            tz = (fields(r, z + eps)[1] - fields(r, z - eps)[1]) / (2 * eps)
            return r * out[3] * tr, out[3] * tz, t

        loc = local(rr, zz)
        source = loc[2] - rho * loc[5] ** 1.5 * loc[4] / d
        exact.append((d_dr(heat, rr, zz, 0) / rr + d_dz(heat, rr, zz, 1) + source)
                     / (1.5 * inertia))
    inner = (slice(2, -2), slice(2, -2))
    return [np.sqrt(np.mean((rate[k][inner] - e[inner]) ** 2)) / np.abs(e[inner]).max()
            for k, e in enumerate(exact)]


@njit
def _mu_i_viscosity(model, fns, p, rate, d, rho, reg):
    return core.mu_i_viscosity(model, fns, p, rate, d, rho, reg)[0]


@njit
def _frictional_viscosity(model, fns, p_f, rate, d, rho, reg):
    return core.frictional_viscosity(model, fns, p_f, rate)[0]


@njit
def _loop(f, model, fns, a, b, d, rho, reg, out):
    for i in range(a.size):
        out[i] = f(model, fns, a[i], b[i], d, rho, reg)


def _pointwise(f, model, fns, a, b, d, rho, reg):
    """f at each pair of (a, b) (compiled: no typing of the slots per call)."""
    a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    out = np.empty(a.size)
    _loop(f, model, fns, np.ascontiguousarray(a).ravel(), np.ascontiguousarray(b).ravel(),
          d, rho, reg, out)
    return out.reshape(a.shape)


@pytest.mark.parametrize("family", ["ktgf", "ktgf_friction", "divergence", "mu_i", "newtonian"])
def test_interior_operators_converge_at_second_order(family):
    """Manufactured smooth (r, z) fields: the discrete momentum (and energy) rates
    approach the continuous operator at second order away from the walls (RMS over the
    cells two or more cells from a wall)."""
    coarse, fine = _mms_rates(family, 32), _mms_rates(family, 64)
    orders = np.log2(np.array(coarse) / np.array(fine))
    assert np.all(orders > 1.75), (coarse, fine, orders)
    assert np.all(orders < 2.25), (coarse, fine, orders)
