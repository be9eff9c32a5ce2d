"""The paper comparison: qualitative outcomes the physics predicts (docs/physics/exact.rst,
experiments.rst).

Each family has its own expected outcome; the assertions fail when the
families are swapped.
"""

import json
import math

import numpy as np
import pytest

from granpde.analysis import regimes
from granpde.analysis.comparison import ComparisonSetup, run_comparison, run_sweep
from granpde.analysis.report import summary_text, write_report

SETUP = ComparisonSetup(speeds=(0.03, 0.1, 1.0, 3.0), cells=48)


@pytest.fixture(scope="module")
def sweeps():
    cases = [(f, c) for f in SETUP.families for c in ("fill", "pressure")]
    return {case: run_sweep(SETUP, *case, "no_slip") for case in cases}


def exponent(sweep, speeds=None):
    v, tau = sweep.stresses()
    if speeds is not None:
        keep = np.isin(v, speeds)
        v, tau = v[keep], tau[keep]
    return regimes.stress_exponent(v, tau).value


def test_pure_ktgf_and_divergence_are_bagnold_under_fill(sweeps):
    """Fill confinement leaves no stress scale: tau ~ V^2 exactly (scale-free KTGF)."""
    for family in ("ktgf", "divergence", "mu_i"):
        sweep = sweeps[(family, "fill")]
        assert len(sweep.solutions) == len(SETUP.speeds), sweep.failures
        assert exponent(sweep) == pytest.approx(2.0, abs=1e-6)


def test_friction_gives_a_rate_independent_plateau_at_low_speed(sweeps):
    sweep = sweeps[("ktgf_friction", "fill")]
    low = sorted(sweep.solutions)[:2]
    assert abs(exponent(sweep, low)) < 0.2
    high = sorted(sweep.solutions)[-2:]
    assert exponent(sweep, high) > exponent(sweep, low) + 0.3  # towards Bagnold at high speed


@pytest.mark.parametrize(("family", "band", "exponent_range"), [
    ("ktgf", False, (0.6, 1.2)),
    ("ktgf_friction", True, (-1.0, 0.3)),
    ("divergence", True, (0.35, 0.45)),
])
def test_band_and_fluctuation_exponent(sweeps, family, band, exponent_range):
    """Only the divergence model gives the measured dV ~ shear_rate^0.4 (= 1/(2 beta - 1))."""
    sol = sweeps[(family, "fill")].solutions[1.0]
    analysis = regimes.analyze(sol)
    assert analysis.decays["velocity"].ok is band
    n = analysis.exponent.value
    assert exponent_range[0] < n < exponent_range[1]


def test_divergence_exponent_is_one_over_two_beta_minus_one(sweeps):
    sol = sweeps[("divergence", "fill")].solutions[1.0]
    beta = sol.scene.model["viscosity"].par[0]
    assert regimes.analyze(sol).exponent.value == pytest.approx(1 / (2 * beta - 1), abs=0.03)


def test_pressure_confinement_gives_a_stress_scale(sweeps):
    """With p imposed, KTGF's sigma/p saturates at mu_eff(e) (docs/physics/exact.rst): rate
    independent; the zero-flux divergence model weakens with speed, n ~ -(beta-1)/beta
    (scaling symmetry)."""
    assert abs(exponent(sweeps[("ktgf", "pressure")])) < 0.1
    div = sweeps[("divergence", "pressure")]
    assert -0.6 < exponent(div) < -0.05


def test_mu_i_stress_ratio_is_bounded(sweeps):
    """The mu(I) wall stress ratio lies between mu_s and mu_2 at every speed."""
    sweep = sweeps[("mu_i", "pressure")]
    mu_s, mu_2 = sweep.solutions[1.0].scene.model["mu_i"].par[:2]
    for sol in sweep.solutions.values():
        ratio = sol.shear_stress_inner / SETUP.pressure
        assert mu_s < ratio < mu_2


def test_report_files_and_verdicts(tmp_path):
    setup = ComparisonSetup(speeds=(0.3, 1.0), cells=40, families=("ktgf", "divergence"))
    result = run_comparison(setup, progress=False)
    paths = write_report(result, tmp_path)
    names = {p.name for p in paths}
    assert {"profiles.png", "stress_vs_speed.png", "fluctuations.png", "regime_map.png",
            "walls.png", "summary.csv", "summary.json"} <= names
    for p in paths:
        assert p.stat().st_size > 0
    data = json.loads((tmp_path / "summary.json").read_text())
    verdicts = data["families"]["divergence"]["verdicts"]
    assert verdicts["fluctuation_power_law"]["reproduced"] is True
    assert data["families"]["ktgf"]["verdicts"]["fluctuation_power_law"]["reproduced"] is False
    for fam in data["families"].values():
        for v in fam["verdicts"].values():
            assert v["value"] is None or math.isfinite(v["value"])
    text = summary_text(result)
    assert "divergence" in text
    assert "fact 5" in text
