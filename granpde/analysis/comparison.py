"""The paper's comparison: the model families in a Couette cell against the experiments.

:func:`run_comparison` solves a documented default cell (:class:`ComparisonSetup`)
for every family, over a sweep of wall speeds, with fill and pressure
confinement and with no-slip and Johnson-Jackson walls, and judges each
family against the verified experimental facts (:mod:`granpde.experiments`).
Each case is a sweep (:mod:`granpde.sweep`): its solves go into a store, and the
summaries and figures read the store (:mod:`granpde.sweep.solutions`), so a finished
comparison is redrawn from its stores without solving again. Figures and tables are
made by :mod:`granpde.analysis.report`; what the comparison solves and how to read it:
:ref:`user-compare`.
"""

from __future__ import annotations

import contextlib
import shutil
import tempfile
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from .. import experiments, models
from ..scenes.couette import Couette, Wall
from . import regimes

FAMILIES = ("ktgf", "ktgf_friction", "divergence", "mu_i")
CONFINEMENTS = ("fill", "pressure")
WALLS = ("no_slip", "johnson_jackson")


@dataclass(frozen=True)
class ComparisonSetup:
    """The default cell of the comparison (SI units).

    A gap of 20 glass-bead diameters (d = 1 mm, rho_s = 2500 kg/m^3, e = 0.9)
    between cylinders of 50 and 70 mm, sheared by the inner one: the order of
    magnitude of the Couette cells of Bocquet, Losert et al. and of the
    Chalmers cell (their exact geometry is not known here,
    :ref:`physics-experiments`).
    Fill 0.6 (closed cell; mu(I) with its dilatancy law needs a dense fill)
    or an outer-wall pressure of 1 kPa; wall speeds over three decades
    around 1 m/s. The wall study puts a Johnson-Jackson
    wall (specularity 0.5, wall restitution 0.9) at the sheared inner
    cylinder, where the stress scale of the dense-limit solution comes from
    (:ref:`physics-jj-mechanism`); the outer
    wall stays no-slip and adiabatic.
    """

    r_inner: float = 0.05
    r_outer: float = 0.07
    diameter: float = 1e-3
    density: float = 2500.0
    restitution: float = 0.9
    fill: float = 0.6
    pressure: float = 1000.0
    reference_speed: float = 1.0
    speeds: tuple[float, ...] = tuple(float(v) for v in np.geomspace(0.01, 10.0, 7))
    cells: int = 120
    families: tuple[str, ...] = FAMILIES
    specularity: float = 0.5
    wall_restitution: float = 0.9

    @classmethod
    def quick(cls) -> ComparisonSetup:
        """A smaller run for tests and a first look (4 speeds, 60 cells)."""
        return cls(speeds=tuple(float(v) for v in np.geomspace(0.01, 10.0, 4)), cells=60)

    def model(self, family: str) -> models.Model:
        return models.build(family, restitution=self.restitution)

    def wall(self, kind: str) -> Wall:
        if kind == "no_slip":
            return Wall()
        return Wall("johnson_jackson", "johnson_jackson", specularity=self.specularity,
                    wall_restitution=self.wall_restitution)

    def scene(self, family: str, speed: float, confinement: str, walls: str) -> Couette:
        conf = {"fill": self.fill} if confinement == "fill" else {"pressure": self.pressure}
        return Couette(self.model(family), self.r_inner, self.r_outer, speed, self.diameter,
                       self.density, inner=self.wall(walls), outer=Wall(), cells=self.cells,
                       **conf)

    def cases(self) -> list[tuple[str, str, str]]:
        """(family, confinement, walls) combinations; mu(I) is solved with no-slip walls."""
        return [(f, c, w) for f in self.families for c in CONFINEMENTS for w in WALLS
                if not (f == "mu_i" and w != "no_slip")]

    def start_speed(self) -> float:
        """The speed nearest the reference, where each case's continuation starts."""
        speeds = np.array(self.speeds)
        return float(speeds[np.argmin(np.abs(np.log(speeds / self.reference_speed)))])

    def describe(self) -> dict:
        out = asdict(self)
        out["gap_in_diameters"] = (self.r_outer - self.r_inner) / self.diameter
        return out


