"""Continuation chains: warm starts as solve_couette makes them, bisected steps, the fold
of the pressure-confined KTGF cell, and resumed chains that continue bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granpde import models
from granpde.analysis import solve_couette
from granpde.scenes.couette import Couette
from granpde.sweep import spec as sweep_spec
from granpde.sweep import store
from granpde.sweep.chains import PointSolver, chains, previous_solution
from granpde.sweep.run import sweep

from ._common import BASE, SWEEP, assert_same_results


def _cell(**changes):
    base = Couette(models.ktgf(), 0.05, 0.07, 1.0, 1e-3, 2500.0, fill=0.5, cells=32)
    return base.with_(**changes)


@pytest.mark.parametrize("family", ["ktgf", "ktgf_friction"])
def test_a_recorded_solution_warm_starts_as_the_solution_itself(family):
    first = solve_couette(_cell(model=models.build(family)))
    nxt = first.scene.with_(wall_speed=1.7)
    own = solve_couette(nxt, initial=first)
    recorded = np.array([first.u_theta, first.temperature, first.nu])  # as the store has it
    ours = solve_couette(nxt, initial=previous_solution(first.scene, recorded))
    for a, b in zip(own.result.data, ours.result.data, strict=True):
        assert np.array_equal(a, b)
    assert own.result.iterations == ours.result.iterations


def test_chains_run_along_the_chosen_axis():
    spec = sweep_spec.parse(SWEEP)
    assert chains(spec) == [[0, 1, 2, 3], [4, 5, 6, 7]]
    spec = sweep_spec.parse('chain = "confinement.fill"\n' + SWEEP)
    assert chains(spec) == [[0, 4], [1, 5], [2, 6], [3, 7]]


def test_fast_scene_path_builds_the_scene_of_the_file():
    spec = sweep_spec.parse(SWEEP.replace("cells = 16", "cells = 16\ntol = 1e-9"))
    solver = PointSolver(spec)
    assert solver.fast
    from granpde import io
    for flat in range(spec.size):
        assert solver.scene(solver.point(flat)) == io.couette_from_dict(
            spec.scene_dict(np.unravel_index(flat, spec.shape)))


def _chain_sweep(tmp_path, key, values, conf="fill = 0.6", cells=32):
    text = BASE.replace("fill = 0.5", conf).replace("cells = 16", f"cells = {cells}")
    text += f'[[axis]]\nkey = "{key}"\nvalues = {values!r}\n'
    return sweep(sweep_spec.parse(text), tmp_path / "s", executor="serial", progress=False)


def test_a_failed_step_is_bisected(tmp_path):
    ds = _chain_sweep(tmp_path, "confinement.pressure", [10.0, 1e5], conf="pressure = 10.0")
    assert list(ds.status.values) == ["solved", "solved"]
    assert ds.reason.values[1].startswith("warm, ")
    assert "bisections" in ds.reason.values[1]
    cold = solve_couette(_cell(fill=None, pressure=1e5))
    # the same steady state, to the solver tolerance (1e-8 on the scaled residual)
    assert ds.shear_stress_inner.values[1] == pytest.approx(cold.shear_stress_inner, rel=1e-6)


def _pressure_minimum_of_the_fill_family(speed=1.0):
    """min over fill of the pressure of the closed cell: for a scale-free kinetic model
    (p ~ V^2 at a given fill) the pressure-confined cell at p folds at V = speed sqrt(p/min)."""
    sol = solve_couette(_cell(fill=0.2, wall_speed=speed))
    fills = np.linspace(0.2, 0.04, 81)
    p = []
    for f in fills:
        sol = solve_couette(_cell(fill=float(f), wall_speed=speed), initial=sol)
        p.append(sol.pressure[-1])
    k = int(np.argmin(p))
    a, b, c = np.polyfit(fills[k - 2:k + 3], p[k - 2:k + 3], 2)
    return c - b * b / (4 * a)


def test_the_pressure_confined_cell_folds_where_the_closed_cell_has_its_least_pressure(
        tmp_path):
    """Two formulations of one family: the fold that arclength continuation finds in the
    wall speed of the cell held at 10 Pa, and the least pressure of the closed cells."""
    ds = _chain_sweep(tmp_path, "drive.wall_speed", [1.0, 1.1, 1.2, 1.3, 1.5],
                      conf="pressure = 10.0")
    assert list(ds.status.values) == ["solved"] * 3 + ["failed"] * 2
    assert "folds back at drive.wall_speed = 1.26" in ds.reason.values[3]
    assert ds.reason.values[4] == ds.reason.values[3]  # reported past the fold too
    fold = ds.fold.values[3]
    assert fold == pytest.approx(math.sqrt(10.0 / _pressure_minimum_of_the_fill_family()),
                                 rel=1e-5)
    assert np.isnan(ds.fold.values[:3]).all()


def test_an_interrupted_chain_resumes_bit_for_bit(tmp_path):
    spec = sweep_spec.parse(SWEEP)
    reference = sweep(spec, tmp_path / "ref", executor="serial", progress=False)
    path = store.create(tmp_path / "cut", spec)
    solver = PointSolver(spec)
    for n, chain in enumerate(chains(spec)):  # a run killed after part of each chain
        with store.Writer(path, n) as w:
            for k, rec in enumerate(solver.records(chain, {})):
                if k == n + 1:
                    break
                w.append(rec)
    assert len(store.records(path)) == 3
    resumed = sweep(spec, path, resume=True, executor="serial", progress=False)
    assert_same_results(reference, resumed)


def test_an_invalid_combination_is_refused_and_the_chain_goes_on(tmp_path):
    """Each value is valid with the others' first values (checked when the file is read);
    fill 0.6 with nu_max 0.58 is not, and is refused when the sweep meets it."""
    text = BASE + """
