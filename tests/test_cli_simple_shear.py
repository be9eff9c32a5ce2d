"""``granpde solve`` on homogeneous simple-shear scene files."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from granpde import cli, schema
from granpde.scenes import SimpleShear, solve_simple_shear
from granpde.testing import strategies as gst

SCENE = """\
[scene]
kind = "simple_shear"

[drive]
shear_rate = {shear_rate}

[material]
diameter = {diameter}
density = 2500.0
restitution = {restitution}

[confinement]
fill = {fill}

[model]
family = "{family}"
{model_extra}
"""
DEFAULTS = {
    "shear_rate": 10.0,
    "diameter": 1e-3,
    "restitution": 0.9,
    "fill": 0.55,
    "family": "ktgf",
    "model_extra": "",
}


def write_scene(tmp_path: Path, **changes) -> Path:
    path = tmp_path / "scene.toml"
    path.write_text(SCENE.format(**{**DEFAULTS, **changes}))
    return path


@pytest.mark.parametrize("family", ["ktgf", "ktgf_friction", "divergence"])
def test_solve_writes_json(tmp_path, capsys, family):
    out = tmp_path / "result.json"
    assert cli.main(["solve", str(write_scene(tmp_path, family=family)), "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    scene = data["scene"]
    assert scene["kind"] == "simple_shear"
    assert scene["fill"] == 0.55
    assert scene["model"]["family"] == family
    expected = solve_simple_shear(
        SimpleShear(gst.cached_model(family, restitution=0.9), 0.55, 10.0, 1e-3, 2500.0)
    )
    for key in ("temperature", "shear_stress", "pressure", "mu_eff"):
        assert data[key] == pytest.approx(getattr(expected, key), rel=1e-12), key
    assert data["mu_eff"] == pytest.approx(data["shear_stress"] / data["pressure"], rel=1e-12)
    captured = capsys.readouterr()
    assert f"wrote {out}" in captured.out
    assert captured.err == ""


BAD_SCENES = [
    ({"fill": 0.7}, "fill"),
    ({"fill": "nan"}, "fill"),
    ({"fill": "-inf"}, "fill"),
    ({"shear_rate": -1.0}, "shear_rate"),
    ({"shear_rate": 0.0}, "shear_rate"),
    ({"shear_rate": 1e200}, "[drive] shear_rate must be a number in (0, 100000] 1/s"),
    ({"diameter": 0.0}, "diameter"),
    ({"restitution": 1.5}, "restitution"),
    ({"restitution": 1.0}, "restitution"),
    ({"fill": '"dense"'}, "fill"),
    ({"family": "nope"}, "[model] family must be one of"),
    ({"model_extra": 'radial = "nope"'}, "[model] radial must be one of"),
    ({"model_extra": "beta = 0.5", "family": "divergence"}, "beta"),
    ({"model_extra": "colour = 1"}, "colour"),
    ({"model_extra": "[extra]"}, "unknown section [extra]"),
    ({"model_extra": "restitution = ["}, "not valid TOML"),
]


@pytest.mark.parametrize(("changes", "match"), BAD_SCENES)
def test_bad_scene_exits_2_with_one_line(tmp_path, capsys, changes, match):
    out = tmp_path / "result.json"
    assert cli.main(["solve", str(write_scene(tmp_path, **changes)), "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("granpde: ")
    assert match in err
    assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.toml"]  # no JSON, no temp file


def test_missing_scene_file(tmp_path, capsys):
    assert cli.main(["solve", str(tmp_path / "missing.toml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "does not exist" in err


def test_unknown_scene_kind(tmp_path, capsys):
    path = write_scene(tmp_path)
    path.write_text(path.read_text().replace('"simple_shear"', '"vortex"'))
    assert cli.main(["solve", str(path)]) == 2
    assert ("[scene] kind must be one of \"simple_shear\", \"couette\", \"couette_depth\", "
            "\"split_bottom\", \"bowl\", got 'vortex'") in \
        capsys.readouterr().err


def test_installed_entry_point(tmp_path):
    exe = Path(sys.executable).with_name("granpde")
    out = tmp_path / "result.json"
    good = subprocess.run(
        [str(exe), "solve", str(write_scene(tmp_path)), "--json", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert good.returncode == 0, good.stderr
    assert json.loads(out.read_text())["mu_eff"] == pytest.approx(0.30745, abs=1e-5)
    bad_dir = tmp_path / "bad"
    bad_dir.mkdir()
    bad = subprocess.run(
        [
            str(exe),
            "solve",
            str(write_scene(bad_dir, fill=0.7)),
            "--json",
            str(bad_dir / "result.json"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1
    assert "fill" in bad.stderr
    assert not (bad_dir / "result.json").exists()


def test_table_lists_every_simple_shear_family_with_bagnold_scaling(tmp_path):
    """``granpde table`` at two shear rates: one row per family and fill that homogeneous
    shear takes; the stresses scale as the rate squared (Bagnold) except the frictional
    stress of ktgf_friction above its onset fraction, which does not grow with the rate."""
    tables = {}
    for rate in (10.0, 20.0):
        out = tmp_path / f"table_{rate:g}.json"
        assert cli.main(["table", "--shear-rate", str(rate), "--fill", "0.3", "0.55",
                         "--json", str(out)]) == 0
        tables[rate] = json.loads(out.read_text())["rows"]
    families = {row["family"] for row in tables[10.0]}
    assert families == set(schema.KINDS["simple_shear"].families)
    assert len(tables[10.0]) == 2 * len(families)
    for slow, fast in zip(tables[10.0], tables[20.0], strict=True):
        assert (slow["family"], slow["fill"]) == (fast["family"], fast["fill"])
        ratio = fast["shear_stress"] / slow["shear_stress"]
        if (slow["family"], slow["fill"]) == ("ktgf_friction", 0.55):
            assert 1.0 < ratio < 2.0
            continue
        assert ratio == pytest.approx(4.0, rel=1e-9)
        assert fast["pressure"] / slow["pressure"] == pytest.approx(4.0, rel=1e-9)