#: kinds of :class:`Failure`: the solver found no steady state, or the model has none
FAILURE_KINDS = ("failed", "refused")


@dataclass(frozen=True)
class Failure:
    """A speed of a sweep without a solution.

    Attributes:
        kind: ``"failed"`` (the steady solver stopped without converging) or
            ``"refused"`` (the model has no state there, e.g. the mu(I)
            dilatancy law gives nu <= 0).
        message: the error message.
    """

    kind: str
    message: str

    def __post_init__(self):
        if self.kind not in FAILURE_KINDS:
            msg = f"unknown failure kind {self.kind!r}; known: {', '.join(FAILURE_KINDS)}"
            raise ValueError(msg)

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass
class Sweep:
    """Solutions of one (family, confinement, walls) case over the wall speeds."""

    family: str
    confinement: str
    walls: str
    solutions: dict[float, object] = field(default_factory=dict)
    failures: dict[float, Failure] = field(default_factory=dict)

    @property
    def speeds(self) -> list[float]:
        return sorted(self.solutions)

    def ordered(self, reference: float) -> list:
        """Solutions with the one closest to ``reference`` first."""
        speeds = sorted(self.solutions, key=lambda v: abs(np.log(v / reference)))
        return [self.solutions[v] for v in speeds]

    def stresses(self) -> tuple[np.ndarray, np.ndarray]:
        v = np.array(self.speeds)
        return v, np.array([self.solutions[s].shear_stress_inner for s in v])


def case_sweep(setup: ComparisonSetup, family: str, confinement: str, walls: str):
    """The sweep of one (family, confinement, walls) case: its scene at every speed of
    ``setup``, one continuation chain from the reference speed up, then from it down (a
    :class:`~granpde.sweep.spec.SweepSpec`, solved in this process)."""
    from .. import io
    from ..sweep import spec

    material = {"diameter": setup.diameter, "density": setup.density}
    if family in models.KINETIC_FAMILIES:
        material["restitution"] = setup.restitution
    base = {
        "scene": {"kind": "couette", "name": f"comparison {family} {confinement} {walls}"},
        "geometry": {"r_inner": setup.r_inner, "r_outer": setup.r_outer},
        "drive": {"wall_speed": setup.reference_speed},
        "material": material,
        "confinement": {"fill": setup.fill} if confinement == "fill" else
                       {"pressure": setup.pressure},
        "model": {"family": family},
        "numerics": {"cells": setup.cells},
    }
    if walls == "johnson_jackson":
        base["walls"] = {"inner": {"slip": "johnson_jackson", "temperature": "johnson_jackson",
                                   "specularity": setup.specularity,
                                   "wall_restitution": setup.wall_restitution}}
    text = io.dump_toml({"chain": "drive.wall_speed", "start": setup.start_speed(),
                         "executor": "serial", "base": base})
    text += f"\n[[axis]]\nkey = \"drive.wall_speed\"\nvalues = {sorted(setup.speeds)!r}\n"
    return spec.parse(text, name=f"{family}-{confinement}-{walls}")


def store_name(case: tuple[str, str, str]) -> str:
    """The store of a case in a comparison's folder of stores."""
    return "-".join(case) + ".sweep"


def solve_case(setup: ComparisonSetup, case: tuple[str, str, str], stores, *,
               resume: bool = False) -> Path:
    """Solve one case into its store in the folder ``stores`` (``resume``: finish the
    store a run with the same setup left; else a store there is replaced)."""
    from ..sweep import sweep

    path = Path(stores) / store_name(case)
    if path.exists() and not resume:
        shutil.rmtree(path)
    sweep(case_sweep(setup, *case), path, resume=path.exists(), progress=False)
    return path


