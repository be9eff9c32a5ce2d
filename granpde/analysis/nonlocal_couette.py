"""Steady Couette solutions of the nonlocal fluidity model: profiles and derived
quantities (SI units), with the interface of :class:`~.couette.CouetteSolution`."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .. import core
from ..pdes.nonlocal_couette import NonlocalCouettePDE
from ..scenes.couette import Couette
from ..solvers.continuation import WARM_DTAU, refine
from ..solvers.steady import SteadyResult, solve_steady
from .richardson import richardson

#: coarsest grid of the grid sequencing of cold solves
COARSEST = 32


@dataclass(frozen=True)
class NonlocalCouetteSolution:
    """A steady state of a nonlocal Couette scene (uniform pressure and packing; no
    granular temperature: ``temperature`` is None)."""

    scene: Couette
    pde: NonlocalCouettePDE
    result: SteadyResult
    temperature = None
    order = 2

    @property
    def state(self):
        """The steady state (a py-pde field collection)."""
        return self.result.state

    @property
    def r(self) -> np.ndarray:
        return self.pde.r

    @property
    def u_theta(self) -> np.ndarray:
        return self.result.data[0]

    @property
    def fluidity(self) -> np.ndarray:
        return self.result.data[1]

    @property
    def nu(self) -> np.ndarray:
        return np.full_like(self.r, self.scene.model.nu_max)

    @property
    def pressure(self) -> np.ndarray:
        return np.full_like(self.r, self.scene.pressure)

    @cached_property
    def faces(self) -> dict[str, np.ndarray]:
        return self.pde.faces(self.result.data)

    @property
    def shear_rate(self) -> np.ndarray:
        g = self.faces["shear_rate"]
        return 0.5 * (g[1:] + g[:-1])

    @property
    def stress_ratio(self) -> np.ndarray:
        """mu = |tau| / p at the cell centres (the mean torque of their faces)."""
        t = self.faces["torque"]
        return 0.5 * np.abs(t[1:] + t[:-1]) / (self.r**2 * self.scene.pressure)

    @property
    def inertial_number(self) -> np.ndarray:
        s = self.scene
        return core.inertial_number(self.shear_rate, s.diameter, s.density, self.pressure)

    @property
    def shear_stress_inner(self) -> float:
        """|tau_r_theta| at the inner wall [Pa]."""
        return abs(float(self.faces["torque"][0])) / self.scene.r_inner**2

    @property
    def torque_per_height(self) -> float:
        """Torque on the inner cylinder per unit height, 2 pi R_i^2 |tau_i| [N]."""
        return 2.0 * math.pi * abs(float(self.faces["torque"][0]))

    @property
    def distance(self) -> np.ndarray:
        return (self.r - self.scene.r_inner) / self.scene.diameter

    def inventory(self) -> float:
        return self.scene.model.nu_max

    def coarser(self) -> list[NonlocalCouetteSolution]:
        """The solutions on the coarser grids of the grid sequence, coarsest first."""
        return [NonlocalCouetteSolution(self.scene.with_(cells=level.unknowns.shape[1]),
                                        level.problem.pde, level)
                for level in self.result.levels]

    def extrapolated(self, quantity: str = "shear_stress_inner") -> dict:
        """Richardson extrapolation of a scalar property from the grid sequence."""
        grids = [*self.coarser()[-2:], self]
        if len(grids) < 2:
            msg = "extrapolation needs the coarser grids of a grid sequence"
            raise ValueError(msg)
        return richardson([getattr(g, quantity) for g in grids],
                          [g.scene.cells for g in grids], formal=2)

    def to_dict(self) -> dict:
        return {
            "r": self.r, "u_theta": self.u_theta, "temperature": None, "nu": self.nu,
            "fluidity": self.fluidity, "stress_ratio": self.stress_ratio,
            "pressure": self.pressure, "shear_rate": self.shear_rate,
            "inertial_number": self.inertial_number,
            "shear_stress_inner": self.shear_stress_inner,
            "torque_per_height": self.torque_per_height, "mean_fill": self.inventory(),
            "residual": self.result.residual, "stalled": self.result.stalled,
            "iterations": self.result.iterations, "seconds": self.result.seconds,
            "order": 2, "scene": self.scene.describe(),
        }

    def plot(self, path=None):
        from .couette import plot_solution

        return plot_solution(self, path)


def solve_nonlocal_couette(scene: Couette, initial=None, *, coarsest: int | None = COARSEST,
                           **options) -> NonlocalCouetteSolution:
    """Steady state of a nonlocal Couette scene; ``initial`` a previous solution of the same
    grid (a warm start) or None (grid sequencing from ``coarsest`` cells)."""
    pde = NonlocalCouettePDE(scene)
    if initial is not None:
        start = pde.state_from_arrays(*np.asarray(initial.result.data))
        return NonlocalCouetteSolution(scene, pde, solve_steady(
            pde, start, **{"dtau": WARM_DTAU, **options}))

    def make(cells):
        return pde if cells == scene.cells else NonlocalCouettePDE(scene.with_(cells=cells))

    if coarsest is None:
        return NonlocalCouetteSolution(scene, pde, solve_steady(pde, **options))
    return NonlocalCouetteSolution(scene, pde, refine(make, scene.cells, coarsest=coarsest,
                                                      **options))
