r"""Verified experimental facts of the Gollub-lab Couette cell, as data, with checks.

Five statements from the abstracts of Losert et al., PRL 85, 1428 (2000) and
Bocquet et al., PRE 65, 011307 (2001), verified against those abstracts
([V-abs], granpde physics reference, :ref:`physics-experiments`). Only the abstracts
were read: the geometry, bead size, speed range, band widths in grain
diameters and stress values are **not** known here, and recollections of them
([M]) are deliberately not recorded. The only measured number is the exponent
of fact 4.

Each fact has a check that decides whether a model result reproduces it and
returns a :class:`Verdict`: the decision (yes, no or not decided), the number
that decides it, the criterion as text and, for every answer but yes, the
reason. The thresholds are named keyword arguments; their defaults are
conventions chosen here (justified in each docstring), not measurements.
The facts, their sources and what decides each are described in the granpde
physics reference, :ref:`physics-experiments`.

    >>> from granpde.experiments import FACTS_BY_ID
    >>> FACTS_BY_ID["fluctuation_power_law"].measured
    Measurement(value=0.4, uncertainty=0.05, unit='-')
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from ..analysis.regimes import (
    as_profile,
    decay_length,
    fluctuation_exponent,
    stress_exponent,
    stress_sweep,
)

LOSERT_2000 = ("W. Losert, L. Bocquet, T. C. Lubensky and J. P. Gollub, "
               "Phys. Rev. Lett. 85, 1428 (2000); arXiv:cond-mat/0004401")
BOCQUET_2001 = ("L. Bocquet, W. Losert, D. Schalk, T. C. Lubensky and J. P. Gollub, "
                "Phys. Rev. E 65, 011307 (2001; issue dated 2002); arXiv:cond-mat/0012356")
_WHERE = "the abstract (granpde physics reference: docs/physics/experiments.rst)"


@dataclass(frozen=True)
class Measurement:
    """A measured number with its quoted uncertainty.

    Attributes:
        value: the quoted value.
        uncertainty: the quoted ± (the abstract does not say whether it is a
            standard error or a range).
        unit: unit of both, ``"-"`` when dimensionless.
    """

    value: float
    uncertainty: float
    unit: str = "-"

    @property
    def interval(self) -> tuple[float, float]:
        return self.value - self.uncertainty, self.value + self.uncertainty


@dataclass(frozen=True)
class Fact:
    """One experimental statement.

    Attributes:
        id: short key.
        number: position in :data:`FACTS` (1-5).
        statement: what was observed, as close to the abstract as possible.
        citation: the paper(s).
        provenance: provenance tag (:ref:`physics-provenance`).
        source: where it was verified.
        measured: the measured number, where the fact has one.
    """

    id: str
    number: int
    statement: str
    citation: str
    provenance: str
    source: str
    measured: Measurement | None = None

    def as_dict(self) -> dict:
        return asdict(self)


FACTS = (
    Fact("shear_band", 1,
         "The flow is confined to a small shear band at the moving wall: the normalised "
         "tangential velocity declines strongly with distance from it. (Its width in grain "
         "diameters is not verified here.)",
         f"{BOCQUET_2001}; {LOSERT_2000}", "[V-abs]", _WHERE),
    Fact("rate_independent_profile", 2,
         "The normalised tangential velocity V(y)/V0 is independent of the shear rate and of "
         "the shear dynamics.",
         LOSERT_2000, "[V-abs]", _WHERE),
    Fact("exponential_fluctuations", 3,
         "Velocity fluctuations decay approximately exponentially away from the sheared wall.",
         BOCQUET_2001, "[V-abs]", _WHERE),
    Fact("fluctuation_power_law", 4,
         "Local RMS velocity fluctuations dV(y) scale with the local velocity gradient to the "
         "power 0.4 ± 0.05.",
         LOSERT_2000, "[V-abs]", _WHERE, Measurement(0.40, 0.05)),
    Fact("rate_independent_stress", 5,
         "The shear stress is approximately independent of the shear rate.",
         BOCQUET_2001, "[V-abs]", _WHERE),
)
FACTS_BY_ID = {f.id: f for f in FACTS}


#: the three answers of a :class:`Verdict`, by its ``reproduced`` value
ANSWERS = {True: "yes", False: "no", None: "not decided"}


@dataclass(frozen=True)
class Verdict:
    """Whether a model result reproduces a fact.

    Attributes:
        fact: id of the :class:`Fact`.
        reproduced: the decision: ``True`` (yes), ``False`` (no) or ``None``
            (not decided: the result cannot show the fact either way, e.g. a
            model without a granular temperature, or a tail too short to fit).
        value: the number that decides it; ``None`` when it could not be computed.
        criterion: the rule applied, as text.
        reason: why the answer is not yes (the number against the criterion, or
            why no number could be computed); ``None`` for a yes.
    """

    fact: str
    reproduced: bool | None
    value: float | None
    criterion: str
    reason: str | None = None

    def __post_init__(self):
        if self.reproduced is not True and not self.reason:
            msg = f"a {self.answer!r} verdict on {self.fact!r} needs a reason"
            raise ValueError(msg)

    @property
    def answer(self) -> str:
        """``"yes"``, ``"no"`` or ``"not decided"``."""
        return ANSWERS[self.reproduced]

    def as_dict(self) -> dict:
        return {**asdict(self), "answer": self.answer}


def _from_fit(fact: str, fit, criterion: str, undecided: tuple[str, ...]) -> Verdict:
    """The verdict of a fit that could not be made: not decided when its failure is
    one of ``undecided``, else no; the fit's reason either way."""
    decided = fit.failure not in undecided
    return Verdict(fact, False if decided else None, None, criterion, fit.reason)


