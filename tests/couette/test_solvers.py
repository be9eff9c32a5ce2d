"""Solvers on the Couette cell and on a user's own py-pde PDE: transient conservation,
transient-to-steady agreement, failure reports, physical admissibility, warm starts."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba.core.errors import NumbaExperimentalFeatureWarning
from pde import FieldCollection, MemoryStorage, PDEBase, PolarSymGrid, ScalarField
from pde.trackers import SteadyStateTracker

from granpde import io
from granpde.analysis.couette import solve_couette
from granpde.pdes.couette import FIELDS, CouettePDE
from granpde.solvers import SteadyStateError, solve_steady
from granpde.solvers.banded import BandedLU
from granpde.solvers.continuation import refine, sweep
from granpde.solvers.steady import SteadyProblem
from granpde.testing import strategies as gst

from . import R_IN, SCENES, D, area_weights, inventory

# --- the generic steady solver on a user's PDE -------------------------------------------

R_I, R_O = 0.5, 1.5
BC = {"inner": {"derivative": 0.0}, "outer": {"value": 0.0}}


def _faces(grid):
    ((r_in, r_out),) = grid.axes_bounds
    n = grid.shape[0]
    h = (r_out - r_in) / n
    return n, h, grid.axes_coords[0], r_in + h * np.arange(n + 1)


class SourcePDE(PDEBase):
    """dc/dt = laplace(c) + 1 on an annulus, zero flux inside, c = 0 outside.

    ``evolution_rate`` uses py-pde's operator; the compiled rate is the same finite-volume
    scheme written out (so the consistency check compares two implementations).
    """

    def evolution_rate(self, state, t=0):
        return FieldCollection([state[0].laplace(BC) + 1.0])

    def make_evolution_rate(self, state, backend):
        n, h, r_c, r_f = _faces(state.grid)

        def rhs(data, t):
            c = data[0]
            flux = np.zeros(n + 1)  # r dc/dr on the faces; zero at the inner wall
            for k in range(1, n):
                flux[k] = r_f[k] * (c[k] - c[k - 1]) / h
            flux[n] = r_f[n] * 2.0 * (0.0 - c[n - 1]) / h
            out = np.empty_like(data)
            for i in range(n):
                out[0, i] = (flux[i + 1] - flux[i]) / (r_c[i] * h) + 1.0
            return out

        return rhs


class ScalarSourcePDE(PDEBase):
    """The same PDE on a ScalarField state, the usual form of a py-pde PDE."""

    def evolution_rate(self, state, t=0):
        return state.laplace(BC) + 1.0

    def make_evolution_rate(self, state, backend):
        n, h, r_c, r_f = _faces(state.grid)

        def rhs(c, t):
            flux = np.zeros(n + 1)
            for k in range(1, n):
                flux[k] = r_f[k] * (c[k] - c[k - 1]) / h
            flux[n] = r_f[n] * 2.0 * (0.0 - c[n - 1]) / h
            out = np.empty_like(c)
            for i in range(n):
                out[i] = (flux[i + 1] - flux[i]) / (r_c[i] * h) + 1.0
            return out

        return rhs


def source_exact(r):
    return (R_O**2 - r**2) / 4 + (R_I**2 / 2) * np.log(r / R_O)


@pytest.fixture(scope="module")
def user_pde_solutions():
    """solve_steady on SourcePDE for 32, 64, 128 cells (each grid compiles its own rhs)."""
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NumbaExperimentalFeatureWarning)
        for n in (32, 64, 128):
            grid = PolarSymGrid((R_I, R_O), n)
            out[n] = solve_steady(SourcePDE(), FieldCollection([ScalarField(grid, 0.1)]))
    return out


def test_user_pde_compiled_rate_matches_py_pde_operator():
    grid = PolarSymGrid((R_I, R_O), 32)
    eq = SourcePDE()
    probe = FieldCollection([ScalarField.random_uniform(grid, 0.0, 1.0,
                                                        rng=np.random.default_rng(0))])
    assert eq.determine_backend(probe).name == "numba"
    eq.check_rhs_consistency(eq.make_pde_rhs(probe, backend="numba"), probe, tol=1e-10)


def test_steady_solver_on_a_user_pde_is_second_order(user_pde_solutions):
    errors = []
    for result in user_pde_solutions.values():
        assert result.residual < 1e-8
        r = result.state.grid.axes_coords[0]
        errors.append(np.max(np.abs(result.state.data[0] - source_exact(r))))
    errors = np.array(errors)
    assert errors[-1] < 2e-5 * np.max(source_exact(np.linspace(R_I, R_O, 50)))
    order = np.log2(errors[:-1] / errors[1:])
    assert np.all(np.abs(order - 2.0) < 0.1), order


@pytest.mark.filterwarnings("ignore::numba.core.errors.NumbaExperimentalFeatureWarning")
def test_steady_solver_on_a_scalar_field_pde(user_pde_solutions):
    """A ScalarField state (the usual py-pde PDE) gives the FieldCollection answer."""
    grid = PolarSymGrid((R_I, R_O), 32)
    result = solve_steady(ScalarSourcePDE(), ScalarField(grid, 0.1))
    assert isinstance(result.state, ScalarField)
    assert result.residual < 1e-8
    np.testing.assert_allclose(result.state.data, user_pde_solutions[32].state.data[0],
                               rtol=1e-10, atol=1e-12)


# --- transients --------------------------------------------------------------------------

TRANSIENT = ("ktgf/jj/jj/fill/centrifugal", "friction/no-slip/adiabatic/fill")


def _start(pde):
    """A non-uniform start: Newtonian u, T and nu modulated across the gap, holding the
    scene's fill (so that its steady state is the one solve_steady finds)."""
    base = pde.initial_state().data
    x = np.linspace(0.0, 1.0, pde.scene.cells)
    nu = base[2] * (1.0 + 0.06 * np.cos(7 * x))
    w = area_weights(pde)
    nu *= pde.scene.fill / (w @ nu / w.sum())
    return pde.state_from_arrays(base[0], base[1] * np.exp(0.5 * np.sin(5 * x)), nu)


