"""The comparison's figures and tables show what failed and say what they fit.

Built from stand-in solutions (exponential profiles with the attributes of a
``CouetteSolution``), so no solve is needed: the report machinery is what is tested.
"""

import json
from dataclasses import dataclass
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.patches import Rectangle

from granpde.analysis import figures
from granpde.analysis.comparison import (
    ComparisonResult,
    ComparisonSetup,
    Failure,
    Sweep,
    summarize,
)
from granpde.analysis.couette import UNIFORM_PRESSURE, plot_solution
from granpde.analysis.report import summary_text, write_report

D, R_I, R_O = 1e-3, 0.05, 0.07
SETUP = ComparisonSetup(speeds=(0.1, 1.0, 10.0), families=("ktgf", "divergence"), cells=40)
FAILED = ("divergence", "pressure", "no_slip", 0.1)
REFUSED = ("ktgf", "pressure", "johnson_jackson", 10.0)


@dataclass
class StandIn:
    """A steady state with u ~ V exp(-y/l), sqrt(T) ~ exp(-y/2.5 l): the attributes the
    report reads from a CouetteSolution."""

    scene: SimpleNamespace
    cells: int = 40
    length: float = 1.0  # l in grain diameters
    stress: float = 1.0

    @property
    def r(self):
        return R_I + (np.arange(self.cells) + 0.5) * (R_O - R_I) / self.cells

    @property
    def distance(self):
        return (self.r - R_I) / D

    @property
    def u_theta(self):
        return self.scene.speed_scale * np.exp(-self.distance / self.length)

    @property
    def temperature(self):
        return (0.3 * self.scene.speed_scale * np.exp(-self.distance / (2.5 * self.length)))**2

    @property
    def shear_rate(self):
        return -self.u_theta / (self.length * D) - self.u_theta / self.r

    @property
    def nu(self):
        return np.full(self.cells, 0.58)

    @property
    def pressure(self):
        return np.full(self.cells, 1e3)

    @property
    def shear_stress_inner(self):
        return self.stress


def stand_in(family, confinement, speed):
    model = SimpleNamespace(family=family, has_friction=False)
    scene = SimpleNamespace(model=model, speed_scale=speed, diameter=D, density=2500.0,
                            r_inner=R_I, r_outer=R_O)
    stress = 300.0 * speed**2 if confinement == "fill" else 400.0
    return StandIn(scene, stress=stress)


@pytest.fixture(scope="module")
def result():
    sweeps = {}
    for family, conf, walls in SETUP.cases():
        sweep = Sweep(family, conf, walls)
        for v in SETUP.speeds:
            if (family, conf, walls, v) == FAILED:
                sweep.failures[v] = Failure("failed", "no steady state after 300 iterations: "
                                            "max residual 2e-06; history 2e-06, 2e-06")
            elif (family, conf, walls, v) == REFUSED:
                sweep.failures[v] = Failure("refused", "the model has no state here")
            else:
                sweep.solutions[v] = stand_in(family, conf, v)
        sweeps[(family, conf, walls)] = sweep
    return ComparisonResult(SETUP, sweeps, *summarize(SETUP, sweeps))


@pytest.fixture
def drawn(monkeypatch):
    """The figures the plot functions would write, kept open."""
    kept = []
    monkeypatch.setattr(figures, "_save", lambda fig, path: kept.append(fig))
    yield kept
    import matplotlib.pyplot as plt

    for fig in kept:
        plt.close(fig)


def test_a_failure_kind_must_be_known():
    with pytest.raises(ValueError, match="failure kind"):
        Failure("crashed", "?")


def test_failed_and_refused_solves_are_marked_and_counted_in_the_stress_figure(result, drawn):
    figures.plot_stress(result, "unused.png")
    (fig,) = drawn
    fill, pressure = fig.axes
    marks = {(line.get_marker(), tuple(line.get_xdata())) for line in pressure.get_lines()}
    assert ("x", (0.1,)) in marks
    assert ("D", (10.0,)) in marks
    assert not any(line.get_marker() in ("x", "D") and len(line.get_xdata())
                   for line in fill.get_lines())
    assert "10 of 12 solves, 2 without a solution" in pressure.get_title()
    assert "12 of 12 solves, 0 without a solution" in fill.get_title()
    legend = " | ".join(t.get_text() for t in fig.legends[0].get_texts())
    assert figures.FAILURE_TEXT["failed"] in legend
    assert figures.FAILURE_TEXT["refused"] in legend
    assert "geometric mean" in legend  # what the guide lines are anchored to


