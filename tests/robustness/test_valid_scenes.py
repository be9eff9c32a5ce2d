"""Valid Couette scene files over the documented space, through the CLI's code path
(:func:`granpde.bench.robustness.run_file`): exit 0 with a converged, physical result
that passes its own checks and an independent energy balance, or a refusal with a class
(exit 3) - never a traceback, never exit 2 on a valid file, never a wrong answer at
exit 0. The property tests count their solved scenes and require a solve rate; the
examples they found, and a reproducer of each hard region of the input space, are kept
as explicit cases."""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings

from granpde import cli, io
from granpde.bench import robustness, valid_scenes
from granpde.solvers.steady import REASONS

from .strategies import couette_scene_files

#: the classes a refusal may carry (exit 3)
CLASSES = set(REASONS) | {"failed_check"}
#: examples of the fast property (CI), on grids of at most 64 cells
FAST_EXAMPLES, FAST_CELLS = 12, (32, 64)
#: ... and of the long one (--runslow), on the benchmark's grids
LONG_EXAMPLES = 150
#: least solve rate of the long profile: every 5th scene of the fixed-seed sample solves
#: 31 of 80 (0.39) on the benchmark's grids (benchmarks/results/robustness.md)
LONG_RATE = 0.25
#: the first scenes of the fixed-seed sample on at most 64 cells, and how many of them
#: solve: the solve rate held in CI (hypothesis's examples of a slow test differ from run
#: to run, even derandomized, so a bound on a dozen of them fails by chance)
SLICE, SLICE_SOLVED, SLICE_CELLS = 16, 8, 64


def _outcomes(examples: int, cells: tuple[int, ...], folder) -> list[dict]:
    rows = []

    @settings(max_examples=examples, deadline=None, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(data=couette_scene_files(cells))
    def check(data):
        row = robustness.run_file(data, folder)
        rows.append(row)
        assert row["outcome"] in ("solved", "refused"), (row, io.dump_toml(data))
        if row["outcome"] == "refused":
            assert row["reason"] in CLASSES, row
            assert row["detail"].startswith(row["reason"] + ": ")

    check()
    return rows


def _rate(rows: list[dict]) -> float:
    return sum(r["outcome"] == "solved" for r in rows) / len(rows)


def test_valid_scenes_are_solved_or_refused_with_a_class(tmp_path):
    rows = _outcomes(FAST_EXAMPLES, FAST_CELLS, tmp_path)
    assert len(rows) >= FAST_EXAMPLES


def test_a_slice_of_the_fixed_sample_is_solved_at_its_rate(tmp_path):
    files = valid_scenes.sample(SLICE)
    for data in files:
        data["numerics"]["cells"] = min(data["numerics"]["cells"], SLICE_CELLS)
    rows = [robustness.run_file(data, tmp_path) for data in files]
    refused = [r for r in rows if r["outcome"] != "solved"]
    assert all(r["outcome"] == "refused" and r["reason"] in CLASSES for r in refused), refused
    assert len(rows) - len(refused) >= SLICE_SOLVED, [r["reason"] for r in rows]


@pytest.mark.slow
def test_valid_scenes_long(tmp_path):
    rows = _outcomes(LONG_EXAMPLES, valid_scenes.CELLS, tmp_path)
    assert len(rows) >= LONG_EXAMPLES
    assert _rate(rows) >= LONG_RATE


def test_the_sample_is_fixed_valid_and_covers_the_hard_regions():
    """The benchmark's sample: the same files for the same seed, every one valid, and every
    region the issue lists drawn at least 40 times in the 400."""
    files = valid_scenes.sample(400)
    assert files[:3] == valid_scenes.sample(3)
    assert valid_scenes.sample(3, seed=1) != files[:3]
    for data in files:
        io.couette_from_dict(data)
    counts = {name: sum(name in valid_scenes.regions(d) for d in files)
              for name in robustness.REGIONS}
    assert min(counts.values()) >= 40, counts
    families = {d["model"]["family"] for d in files}
    assert families == {"ktgf", "ktgf_friction", "divergence", "mu_i"}


def test_the_table_counts_every_scene_once_per_region():
    rows = [{"index": 0, "outcome": "solved", "reason": "", "detail": "",
             "regions": ["family ktgf", "fill", "gap 25-60 d"]},
            {"index": 1, "outcome": "refused", "reason": "no_steady_state",
             "detail": "no_steady_state: x", "regions": ["family ktgf", "pressure"]}]
    table = {r["region"]: r for r in robustness.table(rows)}
    assert table["all"]["scenes"] == 2
    assert table["all"]["solved"] == 1
    assert table["family ktgf"]["failure_rate"] == 0.5
    assert table["pressure"]["classes"] == {"refused:no_steady_state": 1}
    assert table["gap 25-60 d"]["failure_rate"] == 0.0
    assert table["gap 60-200 d"]["scenes"] == 0
    text = robustness.markdown({"rows": rows, "seed": 7, "seconds": 1.0})
    assert "| pressure | 1 | 0 | 100 % | refused:no_steady_state 1 |" in text
    later = [{**rows[0], "index": 0}, {**rows[1], "outcome": "solved", "reason": ""},
             {**rows[1], "index": 2}]  # scene 2: not in the first run, not compared
    text = robustness.before_after({"rows": rows}, {"rows": later})
    assert "| all | 2 | 1 | 2 | 50 % | 0 % |" in text
    assert "| pressure | 1 | 0 | 1 | 100 % | 0 % |" in text
    assert "gap 60-200 d" not in text  # no scenes there


def test_cli_exit_3_leads_with_the_class(tmp_path, capsys):
    """A pressure below the least pressure of the sheared gas: exit 3, one line on stderr
    naming the class and the evidence."""
    data = valid_scenes.sample(1)[0]
    data.update(
        geometry={"r_inner": 0.05, "r_outer": 0.07}, drive={"wall_speed": 1.0},
        material={"diameter": 2e-3, "density": 2500.0, "restitution": 0.9},
        model={"family": "ktgf"}, confinement={"pressure": 10.0}, numerics={"cells": 32})
    for key in ("walls", "physics"):
        data.pop(key, None)
    path = tmp_path / "below.toml"
    path.write_text(io.dump_toml(data))
    out = tmp_path / "out.json"
    assert cli.main(["solve", str(path), "--json", str(out)]) == cli.EXIT_SOLVER
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert err.startswith("granpde: solver failed: no_steady_state: the pressure 10 Pa is "
                          "below")
    assert not out.exists()
    json.dumps(err)  # plain text


@pytest.mark.parametrize("cells", [32, 64])
def test_no_wrong_stress_at_exit_0_on_the_wide_dense_limit(cells):
    """The exact planar dense limit in a 6-band gap (T falls 5 decades): a state accepted
    at its round-off floor above floor_tol held a stress 55 % off the exact one on 64
    cells. Now: the exact stress to 1 % (the second-order error of 32 cells is 2e-3), or
    a refusal at the round-off floor."""
    from granpde._commands import SolverFailure, solve_checked
    from granpde.bench import exact

    ex = exact.dense_limit(lengths=6.0)
    try:
        sol = solve_checked(ex.scene(cells), {})
    except SolverFailure as err:
        reason = err.reason
    else:
        reason = None
        assert sol.shear_stress_inner == pytest.approx(ex.tau_inner, rel=1e-2)
    assert reason in (None, "round_off_floor")
