"""``granpde solve SCENE.toml --rtol R [--explain]`` and ``[numerics] rtol``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from granpde import cli, schema

GALLERY = Path(__file__).parents[2] / "gallery" / "scenes"
DIVERGENCE = GALLERY / "couette_divergence.toml"


def run(capsys, *argv):
    status = cli.main(["solve", *map(str, argv)])
    out, err = capsys.readouterr()
    return status, out, err


def test_rtol_plans_and_reports_its_verdict(capsys, tmp_path):
    out_json = tmp_path / "out.json"
    status, out, err = run(capsys, DIVERGENCE, "--rtol", "1e-4", "--json", out_json)
    assert status == 0
    assert not err
    assert "planned for rtol 0.0001: order" in out
    assert ": met" in out
    data = json.loads(out_json.read_text())
    assert data["plan"]["met"]
    assert data["plan"]["error"]["profiles"] <= 1e-4
    assert data["plan"]["plan"]["decisions"][-1]["topic"] == "discretisation"


def test_explain_prints_the_plan_table(capsys):
    status, out, _ = run(capsys, DIVERGENCE, "--rtol", "1e-6", "--explain")
    assert status == 0
    for word in ("temperature", "centrifugal", "friction", "dimension", "discretisation",
                 "discretisation estimate", "estimated error"):
        assert word in out


def test_numerics_rtol_key(capsys, tmp_path):
    text = DIVERGENCE.read_text().replace("cells = 128", "cells = 128\nrtol = 1e-3")
    scene = tmp_path / "planned.toml"
    scene.write_text(text)
    status, out, _ = run(capsys, scene)
    assert status == 0
    assert "planned for rtol 0.001" in out
    status, out, _ = run(capsys, scene, "--rtol", "1e-5")  # the flag wins
    assert status == 0
    assert "planned for rtol 1e-05" in out
    assert "rtol" in schema.describe("couette")


@pytest.mark.parametrize(("edit", "argv", "needle"), [
    (None, ["--rtol", "2"], "rtol must lie in"),
    (None, ["--explain"], "--explain explains a planned solve"),
    ("rtol = 1e-12", [], "rtol must be a number in"),
])
def test_bad_tolerances_exit_2_with_one_line(capsys, tmp_path, edit, argv, needle):
    scene = DIVERGENCE
    if edit:
        scene = tmp_path / "bad.toml"
        scene.write_text(DIVERGENCE.read_text().replace("cells = 128", f"cells = 128\n{edit}"))
    status, out, err = run(capsys, scene, *argv)
    assert status == 2
    assert needle in err
    assert err.count("\n") == 1
    assert not out


def test_rtol_is_for_couette_scenes(capsys):
    status, _, err = run(capsys, GALLERY / "simple_shear.toml", "--rtol", "1e-3")
    assert status == 2
    assert "--rtol is only available for couette, couette_depth, split_bottom scenes" in err


RZ_CELL = """[scene]
kind = "couette_depth"
[geometry]
r_inner = 0.05
r_outer = 0.07
height = 0.01
[drive]
omega = 20.0
[gravity]
g = {g}
[top]
pressure = 200.0
[material]
diameter = 0.002
density = 2500.0
[model]
family = "ktgf"
[numerics]
rtol = 1e-3
"""


def test_an_rz_cell_uniform_in_z_is_planned_as_its_cross_section(capsys, tmp_path):
    scene = tmp_path / "cell.toml"
    scene.write_text(RZ_CELL.format(g=0.0))
    out_json = tmp_path / "cell.json"
    status, out, err = run(capsys, scene, "--explain", "--json", out_json)
    assert status == 0, err
    assert "solved as its radial cross-section: inner-cylinder torque" in out
    assert "1-D (radial cross-section)" in out
    assert "uniform in z: holds" in out
    data = json.loads(out_json.read_text())
    assert data["plan"]["met"]
    assert data["plan"]["scene"]["kind"] == "couette_depth"
    # the torque per height of the radial cell times the depth
    torque = float(out.split("inner-cylinder torque ")[1].split()[0])
    assert torque == pytest.approx(data["torque_per_height"] * 0.01, rel=1e-5)


def test_an_rz_cell_with_weight_is_planned_in_rz(capsys, tmp_path):
    scene = tmp_path / "cell.toml"
    scene.write_text(RZ_CELL.format(g=9.81))
    out_json = tmp_path / "cell.json"
    status, out, err = run(capsys, scene, "--rtol", "1e-2", "--explain", "--json", out_json)
    assert status == 0, err
    assert "2-D (r, z)" in out
    assert "rho_s nu g H / p_top" in out  # what makes it depend on z
    assert "along z stress" in out
    data = json.loads(out_json.read_text())
    assert data["plan"]["met"]
    assert data["plan"]["error"]["profiles"] <= 1e-2
    assert len(data["u_theta"]) == data["plan"]["grids"][-1][0]


def test_rtol_on_a_family_the_planner_does_not_estimate_exits_2(capsys):
    status, out, err = run(capsys, GALLERY / "couette_nonlocal.toml", "--rtol", "1e-3")
    assert status == 2
    assert not out
    assert "not the nonlocal family" in err