[[axis]]
key = "confinement.fill"
values = [0.4, 0.6]

[[axis]]
key = "model.nu_max"
values = [0.64, 0.58, 0.62]
"""
    ds = sweep(sweep_spec.parse(text), tmp_path / "s", executor="serial", progress=False)
    assert list(ds.status.values[1]) == ["solved", "refused", "solved"]
    assert "fill" in ds.reason.values[1, 1]
    assert np.isnan(ds.shear_stress_inner.values[1, 1])
    assert (ds.status.values[0] == "solved").all()
    # a previous solution denser than a lower nu_max allows is no warm start: a cold solve
    assert ds.reason.values[0, 1].startswith("cold (the previous solution does not fit")
    assert ds.reason.values[1, 2].startswith("cold (the previous solution does not fit")
    assert ds.reason.values[0, 2] == "warm"  # nu_max 0.62 from the solution at 0.58


STARTED = 'start = 2.0\n' + SWEEP.replace("[0.5, 4.0, 4]", "[0.5, 4.0, 7]")


def test_chains_from_a_start_run_out_both_ways_and_match_a_chain_from_the_first_value(
        tmp_path):
    spec = sweep_spec.parse(STARTED)
    assert spec.axes[spec.chain].values[spec.start] == pytest.approx(2.0, rel=1e-12)
    solver = PointSolver(spec)
    chain = chains(spec)[0]
    order = [rec.index for rec in solver.records(chain, {})]
    k = spec.start
    assert order == chain[k:] + chain[:k][::-1]
    started = sweep(spec, tmp_path / "started", executor="serial", progress=False)
    plain = sweep(sweep_spec.parse(STARTED.replace("start = 2.0\n", "")), tmp_path / "plain",
                  executor="serial", progress=False)
    assert (started.status.values == "solved").all()
    for name in ("shear_stress_inner", "torque_per_height", "u_theta", "temperature", "nu"):
        np.testing.assert_allclose(started[name].values, plain[name].values, rtol=1e-6,
                                   err_msg=name)


def test_a_chain_cut_in_its_second_leg_resumes_bit_for_bit(tmp_path):
    spec = sweep_spec.parse(STARTED)
    reference = sweep(spec, tmp_path / "ref", executor="serial", progress=False)
    path = store.create(tmp_path / "cut", spec)
    solver = PointSolver(spec)
    first_leg = len(spec.axes[spec.chain].values) - spec.start
    for n, chain in enumerate(chains(spec)):  # cut one point into the second leg
        with store.Writer(path, n) as w:
            for k, rec in enumerate(solver.records(chain, {})):
                if k == first_leg + 1:
                    break
                w.append(rec)
    assert len(store.records(path)) == 2 * (first_leg + 1)
    resumed = sweep(spec, path, resume=True, executor="serial", progress=False)
    assert_same_results(reference, resumed)


def test_a_start_off_the_chain_axis_is_refused_naming_its_values():
    with pytest.raises(ValueError, match=r"start must be a value of the chain axis "
                                         r"drive.wall_speed \(0.5, 0.707107, 1,"):
        sweep_spec.parse(STARTED.replace("start = 2.0", "start = 2.5"))