def sweep_from_store(path, family: str, confinement: str, walls: str) -> Sweep:
    """The :class:`Sweep` of a case from its store: solved speeds as stored solutions
    (:mod:`granpde.sweep.solutions`), failed and refused ones with their reasons."""
    from ..sweep.solutions import stored_points
    from ..sweep.store import StoreError

    out = Sweep(family, confinement, walls)
    for point in stored_points(path):
        speed = float(point.assignment["drive.wall_speed"])
        if point.status == "solved":
            out.solutions[speed] = point.solution
        elif point.status in FAILURE_KINDS:
            out.failures[speed] = Failure(point.status, point.reason)
        else:
            msg = f"store {str(path)!r} has unsolved points: finish it with resume"
            raise StoreError(msg)
    return out


@dataclass
class FamilySummary:
    """What the comparison found for one family.

    The profile numbers (lengths, fluctuation exponent, regime fractions) and
    facts 1, 3 and 4 are those of the closed cell (fill confinement) with no-slip
    walls at the reference speed, fact 2 that of its sweep; ``stress_exponent`` and
    ``regime_exponents`` are keyed by confinement (no-slip walls), and fact 5 is
    judged in both confinements.
    """

    family: str
    analysis: dict | None
    velocity_length: float | None
    temperature_length: float | None
    fluctuation_exponent: float | None
    stress_exponent: dict[str, float | None]
    fractions: dict[str, float] | None
    verdicts: dict[str, dict]
    regime_exponents: dict[str, dict[str, dict]] = field(default_factory=dict)


@dataclass
class ComparisonResult:
    setup: ComparisonSetup
    sweeps: dict[tuple[str, str, str], Sweep]
    summaries: dict[str, FamilySummary]
    wall_table: list[dict]

    def reference(self, family: str, confinement: str = "fill", walls: str = "no_slip"):
        sweep = self.sweeps[(family, confinement, walls)]
        return sweep.ordered(self.setup.reference_speed)[0] if sweep.solutions else None


def _value(fit) -> float | None:
    return fit.value if fit is not None and fit.ok else None


def _regime_text(fits: dict) -> str:
    """'dense liquid n = 0.005 (0.01 to 0.316 m/s, 4 speeds), ...' of regime fits."""
    parts = []
    for name, fit in fits.items():
        label = regimes.REGIME_LABELS[name]
        if fit.ok:
            lo, hi = fit.window
            parts.append(f"{label} n = {fit.value:.3g} ({lo:.3g} to {hi:.3g} m/s, "
                         f"{fit.points} speeds)")
        else:
            parts.append(f"{label}: {fit.points} speed, no fit")
    return ", ".join(parts)


def stress_verdict(sweep: Sweep) -> tuple[experiments.Verdict, dict]:
    """Fact 5 on a sweep, and the stress exponents per regime of the sheared wall.

    The verdict is on one power law over all solved speeds; a no or not-decided
    answer adds, to its reason, the exponent of each wall regime (where the wall
    changes regime over the sweep) and the number of speeds without a solution.
    """
    sols = [sweep.solutions[v] for v in sweep.speeds]
    verdict = experiments.check_rate_independent_stress(sols)
    fits = regimes.stress_exponents_by_regime(sols) if len(sols) >= 2 else {}
    if verdict.reproduced is not True:
        notes = [verdict.reason]
        if len(fits) > 1:
            notes.append("per wall regime: " + _regime_text(fits))
        if sweep.failures:
            notes.append(f"{len(sweep.failures)} of {len(sweep.failures) + len(sols)} "
                         "speeds without a solution")
        verdict = replace(verdict, reason="; ".join(notes))
    return verdict, fits


