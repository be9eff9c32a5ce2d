"""The kinetic split-bottom cell at a reference fill (issue 13), Fenistein and van Hecke's
geometry with the default walls and lid: KTGF with friction solves cold; plain KTGF,
whose resting and rigidly turning zones jam beyond double precision, is refused with
the evidence."""

from __future__ import annotations

import numpy as np
import pytest

from granpde import models
from granpde.analysis.cylinder import solve_cylinder
from granpde.scenes.cylinder import split_bottom
from granpde.solvers.steady import SteadyStateError

#: the shallowest of the reference fill heights [m] and the rotation rate [rad/s]
FILL, OMEGA = 0.010, 0.16


def test_frictional_kinetic_split_bottom_cell_solves_cold_with_balanced_torques():
    """Cold start on 16 x 8 cells: the patch torques add up to zero to 1e-10 of the
    largest, the turning ring is held back and drags the resting disc, and the surface
    turns from rest at the inner cylinder to the ring's speed at the outer one through a
    band over the split (a local model's band: within a cell of it)."""
    scene = split_bottom(models.ktgf_friction(), height=FILL, omega=OMEGA, cells_r=16,
                         cells_z=8)
    sol = solve_cylinder(scene)
    assert abs(sol.torque_imbalance) <= 1e-10, sol.torque
    assert sol.torque["bottom_outer"] < 0 < sol.torque["bottom_inner"]
    ratio = sol.surface() / OMEGA
    assert np.all(np.diff(ratio) > 0)
    assert ratio[0] < 0.01
    assert ratio[-1] > 0.99
    half = np.interp(0.5, ratio, sol.r)
    assert abs(half - 0.085) < scene.gap / scene.cells_r
    assert np.all(np.isfinite(sol.temperature))
    assert np.all(sol.temperature > 0)
    assert np.all(sol.nu < scene.model.nu_max)


def test_plain_kinetic_split_bottom_cell_is_refused_as_jammed():
    """Without friction only T carries the weight: where the cell rests or turns rigidly
    T falls by decades and nu packs to within round-off of nu_max. The refusal names
    that, where, and what to use instead."""
    scene = split_bottom(models.ktgf(), height=FILL, omega=OMEGA, cells_r=8, cells_z=8)
    with pytest.raises(SteadyStateError, match="the cell jams") as info:
        solve_cylinder(scene)
    assert info.value.reason == "outside_validity"
    assert "ktgf_friction" in str(info.value)
