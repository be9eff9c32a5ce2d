"""The split-bottom comparison: the facts and their verdicts on synthetic numbers, the zone
numbers of drawn profiles, a run that keeps its failures, and the command."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.special import erf

from granpde import cli
from granpde.analysis import cylinder
from granpde.analysis.split_bottom_comparison import (
    SplitBottomSetup,
    band_numbers,
    run_split_bottom,
)
from granpde.analysis.split_bottom_report import summary_text, write_report
from granpde.experiments import split_bottom as facts
from granpde.solvers.steady import SteadyStateError

D = 3e-4
R = np.linspace(0.0655, 0.1045, 40)
FILLS = (0.01, 0.02, 0.03, 0.04, 0.05)
CLEAR = (True,) * 5


def _erf(centre, width):
    return 0.5 + 0.5 * erf((R - centre) / width)


def test_facts_carry_citations_and_verified_tags_and_the_laws_are_guides_only():
    assert [f.number for f in facts.FACTS] == [1, 2, 3, 4, 5]
    for fact in facts.FACTS:
        assert fact.provenance == "[V-page]"
        assert "Fenistein" in fact.citation
    assert {g.provenance for g in facts.GUIDES} == {"[M]"}
    assert all("recollected" in g.note for g in facts.GUIDES)
    # the 5/2 law: R_c = R_s at h = 0 and R_c = 0 at h = R_s
    np.testing.assert_allclose(facts.recollected_centre([0.0, 0.085], 0.085), [0.085, 0.0],
                               atol=1e-15)


def test_band_numbers_recover_a_drawn_erf_zone_and_flag_a_band_at_the_inner_cylinder():
    band = band_numbers(R, _erf(0.08, 0.004), D)
    assert band["centre"] == pytest.approx(0.08, rel=1e-6)
    assert band["width"] == pytest.approx(0.004, rel=1e-6)
    assert band["crossing"] == pytest.approx(0.08, abs=(R[1] - R[0]) ** 2 / 0.004)
    assert band["zone_10_90"] == pytest.approx(2 * 0.906194 * 0.004, rel=0.02)
    assert band["clear"]
    assert band["rms"] < 1e-6
    assert not band_numbers(R, _erf(0.064, 0.004), D)["clear"]
    flat = band_numbers(R, np.ones_like(R), D)  # no zone: no fit, a reason, never clear
    assert math.isnan(flat["width"])
    assert flat["fit_error"]
    assert not flat["clear"]


def test_erf_collapse_separates_erf_profiles_from_linear_ramps():
    erfs = [band_numbers(R, _erf(0.085 - k * 0.004, 0.002 * (k + 1)), D)["rms"]
            for k in range(3)]
    ramps = [band_numbers(R, np.clip((R - c) / 0.02 + 0.5, 0, 1), D)["rms"]
             for c in (0.08, 0.085)]
    assert facts.check_erf_collapse(erfs, (True,) * 3).answer == "yes"
    verdict = facts.check_erf_collapse(ramps, (True, True))
    assert verdict.answer == "no"
    assert verdict.value > 0.02
    assert verdict.reason
    assert facts.check_erf_collapse([0.001, 0.5], (True, False)).answer == "not decided"


def test_inward_shift_needs_every_step_inward_by_more_than_a_cell():
    centres = [0.084, 0.082, 0.079, 0.074, 0.067]
    yes = facts.check_inward_shift(FILLS, centres, CLEAR, cell=1e-3)
    assert yes.answer == "yes"
    assert yes.value == pytest.approx(-0.002)
    assert facts.check_inward_shift(FILLS, centres, CLEAR, cell=2.5e-3).answer == "no"
    outward = facts.check_inward_shift(FILLS, [0.084, 0.082, 0.083, 0.074, 0.067], CLEAR)
    assert outward.answer == "no"
    assert outward.value == pytest.approx(0.001)
    # once at the inner cylinder the band stops: the steps from there are not judged
    stuck = facts.check_inward_shift(FILLS, [0.084, 0.080, 0.070, 0.066, 0.066],
                                     (True, True, True, False, False))
    assert stuck.answer == "yes"
    assert facts.check_inward_shift(FILLS, [0.084] + [math.nan] * 4,
                                    CLEAR).answer == "not decided"


@pytest.mark.parametrize(("alpha", "answer"), [(0.6, "yes"), (2 / 3, "yes"), (1.4, "no"),
                                               (-0.3, "no")])
def test_widening_is_decided_by_the_fitted_exponent(alpha, answer):
    widths = [1e-3 * (h / 0.01) ** alpha for h in FILLS]
    verdict = facts.check_widening(FILLS, widths, CLEAR)
    assert verdict.answer == answer
    assert verdict.value == pytest.approx(alpha, abs=1e-12)


def test_widening_refuses_a_non_monotone_width_and_too_few_fills():
    bumpy = facts.check_widening(FILLS, [1.0, 2.0, 1.5, 2.5, 3.0], CLEAR)
    assert bumpy.answer == "no"
    assert "every step" in bumpy.reason
    few = facts.check_widening(FILLS, [1.0, 2.0, 3.0, 4.0, 5.0], (True,) + (False,) * 4)
    assert few.answer == "not decided"
    assert few.value is None


def test_rate_independence_and_wide_zones_verdicts():
    assert facts.check_rate_independence([0.01, 0.04]).answer == "yes"
    no = facts.check_rate_independence([0.01, 0.2])
    assert no.answer == "no"
    assert no.value == pytest.approx(0.2)
    assert facts.check_rate_independence([math.nan]).answer == "not decided"
    assert facts.check_wide_zones([60 * D], [110 * D], (True,), D).answer == "yes"
    between = facts.check_wide_zones([40 * D], [72 * D], (True,), D)
    assert between.answer == "not decided"
    assert between.value == pytest.approx(40)
    assert facts.check_wide_zones([20 * D], [36 * D], (True,), D).answer == "no"
    # a band cut by the inner cylinder has no full width
    assert facts.check_wide_zones([90 * D], [160 * D], (False,), D).answer == "not decided"


def test_setup_refuses_bad_values_naming_them():
    with pytest.raises(ValueError, match="families"):
        SplitBottomSetup(families=("newtonian",))
    with pytest.raises(ValueError, match="rate_fill"):
        SplitBottomSetup(rate_fill=0.025)
    with pytest.raises(ValueError, match="fills"):
        SplitBottomSetup(fills=(0.03, 0.01), rate_fill=0.01)


TINY = SplitBottomSetup(families=("mu_i",), fills=(0.01, 0.03, 0.05), cells_r=16, cells_z=8)


def test_a_failed_solve_is_kept_listed_and_noted_in_the_verdicts(monkeypatch, tmp_path):
    solve = cylinder.solve_cylinder

    def failing(scene, initial=None, **kw):
        if abs(scene.height - 0.05) < 1e-12:
            msg = "no steady state after 3 iterations: drawn for the test"
            raise SteadyStateError(msg, [1.0], None)
        return solve(scene, initial=initial, **kw)

    monkeypatch.setattr(cylinder, "solve_cylinder", failing)
    result = run_split_bottom(TINY, progress=False)
    fam = result.families["mu_i"]
    assert [x.fill for x in fam.failures] == [0.05]
    assert "warm start" in fam.failures[0].failure.message  # both starts were tried
    assert "cold start" in fam.failures[0].failure.message
    assert [x.solution is not None for x in fam.fills] == [True, True, False]
    text = summary_text(result)
    assert "failed solves: 1" in text
    assert "drawn for the test" in text
    assert "h = 50 mm" in text
    write_report(result, tmp_path)
    data = json.loads((tmp_path / "summary.json").read_text())
    assert data["failures"][0]["fill"] == 0.05
    undecided = [v for v in data["families"]["mu_i"]["verdicts"].values()
                 if v["answer"] != "yes"]
    assert all("without a solution" in v["reason"] for v in undecided)


def test_the_command_writes_its_files(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(SplitBottomSetup, "quick", classmethod(lambda cls: TINY))
    out = tmp_path / "sb"
    assert cli.main(["compare", "--scene", "split_bottom", "--quick", "--no-progress",
                     "--out", str(out)]) == 0
    names = {p.name for p in out.iterdir()}
    assert names == {"surface_profiles.png", "centre_width.png", "band_rz.png",
                     "rate_dependence.png", "summary.csv", "bands.csv", "summary.json",
                     "summary.txt"}
    data = json.loads((out / "summary.json").read_text())
    assert {f["id"] for f in data["facts"]} == {f.id for f in facts.FACTS}
    assert set(data["families"]["mu_i"]["verdicts"]) == {f.id for f in facts.FACTS}
    assert data["failures"] == []
    # mu(I) puts its band where the local limit does: inward with h (fact 2)
    assert data["families"]["mu_i"]["verdicts"]["inward_shift"]["answer"] == "yes"
    printed = capsys.readouterr().out
    assert "experimental facts" in printed
    assert (out / "summary.txt").read_text() in printed


@pytest.mark.parametrize("argv", [["--scene", "bowlish"], ["--scene", "split_bottom",
                                                             "--resume"]])
def test_bad_input_exits_2_with_one_line(argv, tmp_path, capsys):
    try:
        status = cli.main(["compare", *argv, "--out", str(tmp_path)])
    except SystemExit as stop:  # a usage error, from the parser
        status = stop.code
    assert status == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("granpde:")