@pytest.mark.parametrize("name", TRANSIENT)
def test_implicit_transient_conserves_inventory(name):
    pde = CouettePDE(SCENES[name].with_(cells=32))
    start = _start(pde)
    inv0 = inventory(pde, start.data[2])
    storage = MemoryStorage()
    out = pde.solve(start, t_range=0.02, dt=1e-6, solver="granpde-implicit",
                    tracker=[storage.tracker(0.005)])
    assert pde.diagnostics["solver"]["steps"] > 5
    assert len(storage) == 5
    for frame in storage:
        assert np.all(frame.data[1] > 0)
        assert np.all((frame.data[2] > 0) & (frame.data[2] < pde.scene.model.nu_max))
        assert inventory(pde, frame.data[2]) == pytest.approx(inv0, rel=1e-13, abs=0)
    assert np.max(np.abs(out.data[2] - start.data[2])) > 1e-3  # nu did redistribute


def test_long_implicit_transient_lands_on_the_steady_state():
    """Newton time stepping to a stationary state (py-pde's SteadyStateTracker stops it)
    ends on solve_steady's solution."""
    pde = CouettePDE(SCENES["ktgf/jj/jj/fill/centrifugal"].with_(cells=32))
    start = _start(pde)

    def rate(data, t):
        out = np.empty_like(data)
        pde.kernel.rates(np.ascontiguousarray(data), out)
        return out

    tracker = SteadyStateTracker(1.0, atol=1e-14, rtol=1e-8, evolution_rate=rate)
    final, info = pde.solve(start, t_range=1e4, dt=1e-6, solver="granpde-implicit",
                            tracker=[tracker], ret_info=True)
    assert info["controller"]["stop_reason"] == "Reached stationary state"
    assert info["controller"]["t_final"] < 1e3
    steady = solve_steady(pde, start, tol=1e-12)
    scale = np.max(np.abs(steady.state.data), axis=1)
    err = np.max(np.abs(final.data - steady.state.data), axis=1) / scale
    assert np.all(err < 1e-8), err
    assert inventory(pde, final.data[2]) == pytest.approx(inventory(pde, start.data[2]),
                                                          rel=1e-13)


