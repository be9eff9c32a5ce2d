"""Regime analysis and fact checks on real steady Couette solutions (64 cells).

The scene is gallery/scenes/couette_divergence.toml: the viscosity-divergence
model, fill 0.55, V = 1 m/s, a 10 d gap, no-slip adiabatic walls. At fixed fill
with these walls the equations have no velocity scale of their own, so T ∝ V²,
p ∝ V², γ̇ ∝ V: u/V and I do not depend on V and the stress scales as V² [R].
"""

import json
from pathlib import Path

import numpy as np
import pytest

from granpde.analysis import REGIMES, analyze, solve_couette
from granpde.experiments import check_facts
from granpde.io import couette_from_dict, load_toml

SCENE = Path(__file__).parents[2] / "gallery" / "scenes" / "couette_divergence.toml"


@pytest.fixture(scope="module")
def sweep():
    scene, options = couette_from_dict(load_toml(SCENE))
    scene = scene.with_(cells=64)
    return [solve_couette(scene.with_(wall_speed=v), **options) for v in (1.0, 0.3)]


@pytest.fixture(scope="module")
def wide():
    """The same material in a 20 d gap, where the tails have room."""
    scene, options = couette_from_dict(load_toml(SCENE))
    return solve_couette(scene.with_(cells=64, r_outer=scene.r_inner + 20 * scene.diameter),
                         **options)


def test_regime_fractions_sum_to_one_and_follow_inertial_number(sweep):
    result = analyze(sweep[0])
    assert sum(result.fractions.values()) == pytest.approx(1.0, abs=1e-12)
    assert set(result.fractions) == set(REGIMES)
    order = np.argsort(result.inertial)
    assert np.all(np.diff(result.codes[order]) >= 0)
    # I falls away from the moving wall, so the labels never go back up
    assert np.all(np.diff(result.inertial) < 0)
    assert np.all(np.diff(result.codes) <= 0)
    json.dumps(result.as_dict(), allow_nan=False)


def test_inertial_number_does_not_depend_on_wall_speed(sweep):
    fast, slow = (analyze(s) for s in sweep)
    np.testing.assert_allclose(fast.inertial, slow.inertial, rtol=1e-6)
    assert fast.fractions == pytest.approx(slow.fractions, abs=1e-12)


def test_fact_checks_on_the_gallery_scene(sweep):
    verdicts = check_facts(sweep)
    assert verdicts["rate_independent_profile"].reproduced
    assert verdicts["rate_independent_profile"].value < 1e-6
    stress = verdicts["rate_independent_stress"]
    assert not stress.reproduced
    assert stress.value == pytest.approx(2.0, abs=1e-5)  # Bagnold, at fixed fill
    band = verdicts["shear_band"]
    assert band.reproduced  # docs/physics/exact.rst: a band a few d wide [R]
    assert 0.5 < band.value < 3.0
    assert verdicts["fluctuation_power_law"].reproduced  # 1/(2 beta - 1) = 0.4 [R]
    for verdict in verdicts.values():
        assert verdict.value is not None or verdict.reason
        json.dumps(verdict.as_dict(), allow_nan=False)


def test_wide_gap_tails_follow_the_dense_limit(wide):
    """Decay lengths near the §6.3 values: l(sqrt T)/l(u) ~ 2 beta - 1 = 2.5 [R].

    The closures are not the pure dense limit (nu = 0.4-0.63 across the gap),
    so only closeness, not equality, is expected.
    """
    result = analyze(wide)
    ratio, stderr = result.decay_ratio
    assert ratio == pytest.approx(2.5, rel=0.1)
    assert stderr > 0
    assert result.exponent.value == pytest.approx(0.4, abs=0.05)
    assert result.exponent.interval[0] < result.exponent.value < result.exponent.interval[1]