def _judged(fact: str, passed: bool, value: float, criterion: str, why: str) -> Verdict:
    return Verdict(fact, bool(passed), value, criterion, None if passed else why)


def check_shear_band(solution, *, max_length: float = 10.0, **fit_options) -> Verdict:
    """Fact 1: the velocity decays from the moving wall within a narrow band.

    Decided by the e-folding length ℓ of u/V (:func:`~granpde.analysis.regimes.decay_length`),
    in grain diameters. Default ``max_length`` = 10 d, a generous bound for
    "small" (the band width in d was not verified, so no measured width is
    used). That the band does not fill the gap is enforced by the tail fit
    itself: with its defaults u/V must fall to a tenth (about 2.3 ℓ), decay
    exponentially over two more lengths and stay two lengths clear of the far
    wall, so a fit exists only for ℓ below about a sixth of the gap. A
    profile without such a tail is not a band: the answer is no, with the
    fit's reason. It is not decided where the grid does not resolve the tail
    (too few cells in it) or there is no velocity profile to fit.

    Args:
        solution: a :class:`~granpde.analysis.regimes.Profile` or solution-like object.
        max_length: largest ℓ [d].
        **fit_options: passed to :func:`~granpde.analysis.regimes.decay_length`.
    """
    criterion = (f"u/V has an exponential tail clear of the far wall, with e-folding "
                 f"length l_u <= {max_length:g} d")
    fit = decay_length(solution, "velocity", **fit_options)
    if not fit.ok:
        return _from_fit("shear_band", fit, criterion, ("no_data", "unresolved"))
    return _judged("shear_band", fit.value <= max_length, fit.value, criterion,
                   f"l_u = {fit.value:.3g} d > {max_length:g} d")


def check_rate_independent_profile(solutions: Sequence, *, tolerance: float = 0.05) -> Verdict:
    """Fact 2: u/V profiles at different wall speeds collapse.

    Decided by the largest |u/V difference| between any profile and the first
    one, on the first one's cells (others interpolated linearly in distance,
    so compare profiles of the same gap).
    Default ``tolerance`` = 0.05 of the wall speed: a convention for
    "independent" (the experimental scatter is not known here).

    Args:
        solutions: at least two profiles or solution-like objects at different speeds.
        tolerance: largest allowed |u/V difference| [-].
    """
    criterion = f"max |u/V - u_ref/V_ref| over the gap <= {tolerance:g}"
    profs = [as_profile(s) for s in solutions]
    if len({p.speed for p in profs}) < 2:
        return Verdict("rate_independent_profile", None, None, criterion,
                       "needs profiles at two or more wall speeds")
    ref = profs[0]
    x = ref.distance
    diffs = [
        float(np.max(np.abs(np.interp(x, p.distance, p.velocity_ratio) - ref.velocity_ratio)))
        for p in profs[1:]
    ]
    worst = int(np.argmax(diffs))
    diff = diffs[worst]
    return _judged("rate_independent_profile", diff <= tolerance, diff, criterion,
                   f"u/V at V = {profs[1 + worst].speed:.3g} m/s differs from u/V at "
                   f"V = {ref.speed:.3g} m/s by up to {diff:.3g} > {tolerance:g}")


def check_exponential_fluctuations(solution, *, min_r_squared: float = 0.99,
                                   **fit_options) -> Verdict:
    """Fact 3: √T decays roughly exponentially from the sheared wall.

    Decided by R² of the fit of ln √T against distance on the tail window
    (:func:`~granpde.analysis.regimes.decay_length`). Default 0.99: on the
    default window (from a tenth of the wall value, over at least two decay
    lengths, i.e. a fall by e² ≈ 7.4 or more), "approximately exponential"
    leaves at most 1 % of the variance of ln √T unexplained; the exact §6.3
    profile gives R² > 0.9999. A convention, not a measured bound.
    Not decided where no tail of two decay lengths fits in the gap, the grid
    does not resolve it, or the model has no temperature; no where √T does
    not fall off or the fit is poor.

    Args:
        solution: a :class:`~granpde.analysis.regimes.Profile` or solution-like object.
        min_r_squared: smallest R² of the exponential fit.
        **fit_options: passed to :func:`~granpde.analysis.regimes.decay_length`.
    """
    criterion = f"R^2 of the exponential fit of sqrt(T) on its tail >= {min_r_squared:g}"
    fit = decay_length(solution, "fluctuation", **fit_options)
    if not fit.ok:
        return _from_fit("exponential_fluctuations", fit, criterion,
                         ("no_data", "unresolved", "short_window"))
    if fit.r_squared is None:
        return Verdict("exponential_fluctuations", None, None, criterion,
                       "R^2 undefined: sqrt(T) is constant on the window")
    return _judged("exponential_fluctuations", fit.r_squared >= min_r_squared,
                   fit.r_squared, criterion, f"R^2 = {fit.r_squared:.4g} < {min_r_squared:g}")