# --- failures and admissibility ----------------------------------------------------------


def test_max_iter_one_raises_with_diagnostics():
    pde = CouettePDE(SCENES["divergence/no-slip/adiabatic/fill"])
    start = pde.initial_state()
    with pytest.raises(SteadyStateError) as caught:
        solve_steady(pde, start, max_iter=1)
    err = caught.value
    field, cell = err.worst
    assert field in FIELDS
    assert 0 <= cell < pde.scene.cells
    assert f"{field} at cell {cell}" in str(err)
    # the residual history: the start, then one step, both finite and named in the message
    assert len(err.history) == 2
    assert all(np.isfinite(err.history))
    prob = SteadyProblem(pde, start)
    prob.residual(prob.transforms.to_y(np.asarray(start.data)))
    assert err.history[0] == pytest.approx(float(np.max(np.abs(prob.scaled))), rel=1e-12)
    assert f"{err.history[-1]:.3g}" in str(err)
    assert err.history[-1] > 1e-8


STRUCTURES = list(SCENES)


@st.composite
def couette_scenes(draw):
    """Scenes of the shared structures with drawn speeds, gaps, fills, pressures, grids."""
    base = SCENES[draw(st.sampled_from(STRUCTURES))]
    changes = {
        "wall_speed": draw(gst.log_uniform(0.01, 10.0)),
        "r_outer": R_IN + D * draw(st.floats(5.0, 15.0)),
        "cells": draw(st.sampled_from([24, 48])),
        "centrifugal": draw(st.booleans()),
    }
    if base.outer_speed:
        changes["outer_speed"] = -0.3 * changes["wall_speed"]
    if base.fill is not None:
        changes["fill"] = draw(st.floats(0.05, 0.6))
    else:
        changes["pressure"] = draw(gst.log_uniform(1.0, 1e3))
    return base.with_(**changes)


@settings(max_examples=4, deadline=None)
@given(scenes=st.lists(couette_scenes(), min_size=8, max_size=8))
def test_returned_solutions_are_physical(scenes):
    """A solve either raises SteadyStateError or returns finite, admissible profiles;
    and most of the drawn scenes are solved (39 of 40 in a trial: a solver that failed
    on every scene must not pass)."""
    solved = 0
    for scene in scenes:
        try:
            sol = solve_couette(scene)
        except SteadyStateError:
            continue  # a reported failure is an admissible outcome
        solved += 1
        # converged, or (a solver that accepts a round-off floor) flagged as stalled
        assert sol.result.residual < 1e-8 or getattr(sol.result, "stalled", False)
        assert sol.result.residual < 1e-6
        data = sol.state.data
        assert np.all(np.isfinite(data))
        assert np.all(sol.temperature > 0)
        assert np.all((sol.nu > 0) & (sol.nu < scene.model.nu_max))
        assert np.all(np.isfinite(sol.pressure))
        assert np.all(sol.pressure > 0)
        io._clean(sol.to_dict())  # raises on NaN or inf anywhere in the result
        if scene.fill is not None:  # the inventory is a row of the residual: within tol
            assert sol.inventory() == pytest.approx(scene.fill, rel=1e-8)
    assert solved >= 6


# --- continuation and warm starts --------------------------------------------------------


def _close(a, b, rtol=1e-8):
    """Two states agree field by field, relative to each field's magnitude."""
    for name, fa, fb in zip(FIELDS, np.asarray(a.data), np.asarray(b.data), strict=True):
        np.testing.assert_allclose(fa, fb, rtol=0, atol=rtol * np.max(np.abs(fb)),
                                   err_msg=name)


