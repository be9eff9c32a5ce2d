"""The nonlocal family in the (r, z) cells: the compiled kernel against its numpy twin, the
z-uniform cell against the 1-D nonlocal Couette solve, the walls' fluidity conditions, and
the split-bottom band (torques, position and width with the fill, width against the grid
and the rate)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import csr_matrix

from granpde import core, models
from granpde.analysis import split_bottom as sb
from granpde.analysis.couette import solve_couette
from granpde.analysis.cylinder import solve_cylinder
from granpde.pdes.cylinder_nonlocal import REST, NonlocalCylinderPDE
from granpde.scenes.couette import Couette
from granpde.scenes.cylinder import CellWall, couette_depth, split_bottom
from granpde.solvers.sparse_linear import SparseSystem
from granpde.solvers.sparse_ptc import SparseNewton

NONLOCAL = models.build("nonlocal")
SLIP = CellWall("frictionless")
LOCAL = CellWall(fluidity="local")
#: Fenistein and van Hecke's drive [rad/s] and grain diameter [m] (the split_bottom defaults)
OMEGA, D = 0.16, 3e-4


def _split(height=0.02, **kw):
    return split_bottom(NONLOCAL, **{"cells_r": 16, "cells_z": 8, "height": height, **kw})


def _scenes():
    yield _split(top=CellWall("frictionless", fluidity="local"))
    yield couette_depth(NONLOCAL, inner=LOCAL, bottom=CellWall("frictionless", fluidity="local"),
                        cells_r=12, cells_z=6)
    yield _split(r_inner=0.0)  # a full cylinder: the axis


@pytest.mark.parametrize("scene", list(_scenes()), ids=("split-local-lid", "couette-local",
                                                      "axis"))
def test_kernel_equals_numpy_twin(scene):
    pde = NonlocalCylinderPDE(scene)
    rng = np.random.default_rng(3)
    for _ in range(2):
        x = pde.initial_data().copy()
        x[0] *= 1.0 + 0.3 * rng.standard_normal(x.shape[1])
        x[1] *= np.exp(rng.standard_normal(x.shape[1]))
        fast = pde.rates(x)
        slow = pde.evolution_rate(pde.state_from_arrays(*x)).data.reshape(fast.shape)
        scale = np.abs(slow).max(axis=1, keepdims=True)
        np.testing.assert_allclose(fast / scale, slow / scale, rtol=0, atol=1e-10)


def test_nonlocal_scene_refuses_its_own_packing_and_other_families_a_fluidity_wall():
    with pytest.raises(ValueError, match="fraction does not apply to the nonlocal family"):
        _split(fraction=0.6)
    with pytest.raises(ValueError, match="needs the nonlocal family"):
        split_bottom(models.build("mu_i"), wall=LOCAL)
    with pytest.raises(ValueError, match="fluidity must be one of"):
        CellWall(fluidity="wet")


def _z_uniform(reg):
    """No gravity, frictionless floor and lid: every layer is the radial cell under the
    lid pressure; ``reg`` the fluidity floor in units of the drive's rate V / gap."""
    scene = couette_depth(NONLOCAL, gravity=0.0, p_top=100.0, bottom=SLIP, omega=0.05,
                          cells_r=32, cells_z=4)
    return scene.with_(shear_rate_reg=reg * scene.speed_scale / scene.gap)


def test_z_uniform_cell_tends_to_the_radial_nonlocal_cell_with_the_floor():
    """The 1-D nonlocal Couette solve (its own kernel, no fluidity floor) is the limit of
    the (r, z) cell as the flow rule's floor g_min -> 0; the gap closes linearly in it."""
    scene = _z_uniform(1e-3)
    radial = solve_couette(Couette(NONLOCAL, scene.r_inner, scene.r_outer, scene.speed_scale,
                                   scene.diameter, scene.density, pressure=scene.p_top,
                                   cells=32), tol=1e-11)
    gaps = []
    for reg in (1e-3, 1e-4):  # the default floor, and a tenth of it
        two = solve_cylinder(_z_uniform(reg))
        assert abs(two.torque_imbalance) < 1e-9  # the residual floor grows as 1 / g_min
        np.testing.assert_allclose(two.u_theta, np.repeat(two.u_theta[:, :1], 4, axis=1),
                                   rtol=1e-9)  # z-uniform
        gaps.append((np.abs(two.u_theta[:, 0] - radial.u_theta).max() / scene.speed_scale,
                     np.abs(two.fluidity[:, 0] / radial.fluidity - 1.0).max()))
    (u1, g1), (u2, g2) = gaps
    assert max(u1, g1) < 2e-3, gaps  # O(g_min / g): g ~ V / gap in the band
    assert 5.0 < u1 / u2 < 20.0, gaps
    assert 5.0 < g1 / g2 < 20.0, gaps


