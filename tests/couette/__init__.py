"""Tests of the Couette cell (docs/physics/couette.rst, exact.rst).

Scenes are built from a few shared *structures* (model closures, wall kinds,
confinement kind): each structure compiles once per process (2-3 s), and
everything else (speeds, sizes, fill, cells) is runtime data. Build scenes
with :func:`scene` and the walls below so the test modules share kernels.
"""

from __future__ import annotations

import functools

import numpy as np

from granpde import models
from granpde.scenes.couette import Couette, Wall

D = 2e-3  # grain diameter [m]
RHO = 2500.0  # grain density [kg/m^3]
R_IN, R_OUT = 0.05, 0.07  # a gap of 10 grain diameters
FILL = {"ktgf": 0.5, "ktgf_friction": 0.55, "divergence": 0.55}
FAMILIES = tuple(FILL)

NO_SLIP = Wall()
JJ = Wall(slip="johnson_jackson", temperature="johnson_jackson")
JJ_SLIP = Wall(slip="johnson_jackson", temperature="adiabatic")
HOT = Wall(temperature="fixed", value=2e-3)
JJ_HOT = Wall(slip="johnson_jackson", temperature="fixed", value=1e-3)


@functools.cache
def default_model(family: str) -> models.Model:
    """The default model of a family (one object per family and process)."""
    return models.FACTORIES[family]()


def scene(family: str = "ktgf", *, model: models.Model | None = None, **changes) -> Couette:
    """A 10 d Couette cell, V = 1 m/s, 64 cells, fill confinement unless ``pressure`` given."""
    options = dict(r_inner=R_IN, r_outer=R_OUT, wall_speed=1.0, diameter=D, density=RHO,
                   cells=64, fill=None if "pressure" in changes else FILL[family])
    options.update(changes)
    return Couette(model or default_model(family), **options)


# every family, both slip conditions, all three temperature conditions, both
# confinements, centrifugal term on and off, a counter-rotating outer wall; one
# structure each. A structure costs ~2 s for its kernel and ~2.5 s more for the
# steady solver's specialisations, so the other modules reuse these.
SCENES = {
    "ktgf/no-slip/adiabatic/fill": scene("ktgf"),
    "ktgf/jj/jj/fill/centrifugal": scene("ktgf", inner=JJ, outer=JJ, centrifugal=True),
    "friction/no-slip/adiabatic/fill": scene("ktgf_friction"),
    "friction/jj-fixed|fixed/pressure/centrifugal": scene(
        "ktgf_friction", pressure=200.0, inner=JJ_HOT, outer=HOT, centrifugal=True),
    "divergence/no-slip/adiabatic/fill": scene("divergence"),
    "divergence/jj/jj/fill": scene("divergence", inner=JJ, outer=JJ),
    "divergence/fixed|jj-adiabatic/pressure/centrifugal/counter": scene(
        "divergence", pressure=50.0, inner=HOT, outer=JJ_SLIP, centrifugal=True,
        outer_speed=-0.3),
}


def area_weights(pde) -> np.ndarray:
    """Cell volumes per unit height and angle (r h) of a CouettePDE."""
    return pde.r * pde.h


def inventory(pde, nu) -> float:
    """Solids volume per unit height and angle, sum of r h nu."""
    return float(area_weights(pde) @ np.asarray(nu))
