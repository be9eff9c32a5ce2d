"""Smoke tests of the benchmark machinery on tiny configurations (no timing asserts)."""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict, replace

import numpy as np
import pytest

from granpde.analysis.couette import solve_couette
from granpde.bench import add_parser, bvp, cases, conservation, exact, regularisation, steppers
from granpde.bench import workprecision as wp
from granpde.scenes.couette import Wall


def tiny_config() -> wp.Config:
    return replace(
        wp.config(quick=True), families=("ktgf",), sizes=(32, 64), ref_sizes=(32, 64, 128),
        repeats=1, big_repeats=1, cold={}, steppers={"granpde-implicit": (16,)},
        stepper_families=("ktgf",), pypde_families=(), cap=5.0, bvp_tols=(1e-3,),
        bvp_max_nodes=2000, bvp_families=("ktgf",), exact=("dense_limit",),
        exact_sizes=(32, 64), fourth_sizes=(32, 64, 128), fourth_ref_sizes=(32, 64, 128),
        sixth_sizes=(32, 64), sixth_ref_sizes=(32, 64, 128), sweep_cells=32)


@pytest.fixture(scope="module")
def report():
    return wp.run_report(cfg=tiny_config(), log=lambda *a: None)


def test_report_contents(report):
    fam = report["families"]["ktgf"]
    methods = {p["method"] for p in fam["points"]}
    assert {"granpde steady (warm)", "granpde steady + Richardson",
            "granpde-implicit to steady", "solve_bvp (first guess)",
            "solve_bvp (guess: granpde N=32)", wp.FOURTH, wp.SIXTH} <= methods
    ref = fam["reference"]
    assert ref["discretisation_order"] == 6  # the reference of a kinetic model
    assert ref["order"] > 5.0  # at least the formal order less one (the errors may cross zero)
    assert 3.0 < ref["checks"]["order_4"]["order"] < 5.0
    assert 1.0 < ref["checks"]["order_2"]["order"] < 3.0
    assert abs(ref["checks"]["order_2"]["value"] / ref["value"] - 1.0) < 1e-4
    assert abs(ref["checks"]["order_4"]["value"] / ref["value"] - 1.0) < 1e-7
    sixth = sorted((p["extra"]["cells"], p["error"]) for p in fam["points"]
                   if p["method"] == wp.SIXTH)
    assert sixth[1][1] < sixth[0][1] / 32
    fourth = sorted((p["extra"]["cells"], p["error"]) for p in fam["points"]
                    if p["method"] == wp.FOURTH)
    steady = dict((p["extra"]["cells"], p["error"]) for p in fam["points"]
                  if p["method"] == "granpde steady (warm)")
    assert fourth[1][1] < fourth[0][1] / 8
    assert fourth[1][1] < steady[64] / 100  # far more accurate on the same grid
    summary = fam["summary"]
    assert summary["fourth_64_error"] == fourth[1][1]
    (ext,) = [p for p in fam["points"] if p["method"] == wp.FOURTH_R]
    assert ext["setting"] == "N=32+64+128"
    assert 3.0 < ext["extra"]["order"] < 5.0
    assert {"best_bvp", "best_bvp_seeded", "best_pypde", "best_implicit"} <= set(summary)
    for p in fam["points"]:
        assert p["seconds"] > 0
        if p["ok"]:
            assert np.isfinite(p["error"])
    # solve_bvp and the extrapolated finite volumes agree on the stress
    assert fam["reference"]["bvp_check"]["relative_difference"] < 1e-4
    assert "exponent" in fam["growth"]
    assert fam["sweep_step"]["ok"]
    ex = report["exact"]["dense_limit"]
    steady = [p for p in ex["points"] if p["method"] == "granpde steady (warm)"]
    assert steady[1]["error"] < steady[0]["error"] < 1e-2
    for key in ("uname", "cpu_model", "python", "numpy", "numba", "py-pde"):
        assert report["machine"][key]


def test_write_outputs(report, tmp_path):
    paths = wp.write(report, tmp_path / "out")
    assert paths["png"].stat().st_size > 10_000
    data = json.loads(paths["json"].read_text())
    assert data["families"]["ktgf"]["reference"]["value"] > 0
    md = paths["md"].read_text()
    assert "| family | steady N=256 warm [s]" in md
    assert "granpde steady (warm)" in md
    assert "solve_bvp seeded by granpde N=32" in md
    assert "Check, order 2: Reference tau_i" in md
    assert "| 6th order N=128 [s] |" in md


def test_speedups_pick_the_cheapest_granpde_grid_as_accurate():
    pts = [wp.Point("granpde steady (warm)", "N=64", 1.0, error=1e-3),
           wp.Point("granpde steady (warm)", "N=128", 2.0, error=2e-4),
           wp.Point("solve_bvp (first guess)", "tol=1e-3", 10.0, error=5e-4),
           wp.Point("solve_bvp (first guess)", "tol=1e-8", 10.0, error=1e-9)]
    rows = wp.speedups(pts)
    assert rows[0]["speedup"] == pytest.approx(5.0)
    assert rows[0]["granpde"] == "granpde steady (warm) N=128"
    assert rows[1]["speedup"] is None


def test_cold_process():
    out = wp.cold_run("ktgf", 16)
    assert "error" not in out, out.get("error")
    assert out["first_s"] > 0
    assert out["process_wall_s"] > out["first_s"]
    assert out["tau_inner"] > 0


def test_bvp_failure_is_reported_not_raised():
    r = bvp.solve_couette_bvp(exact.dense_limit().scene(32), tol=1e-3, max_nodes=200)
    assert not r.success
    assert r.message


def test_stepper_at_the_cap_reports_where_it_got():
    r = steppers.run_to_steady(cases.base(cells=16), "granpde-implicit", cap=1e-9)
    assert not r.steady
    assert "cap" in r.stop_reason
    assert np.isfinite(r.residual)


def test_regularisation_study_and_table():
    rows = regularisation._study(
        "tol [-]", "ktgf base, 16 cells", (1e-10, 1e-6),
        lambda t: solve_couette(cases.base(cells=16), tol=t))
    assert rows[0].tau_change == 0.0
    assert rows[1].tau_change < 1e-5
    md = regularisation.markdown({"cells": 16, "studies": {"tol": [asdict(r) for r in rows]}})
    assert "| tol [-] | status |" in md


@pytest.mark.parametrize("walls", [
    dict(inner=Wall("johnson_jackson", "adiabatic", specularity=0.1),
         outer=Wall(temperature="fixed", value=0.01)),
    dict(inner=Wall("johnson_jackson", "fixed", value=0.05),
         outer=Wall("johnson_jackson", "johnson_jackson"), centrifugal=True, fill=None,
         pressure=300.0),
], ids=["jj-adiabatic|fixed", "jj-fixed|jj/pressure/centrifugal"])
def test_energy_balance_closes_for_every_wall_kind(walls):
    sol = solve_couette(cases.base(cells=32, **walls), tol=1e-11)
    balances = conservation.check_all(sol)
    terms = balances["energy"].terms
    if walls["inner"].temperature == "adiabatic":
        assert terms["slip_work_lost"] > 0
    assert terms["wall_heat_loss"] != 0.0
    for b in balances.values():
        assert b.relative_error < 1e-9, b


def test_cli_hook(tmp_path):
    parser = argparse.ArgumentParser(prog="granpde")
    add_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["bench", "--quick", "--out", str(tmp_path)])
    assert args.quick
    assert args.out == tmp_path
    assert callable(args.func)