def test_henann_annular_cell_converges_to_the_tolerance():
    """Henann and Kamrin's annular cell under gravity (16 x 12 cells): no rigid zone
    holds the residual up, so the solve reaches the default tolerance (not a raised one)
    and the torques balance to round-off."""
    sol = solve_cylinder(couette_depth(NONLOCAL, cells_r=16, cells_z=12))
    assert not sol.result.stalled
    assert sol.result.residual <= 1e-10
    assert abs(sol.torque_imbalance) < 1e-11
    assert sol.torque["inner"] < 0.0  # the material holds the turning cylinder back


@pytest.fixture(scope="module")
def band():
    """The nonlocal split-bottom cell at three fills (16 x 8 cells)."""
    return {h: solve_cylinder(_split(h)) for h in (0.01, 0.02, 0.03)}


def _sources(sol):
    """Per cell: volume and m (g - g_loc - rest), the fluidity equation's sink term."""
    s, f = sol.scene, sol.pde.fluxes(sol.result.data)
    pair = np.vectorize(lambda p, mu: core.fluidity(s.model.runtime[0], p, s.density,
                                                    s.diameter, mu), otypes=[float, float])
    g_loc, m = pair(f["pressure"], f["stress_ratio"])
    volume = sol.r[:, None] * (s.gap / s.cells_r) * (s.height / s.cells_z) * np.ones(s.shape)
    return f, volume, m * (sol.fluidity - g_loc - REST * s.regularisation)


def test_zero_flux_walls_conserve_the_fluidity_source(band):
    """Zero fluidity flux at every wall: at steady state the sink m (g - g_loc) integrates
    to zero over the cell (the diffusion only moves fluidity about)."""
    sol = band[0.02]
    f, volume, sink = _sources(sol)
    for rows in (f["r"]["fluidity_flux"][[0, -1]], f["z"]["fluidity_flux"][:, [0, -1]]):
        assert np.all(rows == 0.0)
    assert abs(np.sum(volume * sink)) < 1e-8 * np.sum(volume * np.abs(sink))


def test_local_fluidity_wall_carries_the_source():
    """A ``local`` lid imposes g_loc there: fluidity flows through it, and the sink's
    integral equals that flux (Gauss over the cell)."""
    sol = solve_cylinder(_split(top=CellWall("frictionless", fluidity="local")))
    f, volume, sink = _sources(sol)
    s = sol.scene
    lid = f["z"]["fluidity_flux"][:, -1]
    assert np.abs(lid).max() > 0.0
    through = np.sum(sol.r * (s.gap / s.cells_r) * lid)
    assert abs(np.sum(volume * sink) - through) < 1e-8 * np.sum(volume * np.abs(sink))
    assert abs(through) > 1e-3 * np.sum(volume * np.abs(sink))
    assert abs(sol.torque_imbalance) < 1e-10


def test_diagonal_pivots_keep_the_order_and_solve_as_accurately(band):
    """The Newton system of the nonlocal cell at its steady state, factored in the
    nested-dissection order with the PDE's small pivot threshold and with partial pivoting:
    less fill (measured 0.66, 0.47, 0.32 of it on 16 x 8 to 64 x 32) and a residual of the
    linear solve at round-off."""
    sol = band[0.02]
    newton = SparseNewton(sol.result.problem)
    newton.residual(sol.result.unknowns)
    newton.jacobian(sol.result.unknowns)
    matrix = csr_matrix((-newton.values, newton.indices, newton.indptr))
    rhs = np.random.default_rng(0).standard_normal(matrix.shape[0])
    assert newton.system.inner.pivot == sol.pde.steady_spec().pivot_threshold < 1e-6
    fills = {}
    for pivot in (None, sol.pde.steady_spec().pivot_threshold):
        system = SparseSystem(newton.indptr, newton.indices, order=newton.system.inner.order,
                              pivot=pivot)
        system.factor(newton.values.copy(), 0.0)
        x = system.solve(rhs)
        assert np.linalg.norm(matrix @ x - rhs) < 1e-10 * np.linalg.norm(rhs)
        fills[pivot] = system.inner.lu.L.nnz + system.inner.lu.U.nnz
    assert fills[sol.pde.steady_spec().pivot_threshold] < 0.8 * fills[None], fills


