"""The split-bottom comparison: every family in Fenistein's cell against the experiments.

:func:`run_split_bottom` solves the split-bottom cell
(:func:`granpde.scenes.cylinder.split_bottom`, Fenistein and van Hecke's geometry) for every
family of :class:`SplitBottomSetup` at the reference fills, each fill warm-started from the
last one solved (a cold start where that fails), and at one fill under Omega x 10 and
Omega / 10.
Each family's numbers (:mod:`granpde.analysis.split_bottom`: the error-function fit of the
surface profile, its 10-90 % width, the band's path in depth) are judged against the facts
of :mod:`granpde.experiments.split_bottom`. A solve that fails is kept as a
:class:`~granpde.analysis.comparison.Failure` with its message, never dropped. Figures and
tables: :mod:`granpde.analysis.split_bottom_report`.
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from .. import models
from ..experiments import split_bottom as facts
from ..scenes.cylinder import split_bottom
from . import split_bottom as zones
from .comparison import Failure

FAMILIES = ("ktgf", "ktgf_friction", "divergence", "mu_i", "nonlocal")
#: the band counts as clear of the inner cylinder where the surface omega/Omega there is below
CLEAR_LEVEL = 0.1
#: pseudo-time steps a warm start may take before the solve is restarted cold (a warm start
#: from the previous fill converges in 5-60 steps where it works at all)
WARM_ITERATIONS = 100


@dataclass(frozen=True)
class SplitBottomSetup:
    """What the split-bottom comparison solves (SI units).

    Fenistein and van Hecke's cell (radii 65, 105 mm, split at 85 mm, d = 0.3 mm,
    Omega = 0.16 rad/s, fills 10 to 50 mm), every family with its default parameters,
    on ``cells_r`` x ``cells_z`` cells (the radial cell is 40 mm / cells_r: 4.2 d at 32
    cells, so a local band narrower than a few cells is set by the grid). 32 x 16 keeps the
    whole comparison near a minute on two shared cores (measured: README, "The split-bottom
    comparison"). The rate-dependence panel solves ``rate_fill`` at Omega times each of
    ``rate_factors``.
    """

    families: tuple[str, ...] = FAMILIES
    fills: tuple[float, ...] = (0.010, 0.020, 0.030, 0.040, 0.050)
    cells_r: int = 32
    cells_z: int = 16
    omega: float = 0.16
    rate_fill: float = 0.030
    rate_factors: tuple[float, ...] = (10.0, 0.1)

    def __post_init__(self):
        unknown = [f for f in self.families if f not in FAMILIES]
        if unknown or not self.families:
            msg = (f"families: unknown {', '.join(unknown) or '(none given)'}; "
                   f"allowed: {', '.join(FAMILIES)}")
            raise ValueError(msg)
        if not self.fills or list(self.fills) != sorted(set(self.fills)) or self.fills[0] <= 0:
            msg = f"fills must be positive and increasing, got {self.fills}"
            raise ValueError(msg)
        if self.rate_fill not in self.fills:
            msg = f"rate_fill {self.rate_fill} must be one of the fills {self.fills}"
            raise ValueError(msg)
        if self.cells_r < 8 or self.cells_z < 4:
            msg = f"cells must be at least 8 x 4, got {self.cells_r} x {self.cells_z}"
            raise ValueError(msg)

    @classmethod
    def quick(cls) -> SplitBottomSetup:
        """For tests and a first look: 16 x 8 cells, three fills, the local families."""
        return cls(families=("mu_i", "ktgf_friction"), fills=(0.010, 0.030, 0.050),
                   cells_r=16, cells_z=8)

    def scene(self, family: str, fill: float, factor: float = 1.0):
        return split_bottom(models.build(family), height=fill, omega=self.omega * factor,
                            cells_r=self.cells_r, cells_z=self.cells_z)

    def solves(self) -> int:
        """How many solves the comparison makes."""
        return len(self.families) * (len(self.fills) + len(self.rate_factors))

    def describe(self) -> dict:
        scene = self.scene(self.families[0], self.fills[0])
        return {**asdict(self), "r_inner": scene.r_inner, "r_outer": scene.r_outer,
                "r_split": _split_radius(scene), "diameter": scene.diameter,
                "cell_in_diameters": (scene.r_outer - scene.r_inner)
                / (self.cells_r * scene.diameter)}


def _split_radius(scene) -> float:
    return next(p.start for p in scene.patches if p.name == "bottom_outer")


@dataclass
class FillResult:
    """One family at one fill (and rate factor): its solution or its failure."""

    family: str
    fill: float
    factor: float
    omega: float
    solution: object | None = None
    failure: Failure | None = None
    seconds: float = 0.0
    start: str = "cold"

    @property
    def ratio(self) -> np.ndarray:
        """omega/Omega of the solution, shape (cells_r, cells_z)."""
        return self.solution.omega / self.omega


def band_numbers(r: np.ndarray, surface: np.ndarray, diameter: float) -> dict:
    """The zone of one surface profile omega/Omega(r): erf fit (centre, width, errors, rms),
    the 1/2 crossing, the 10-90 % width and whether it is clear of the inner cylinder."""
    out = {"crossing": zones.crossing(r, surface, 0.5),
           "zone_10_90": zones.zone_width(r, surface),
           "clear": bool(surface[0] < CLEAR_LEVEL), "fit_error": None}
    try:
        fit = zones.erf_fit(r, surface)
    except (ValueError, RuntimeError) as err:  # no zone crossing 1/2, or no fit converged
        nan = float("nan")
        out.update(centre=nan, width=nan, centre_error=nan, width_error=nan, rms=nan,
                   fit_error=str(err))
        out["clear"] = False
    else:
        out.update(fit.as_dict())
    out["width_in_diameters"] = out["width"] / diameter
    return out


@dataclass
class FamilyResult:
    """A family's fills (at the reference rate), its rate solves and its verdicts."""

    family: str
    fills: list[FillResult] = field(default_factory=list)
    rates: list[FillResult] = field(default_factory=list)
    bands: dict[float, dict] = field(default_factory=dict)
    rate_changes: dict[float, float] = field(default_factory=dict)
    width_exponent: float = float("nan")
    verdicts: dict[str, dict] = field(default_factory=dict)

    @property
    def failures(self) -> list[FillResult]:
        return [x for x in [*self.fills, *self.rates] if x.failure is not None]

    def solved(self, fill: float) -> FillResult | None:
        return next((x for x in self.fills if x.fill == fill and x.solution is not None), None)


@dataclass
class SplitBottomResult:
    setup: SplitBottomSetup
    families: dict[str, FamilyResult]
    seconds: float = 0.0


def _solve(setup: SplitBottomSetup, family: str, fill: float, factor: float,
           warm) -> FillResult:
    """One solve: warm from ``warm`` if given, cold where that fails; a failure kept."""
    from ..solvers.steady import SteadyStateError
    from .cylinder import solve_cylinder

    scene = setup.scene(family, fill, factor)
    out = FillResult(family, fill, factor, setup.omega * factor)
    start = time.perf_counter()
    attempts = ([("warm", warm, {"max_iter": WARM_ITERATIONS})] if warm is not None else [])
    messages = []
    for name, initial, options in [*attempts, ("cold", None, {})]:
        try:
            out.solution = solve_cylinder(scene, initial=initial, **options)
        except SteadyStateError as err:
            messages.append(f"{name} start: {err.reason}: {str(err).split('; history')[0]}")
            continue
        out.start = name
        break
    else:
        out.failure = Failure("failed", "; ".join(messages))
    out.seconds = time.perf_counter() - start
    return out


def _rate_change(reference: FillResult, other: FillResult) -> float:
    if reference is None or other.solution is None:
        return float("nan")
    return zones.rate_change(reference.ratio, other.ratio)


def summarize_family(setup: SplitBottomSetup, res: FamilyResult) -> FamilyResult:
    """Fill in the band numbers, rate changes, width exponent and verdicts of ``res``."""
    diameter = None
    for x in res.fills:
        if x.solution is not None:
            diameter = x.solution.scene.diameter
            res.bands[x.fill] = band_numbers(x.solution.r, x.ratio[:, -1], diameter)
    reference = res.solved(setup.rate_fill)
    res.rate_changes = {x.factor: _rate_change(reference, x) for x in res.rates}
    nan = float("nan")
    rows = [res.bands.get(h, {}) for h in setup.fills]
    per = {k: [row.get(k, nan) for row in rows]
           for k in ("crossing", "width", "rms", "zone_10_90")}
    clear = [row.get("clear", False) for row in rows]
    res.width_exponent = facts.width_exponent(setup.fills, per["width"], clear)
    scene = setup.scene(res.family, setup.fills[0])
    verdicts = facts.check_facts(
        setup.fills, per["crossing"], per["width"], per["rms"], per["zone_10_90"], clear,
        list(res.rate_changes.values()), diameter=diameter or scene.diameter,
        cell=(scene.r_outer - scene.r_inner) / setup.cells_r)
    unsolved = [x for x in res.fills if x.failure is not None]
    for key, verdict in verdicts.items():
        if verdict.reproduced is not True and unsolved:
            note = (f"{len(unsolved)} of {len(res.fills)} fills without a solution "
                    f"(h = {', '.join(f'{1e3 * x.fill:g}' for x in unsolved)} mm)")
            verdict = replace(verdict, reason=f"{verdict.reason}; {note}")
        res.verdicts[key] = verdict.as_dict()
    return res


def run_split_bottom(setup: SplitBottomSetup | None = None, *,
                     progress: bool = True) -> SplitBottomResult:
    """Solve every family of ``setup`` at its fills and rates and judge it (a progress bar
    over the solves unless ``progress`` is false)."""
    from tqdm.auto import tqdm

    setup = setup or SplitBottomSetup()
    start = time.perf_counter()
    out = {}
    with contextlib.ExitStack() as stack:
        bar = stack.enter_context(tqdm(total=setup.solves(), disable=not progress,
                                       unit="solve", desc="split bottom"))
        for family in setup.families:
            res = FamilyResult(family)
            warm = None
            for fill in setup.fills:
                bar.set_postfix_str(f"{family} h = {1e3 * fill:g} mm")
                res.fills.append(_solve(setup, family, fill, 1.0, warm))
                warm = res.fills[-1].solution or warm
                bar.update()
            reference = res.solved(setup.rate_fill)
            for factor in setup.rate_factors:
                bar.set_postfix_str(f"{family} Omega x {factor:g}")
                base = reference.solution if reference is not None else None
                res.rates.append(_solve(setup, family, setup.rate_fill, factor, base))
                bar.update()
            out[family] = summarize_family(setup, res)
    return SplitBottomResult(setup, out, time.perf_counter() - start)
