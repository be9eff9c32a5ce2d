"""Why a kinetic (r, z) cell without friction has no steady state the solver can report.

Kinetic theory without friction carries the pressure of a region only by its granular
temperature. Where an (r, z) cell rests or turns rigidly (the split-bottom cell's inner
disc and outer ring at a low inertial number), no shear heats the material: T falls
there by decades from the band's, and the column's weight packs the grains to within
round-off of nu_max, where the collisional stresses, growing like a power of
1 / (nu_max - nu), are round-off in double precision. :func:`jammed` recognises such a
state where the solver stopped and says where and how far it jammed.
"""

from __future__ import annotations

import math

import numpy as np

from ..scenes.cylinder import Cylinder
from ..solvers.sequencing import levels
from ..solvers.steady import SteadyStateError
from ..solvers.transforms import Transforms
from .diagnosis import JAMMED


def jammed(scene: Cylinder, spec, err: SteadyStateError, coarsest: int | None) -> \
        SteadyStateError | None:
    """An ``outside_validity`` error with the evidence when the state where a cold solve
    of a kinetic family without friction stopped (``err.unknowns``, on one of the grids
    of the sequence to the scene's, ``coarsest`` as in :func:`.cylinder.solve_cylinder`)
    is packed to within :data:`~.diagnosis.JAMMED` of nu_max; else None."""
    m = scene.model
    if not m.is_kinetic or m.has_friction or err.unknowns is None:
        return None
    x, _ = Transforms(spec).to_x(err.unknowns, complements=1)
    gap, temp = x[3], x[1]
    cells = gap.size
    grids = levels(scene.shape, coarsest) if coarsest is not None else [scene.shape]
    shape = next((s for s in grids if s[0] * s[1] == cells), None)
    k = int(np.argmin(gap))
    if shape is None or gap[k] >= JAMMED * m.nu_max:
        return None
    i, j = divmod(k, shape[1])
    r = scene.r_inner + (i + 0.5) * scene.gap / shape[0]
    z = (j + 0.5) * scene.height / shape[1]
    decades = math.log10(float(np.max(temp) / np.min(temp)))
    count = int(np.sum(gap < JAMMED * m.nu_max))
    msg = (f"the cell jams: nu_max - nu falls to {gap[k] / m.nu_max:.3g} of nu_max at "
           f"r = {1e3 * r:.4g} mm, z = {1e3 * z:.4g} mm ({count} of {cells} cells of the "
           f"{shape[0]} x {shape[1]} grid below {JAMMED:g}), T spans {decades:.0f} decades: "
           f"the resting and rigidly turning zones, which kinetic theory without friction "
           "does not describe (its stresses there are round-off in double precision); use "
           f"ktgf_friction, mu_i or nonlocal, or a faster, shallower or coarser-grained "
           f"cell (the solver: {err})")
    return SteadyStateError(msg, err.history, err.worst, reason="outside_validity",
                            unknowns=err.unknowns, floor=err.floor)


__all__ = ["jammed"]