def check_fluctuation_exponent(solution, *, tolerance: float | None = None,
                               window: tuple[float, float] | None = None) -> Verdict:
    """Fact 4: δV = √T ∝ |γ̇|^n with n = 0.40 ± 0.05.

    Decided by the fitted exponent n
    (:func:`~granpde.analysis.regimes.fluctuation_exponent`). Default
    ``tolerance``: the measured ± 0.05; a wider one may be justified, e.g. by
    the conversion T ≈ δV² (isotropy) or the averaging window of the
    measured δV, and must then be stated.

    Args:
        solution: a :class:`~granpde.analysis.regimes.Profile` or solution-like object.
        tolerance: largest |n - 0.40|; default the measured uncertainty.
        window: distance range [d] of the cells used; default the whole gap.
    """
    measured = FACTS_BY_ID["fluctuation_power_law"].measured
    tol = measured.uncertainty if tolerance is None else tolerance
    criterion = f"|n - {measured.value:g}| <= {tol:g} for sqrt(T) ~ |shear rate|^n"
    fit = fluctuation_exponent(solution, window=window)
    if not fit.ok:
        return _from_fit("fluctuation_power_law", fit, criterion, ("no_data",))
    miss = abs(fit.value - measured.value)
    return _judged("fluctuation_power_law", miss <= tol, fit.value, criterion,
                   f"n = {fit.value:.3g}: |n - {measured.value:g}| = {miss:.3g} > {tol:g}")


def check_rate_independent_stress(solutions: Sequence = (), *, speeds=None, stresses=None,
                                  max_exponent: float = 0.2) -> Verdict:
    """Fact 5: the wall shear stress hardly depends on the shear rate.

    Decided by the exponent n of τ ∝ V^n over a speed sweep
    (:func:`~granpde.analysis.regimes.stress_exponent`), from solutions or
    from ``speeds`` and ``stresses``. Default ``max_exponent`` = 0.2: it
    separates "approximately independent" from every rival scaling of
    the physics reference: Bagnold n = 2 (:ref:`physics-homogeneous-shear`),
    Newtonian n = 1, and the zero-flux viscosity-divergence model
    n = -(β-1)/β = -0.43 (:ref:`physics-scaling-symmetry`) [R]; over two
    decades of speed |n| = 0.2 changes the stress by at most 100^0.2 ≈ 2.5 times.
    The exponent is one power law over the whole sweep;
    :func:`~granpde.analysis.regimes.stress_exponents_by_regime` shows where
    the sweep is two laws.

    Args:
        solutions: profiles with ``wall_stress``, or solution-like objects
            (``scene.speed_scale``, ``shear_stress_inner``), of a sweep.
        speeds: wall speeds [m/s], instead of ``solutions``.
        stresses: wall shear stresses [Pa], with ``speeds``.
        max_exponent: largest |n|.
    """
    criterion = f"|n| < {max_exponent:g} for shear stress ~ V^n"
    if speeds is None:
        speeds, stresses = stress_sweep(solutions)
    if np.unique(np.asarray(speeds, dtype=float)).size < 2:
        return Verdict("rate_independent_stress", None, None, criterion,
                       "needs two or more wall speeds")
    fit = stress_exponent(speeds, stresses)
    if not fit.ok:
        return _from_fit("rate_independent_stress", fit, criterion, ("no_data",))
    low, high = fit.window
    return _judged("rate_independent_stress", abs(fit.value) < max_exponent, fit.value,
                   criterion, f"|n| = {abs(fit.value):.3g} >= {max_exponent:g} over "
                   f"V = {low:.3g} to {high:.3g} m/s")


def check_facts(solutions: Sequence) -> dict[str, Verdict]:
    """All five checks with default thresholds, keyed by fact id.

    Facts 1, 3 and 4 are judged on the first solution, facts 2 and 5 on the
    whole sweep (they need two or more wall speeds).
    """
    solutions = list(solutions)
    if not solutions:
        msg = "check_facts needs at least one solution"
        raise ValueError(msg)
    first = solutions[0]
    return {
        "shear_band": check_shear_band(first),
        "rate_independent_profile": check_rate_independent_profile(solutions),
        "exponential_fluctuations": check_exponential_fluctuations(first),
        "fluctuation_power_law": check_fluctuation_exponent(first),
        "rate_independent_stress": check_rate_independent_stress(solutions),
    }
