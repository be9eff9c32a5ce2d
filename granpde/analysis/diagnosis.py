"""Why a Couette cell has no steady state the solver can report: the evidence, classified.

:func:`diagnose` looks at where the steady solver stopped (its unknowns, the last state of
a pseudo-time path that follows the cell's own dynamics from the first guess) and at the
scene, and returns the class of :data:`granpde.solvers.steady.REASONS` with a sentence of
evidence a user can act on:

* ``no_steady_state``: a pressure-confined kinetic cell below the least pressure a sheared
  kinetic gas exerts at the cell's mean shear rate (:func:`least_pressure`: then the
  material dilates without end); or the whole cell cooling towards T = 0 (the walls stop
  shearing it: a Johnson-Jackson wall whose stress falls with sqrt(T) slides over a
  static bed);
* ``outside_validity``: a region emptied (nu below :data:`DILUTE`, the grains' mean free
  path longer than the gap: no continuum), or jammed (nu_max - nu below :data:`JAMMED` of
  nu_max, where the collisional stresses, growing like 1 / (nu_max - nu), are round-off
  in double precision), or frozen (T below :data:`FROZEN` of the shear scale
  (d V / gap)^2 in a model without friction: a static zone, which kinetic theory alone
  does not describe);
* ``round_off_floor``: the residual stopped at its round-off floor (its level), above what
  the result's checks accept;
* ``not_converged``: none of these (the solver's failure, with its diagnostics).
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass

import numpy as np

from .. import core
from ..pdes.couette import CouettePDE
from ..pdes.couette_kernel import geometry
from ..solvers._ptc import FLOOR_FACTOR
from ..solvers.steady import solve_steady

#: the largest residual a state is accepted at when it stalls at its round-off floor
FLOOR_TOL = inspect.signature(solve_steady).parameters["floor_tol"].default

#: a volume fraction below this is a region the grains have left (mean free path
#: d / (6 sqrt(2) nu g0) of hundreds of diameters)
DILUTE = 1e-3
#: a packing gap (nu_max - nu) / nu_max below this is jammed beyond what double precision
#: resolves: the collisional viscosity ~ 1 / gap makes the stress of a shear rate
#: resolved to eps relative round-off of 1e-16 / gap and more
JAMMED = 1e-11
#: a temperature below this fraction of (d V / gap)^2 is a static (frozen) zone
FROZEN = 1e-16
#: with friction: a temperature below this fraction of (d V / gap)^2 in the whole cell is
#: a cell that has stopped shearing (T ~ (d shear rate)^2: shear rates below 1e-5 V / gap)
STOPPED = 1e-10
#: a swing of nu by this fraction of its range between neighbouring extrema counts as a
#: dense layer (cluster) of the profile ...
PROMINENCE = 0.2
#: ... and by at least this much of nu itself: wiggles of a profile packed near nu_max
#: everywhere (0.61-0.63) are no clusters
LAYER_SWING = 0.05


@dataclass(frozen=True)
class Diagnosis:
    """The class of a failure and its evidence."""

    reason: str
    evidence: str

    def __str__(self) -> str:
        return f"{self.reason}: {self.evidence}"


def least_pressure(scene, rate: float) -> tuple[float, float]:
    """The least pressure of homogeneous shear at ``rate`` of the scene's kinetic model,
    min over nu of rho (d rate)^2 F_p F_mu / F_gamma (+ p_f), and the fraction where it
    is reached; below it, no homogeneous shear state exists at that rate."""
    m = scene.model
    nu = np.linspace(1e-3, m.nu_max * (1.0 - 1e-9), 2000)
    c = m.coefficients(nu)
    scale = scene.density * (scene.diameter * rate) ** 2
    p = scale * c["F_p"] * c["F_mu"] / c["F_gamma"] + c["p_f"]
    k = int(np.argmin(p))
    return float(p[k]), float(nu[k])


def dense_layers(nu: np.ndarray) -> int:
    """The number of dense layers inside a profile: interior maxima of nu, each set apart
    from its neighbours by dips of at least :data:`PROMINENCE` of the profile's range (a
    profile dense at a wall and loose at the other has none), and by :data:`LAYER_SWING`."""
    span = max(float(np.max(nu) - np.min(nu)), LAYER_SWING / PROMINENCE)
    layers, rising, at = 0, True, 0
    for i in range(1, nu.size):
        if (nu[i] > nu[at]) == rising:
            at = i  # the extreme moves on
        elif abs(nu[i] - nu[at]) > PROMINENCE * span:
            layers += rising and at > 0  # a maximum confirmed by the dip after it
            rising, at = not rising, i
    return int(layers)


def _where(scene, r: np.ndarray, i: int) -> str:
    return f"{(r[i] - scene.r_inner) / scene.diameter:.1f} d from the inner wall"


def diagnose(scene, err) -> Diagnosis:
    """The class and evidence of the steady solver's failure ``err``
    (:class:`~granpde.solvers.steady.SteadyStateError`, on the grid of its unknowns) on
    ``scene``."""
    m = scene.model
    rate = scene.speed_scale / scene.gap
    no_slip = not (scene.inner.slips or scene.outer.slips)
    if (scene.pressure is not None and no_slip and m.restitution < 1.0
            and not m.has_friction):
        p_min, nu_at = least_pressure(scene, rate)
        if scene.pressure < p_min:
            return Diagnosis("no_steady_state", (
                f"the pressure {scene.pressure:.4g} Pa is below {p_min:.4g} Pa, the least "
                f"pressure of this model's gas sheared at the mean rate V / gap = "
                f"{rate:.4g} 1/s (at nu = {nu_at:.3f}): the material dilates without end; "
                "raise the pressure or lower the wall speed"))
    y = err.unknowns
    if y is None or not np.all(np.isfinite(y)):
        return Diagnosis("not_converged", "the solver stopped on a state that is not finite")
    temp, nu_max = np.exp(y[1]), m.nu_max
    nu, gap = nu_max / (1.0 + np.exp(-y[2])), nu_max / (1.0 + np.exp(y[2]))
    r = geometry(scene.with_(cells=y.shape[1]))[0]
    t_scale = (scene.diameter * rate) ** 2
    i = int(np.argmin(nu))
    if nu[i] < DILUTE:
        g0 = core.local(*m.runtime, float(nu[i]), float(gap[i]))[0]
        path = scene.diameter / (6.0 * math.sqrt(2.0) * nu[i] * g0)
        return Diagnosis("outside_validity", (
            f"the solids fraction falls to {nu[i]:.3g} {_where(scene, r, i)}: the grains' "
            f"mean free path there, {path / scene.diameter:.3g} d, is no continuum "
            f"(the gap is {scene.gap_in_diameters():.3g} d)"
            + ("; the centrifugal term throws the grains outwards" if scene.centrifugal
               else "")))
    cold = temp / t_scale
    j = int(np.argmin(cold))
    if m.has_friction and np.max(cold) < STOPPED:
        return Diagnosis("no_steady_state", (
            f"the granular temperature decays towards 0 in the whole cell (at most "
            f"{np.max(cold):.3g} of (d V / gap)^2): the material stops and the walls do not "
            "shear it (a Johnson-Jackson wall's stress vanishes with T)"
            if scene.inner.slips or scene.outer.slips else
            f"the granular temperature decays towards 0 in the whole cell (at most "
            f"{np.max(cold):.3g} of (d V / gap)^2): the material stops"))
    layers = dense_layers(nu)
    if layers >= 2:
        return Diagnosis("no_steady_state", (
            f"the cell's own dynamics form {layers} dense layers (nu between "
            f"{np.min(nu):.3f} and {np.max(nu):.3f}): the clustering instability of "
            f"inelastic grains (restitution {m.restitution:g}); no steady state was found on "
            "that path; a higher restitution or a narrower gap stabilises the shear"))
    k = int(np.argmin(gap))
    if gap[k] < JAMMED * nu_max or (not m.has_friction and cold[j] < FROZEN):
        what = (f"nu_max - nu falls to {gap[k] / nu_max:.3g} of nu_max {_where(scene, r, k)}"
                if gap[k] < JAMMED * nu_max else
                f"T falls to {cold[j]:.3g} of (d V / gap)^2 {_where(scene, r, j)}")
        ell = CouettePDE(scene).band_length(float(np.mean(nu)))
        decades = 2.0 * scene.gap / ell / math.log(10.0)
        return Diagnosis("outside_validity", (
            f"the cell jams: {what}, a static zone that kinetic theory without friction "
            "does not describe, where its stresses are round-off in double precision (the "
            f"dense-limit band is {ell / scene.diameter:.3g} d wide: across the "
            f"{scene.gap_in_diameters():.3g} d gap T falls by about {decades:.0f} "
            "decades); use ktgf_friction or mu_i, a narrower gap, or a lower pressure or "
            "fill"))
    floor = err.floor
    norm = err.history[-1] if err.history else math.nan
    if np.isfinite(floor) and norm <= FLOOR_FACTOR * floor:
        return Diagnosis("round_off_floor", (
            f"the residual stopped at {norm:.3g}, within its round-off floor (a rounding "
            f"error of every unknown changes the residual by up to {floor:.3g}), above "
            f"{FLOOR_TOL:g}, the most a state is accepted at (a floor above it has held "
            "wrong stresses); fewer cells lower the floor (it grows like cells^2)"))
    return Diagnosis("not_converged", "no evidence against a steady state was found")
