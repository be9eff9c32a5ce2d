"""Sweep files: parsing, and bad input treated as in scene files (exit 2, one line)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from granpde import io
from granpde.cli import main
from granpde.sweep import spec as sweep_spec

from ._common import AXES, BASE, SWEEP, write

ROOT = Path(__file__).resolve().parents[2]


def test_product_of_axes_last_one_fastest():
    spec = sweep_spec.parse(SWEEP)
    assert spec.dims == ("confinement.fill", "drive.wall_speed")
    assert spec.shape == (2, 4)
    assert spec.size == 8
    assert spec.chain_key == "drive.wall_speed"
    np.testing.assert_allclose(spec.axes[1].values, [0.5, 1.0, 2.0, 4.0], rtol=1e-14)
    assert spec.assignment((1, 2)) == {"confinement.fill": 0.55, "drive.wall_speed": 2.0}
    data = spec.scene_dict((1, 2))
    assert data["confinement"] == {"fill": 0.55}
    assert data["drive"] == {"wall_speed": 2.0}


def test_zip_varies_keys_together_and_replaces_the_exclusive_key():
    text = BASE + """
[[axis]]
key = "confinement.pressure"
values = [10.0, 100.0]
[[axis.zip]]
key = "geometry.r_outer"
values = [0.07, 0.08]
"""
    spec = sweep_spec.parse(text)
    assert spec.shape == (2,)
    data = spec.scene_dict((1,))
    assert data["confinement"] == {"pressure": 100.0}  # fill removed: one confinement
    assert data["geometry"]["r_outer"] == 0.08


def test_base_from_a_scene_file(tmp_path):
    (tmp_path / "cell.toml").write_text(BASE.replace("[base.", "["), encoding="utf-8")
    spec = sweep_spec.load(write(tmp_path, 'base = "cell.toml"\n' + AXES))
    assert spec.base["numerics"]["cells"] == 16
    assert spec.base_text.startswith("\n[scene]")


def test_chain_along_a_chosen_axis():
    spec = sweep_spec.parse('chain = "confinement.fill"\n' + SWEEP)
    assert spec.chain == 0


BAD = [
    ("unknown top key", 'colour = "red"\n' + SWEEP, "unknown key(s) colour"),
    ("unknown axis key", SWEEP.replace('spacing = "log"', 'spacing = "log"\nstep = 2'),
     "unknown key(s) step in [axis 2 (drive.wall_speed)]"),
    ("bad axis key", SWEEP.replace('"drive.wall_speed"', '"wall_speed"'),
     "bad axis key 'wall_speed'"),
    ("unknown scene key", SWEEP.replace('"drive.wall_speed"', '"drive.speed"'),
     "axis 2 (drive.speed): unknown key 'speed' in [drive]"),
    ("bad range", SWEEP.replace("[0.5, 4.0, 4]", "[0.5, 4.0]"), "range must be [low, high, count]"),
    ("bad range count", SWEEP.replace("[0.5, 4.0, 4]", "[0.5, 4.0, 0]"),
     "range count must be an integer >= 1"),
    ("bad log range", SWEEP.replace("[0.5, 4.0, 4]", "[0.0, 4.0, 4]"),
     "a log range needs low and high > 0"),
    ("empty axis", SWEEP.replace("[0.4, 0.55]", "[]"), "values must be a non-empty list"),
    ("no axis", BASE, "missing key(s) axis"),
    ("value out of range", SWEEP.replace("[0.4, 0.55]", "[0.4, 0.7]"),
     "axis 1 at confinement.fill = 0.7: fill must"),
    ("value out of range inside an axis", SWEEP.replace("[0.4, 0.55]", "[0.4, 0.7, 0.5]"),
     "axis 1 at confinement.fill = 0.7: fill must"),
    ("both values and range", SWEEP.replace('values = [0.4, 0.55]',
                                            'values = [0.4]\nrange = [0.1, 0.2, 2]'),
     "give exactly one of values"),
    ("repeated key", SWEEP + '[[axis]]\nkey = "confinement.fill"\nvalues = [0.3]\n',
     "appears on more than one axis"),
    ("zip length", SWEEP + '[[axis.zip]]\nkey = "geometry.r_outer"\nvalues = [0.07]\n',
     "1 values, the axis has 4"),
    ("bad executor", 'executor = "mpi"\n' + SWEEP, "executor must be one of"),
    ("scheduler with another executor",
     'executor = "local"\nscheduler = "tcp://host:8786"\n' + SWEEP,
     'scheduler is the address of a Dask cluster: it needs executor = "dask"'),
    ("not toml", SWEEP + "[[axis]\n", "is not valid TOML"),
]


@pytest.mark.parametrize(("text", "expected"), [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_sweep_file_exits_2_with_one_line(tmp_path, capsys, text, expected):
    path = write(tmp_path, text)
    assert main(["sweep", str(path), "--out", str(tmp_path / "store")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith("granpde: "), err
    assert expected in err, err
    assert not (tmp_path / "store").exists()  # nothing half-written


def test_missing_sweep_file(tmp_path, capsys):
    assert main(["sweep", str(tmp_path / "none.toml"), "--out", str(tmp_path / "s")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_a_scheduler_in_the_file_implies_dask():
    spec = sweep_spec.parse('scheduler = "tcp://host:8786"\n' + SWEEP)
    assert (spec.executor, spec.scheduler) == ("dask", "tcp://host:8786")


def test_parse_raises_scene_error():
    with pytest.raises(io.SceneError, match="range"):
        sweep_spec.parse(SWEEP.replace("[0.5, 4.0, 4]", "[4.0, 4.0, 3]"))


@pytest.mark.parametrize("path", sorted((ROOT / "gallery" / "sweeps").glob("*.toml")),
                         ids=lambda p: p.stem)
def test_gallery_sweep_files_parse(path):
    spec = sweep_spec.load(path)
    assert spec.size >= 4
    assert len(spec.axes) == 2
