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
    assert "--rtol is only available for couette scenes" in err
