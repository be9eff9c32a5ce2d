"""``granpde solve`` on Couette scene files: JSON and PNG output, exit codes 2 and 3."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from granpde import cli, io
from granpde.analysis.couette import solve_couette

SCENE = """\
[scene]
kind = "couette"
name = "test"

[geometry]
r_inner = {r_inner}
r_outer = {r_outer}

[drive]
{drive}

[material]
diameter = {diameter}
density = 2500.0
restitution = {restitution}

[confinement]
{confinement}

[model]
family = "divergence"
radial = "{radial}"
nu_max = 0.63
beta = 1.75
{model_extra}

[walls.inner]
slip = "no_slip"
temperature = "adiabatic"
{wall_extra}

[walls.outer]
slip = "no_slip"
temperature = "adiabatic"

[physics]
centrifugal = false

[numerics]
cells = {cells}
{numerics_extra}
"""
DEFAULTS = {
    "r_inner": 0.05,
    "r_outer": 0.07,
    "drive": "wall_speed = 1.0",
    "diameter": 2e-3,
    "restitution": 0.9,
    "confinement": "fill = 0.55",
    "radial": "sinclair_jackson",
    "model_extra": "",
    "wall_extra": "",
    "cells": 64,
    "numerics_extra": "",
}
ARRAYS = ("r", "u_theta", "temperature", "nu", "pressure")
SCALARS = ("shear_stress_inner", "torque_per_height", "residual", "iterations", "seconds")
GALLERY = Path(__file__).parents[2] / "gallery" / "scenes" / "couette_divergence.toml"


def write_scene(folder: Path, **changes) -> Path:
    path = folder / "scene.toml"
    path.write_text(SCENE.format(**{**DEFAULTS, **changes}))
    return path


def only_the_scene_left(folder: Path) -> bool:
    """No JSON, PNG or temporary file was left beside the scene."""
    return sorted(p.name for p in folder.iterdir()) == ["scene.toml"]


def test_solve_writes_json_and_plot(tmp_path, capsys):
    scene_file = write_scene(tmp_path)
    (tmp_path / "out").mkdir()
    out, png = tmp_path / "out" / "result.json", tmp_path / "profiles.png"
    assert cli.main(["solve", str(scene_file), "--json", str(out), "--plot", str(png)]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    assert f"wrote {out}" in captured.out
    data = json.loads(out.read_text())
    for key in ARRAYS:
        assert isinstance(data[key], list), key
        assert len(data[key]) == 64, key
        assert all(np.isfinite(data[key])), key
    for key in SCALARS:
        assert isinstance(data[key], int | float), key
    # the same scene solved directly gives the same numbers
    scene, options = io.couette_from_dict(io.load_toml(scene_file))
    assert data["scene"] == json.loads(json.dumps(scene.describe()))
    assert data["scene"]["kind"] == "couette"
    assert data["scene"]["model"]["family"] == "divergence"
    sol = solve_couette(scene, **options)
    for key in ARRAYS:
        np.testing.assert_allclose(data[key], getattr(sol, key), rtol=1e-12, err_msg=key)
    assert data["shear_stress_inner"] == pytest.approx(sol.shear_stress_inner, rel=1e-12)
    # physics of the result
    assert data["residual"] < 1e-8
    assert data["iterations"] > 0
    assert data["torque_per_height"] == pytest.approx(
        2 * np.pi * 0.05**2 * data["shear_stress_inner"], rel=1e-12)
    assert np.all(np.diff(data["u_theta"]) < 0)  # the inner cylinder drags the material
    assert 0.0 < min(data["u_theta"]) < max(data["u_theta"]) < 1.0
    assert data["mean_fill"] == pytest.approx(0.55, rel=1e-12)
    # a real PNG
    head = png.read_bytes()[:8]
    assert head == b"\x89PNG\r\n\x1a\n"
    assert png.stat().st_size > 10_000


def test_gallery_scene_solves(tmp_path, capsys):
    out = tmp_path / "gallery.json"
    assert cli.main(["solve", str(GALLERY), "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert len(data["r"]) == 128
    assert data["residual"] < 1e-8
    # a shear band at the inner wall: T falls by decades across the 10 d gap
    temperature = np.array(data["temperature"])
    assert temperature[0] > 100 * temperature[-1]
    assert "Couette cell, divergence model" in capsys.readouterr().out


def test_high_orders_from_the_scene_file(tmp_path):
    results = {}
    for order in (2, 4, 6):
        out = tmp_path / f"order{order}.json"
        scene = write_scene(tmp_path, numerics_extra=f"order = {order}")
        assert cli.main(["solve", str(scene), "--json", str(out)]) == 0
        results[order] = json.loads(out.read_text())
    for order in (4, 6):
        assert results[order]["order"] == order
        assert results[order]["mean_fill"] == pytest.approx(0.55, rel=1e-12)
    # the 64-cell second-order error (~1e-3) against high-order solves far more accurate
    tau = {order: r["shear_stress_inner"] for order, r in results.items()}
    assert 1e-5 < abs(tau[2] / tau[6] - 1.0) < 1e-2
    assert abs(tau[4] / tau[6] - 1.0) < 1e-3 * abs(tau[2] / tau[6] - 1.0)


def test_omega_drive_equals_wall_speed(tmp_path):
    results = []
    for drive in ("wall_speed = 1.0", "omega = 20.0"):
        folder = tmp_path / drive.split()[0]
        folder.mkdir()
        out = folder / "result.json"
        assert cli.main(["solve", str(write_scene(folder, drive=drive)), "--json", str(out)]) == 0
        results.append(json.loads(out.read_text()))
    assert results[1]["scene"]["wall_speed"] == pytest.approx(1.0, rel=1e-15)
    np.testing.assert_allclose(results[1]["u_theta"], results[0]["u_theta"], rtol=1e-12)


BAD_SCENES = [
    ({"confinement": "fill = 0.63"}, "fill"),  # fill == nu_max
    ({"confinement": "fill = 0.7"}, "fill"),
    ({"confinement": "fill = 0.0"}, "fill"),
    ({"confinement": "fill = 0.5\npressure = 10.0"},
     "[confinement] needs exactly one of fill or pressure"),
    ({"confinement": "pressure = -5.0"}, "pressure"),
    ({"r_inner": 0.07}, "r_inner must be < r_outer"),
    ({"r_inner": 0.08}, "r_inner must be < r_outer"),
    ({"r_inner": -0.05}, "r_inner"),
    ({"diameter": -2e-3}, "diameter"),
    ({"diameter": 0.0}, "diameter"),
    ({"cells": -4}, "cells"),
    ({"restitution": 0.0}, "restitution"),
    ({"restitution": 1.5}, "restitution"),
    ({"restitution": 1.0}, "heat sink"),  # e = 1 and adiabatic walls: no steady state
    ({"restitution": '"nan"'}, "restitution"),
    ({"drive": "wall_speed = 0.0"}, "wall_speed"),
    ({"drive": "wall_speed = 1.0\nomega = 20.0"},
     "[drive] needs exactly one of wall_speed or omega"),
    ({"drive": 'wall_speed = "fast"'}, "wall_speed"),
    ({"drive": "wall_speed = 1e300"}, "wall_speed"),  # finite, but overflows (d rate)^2
    ({"model_extra": "colour = 1"}, "colour"),
    ({"wall_extra": "roughness = 1"}, "roughness"),
    ({"wall_extra": "value = 1.0"}, "value"),
    ({"numerics_extra": "tolerance = 1e-8"}, "tolerance"),
    ({"numerics_extra": "order = 3"}, "[numerics] order must be one of 2, 4, 6, got 3"),
    ({"radial": "nope"}, "[model] radial must be one of"),
    ({"model_extra": "[extra]"}, "unknown section [extra]"),
    ({"model_extra": "beta = ["}, "not valid TOML"),
]


@pytest.mark.parametrize(("changes", "match"), BAD_SCENES)
def test_bad_scene_exits_2_with_one_line(tmp_path, capsys, changes, match):
    out = tmp_path / "result.json"
    argv = ["solve", str(write_scene(tmp_path, **changes)), "--json", str(out), "--plot",
            str(tmp_path / "p.png")]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("granpde: ")
    assert match in err
    assert "Traceback" not in err
    assert only_the_scene_left(tmp_path)


def test_solver_failure_exits_3_without_output(tmp_path, capsys):
    out = tmp_path / "result.json"
    argv = ["solve", str(write_scene(tmp_path, numerics_extra="max_iter = 1")), "--json",
            str(out), "--plot", str(tmp_path / "p.png")]
    assert cli.main(argv) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("granpde: solver failed: ")
    assert "at cell" in err
    assert "Traceback" not in err
    assert only_the_scene_left(tmp_path)
