"""Scenes of the fixed-seed sample (:func:`granpde.bench.valid_scenes.sample`, seed 2024)
whose failures were mis-reported, kept as regression cases on their own grids (at most 64
cells): each now stops for its real cause and carries the class of it."""

from __future__ import annotations

import numpy as np
import pytest

from granpde import io
from granpde.analysis import solve_couette
from granpde.analysis.diagnosis import dense_layers
from granpde.bench import valid_scenes
from granpde.pdes.couette import WALL_SPEED_BOUND, CouettePDE
from granpde.solvers import _ptc
from granpde.solvers.steady import SteadyStateError, solve_steady


@pytest.fixture(scope="module")
def sample():
    return valid_scenes.sample(400)


def _scene(sample, index, folder):
    path = folder / f"scene{index}.toml"
    path.write_text(io.dump_toml(sample[index]))
    return io.load_scene(path)[1]


def test_a_held_pseudo_time_step_stops_the_loop_and_says_so(sample, tmp_path):
    # scene 0 (divergence, 197 d gap, pressure-confined, a wall held at T = 3e-11 m^2/s^2):
    # Newton converges the implicit step only below ~1e-8 time scales, so its 300 steps
    # changed nothing and the residual history printed was flat; the loop now stops after
    # HELD_STEPS of them and names the cause
    scene = _scene(sample, 0, tmp_path)
    assert scene.cells == 64
    with pytest.raises(SteadyStateError, match="pseudo time step held below") as info:
        solve_steady(CouettePDE(scene))
    history = info.value.history
    assert _ptc.HELD_STEPS < len(history) - 1 < 100  # not the 300 iterations of max_iter
    held = history[-_ptc.HELD_STEPS:]
    assert min(held) > 0.5 * held[0]  # no progress over the held steps


#: held cells whose rescue packs them onto nu_max: scene 0 (divergence, 197 d gap, 64 cells:
#: T falls by ~95 decades across ~100 dense-limit band widths) and scene 40 (divergence,
#: 61 d, 16.6 Pa, 32 cells: a first path held at 2e-5 time scales for 300 steps; 39
#: decades); both were reported as not_converged from their flat first paths
HELD_JAMS = (0, 40)


@pytest.mark.parametrize("index", HELD_JAMS)
def test_a_held_cell_is_classified_as_the_jam_it_forms(sample, tmp_path, index):
    scene = _scene(sample, index, tmp_path)
    assert scene.cells <= 64
    with pytest.raises(SteadyStateError) as info:
        solve_couette(scene)
    assert info.value.reason == "outside_validity"  # a static zone, outside kinetic theory
    assert "the cell jams" in str(info.value)


def test_an_absurd_momentum_projection_is_not_taken_as_the_first_guess(sample, tmp_path):
    # scene 170 (ktgf_friction, Schaeffer pressure, fill 0.577 on 32 cells): the frictional
    # pressure of the uniform guess is ~7.5e12 Pa and u made steady for it reached 1e13 m/s
    # at walls moving at 2 cm/s, a start with residual 1e32 whose first step collapsed
    scene = _scene(sample, 170, tmp_path)
    pde = CouettePDE(scene.with_(model=scene.model.vary(shear_rate_reg=1.0)))
    data = np.ascontiguousarray(pde.initial_data())
    projected = pde.project_momentum(data)
    assert np.max(np.abs(projected[0])) > 1e6 * abs(scene.wall_speed)
    assert pde.improve_guess(data) is None  # the guess stays as it was
    bound = WALL_SPEED_BOUND * abs(scene.wall_speed) * scene.r_outer / scene.r_inner
    assert np.max(np.abs(data[0])) <= bound


def test_the_frictional_plug_scene_is_classified_with_its_evidence(sample, tmp_path):
    scene = _scene(sample, 170, tmp_path)
    with pytest.raises(SteadyStateError) as info:
        solve_couette(scene)
    assert "collapsed after 0 iterations" not in str(info.value)
    assert info.value.reason == "no_steady_state"
    assert "decays towards 0 in the whole cell" in str(info.value)


def test_wiggles_of_a_packed_profile_are_no_dense_layers():
    # a profile packed near nu_max everywhere (0.61-0.63) with ripples counted as 5 clusters
    # (no_steady_state) before an absolute swing was asked of a layer
    x = np.linspace(0.0, 1.0, 64)
    assert dense_layers(0.62 + 0.01 * np.sin(10 * np.pi * x)) == 0
    assert dense_layers(0.5 + 0.1 * np.sin(6 * np.pi * x)) == 3  # real layers still count


def test_a_loop_out_of_iterations_reports_its_last_pseudo_time_step(sample, tmp_path):
    # scene 70's second-order cell on 32 cells: the other flat history of the sample, not a
    # held step: Newton converges each implicit step of ~0.8 time scales only in ~9
    # iterations, so the step does not grow and the residual falls ~0.2 % a step
    scene = _scene(sample, 70, tmp_path)
    assert scene.cells == 32
    with pytest.raises(SteadyStateError, match="after 300 iterations") as info:
        solve_steady(CouettePDE(scene))
    last = float(str(info.value).split("the last pseudo time step ")[1].split()[0])
    assert _ptc.HELD_DTAU < last < _ptc.NEWTON_DTAU
    history = info.value.history
    assert 0.9 * history[-50] < history[-1] < history[-50]  # falling, far too slowly
