"""``granpde solve`` on (r, z) scene files: the JSON contract and the bad-input rules."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from granpde.cli import EXIT_BAD_INPUT, main
from granpde.scenes.cylinder import CellWall

SCENE = """
[scene]
kind = "{kind}"
[geometry]
r_inner = 0.065
r_outer = 0.105
height = 0.02
{split}
[drive]
omega = 0.16
[gravity]
g = 9.81
[top]
pressure = 1.5
[material]
diameter = 3e-4
density = 2500.0
[model]
family = "{family}"
{model}
[numerics]
cells_r = {cells_r}
cells_z = 6
"""


def _write(tmp_path, kind="couette_depth", family="newtonian", model='viscosity = 0.5',
           split="", cells_r=8):
    path = tmp_path / "scene.toml"
    path.write_text(SCENE.format(kind=kind, family=family, model=model, split=split,
                                 cells_r=cells_r))
    return path


@pytest.mark.parametrize(("kind", "split", "family", "model"), [
    ("couette_depth", "", "newtonian", "viscosity = 0.5"),
    ("split_bottom", "r_split = 0.085", "mu_i", ""),
    ("split_bottom", "r_split = 0.085\n[walls.top]\nfrictionless = true\nfluidity = 'local'",
     "nonlocal", "A = 0.5"),
])
def test_json_contract(tmp_path, capsys, kind, split, family, model):
    path = _write(tmp_path, kind, family, model, split)
    out = tmp_path / "out.json"
    png = tmp_path / "maps.png"
    assert main(["solve", str(path), "--json", str(out), "--plot", str(png)]) == 0
    data = json.loads(out.read_text())
    assert len(data["r"]) == 8
    assert len(data["z"]) == 6
    for key in ("u_theta", "omega", "nu", "pressure", "shear_rate", "inertial_number"):
        assert np.shape(data[key]) == (8, 6), key
    assert data["temperature"] is None
    assert (data["fluidity"] is None) == (family != "nonlocal")
    assert set(data["torque"]) == {p for p in data["scene"]["patches"]}
    assert abs(data["torque_imbalance"]) < 1e-10
    assert sum(data["torque"].values()) == pytest.approx(0.0, abs=1e-10 * max(
        abs(v) for v in data["torque"].values()))
    for key in ("residual", "iterations", "seconds"):
        assert math.isfinite(data[key])
    np.testing.assert_allclose(np.array(data["omega"]) * np.array(data["r"])[:, None],
                               data["u_theta"], rtol=1e-12)
    assert data["scene"]["kind"] == kind
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "torque_imbalance" in capsys.readouterr().out


@pytest.mark.parametrize(("changes", "message"), [
    ({"split": "r_split = 0.085"}, "unknown key 'r_split' in [geometry]"),
    ({"kind": "split_bottom", "split": "r_split = 0.2"}, "r_split must lie between"),
    ({"kind": "split_bottom"}, "[geometry] needs r_split"),
    ({"cells_r": 3}, "cells_r must be an integer in [4, 1024]"),
    ({"model": "viscosity = -1.0"}, "viscosity must be > 0"),
    ({"kind": "bowl_of_soup"}, "kind must be one of"),
    ({"kind": "bowl"}, "[geometry] needs r_disc"),
    ({"kind": "bowl", "split": "r_disc = 0.2"}, "r_disc must lie in (r_inner, r_outer]"),
    ({"kind": "bowl", "split": "r_disc = 0.05"}, "r_disc must lie in (r_inner, r_outer]"),
    ({"kind": "bowl", "split": "r_disc = 0.0"}, "[geometry] r_disc must be a number in (0,"),
    ({"kind": "bowl", "split": "r_split = 0.085"}, "unknown key 'r_split' in [geometry]"),
    ({"split": "r_disc = 0.085"}, "unknown key 'r_disc' in [geometry]"),
    ({"kind": "split_bottom", "split": "r_split = 0.085\nr_disc = 0.085"},
     "unknown key 'r_disc' in [geometry]"),
    ({"family": "mu_i", "model": "", "kind": "split_bottom", "split": "r_split = 0.085\n"
      "[walls.bottom]\nslip = 'johnson_jackson'"}, "slip is not used by the mu_i family"),
    ({"family": "mu_i", "model": "", "split": "[walls.inner]\nfluidity = 'local'"},
     "fluidity is not used by the mu_i family"),
    ({"family": "nonlocal", "model": "", "split": "[walls.inner]\nfluidity = 'wet'"},
     "fluidity must be one of"),
    ({"family": "nonlocal", "model": "A = 0.0"}, "A = 0 is the local limit"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, changes, message):
    path = _write(tmp_path, **changes)
    out = tmp_path / "out.json"
    assert main(["solve", str(path), "--json", str(out)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert message in err, err
    assert not out.exists()


def test_a_fluidity_condition_alone_keeps_the_sides_default_slip(tmp_path):
    """``fluidity`` alone in a wall section changes only that condition: the lid stays
    frictionless, couette_depth's floor too, a cylinder no-slip."""
    from granpde.io import load_scene

    split = "[walls.top]\nfluidity = 'local'\n[walls.bottom]\nfluidity = 'local'\n" \
            "[walls.inner]\nfluidity = 'local'"
    path = _write(tmp_path, family="nonlocal", model="", split=split)
    _, scene, _ = load_scene(path)
    walls = {p.side: p.wall for p in scene.patches}
    assert walls["top"] == CellWall("frictionless", fluidity="local")
    assert walls["bottom"] == CellWall("frictionless", fluidity="local")
    assert walls["inner"] == CellWall(fluidity="local")
    assert walls["outer"] == CellWall()


def test_nonlocal_split_bottom_example_solves(tmp_path, capsys):
    """The gallery's nonlocal split-bottom scene file, on a coarser grid."""
    from pathlib import Path

    example = Path(__file__).parents[2] / "gallery" / "scenes" / "split_bottom_nonlocal.toml"
    coarse = tmp_path / "coarse.toml"
    coarse.write_text(example.read_text().replace("cells_r = 32", "cells_r = 16")
                      .replace("cells_z = 16", "cells_z = 8"))
    out = tmp_path / "out.json"
    assert main(["solve", str(coarse), "--json", str(out)]) == 0
    assert "split_bottom, nonlocal model, 16 x 8 cells" in capsys.readouterr().out
    data = json.loads(out.read_text())
    assert np.min(data["fluidity"]) > 0.0
    assert abs(data["torque_imbalance"]) < 1e-10