def test_sweep_warm_starts_equal_cold_solves():
    base = SCENES["ktgf/jj/jj/fill/centrifugal"]
    speeds = [0.5, 1.0, 2.0, 4.0]
    results = sweep(lambda v: CouettePDE(base.with_(wall_speed=v)), speeds, tol=1e-10)
    assert [v for v, _ in results] == speeds
    for v, res in results:
        cold = solve_couette(base.with_(wall_speed=v), tol=1e-10)
        _close(res.state, cold.state)
        if v != speeds[0]:
            assert res.iterations <= cold.result.iterations


def test_sweep_over_fill_divergence():
    base = SCENES["divergence/no-slip/adiabatic/fill"]
    fills = [0.5, 0.53, 0.56]
    results = sweep(lambda f: CouettePDE(base.with_(fill=f)), fills, tol=1e-10,
                    geometric=False)
    for f, res in results:
        cold = solve_couette(base.with_(fill=f), tol=1e-10)
        _close(res.state, cold.state)
        w = cold.r * cold.pde.h
        assert float(w @ res.state.data[2] / w.sum()) == pytest.approx(f, rel=1e-12)


@pytest.mark.parametrize("name", ["ktgf/no-slip/adiabatic/fill", "friction/no-slip/adiabatic/fill",
                                  "friction/jj-fixed|fixed/pressure/centrifugal"])
def test_solve_couette_warm_start_equals_cold(name):
    """A warm start from the solution at a 10 % lower wall speed: same answer as the cold
    solve (for friction: its regularisation homotopy), in fewer iterations."""
    base = SCENES[name]
    first = solve_couette(base, tol=1e-10)
    target = base.with_(wall_speed=1.1)
    warm = solve_couette(target, initial=first, tol=1e-10)
    cold = solve_couette(target, tol=1e-10)
    _close(warm.state, cold.state, rtol=1e-8)
    assert warm.torque_per_height == pytest.approx(cold.torque_per_height, rel=1e-8)
    assert warm.result.iterations < cold.result.iterations


@pytest.mark.parametrize("name", ["ktgf/no-slip/adiabatic/fill", "friction/no-slip/adiabatic/fill"])
def test_a_warm_start_at_another_fill_equals_the_cold_solve(name):
    """Regression: with friction, every warm start at another fill collapsed at its first
    pseudo time step (its mass could only move through the last cell's nu, whose equation
    the fill row replaces); the start is now shifted onto the fill first."""
    base = SCENES[name]
    first = solve_couette(base, tol=1e-10)
    target = base.with_(fill=base.fill + 0.01)
    warm = solve_couette(target, initial=first, tol=1e-10)
    cold = solve_couette(target, tol=1e-10)
    _close(warm.state, cold.state, rtol=1e-8)
    assert warm.inventory() == pytest.approx(target.fill, rel=1e-12)


def test_a_start_is_shifted_onto_its_constraint():
    """meet_constraint: nu moved by one uniform shift of its unknown (logit nu) until the
    area-weighted mean is the target, to round-off; u and T untouched; nu inside (0, nu_max)."""
    base = SCENES["friction/no-slip/adiabatic/fill"]
    sol = solve_couette(base)
    for change in (0.04, -0.2):
        target = base.with_(fill=base.fill + change)
        pde = CouettePDE(target)
        prob = SteadyProblem(pde)
        y = prob.transforms.to_y(sol.result.data)
        before = y.copy()
        prob.meet_constraint(y)
        nu = prob.transforms.to_x(y)[0][2]
        assert inventory(pde, nu) / area_weights(pde).sum() == pytest.approx(target.fill,
                                                                               rel=1e-12)
        assert np.array_equal(y[:2], before[:2])
        assert np.ptp(y[2] - before[2]) < 1e-12
        assert nu.min() > 0.0
        assert nu.max() < target.model.nu_max


