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
from granpde.analysis.comparison import (
    ComparisonSetup,
    case_sweep,
    run_comparison,
    run_sweep,
    store_name,
)
from granpde.analysis.report import summary_text, write_report
from granpde.io import couette_from_dict
from granpde.sweep import store

SETUP = ComparisonSetup(speeds=(0.03, 0.1, 1.0, 3.0), cells=48)


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    folder = tmp_path_factory.mktemp("stores")
    cases = [(f, c) for f in SETUP.families for c in ("fill", "pressure")]
    return {case: run_sweep(SETUP, *case, "no_slip", stores=folder) for case in cases}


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


def test_each_case_sweep_holds_the_setups_scenes():
    for case in SETUP.cases():
        spec = case_sweep(SETUP, *case)
        assert spec.axes[spec.chain].values == tuple(sorted(SETUP.speeds))
        assert spec.axes[spec.chain].values[spec.start] == SETUP.reference_speed
        for i, speed in enumerate(spec.axes[0].values):
            scene, _ = couette_from_dict(spec.scene_dict((i,)))
            assert scene == SETUP.scene(case[0], speed, case[1], case[2]), case


def test_a_finished_comparison_is_read_from_its_stores_without_solving(tmp_path):
    setup = ComparisonSetup(speeds=(0.3, 1.0, 3.0), cells=32, families=("ktgf", "mu_i"))
    first = run_comparison(setup, progress=False, stores=tmp_path)
    logs = sorted(p.name for p in tmp_path.glob("*.sweep/records/*.log"))
    assert len(logs) == len(setup.cases())
    again = run_comparison(setup, progress=False, stores=tmp_path, resume=True)
    assert sorted(p.name for p in tmp_path.glob("*.sweep/records/*.log")) == logs
    assert again.summaries == first.summaries
    assert again.wall_table == first.wall_table
    # without resume the stores are replaced, and the results are the same again
    fresh = run_comparison(setup, progress=False, stores=tmp_path)
    assert fresh.summaries == first.summaries
    # a store of another setup is refused, naming it
    other = ComparisonSetup(speeds=(0.3, 1.0), cells=32, families=("ktgf",))
    with pytest.raises(store.StoreError, match=store_name(("ktgf", "fill", "no_slip"))):
        run_comparison(other, progress=False, stores=tmp_path, resume=True)


def test_compare_resume_refuses_the_stores_of_another_run(tmp_path, capsys):
    from granpde import cli
    from granpde.bench.sweeps import product

    stores = tmp_path / "out" / "sweeps"
    stores.mkdir(parents=True)
    store.create(stores / store_name(("ktgf", "fill", "no_slip")), product(2, 2, cells=16))
    assert cli.main(["compare", "--quick", "--resume", "--no-progress",
                     "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith("granpde: "), err
    assert "holds another sweep" in err
