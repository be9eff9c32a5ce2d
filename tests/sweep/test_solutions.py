"""Stored points read as solutions: the same analysis as the live solutions."""

from __future__ import annotations

import numpy as np
import pytest

from granpde.analysis import regimes, solve_couette
from granpde.sweep import spec as sweep_spec
from granpde.sweep.run import sweep
from granpde.sweep.solutions import stored_points

from ._common import BASE, SWEEP

MU_I = BASE.replace('family = "ktgf"', 'family = "mu_i"').replace(
    "fill = 0.5", "pressure = 1000.0") + """
[[axis]]
key = "drive.wall_speed"
values = [0.1, 1.0, 10.0]
"""


def test_a_stored_solution_is_read_as_the_live_solution(tmp_path):
    path = tmp_path / "s"
    sweep(sweep_spec.parse(SWEEP), path, executor="serial", progress=False)
    points = stored_points(path)
    assert len(points) == 8
    assert all(p.status == "solved" for p in points)
    for point in points[::3]:
        stored = point.solution
        assert stored.scene.fill == point.assignment["confinement.fill"]
        assert stored.scene.speed_scale == point.assignment["drive.wall_speed"]
        live = solve_couette(stored.scene, tol=1e-10)  # cold, not warm along a chain
        for name in ("r", "u_theta", "temperature", "nu", "pressure", "shear_rate",
                     "inertial_number", "distance"):
            np.testing.assert_allclose(getattr(stored, name), getattr(live, name),
                                       rtol=1e-6, atol=1e-12, err_msg=name)
        assert stored.shear_stress_inner == pytest.approx(live.shear_stress_inner, rel=1e-6)
        np.testing.assert_allclose(stored.inertial_number, regimes.inertial_number(
            stored.shear_rate, stored.pressure, stored.scene.diameter, stored.scene.density),
            rtol=1e-12)
        assert stored.inventory() == pytest.approx(live.inventory(), rel=1e-9)
        a, b = regimes.analyze(stored).as_dict(), regimes.analyze(live).as_dict()
        assert a["fractions"] == pytest.approx(b["fractions"], abs=1e-9)
        assert a["regime"] == b["regime"]
        assert a["fluctuation_exponent"]["value"] == pytest.approx(
            b["fluctuation_exponent"]["value"], rel=1e-5)


def test_mu_i_points_have_no_temperature_and_refusals_keep_their_reason(tmp_path):
    path = tmp_path / "m"
    sweep(sweep_spec.parse(MU_I), path, executor="serial", progress=False)
    points = stored_points(path)
    solved = [p for p in points if p.status == "solved"]
    assert solved
    assert all(p.solution.temperature is None for p in solved)
    assert all(p.solution.inertial_number is not None for p in solved)
    refused = [p for p in points if p.status == "refused"]
    assert [p.assignment["drive.wall_speed"] for p in refused] == [10.0]
    assert "mu(I)" in refused[0].reason
    assert refused[0].solution is None