def test_friction_warm_starts_go_through_the_grid_sequence():
    """A frictional warm start is carried to the coarsest grid and sequenced up (on the
    fine grid alone its pseudo time steps crawl): the coarser levels are there, and the
    answer is the cold solve's."""
    base = SCENES["friction/no-slip/adiabatic/fill"].with_(cells=128)
    first = solve_couette(base, tol=1e-10)
    target = base.with_(wall_speed=1.3)
    warm = solve_couette(target, initial=first, tol=1e-10)
    assert [lv.unknowns.shape[1] for lv in warm.result.levels] == [32, 64]
    _close(warm.state, solve_couette(target, tol=1e-10).state, rtol=1e-8)
    on_one_grid = solve_couette(target, initial=first, coarsest=None, tol=1e-10)
    assert on_one_grid.result.levels == []
    _close(on_one_grid.state, warm.state, rtol=1e-8)


def test_friction_jj_pressure_cold_solve_at_higher_speed():
    """Regression: the cold (homotopy) solve at V = 1.5 m/s used to stall at a residual of
    1.2e-4 in temperature."""
    target = SCENES["friction/jj-fixed|fixed/pressure/centrifugal"].with_(wall_speed=1.5)
    cold = solve_couette(target, tol=1e-10)
    warm = solve_couette(target, initial=solve_couette(target.with_(wall_speed=1.0)),
                         tol=1e-10)
    _close(warm.state, cold.state, rtol=1e-8)


# --- the compiled linear algebra and grid sequencing -------------------------------------


@settings(max_examples=30)
@given(st.integers(1, 40), st.integers(0, 6), st.booleans(), st.integers(0, 2**32 - 1))
def test_banded_lu_matches_a_dense_solve(n, bw, bordered, seed):
    """Partial pivoting on random band matrices (no diagonal dominance), with and without
    a dense last row."""
    rng = np.random.default_rng(seed)
    dense = np.zeros((n, n))
    ab = np.zeros((2 * bw + 1, n))
    for i in range(n):
        for j in range(max(0, i - bw), min(n, i + bw + 1)):
            dense[i, j] = ab[bw + i - j, j] = rng.normal()
    row = rng.normal(size=n) if bordered and n > 1 else None
    if row is not None:
        dense[-1] = row
    b = rng.normal(size=n)
    if abs(np.linalg.det(dense)) < 1e-8:
        return
    x = BandedLU(ab, row).solve(b)
    np.testing.assert_allclose(dense @ x, b, atol=1e-8 * np.linalg.cond(dense))


def test_banded_lu_refuses_a_singular_matrix():
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        BandedLU(np.zeros((3, 5)))


@pytest.mark.parametrize("name", ["ktgf/no-slip/adiabatic/fill",
                                  "divergence/no-slip/adiabatic/fill",
                                  "friction/no-slip/adiabatic/fill"])
def test_grid_sequence_equals_the_one_grid_solve(name):
    scene = SCENES[name].with_(cells=96)
    seq = solve_couette(scene, tol=1e-10)
    one = solve_couette(scene, tol=1e-10, coarsest=None)
    assert [c.scene.cells for c in seq.coarser()] == [48]
    _close(seq.state, one.state, rtol=1e-8)


def test_restart_from_unknowns_is_converged_at_once():
    pde = CouettePDE(SCENES["divergence/no-slip/adiabatic/fill"])
    first = solve_steady(pde, tol=1e-10)
    again = solve_steady(pde, unknowns=first.unknowns, tol=1e-10)
    assert again.iterations == 0
    np.testing.assert_array_equal(again.unknowns, first.unknowns)
    with pytest.raises(ValueError, match="unknowns must be finite"):
        solve_steady(pde, unknowns=np.full_like(first.unknowns, np.nan))