def test_split_bottom_band_moves_in_and_widens_with_the_fill(band):
    """Fenistein and van Hecke's qualitative laws: erf-shaped surface profiles whose centre
    moves inward and whose width grows with the fill; the band leans inward from the split
    to the surface; the torques on the patches balance."""
    fits = {}
    for h, sol in band.items():
        assert abs(sol.torque_imbalance) <= 1e-10, sol.torque
        ratio = sol.omega / OMEGA
        fits[h] = sb.erf_fit(sol.r, ratio[:, -1])
        assert fits[h].rms < 5e-3, (h, fits[h])  # the erf form
        path = sb.band_trajectory(sol.r, ratio)
        assert np.all(np.diff(path) <= 0.0), path  # inward from floor to surface
        split = next(p.start for p in sol.scene.patches if p.label == "bottom_outer")
        assert abs(path[0] - split) < 2 * sol.scene.gap / sol.scene.cells_r, path
    centres = [fits[h].centre for h in sorted(fits)]
    widths = [fits[h].width for h in sorted(fits)]
    assert np.all(np.diff(centres) < 0), centres
    assert np.all(np.diff(widths) > 0), widths
    assert widths[0] > 5 * D  # many grains wide, not a cell or a grain


def _width(family, cells, omega):
    model = NONLOCAL if family == "nonlocal" else models.build(family)
    scene = split_bottom(model, cells_r=cells, cells_z=cells // 2, height=0.02, omega=omega)
    sol = solve_cylinder(scene)
    return sb.erf_fit(sol.r, sol.omega[:, -1] / omega).width


def test_nonlocal_width_is_set_by_xi_the_local_one_by_the_grid():
    """Slow drive (Omega / 10), 16 x 8 against 32 x 16 cells: the nonlocal width converges
    (measured: -8 % here, then -2 % at 64 x 32), the mu(I) width shrinks with the cells
    (measured 1.45 and then 1.38 per halving, about sqrt 2: the grid sets it)."""
    nonlocal_ = [_width("nonlocal", n, OMEGA / 10) for n in (16, 32)]
    local = [_width("mu_i", n, OMEGA / 10) for n in (16, 32)]
    assert abs(nonlocal_[1] / nonlocal_[0] - 1.0) < 0.12, nonlocal_
    assert local[0] / local[1] > 1.25, local


def test_nonlocal_profiles_lose_their_rate_dependence_as_the_drive_slows(band):
    """omega/Omega over the whole cell under Omega -> Omega / 10 -> Omega / 100: the
    nonlocal law is rate independent in the quasi-static limit, so the change falls with
    the rate (measured 0.021, then 0.0043: the inertial number falls tenfold a step)."""
    sols = [band[0.02]]
    for k in (1, 2):
        omega = OMEGA / 10**k
        sols.append(solve_cylinder(_split(omega=omega), initial=sols[-1]))
        assert abs(sols[-1].torque_imbalance) <= 1e-10
    ratios = [s.omega / (OMEGA / 10**k) for k, s in enumerate(sols)]
    first, second = sb.rate_change(ratios[0], ratios[1]), sb.rate_change(ratios[1], ratios[2])
    assert second < 0.5 * first, (first, second)
    assert second < 0.01


@pytest.mark.slow
def test_nonlocal_width_converges_at_second_order():
    """Three grids (16 x 8 to 64 x 32) at Omega / 10: the width's differences contract by
    about 4 (second order; measured 5.0)."""
    w = [_width("nonlocal", n, OMEGA / 10) for n in (16, 32, 64)]
    assert 3.0 < (w[0] - w[1]) / (w[1] - w[2]) < 8.0, w