def summarize(setup: ComparisonSetup, sweeps: dict) -> tuple[dict, list[dict]]:
    """Per-family summaries and the wall-condition table of fact 5."""
    summaries = {}
    for family in setup.families:
        main = sweeps[(family, "fill", "no_slip")]
        if not main.solutions:
            summaries[family] = FamilySummary(family, None, None, None, None, {}, None, {})
            continue
        ordered = main.ordered(setup.reference_speed)
        analysis = regimes.analyze(ordered[0])
        verdicts = experiments.check_facts(ordered)
        exponents, by_regime = {}, {}
        for conf in CONFINEMENTS:
            verdict, fits = stress_verdict(sweeps[(family, conf, "no_slip")])
            exponents[conf] = verdict.value
            by_regime[conf] = {name: fit.as_dict() for name, fit in fits.items()}
            verdicts["rate_independent_stress" + ("" if conf == "fill" else "_pressure")] = (
                verdict)
        summaries[family] = FamilySummary(
            family=family,
            analysis=analysis.as_dict(),
            velocity_length=_value(analysis.decays["velocity"]),
            temperature_length=_value(analysis.decays["fluctuation"]),
            fluctuation_exponent=_value(analysis.exponent),
            stress_exponent=exponents,
            fractions=dict(analysis.fractions),
            verdicts={k: v.as_dict() for k, v in verdicts.items()},
            regime_exponents=by_regime,
        )
    wall_table = []
    for (family, conf, walls), sweep in sorted(sweeps.items()):
        verdict, fits = stress_verdict(sweep)
        wall_table.append({"family": family, "confinement": conf, "walls": walls,
                           "stress_exponent": verdict.value,
                           "reproduces_fact_5": verdict.reproduced,
                           "answer": verdict.answer, "reason": verdict.reason,
                           "regime_exponents": {k: f.value for k, f in fits.items()},
                           "solved_speeds": len(sweep.solutions),
                           "failed_speeds": len(sweep.failures),
                           "failures": {str(v): f.as_dict() for v, f in sweep.failures.items()}})
    return summaries, wall_table


def run_sweep(setup: ComparisonSetup, family: str, confinement: str, walls: str, *,
              stores=None, resume: bool = False) -> Sweep:
    """Solve one case over the speeds of ``setup`` and read it back as a :class:`Sweep`
    (its store in the folder ``stores``; default a temporary folder, removed)."""
    case = (family, confinement, walls)
    with contextlib.ExitStack() as stack:
        if stores is None:
            stores = stack.enter_context(tempfile.TemporaryDirectory(prefix="granpde-case-"))
        Path(stores).mkdir(parents=True, exist_ok=True)
        return sweep_from_store(solve_case(setup, case, stores, resume=resume), *case)


def run_comparison(setup: ComparisonSetup | None = None, *, progress: bool = True,
                   stores=None, resume: bool = False) -> ComparisonResult:
    """Solve every case of ``setup`` into sweep stores and summarise them (figures:
    :mod:`granpde.analysis.report`).

    Args:
        setup: the cell and the cases (default :class:`ComparisonSetup()`).
        progress: a progress bar over the cases.
        stores: folder of the cases' stores (``granpde compare`` keeps them in
            ``OUT/sweeps``); default a temporary folder, removed afterwards.
        resume: finish the stores a run with the same setup left (all solved: nothing
            is solved again, the result is read from them) instead of replacing them.
    """
    from tqdm.auto import tqdm

    setup = setup or ComparisonSetup()
    cases = setup.cases()
    with contextlib.ExitStack() as stack:
        if stores is None:
            stores = stack.enter_context(tempfile.TemporaryDirectory(prefix="granpde-compare-"))
        bar = stack.enter_context(tqdm(total=len(cases), disable=not progress, unit="case",
                                       desc="comparison"))
        sweeps = {}
        for case in cases:
            bar.set_postfix_str("/".join(case))
            sweeps[case] = run_sweep(setup, *case, stores=stores, resume=resume)
            bar.update()
    summaries, wall_table = summarize(setup, sweeps)
    return ComparisonResult(setup, sweeps, summaries, wall_table)