def test_a_warm_start_given_as_data_is_the_warm_start_given_as_a_state():
    scene = SCENES["divergence/no-slip/adiabatic/fill"]
    pde = CouettePDE(scene)
    first = solve_steady(pde, tol=1e-10)
    other = CouettePDE(scene.with_(wall_speed=1.5 * scene.speed_scale))
    data = np.asarray(first.data)
    by_state = solve_steady(other, other.state_from_arrays(*data), tol=1e-10)
    by_data = solve_steady(other, data, tol=1e-10)
    assert by_data.iterations == by_state.iterations > 0
    np.testing.assert_array_equal(by_data.unknowns, by_state.unknowns)
    # steady already: no Jacobian is taken
    again = solve_steady(other, np.asarray(by_data.data), tol=1e-8)
    assert (again.iterations, again.jacobians) == (0, 0)
    with pytest.raises(ValueError, match=r"state must hold 3 fields of \d+ cells"):
        solve_steady(other, data[:, :-1])


def test_a_user_pde_refuses_a_start_given_as_an_array(user_pde_solutions):
    pde = user_pde_solutions[32].problem.pde
    with pytest.raises(ValueError, match="state as an array needs a PDE with state_from_arrays"):
        solve_steady(pde, np.zeros(8))


def test_a_failing_coarse_grid_falls_back_to_finer_ones():
    """The coarsest grid's cold solve fails (max_iter too small for it alone): refine
    starts on the next grid, and the answer is the one-grid answer."""
    scene = SCENES["ktgf/no-slip/adiabatic/fill"].with_(cells=64)
    calls = []

    def first(cells):
        calls.append(cells)
        if cells < 64:
            raise SteadyStateError("too coarse", [1.0], None)
        return solve_steady(CouettePDE(scene.with_(cells=cells)), tol=1e-10)

    res = refine(lambda n: CouettePDE(scene.with_(cells=n)), 64, coarsest=16, first=first,
                 tol=1e-10)
    assert calls == [16, 32, 64]
    assert res.levels == []
    _close(res.state, solve_couette(scene, tol=1e-10, coarsest=None).state, rtol=1e-8)


def test_warm_start_is_rescaled_to_the_new_wall_speed():
    """Without friction the discrete system is scale-free (u ~ V, T ~ V^2): a previous
    solution at a 10x lower speed, rescaled, is already the steady state."""
    base = SCENES["ktgf/no-slip/adiabatic/fill"]
    slow = solve_couette(base.with_(wall_speed=0.1), tol=1e-10)
    fast = solve_couette(base.with_(wall_speed=1.0), initial=slow, tol=1e-10)
    assert fast.result.iterations == 0
    cold = solve_couette(base.with_(wall_speed=1.0), tol=1e-10)
    _close(fast.state, cold.state, rtol=1e-8)


def _band_matvec(ab, bw, v):
    out = np.zeros(v.size)
    for j in range(v.size):
        for i in range(max(0, j - bw), min(v.size, j + bw + 1)):
            out[i] += ab[bw + i - j, j] * v[j]
    return out


def test_central_difference_jacobian_is_more_accurate():
    """The directional derivative of R against a Richardson-extrapolated central difference:
    central differences (used above 1024 cells, where the condition number turns the forward
    differences' ~1e-8 error into slow Newton convergence) are far more accurate."""
    scene = SCENES["divergence/no-slip/adiabatic/fill"]
    pde = CouettePDE(scene)
    prob = SteadyProblem(pde)
    y = solve_couette(scene, tol=1e-10).result.unknowns
    r0 = prob.residual(y)
    v = np.random.default_rng(3).standard_normal(y.shape)

    def slope(eps):
        return prob.interleave(prob.residual(y + eps * v) - prob.residual(y - eps * v)) / (2 * eps)

    exact = (4 * slope(5e-5) - slope(1e-4)) / 3
    rows = slice(0, y.size - 1)  # the constraint row is replaced in the solve
    err = {}
    for central in (False, True):
        jv = _band_matvec(prob.jacobian(y, r0, central=central), prob.bw, prob.interleave(v))
        err[central] = np.max(np.abs(jv - exact)[rows]) / np.max(np.abs(exact)[rows])
    assert err[False] < 1e-5
    assert err[True] < 0.05 * err[False]
