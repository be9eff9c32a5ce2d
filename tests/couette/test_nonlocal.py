"""The nonlocal fluidity Couette cell (finite volumes) against the independent reference of
the benchmark (shooting on the torque with the fluidity equation solved by Chebyshev
collocation), its kernel against its numpy twin, and what makes it nonlocal."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granpde import models
from granpde.analysis.couette import solve_couette
from granpde.bench.nonlocal_couette import NonlocalCouetteCell, solve_nonlocal_couette
from granpde.pdes.nonlocal_couette import NonlocalCouettePDE
from granpde.scenes.couette import Couette

CELL = NonlocalCouetteCell()  # Henann's AnnularShear_2D_noGrav


def scene(cells: int, **changes) -> Couette:
    base = dict(r_inner=CELL.inner_radius, r_outer=CELL.outer_radius,
                wall_speed=CELL.omega * CELL.inner_radius, diameter=CELL.diameter,
                density=CELL.density, pressure=CELL.pressure, cells=cells)
    return Couette(models.nonlocal_fluidity(), **{**base, **changes})


@pytest.fixture(scope="module")
def reference():
    return solve_nonlocal_couette(CELL)


def test_second_order_against_the_reference(reference):
    errors = {"torque": [], "omega": [], "fluidity": []}
    for cells in (64, 128, 256):
        sol = solve_couette(scene(cells))
        ref = reference.profiles(sol.r)
        errors["torque"].append(abs(sol.torque_per_height / reference.torque - 1))
        errors["omega"].append(np.max(np.abs(sol.u_theta / sol.r - ref["omega"])) / CELL.omega)
        errors["fluidity"].append(np.max(np.abs(sol.fluidity / ref["fluidity"] - 1)))
    for name, e in errors.items():
        orders = np.log2(np.array(e[:-1]) / np.array(e[1:]))
        assert np.all(orders > 1.7), (name, e, orders)
    assert errors["torque"][1] < 2e-4
    assert errors["omega"][1] < 3e-4


def test_one_torque_across_the_gap():
    sol = solve_couette(scene(96))
    torque = sol.faces["torque"]
    assert np.ptp(torque) < 1e-8 * np.max(np.abs(torque))
    np.testing.assert_allclose(sol.stress_ratio, abs(torque[0]) / (sol.r**2 * CELL.pressure),
                               rtol=1e-8)


def test_kernel_equals_its_numpy_twin():
    pde = NonlocalCouettePDE(scene(40))
    rng = np.random.default_rng(7)
    base = pde.initial_data()
    for _ in range(5):
        u = base[0] * (1 + 0.3 * rng.standard_normal(40))
        g = base[1] * np.exp(rng.standard_normal(40))
        state = pde.state_from_arrays(u, g)
        twin = pde.evolution_rate(state).data
        func, args, fns = pde.rate_kernel()
        out = np.empty((2, 40))
        func(np.ascontiguousarray(state.data), out, *args, fns)
        np.testing.assert_allclose(out, twin, rtol=1e-11, atol=1e-12 * np.abs(twin).max())


def test_profiles_lose_their_rate_dependence_as_the_flow_slows():
    """Rate independence is approached as Omega d / sqrt(p/rho) -> 0: the profile u/V
    changes less and less per decade of speed (below 1 % under 1e-5)."""
    scale = math.sqrt(CELL.pressure / CELL.density)
    profiles, changes = None, []
    for speed in (1e-3, 1e-4, 1e-5, 1e-6):
        v = speed * scale
        sol = solve_couette(scene(96, wall_speed=v))
        p = sol.u_theta / v
        if profiles is not None:
            changes.append(np.max(np.abs(p - profiles)))
        profiles = p
    assert np.all(np.diff(changes) < 0), changes
    assert changes[-1] < 1e-2


def test_creep_beyond_the_local_band_edge(reference):
    """Beyond r_c = R_i sqrt(mu_w / mu_s), where a local model is at rest, the nonlocal
    material creeps: omega > 0 out to the outer wall."""
    sol = solve_couette(scene(128))
    beyond = sol.r > reference.band_edge + 2 * CELL.diameter
    assert beyond.any()
    assert np.all(sol.u_theta[beyond] > 0)


@pytest.mark.parametrize(("changes", "match"), [
    ({"pressure": None, "fill": 0.6}, "fill confinement does not apply"),
])
def test_refusals(changes, match):
    with pytest.raises(ValueError, match=match):
        scene(32, **changes)


def test_the_local_limit_is_refused_with_its_remedy():
    local = scene(32).with_(model=models.nonlocal_fluidity(A=0.0))
    with pytest.raises(ValueError, match="mu_i family"):
        NonlocalCouettePDE(local)


def test_the_scene_file_solves_and_a_fill_is_refused(tmp_path, capsys):
    from pathlib import Path

    from granpde.cli import main

    example = Path(__file__).parents[2] / "gallery" / "scenes" / "couette_nonlocal.toml"
    assert main(["solve", str(example)]) == 0
    assert "nonlocal model" in capsys.readouterr().out
    filled = tmp_path / "filled.toml"
    filled.write_text(example.read_text().replace("pressure = 100.0  # Pa", "fill = 0.6"))
    assert main(["solve", str(filled)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "fill" in err
