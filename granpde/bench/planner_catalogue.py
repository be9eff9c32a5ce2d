"""The planner's catalogue: 1-D Couette scenes from dilute to jammed, slow to fast, each
with a fine reference solution of the full model (:func:`reference`).

Every scene is the base cell of :mod:`granpde.bench.cases` (r = 50..70 mm, d = 2 mm,
rho_s = 2500 kg/m^3, 1 m/s, fill 0.55, no-slip adiabatic walls) with one or two things
changed; ``fast`` marks the CI subset. A scene that does not solve today (wide gaps of
60-200 d, the algebraic energy balance in most curved cells) is not in it.

**References.** A scene whose full model has no frictional stress: the sixth order on
:data:`REFERENCE_HIGH` cells. Its own error is taken as the larger of its differences
from the sixth order on half the cells and from the fourth order on the same grid (an
independent discretisation), undivided: no Richardson factor, so that a bias both grids
share -- the residual's round-off floor, ~2e-14 cells^2, in an ill-conditioned cell such
as nearly free slip -- still shows (on finer grids that floor grows: a 1024-cell sixth
order was 4e-7 off on the nearly-free-slip scene, its 256-cell solution 1e-9). With
frictional stress (second order only): the second order on :data:`REFERENCE_SECOND`
cells, its stress Richardson-extrapolated from that grid and the two coarser ones; its
error the extrapolation's uncertainty (stress) and the three-grid estimate (profiles).
A (scene, rtol) pair is judged only where the reference's error is below
:data:`JUDGED` rtol.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

from .. import models
from ..analysis.couette import solve_couette
from ..analysis.richardson import richardson
from ..planner.errors import Error, Profiles, difference, pair_estimate
from ..scenes.couette import Couette, Wall
from .cases import base

#: cells of the sixth-order references (their discretisation error ~1e-11 on the catalogue,
#: the residual's round-off floor ~5e-9) ...
REFERENCE_HIGH = 512
#: ... and of the second-order references of frictional models
REFERENCE_SECOND = 8192
#: a pair is judged where the reference's own error is below this share of rtol
JUDGED = 0.1


def _jj(specularity: float = 0.5, temperature: str = "johnson_jackson") -> Wall:
    return Wall("johnson_jackson", temperature, specularity=specularity)


def _friction(**kw) -> models.Model:
    return models.ktgf_friction(**kw)


@dataclass(frozen=True)
class Scene:
    """One catalogue scene: ``make(cells) -> Couette``, what it exercises, the CI flag."""

    name: str
    description: str
    make: Callable[[int], Couette]
    fast: bool = False

    @property
    def scene(self) -> Couette:
        return self.make(128)

    @property
    def family(self) -> str:
        return self.scene.model.family


def _s(name, description, fast=False, model=None, **changes) -> Scene:
    return Scene(name, description, lambda n: base(model, cells=n, **changes), fast)


_PLANAR = dict(r_inner=10.0, diameter=1e-3, fill=None)
SCENES: tuple[Scene, ...] = (
    # kinetic theory, fill confinement
    _s("ktgf", "ktgf base cell, fill 0.55", fast=True),
    _s("ktgf_dilute", "ktgf, fill 0.15 (a sheared gas)", fill=0.15),
    _s("ktgf_fill_0.4", "ktgf, fill 0.4", fill=0.4),
    _s("ktgf_dense", "ktgf, fill 0.6", fill=0.6),
    _s("ktgf_near_jamming", "ktgf, fill 0.62 (nu_max 0.63)", fill=0.62),
    _s("ktgf_inelastic", "ktgf, restitution 0.5 (T falls 4 decades)",
       model=models.ktgf(restitution=0.5)),
    _s("ktgf_elastic", "ktgf, restitution 0.99", model=models.ktgf(restitution=0.99)),
    _s("ktgf_wide", "ktgf, r = 20..60 mm (R_o/R_i = 3)", r_inner=0.02, r_outer=0.06),
    _s("ktgf_narrow", "ktgf, a 5 d gap", r_outer=0.06),
    _s("ktgf_counter", "ktgf, outer wall counter-rotating at -0.5 m/s", outer_speed=-0.5),
    _s("ktgf_slow", "ktgf, wall speed 1e-2 m/s", wall_speed=1e-2),
    _s("ktgf_fast", "ktgf, wall speed 10 m/s", wall_speed=10.0),
    _s("ktgf_jj", "ktgf, Johnson-Jackson walls (specularity 0.5)", fast=True,
       inner=_jj(), outer=_jj()),
    _s("ktgf_jj_smooth", "ktgf, Johnson-Jackson walls of specularity 1e-3 (nearly free "
       "slip)", inner=_jj(1e-3), outer=_jj(1e-3)),
    _s("ktgf_jj_adiabatic", "ktgf, Johnson-Jackson slip with adiabatic walls",
       inner=_jj(temperature="adiabatic"), outer=_jj(temperature="adiabatic")),
    _s("ktgf_fixed_t", "ktgf, both walls held at T = 1e-3 m^2/s^2",
       inner=Wall(temperature="fixed", value=1e-3), outer=Wall(temperature="fixed",
                                                                value=1e-3)),
    _s("ktgf_centrifugal", "ktgf, centrifugal term on, fill 0.55", centrifugal=True),
    # kinetic theory, pressure confinement
    _s("ktgf_p30", "ktgf, pressure 30 Pa (nu 0.13..0.27)", fill=None, pressure=30.0),
    _s("ktgf_p1e3", "ktgf, pressure 1e3 Pa", fast=True, fill=None, pressure=1e3),
    _s("ktgf_p1e5", "ktgf, pressure 1e5 Pa (jammed: nu_max - nu < 3e-3)", fill=None,
       pressure=1e5),
    _s("ktgf_p1e3_centrifugal", "ktgf, pressure 1e3 Pa, centrifugal term on", fill=None,
       pressure=1e3, centrifugal=True),
    _s("ktgf_p1e5_centrifugal", "ktgf, pressure 1e5 Pa, centrifugal term on (its "
       "pressure change 6e-3 of p)", fast=True, fill=None, pressure=1e5, centrifugal=True),
    _s("ktgf_large_centrifugal", "ktgf, r = 5..5.02 m at 1e5 Pa, centrifugal term on (its "
       "pressure change 6e-5 of p)", fill=None, pressure=1e5, r_inner=5.0, r_outer=5.02,
       centrifugal=True),
    # the viscosity-divergence model
    _s("divergence", "divergence (B2, beta 1.75), fill 0.55", model=models.divergence()),
    _s("divergence_beta_2.5", "divergence, beta 2.5", model=models.divergence(beta=2.5)),
    _s("divergence_b1", "divergence, form B1", model=models.divergence(form="B1")),
    _s("divergence_b3", "divergence, form B3", model=models.divergence(form="B3")),
    _s("divergence_dense", "divergence, fill 0.6", model=models.divergence(), fill=0.6),
    _s("divergence_p1e3", "divergence, pressure 1e3 Pa", model=models.divergence(),
       fill=None, pressure=1e3),
    _s("divergence_p1e5", "divergence, pressure 1e5 Pa (jammed)", model=models.divergence(),
       fill=None, pressure=1e5),
    _s("divergence_jj", "divergence, Johnson-Jackson inner wall",
       model=models.divergence(), inner=_jj()),
    _s("divergence_centrifugal", "divergence, centrifugal term on",
       model=models.divergence(), centrifugal=True),
    _s("divergence_planar", "divergence, nearly planar (r = 100 m, 10 d of 1 mm), 500 Pa: "
       "the local balance within 1e-3 of the conducting solution", fast=True,
       model=models.divergence(), r_inner=100.0, r_outer=100.01, pressure=500.0,
       diameter=1e-3, fill=None),
    _s("divergence_planar_10", "divergence, nearly planar (r = 10 m, 10 d of 1 mm), 500 Pa: "
       "the local balance 7e-3 off", model=models.divergence(), r_outer=10.01,
       pressure=500.0, **_PLANAR),
    _s("ktgf_planar", "ktgf, nearly planar (r = 10 m, 10 d of 1 mm), 500 Pa: the local "
       "balance has no steady state", r_outer=10.01, pressure=500.0, **_PLANAR),
    _s("divergence_planar_wide", "divergence, nearly planar (r = 10 m, 40 d of 1 mm), "
       "5e3 Pa", model=models.divergence(), r_outer=10.04, pressure=5e3, **_PLANAR),
    # kinetic theory with friction
    _s("friction", "ktgf_friction, fill 0.55 (friction active)", model=_friction()),
    _s("friction_onset", "ktgf_friction, fill 0.5: nu crosses nu_min inside the gap",
       model=_friction(), fill=0.5),
    _s("friction_slow", "ktgf_friction, 0.1 m/s", model=_friction(), wall_speed=0.1),
    _s("friction_p300", "ktgf_friction, pressure 300 Pa (nu up to 0.56)", model=_friction(),
       fill=None, pressure=300.0),
    _s("friction_dilute", "ktgf_friction, fill 0.3: nu stays below nu_min", fast=True,
       model=_friction(), fill=0.3),
    _s("friction_p30", "ktgf_friction, pressure 30 Pa: nu below nu_min", model=_friction(),
       fill=None, pressure=30.0),
    _s("friction_dilute_jj", "ktgf_friction, fill 0.3, Johnson-Jackson walls",
       model=_friction(), fill=0.3, inner=_jj(), outer=_jj()),
    _s("friction_dilute_centrifugal", "ktgf_friction, fill 0.3, centrifugal term on",
       model=_friction(), fill=0.3, centrifugal=True),
    # mu(I): exact
    _s("mu_i", "mu(I), fill 0.6 (exact solution)", model=models.mu_i(), fill=0.6),
    _s("mu_i_p1e3", "mu(I), pressure 1e3 Pa (exact solution)", model=models.mu_i(),
       fill=None, pressure=1e3),
)

CATALOGUE: dict[str, Scene] = {s.name: s for s in SCENES}


def get(name: str) -> Scene:
    try:
        return CATALOGUE[name]
    except KeyError:
        msg = f"unknown catalogue scene {name!r}; known: {', '.join(CATALOGUE)}"
        raise ValueError(msg) from None


def fast() -> list[Scene]:
    return [s for s in SCENES if s.fast]


@dataclass(frozen=True)
class Reference:
    """The reference solution of a scene's full model and its own error."""

    profiles: Profiles
    error: Error
    method: str


