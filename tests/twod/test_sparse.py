"""The sparse steady path: colouring, the coloured Jacobian against dense finite
differences, the bordered solve against a dense one, the same iterates as the banded path
in 1-D, and a user's own py-pde PDE on a 2-D grid."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from pde import CylindricalSymGrid, PDEBase, ScalarField
from scipy.sparse import csr_matrix

from granpde import models
from granpde.analysis.cylinder import solve_cylinder
from granpde.pdes.couette import CouettePDE
from granpde.pdes.cylinder import CylinderPDE
from granpde.scenes.couette import Couette, Wall
from granpde.scenes.cylinder import CellWall
from granpde.solvers.sparse_jacobian import Pattern
from granpde.solvers.sparse_linear import SparseSystem
from granpde.solvers.sparse_ptc import SparseNewton
from granpde.solvers.steady import SteadyProblem, solve_steady

from . import HOT, JJ, kinetic_cell


@given(nr=st.integers(3, 9), nz=st.integers(3, 9), cross=st.booleans())
def test_colouring_never_puts_two_cells_of_one_row_together(nr, nz, cross):
    assert Pattern((nr, nz), 1, 1, cross).is_valid_colouring()


@given(n=st.integers(5, 40), stencil=st.integers(1, 2), extra=st.integers(0, 2))
def test_one_dimensional_colouring_with_wall_reach(n, stencil, extra):
    reach = min(stencil + extra, 2 * stencil)
    if n < 2 * stencil + 1:
        return
    assert Pattern((n,), stencil, reach).is_valid_colouring()


SCENES = {
    "ktgf": kinetic_cell("ktgf", inner=JJ, bottom=HOT, cells_r=5, cells_z=4),
    "friction": kinetic_cell("ktgf_friction", bottom=CellWall(), cells_r=4, cells_z=5),
    "mu_i": kinetic_cell("mu_i", omega=0.5, bottom=CellWall(), cells_r=5, cells_z=4),
}
_SUCCESSES: dict[str, int] = {}


@settings(max_examples=12)
@given(name=st.sampled_from(sorted(SCENES)), seed=st.integers(0, 2**16))
@example(name="ktgf", seed=3340)  # an entry 3.6e-6 of the largest off: forward differences
def test_coloured_jacobian_equals_dense_differences(name, seed):
    """Every entry of the coloured sparse Jacobian (and no entry outside its pattern)
    against a dense central-difference Jacobian of the whole residual, at random states
    (to 1e-5 of the largest entry: the coloured Jacobian's forward differences are first
    order; a missing or misplaced entry is off by its whole size)."""
    pde = CylinderPDE(SCENES[name])
    prob = SteadyProblem(pde)
    rng = np.random.default_rng(seed)
    y = prob.transforms.to_y(pde.initial_data())
    y = np.ascontiguousarray(y + 0.1 * rng.standard_normal(y.shape))
    newton = SparseNewton(prob)
    newton.residual(y)
    newton.jacobian(y)
    sparse = csr_matrix((newton.values, newton.indices, newton.indptr)).toarray()
    n = y.size
    dense = np.empty((n, n))
    for col in range(n):
        e = np.zeros(n)
        e[col] = 1e-6
        step = prob.deinterleave(e)
        dense[:, col] = (prob.interleave(prob.residual(y + step))
                         - prob.interleave(prob.residual(y - step))) / 2e-6
    scale = np.abs(dense).max()
    np.testing.assert_allclose(sparse, dense, rtol=0, atol=1e-5 * scale)
    _SUCCESSES[name] = _SUCCESSES.get(name, 0) + 1


def test_every_jacobian_case_ran():
    assert sum(_SUCCESSES.values()) >= 12, _SUCCESSES


@given(n=st.integers(3, 30), seed=st.integers(0, 2**16), shift=st.floats(0.0, 10.0))
def test_bordered_sparse_solve_equals_a_dense_solve(n, seed, shift):
    rng = np.random.default_rng(seed)
    dense = rng.standard_normal((n, n)) * (rng.random((n, n)) < 0.4)
    dense += np.diag(n + rng.random(n))
    structure = csr_matrix(np.where(dense != 0, 1.0, 0.0) + np.eye(n))
    jac = csr_matrix((np.asarray(-dense[structure.nonzero()]).ravel(),
                      structure.indices, structure.indptr), shape=(n, n))
    last = rng.standard_normal(n) + np.eye(n)[-1] * n
    system = SparseSystem(jac.indptr.astype(np.int64), jac.indices.astype(np.int64),
                          bordered=True)
    system.factor(jac.data.copy(), shift, last)
    full = dense + shift * np.eye(n)
    full[-1] = last
    b = rng.standard_normal(n)
    np.testing.assert_allclose(system.solve(b), np.linalg.solve(full, b), rtol=1e-9,
                               atol=1e-9 * np.abs(np.linalg.solve(full, b)).max())


def _random_jacobian(rng, n, density=0.4):
    """A random diagonally dominant sparse matrix: (dense array, CSR structure)."""
    dense = rng.standard_normal((n, n)) * (rng.random((n, n)) < density)
    dense += np.diag(n + rng.random(n))
    structure = csr_matrix(np.where(dense != 0, 1.0, 0.0) + np.eye(n))
    return dense, structure


class _CountingFactors(SparseSystem):
    """A reusing system that counts its factorisations."""

    def __init__(self, indptr, indices):
        super().__init__(indptr, indices, reuse=True)
        self.factorisations = 0
        factor = self.inner.factor

        def counted(values):
            self.factorisations += 1
            factor(values)

        self.inner.factor = counted


@settings(max_examples=30, deadline=None)
@given(n=st.integers(4, 40), seed=st.integers(0, 2**16),
       change=st.sampled_from([1e-3, 0.1, 3.0]), rtol=st.sampled_from([1e-2, 1e-6, 1e-10]),
       shift=st.floats(0.0, 10.0))
def test_a_solve_with_older_factors_meets_its_relative_residual(n, seed, change, rtol, shift):
    """With ``reuse``, a new matrix's system is solved by GMRES preconditioned with the
    factors of the first matrix, or factored anew when that would be slow: either way the
    true residual of the new matrix meets ``rtol`` (a factored solve: round-off)."""
    rng = np.random.default_rng(seed)
    dense, structure = _random_jacobian(rng, n)
    moved = dense + change * rng.standard_normal((n, n)) * (structure.toarray() != 0)
    ptr, idx = structure.indptr.astype(np.int64), structure.indices.astype(np.int64)
    system = _CountingFactors(ptr, idx)
    system.factor(np.asarray(-dense[structure.nonzero()]).ravel(), shift)
    system.factor(np.asarray(-moved[structure.nonzero()]).ravel(), shift)
    b = rng.standard_normal(n)
    x = system.solve(b, rtol)
    full = moved + shift * np.eye(n)
    size = np.linalg.norm(full @ x - b) / np.linalg.norm(b)
    assert size <= (1e-12 if system.factorisations == 2 else rtol * (1 + 1e-6) + 1e-13)


def test_nearby_matrices_reuse_the_factors_and_distant_ones_are_factored():
    rng = np.random.default_rng(7)
    n = 60
    dense, structure = _random_jacobian(rng, n, density=0.1)
    ptr, idx = structure.indptr.astype(np.int64), structure.indices.astype(np.int64)
    system = _CountingFactors(ptr, idx)
    system.factor(np.asarray(-dense[structure.nonzero()]).ravel(), 1.0)
    for change, factorisations in [(1e-4, 1), (1e-2, 1), (30.0, 2)]:
        moved = dense + change * rng.standard_normal((n, n)) * (structure.toarray() != 0)
        system.factor(np.asarray(-moved[structure.nonzero()]).ravel(), 1.0)
        b = rng.standard_normal(n)
        x = system.solve(b, 1e-10)
        np.testing.assert_allclose(x, np.linalg.solve(moved + np.eye(n), b), rtol=0,
                                   atol=1e-8 * np.abs(x).max())
        assert system.factorisations == factorisations, change


@pytest.mark.parametrize("confinement", [{"fill": 0.5}, {"pressure": 50.0}])
def test_sparse_and_banded_paths_take_the_same_iterates_in_1d(confinement):
    scene = Couette(models.ktgf(), 0.05, 0.07, 1.0, 2e-3, 2500.0, cells=32,
                    inner=Wall("johnson_jackson", "johnson_jackson"), **confinement)
    pde = CouettePDE(scene)
    banded = solve_steady(pde, tol=1e-10)
    sparse = solve_steady(pde, tol=1e-10, method="sparse")
    assert (banded.iterations, banded.jacobians) == (sparse.iterations, sparse.jacobians)
    a, b = np.array(banded.history), np.array(sparse.history)
    big = a > 1e-6
    np.testing.assert_allclose(a[big], b[big], rtol=1e-6)
    np.testing.assert_allclose(banded.unknowns, sparse.unknowns, rtol=0, atol=1e-12)


def test_krylov_path_reaches_the_direct_solution():
    scene = kinetic_cell("ktgf", cells_r=8, cells_z=8)
    pde = CylinderPDE(scene)
    direct = solve_steady(pde, tol=1e-10)
    krylov = solve_steady(pde, tol=1e-10, method="krylov")
    np.testing.assert_allclose(krylov.data, direct.data, rtol=1e-8)


class Reaction(PDEBase):
    """A user's PDE: d_t c = lap c - c^3 + s on a hollow cylinder, c = 0 on its walls
    (py-pde's operator and its numba backend; nothing of granpde)."""

    def __init__(self, source):
        super().__init__()
        self.source = source
        self.bc = {"r": {"value": 0.0}, "z": {"value": 0.0}}

    def evolution_rate(self, state, t=0):
        return state.laplace(self.bc) - state**3 + self.source

    def make_evolution_rate(self, state, backend):
        lap = state.grid.make_operator("laplace", bc=self.bc, backend=backend)
        source = self.source

        def rhs(data, t):
            return lap(data) - data**3 + source

        return rhs


def test_a_users_pde_on_a_cylindrical_grid():
    """solve_steady on a user's PDEBase subclass on a 2-D CylindricalSymGrid (its numba
    right-hand side): the steady state zeroes the PDE's own numpy rates too, and is
    symmetric about mid-height as the problem is."""
    grid = CylindricalSymGrid((0.5, 1.5), (0.0, 1.0), (12, 10))
    pde = Reaction(30.0)
    res = solve_steady(pde, ScalarField(grid, 0.1), tol=1e-10)
    assert res.residual < 1e-10
    c = res.state.data
    assert c.min() > 0
    assert np.abs(pde.evolution_rate(res.state).data).max() < 1e-8 * 30.0
    np.testing.assert_allclose(c, c[:, ::-1], rtol=1e-9)


@pytest.mark.parametrize("scene", [kinetic_cell("ktgf", bottom=JJ),
                                   kinetic_cell("mu_i", omega=0.5, bottom=CellWall())],
                         ids=["ktgf", "mu_i"])
def test_older_factors_as_preconditioner_reach_the_factored_solution(scene, monkeypatch):
    """The large-grid path (systems solved by GMRES with the last factors, and
    refactored when that is slow) on a small cell: the steady state of the path that
    factors every matrix, to the residual threshold's accuracy."""
    from granpde.solvers import sparse_ptc

    factored = solve_cylinder(scene, tol=1e-11)
    monkeypatch.setattr(sparse_ptc, "REUSE_UNKNOWNS", 0)
    reused = solve_cylinder(scene, tol=1e-11)
    assert reused.result.residual < 1e-11
    np.testing.assert_allclose(reused.u_theta, factored.u_theta, rtol=1e-8,
                               atol=1e-9 * scene.speed_scale)
