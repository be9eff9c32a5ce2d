"""The cost model: packaged data, interpolation, a fresh measurement, another file."""

from __future__ import annotations

import json
import math

import pytest

from granpde.planner import cost


def test_packaged_model_has_every_step_and_grows_with_the_cells():
    model = cost.load()
    assert model.machine
    for name in cost.STEPS:
        grids = sorted(model.seconds[name])
        times = [model.step(name, n) for n in grids]
        assert all(t > 0 for t in times)
        assert times == sorted(times)  # non-decreasing, whatever the measurement noise


def test_interpolation_is_log_linear_between_grids():
    model = cost.CostModel({k: {16: 1.0, 64: 4.0} for k in cost.STEPS})
    assert model.step("sequence", 32) == pytest.approx(2.0)
    assert model.step("sequence", 128) == pytest.approx(8.0)  # the last slope beyond
    assert model.step("proof", 64) == 4.0


def test_bad_model_data_is_refused():
    with pytest.raises(ValueError, match="needs the steps"):
        cost.CostModel.from_dict({"seconds": {"sequence": {"16": 1.0}}})
    data = {"seconds": {k: {"16": 1.0, "32": math.nan} for k in cost.STEPS}}
    with pytest.raises(ValueError, match="finite"):
        cost.CostModel.from_dict(data)


def test_a_measured_model_is_written_and_read_back(tmp_path, monkeypatch):
    model = cost.measure(repeats=1, grids=(16, 32, 64))
    assert all(len(model.seconds[k]) >= 2 for k in cost.STEPS)
    path = cost.write(model, tmp_path / "cost_model.json")
    assert json.loads(path.read_text())["machine"] == model.machine
    monkeypatch.setenv(cost.ENV, str(path))
    assert cost.load().seconds == model.seconds