@cache
def reference(name: str) -> Reference:
    """The reference of catalogue scene ``name`` (see the module docstring)."""
    entry = get(name)
    scene = entry.make(REFERENCE_HIGH)
    if scene.model.family == "mu_i":  # exact at any points: at the scene's own
        sol = solve_couette(entry.scene)
        return Reference(Profiles.of(sol), Error(0.0, 0.0), "exact (mu(I) quadrature)")
    if not scene.model.has_friction:
        fine = solve_couette(scene, order=6)
        half = solve_couette(entry.make(REFERENCE_HIGH // 2), order=6)
        check = solve_couette(scene, order=4)
        ref = Profiles.of(fine)
        a, b = difference(Profiles.of(half), ref), difference(Profiles.of(check), ref)
        error = Error(max(a.stress, b.stress, 1e-12), max(a.profiles, b.profiles, 1e-12),
                      a.worst_field if a.profiles >= b.profiles else b.worst_field)
        return Reference(ref, error, f"order 6 on {REFERENCE_HIGH} cells, against order 6 "
                         f"on {REFERENCE_HIGH // 2} and order 4 on {REFERENCE_HIGH}")
    sols = [solve_couette(entry.make(REFERENCE_SECOND // k)) for k in (4, 2, 1)]
    grids = [Profiles.of(s) for s in sols]
    estimate = pair_estimate(grids, 2)
    extrapolated = richardson([g.stress for g in grids], [g.r.size for g in grids])
    fine = grids[-1]
    ref = Profiles(extrapolated["value"], fine.r, fine.data, fine.nu_max, fine.speed_scale)
    error = Error(max(extrapolated["uncertainty"] / abs(ref.stress), 1e-12),
                  estimate.error.profiles, estimate.error.worst_field)
    return Reference(ref, error, f"order 2 on {REFERENCE_SECOND} cells, the stress "
                     f"Richardson-extrapolated from {REFERENCE_SECOND // 4}, "
                     f"{REFERENCE_SECOND // 2} and {REFERENCE_SECOND}")
