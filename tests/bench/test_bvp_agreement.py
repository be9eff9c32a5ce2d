"""Two formulations of one Couette cell held against each other: the finite volumes of
the kernel and the ODE form of the benchmark (:mod:`granpde.bench.bvp`, scipy's
collocation), on the cases otherwise checked only by self-convergence: Johnson-Jackson
walls, the centrifugal term and pressure confinement. The finite-volume error against
the collocation solution must be what the grid explains: second order, and the
sixth-order solution at the collocation's own tolerance."""

from __future__ import annotations

import numpy as np
import pytest

from granpde import models
from granpde.analysis.couette import solve_couette
from granpde.bench.bvp import solve_couette_bvp
from granpde.scenes.couette import Couette, Wall

JJ = Wall("johnson_jackson", "johnson_jackson", specularity=0.4, wall_restitution=0.85)
BASE = Couette(models.ktgf(), r_inner=0.05, r_outer=0.06, wall_speed=1.0, diameter=1e-3,
               density=2500.0, fill=0.5, cells=32)
CASES = {
    "jj walls, fill": BASE.with_(inner=JJ, outer=JJ),
    "centrifugal, pressure": BASE.with_(fill=None, pressure=300.0, centrifugal=True,
                                        wall_speed=3.0),
    "divergence, jj inner, pressure": BASE.with_(
        model=models.divergence(), fill=None, pressure=500.0, inner=JJ),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    scene = CASES[request.param]
    fine = solve_couette(scene.with_(cells=128), order=6, tol=1e-11)
    reference = solve_couette_bvp(scene, tol=1e-9, initial=fine, max_nodes=20000)
    assert reference.success, reference.message
    return scene, fine, reference


def test_second_order_error_against_collocation_is_second_order(case):
    scene, _, reference = case
    errors = []
    for cells in (64, 128, 256):
        sol = solve_couette(scene.with_(cells=cells), tol=1e-11)
        errors.append(abs(sol.shear_stress_inner - reference.tau_inner) / reference.tau_inner)
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 1.6), (errors, orders)
    assert 1.85 < orders[-1] < 2.3, (errors, orders)


def test_profiles_agree_with_collocation(case):
    """u and T at the cell centres of the sixth-order solution match the collocation
    solution to well below the second-order error of the same grid."""
    _, fine, reference = case
    profiles = reference.profiles(fine.r)
    v = fine.scene.speed_scale
    assert np.max(np.abs(fine.u_theta - profiles["u_theta"])) / v < 1e-7
    np.testing.assert_allclose(fine.temperature, profiles["temperature"], rtol=1e-6)
    assert fine.shear_stress_inner == pytest.approx(reference.tau_inner, rel=1e-8)