def test_a_failed_speed_is_a_hatched_row_that_says_why_in_the_regime_map(result, drawn):
    figures.plot_regimes(result, "unused.png")
    (fig,) = drawn
    panel = {ax.get_title().split(":")[0]: ax for ax in fig.axes if ax.get_title()}
    div = panel[figures.LABELS["divergence"]]
    assert "2 of 3 speeds solved" in div.get_title()
    hatched = [p for p in div.patches if isinstance(p, Rectangle) and p.get_hatch() == "///"]
    assert len(hatched) == 1
    texts = [t.get_text() for t in div.texts]
    assert any("V = 0.1 m/s" in t and figures.FAILURE_TEXT["failed"] in t for t in texts)
    assert "speeds without a solution: 1" in fig._suptitle.get_text()


def test_the_fluctuation_band_says_what_it_is_anchored_to(result, drawn):
    figures.plot_fluctuations(result, "unused.png")
    (fig,) = drawn
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    band = [t for t in labels if "measured exponent" in t]
    assert band
    assert "median point" in band[0]
    assert figures.LABELS["divergence"] in band[0]
    assert any("fitted n =" in t for t in labels)


def test_the_profiles_show_u_on_a_log_axis_with_the_fitted_tails(result, drawn):
    figures.plot_profiles(result, "unused.png")
    (fig,) = drawn
    velocity, fluctuation, _ = fig.axes[:3]
    assert velocity.get_yscale() == "log"
    assert fluctuation.get_yscale() == "log"
    labels = [t.get_text() for t in velocity.get_legend().get_texts()]
    assert any("R^2" in t for t in labels)
    assert any("fitted exponential tail" in t for t in labels)


def test_the_walls_figure_counts_speeds_and_labels_its_guides(result, drawn):
    figures.plot_walls(result, "unused.png")
    (fig,) = drawn
    ax = fig.axes[0]
    ticks = [t.get_text() for t in ax.get_yticklabels()]
    assert len(ticks) == len(result.wall_table)
    assert any("(2/3 speeds)" in t for t in ticks)
    assert all(t.get_fontsize() >= 8 for t in ax.get_yticklabels())
    texts = " ".join(t.get_text() for t in ax.texts)
    assert "Bagnold" in texts
    assert "n = 2" in texts


def test_the_tables_carry_the_reasons_and_the_failures(result, tmp_path, drawn):
    text = summary_text(result)
    assert "why not yes:" in text
    assert "no solution at V = 0.1 m/s (failed): no steady state after 300 iterations" in text
    assert "; history" not in text
    assert "no solution at V = 10 m/s (refused)" in text
    paths = write_report(result, tmp_path)  # the figures are drawn, not written (drawn)
    assert len(drawn) == 5
    assert {p.name for p in paths} >= {"summary.json", "summary.csv", "summary.txt"}
    data = json.loads((tmp_path / "summary.json").read_text())
    assert data["failures"]["divergence/pressure/no_slip"]["0.1"]["kind"] == "failed"
    assert data["failures"]["ktgf/pressure/johnson_jackson"]["10.0"]["kind"] == "refused"
    for family in data["families"].values():
        for verdict in family["verdicts"].values():
            assert verdict["answer"] in ("yes", "no", "not decided")
            assert (verdict["reason"] is None) is (verdict["answer"] == "yes")
            if verdict["answer"] != "yes":
                assert verdict["reason"] in text
    row = next(r for r in data["walls"] if (r["family"], r["confinement"], r["walls"])
               == FAILED[:3])
    assert row["failed_speeds"] == 1
    assert row["failures"]["0.1"]["message"].startswith("no steady state")


def test_a_rate_dependent_fact_5_names_the_failed_speeds(result):
    verdict = result.summaries["divergence"].verdicts["rate_independent_stress"]
    assert verdict["answer"] == "no"  # 300 V^2: Bagnold under fill
    assert "|n| = 2 >= 0.2" in verdict["reason"]
    pressure = result.summaries["divergence"].verdicts["rate_independent_stress_pressure"]
    assert pressure["answer"] == "yes"  # 400 Pa at every speed


def test_a_uniform_pressure_is_drawn_as_its_round_off(monkeypatch):
    import matplotlib.pyplot as plt

    sol = stand_in("ktgf", "fill", 1.0)
    noise = 1e-12 * np.sin(np.arange(sol.cells))
    monkeypatch.setattr(StandIn, "pressure", property(lambda self: 1e3 * (1.0 + noise)))
    fig = plot_solution(sol)
    ax = fig.axes[-1]
    assert "uniform to round-off" in ax.get_title()
    assert "round-off" in ax.get_ylabel()
    assert np.allclose(ax.get_lines()[0].get_ydata(), noise - noise.mean(), rtol=0, atol=1e-15)
    assert fig.axes[1].get_yscale() == "log"  # sqrt(T)/V
    plt.close(fig)
    monkeypatch.setattr(StandIn, "pressure", property(
        lambda self: 1e3 * (1.0 + 10 * UNIFORM_PRESSURE * np.arange(self.cells))))
    fig = plot_solution(sol)
    assert fig.axes[-1].get_ylabel() == "$p$ [Pa]"
    plt.close(fig)
