"""The store: records survive as written, torn tails are dropped, corruption and foreign
or mismatched stores are refused with a clear error."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

from granpde.cli import main
from granpde.sweep import spec as sweep_spec
from granpde.sweep import store
from granpde.sweep.dataset import open_store

from ._common import SWEEP, write


def _record(i, status="solved", n=16):
    rng = np.random.default_rng(i)
    profiles = {k: rng.random(n) for k in ("r", "u_theta", "temperature", "nu")}
    profiles["r"] = np.linspace(0.05, 0.07, n)
    return store.Record(i, status, "warm" if status == "solved" else "why",
                        {"shear_stress_inner": rng.random(), "iterations": 3,
                         "stalled": False} if status == "solved" else {},
                        profiles if status == "solved" else {})


@pytest.fixture
def made(tmp_path):
    spec = sweep_spec.parse(SWEEP)
    path = store.create(tmp_path / "run.sweep", spec)
    return spec, path


def test_records_round_trip_bit_for_bit(made):
    _, path = made
    with store.Writer(path, 0) as w:
        for i in range(4):
            w.append(_record(i))
    back = store.records(path)
    for i in range(4):
        want = _record(i)
        assert back[i].scalars == want.scalars
        for k, v in want.profiles.items():
            assert np.array_equal(back[i].profiles[k], v)


def test_dataset_labels_every_axis_and_variable(made):
    spec, path = made
    with store.Writer(path, 0) as w:
        w.append(_record(0))
        w.append(_record(5, "failed"))
    ds = xr.open_dataset(path)  # through granpde's xarray backend
    assert ds.status.dims == spec.dims
    assert ds.status.values[0, 0] == "solved"
    assert ds.status.values[1, 1] == "failed"
    assert ds.reason.values[1, 1] == "why"
    assert (ds.status.values == "pending").sum() == 6
    assert ds.u_theta.dims == (*spec.dims, "r")
    np.testing.assert_array_equal(ds.r.values, np.linspace(0.05, 0.07, 16))
    assert ds.shear_stress_inner.values[0, 0] == _record(0).scalars["shear_stress_inner"]
    assert np.isnan(ds.shear_stress_inner.values[1, 1])  # NaN exactly where not solved
    assert ds.attrs["sweep_text"] == SWEEP
    assert ds.attrs["granpde_version"]
    assert ds.attrs["failed_points"] == 1


def _two_records(path):
    """A log of two records; its path."""
    with store.Writer(path, 0) as w:
        w.append(_record(0))
        w.append(_record(1))
    return w.path


def test_torn_last_record_is_dropped(made):
    _, path = made
    log = _two_records(path)
    data = log.read_bytes()
    log.write_bytes(data[:-100])  # a write cut short by a kill
    assert set(store.records(path)) == {0}


def test_bad_record_before_the_end_is_corruption(made):
    _, path = made
    log = _two_records(path)
    data = bytearray(log.read_bytes())
    data[40] ^= 0xFF
    log.write_bytes(bytes(data))
    with pytest.raises(store.StoreError, match=r"corrupted: the record at byte 0 .* checksum"):
        store.records(path)


def test_garbage_in_a_log_is_corruption(made):
    _, path = made
    (path / store.RECORDS / "chain-000000-x.log").write_bytes(b"not a record at all")
    with pytest.raises(store.StoreError, match=r"corrupted: .* has no record at byte 0"):
        open_store(path)


@pytest.mark.parametrize("case", ["empty folder", "foreign manifest", "bad json", "file"])
def test_foreign_or_corrupted_store_is_refused(tmp_path, case, capsys):
    path = tmp_path / "s"
    if case == "file":
        path.write_text("x")
    else:
        path.mkdir()
    if case == "foreign manifest":
        (path / store.MANIFEST).write_text(json.dumps({"format": "zarr"}))
    if case == "bad json":
        (path / store.MANIFEST).write_text("{")
    with pytest.raises(store.StoreError, match=r"not a granpde sweep store|corrupted"):
        open_store(path)
    sweep = write(tmp_path)
    assert main(["sweep", str(sweep), "--out", str(path), "--resume"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert ("not a granpde sweep store" in err or "corrupted" in err)
    assert main(["map", str(path)]) == 2


def test_existing_store_needs_resume_and_the_same_sweep(made, tmp_path, capsys):
    _, path = made
    sweep = write(tmp_path, SWEEP)
    assert main(["sweep", str(sweep), "--out", str(path)]) == 2
    assert "already exists; pass --resume" in capsys.readouterr().err
    other = write(tmp_path, SWEEP.replace("0.55", "0.5"), "other.toml")
    assert main(["sweep", str(other), "--out", str(path), "--resume"]) == 2
    assert "holds another sweep" in capsys.readouterr().err
