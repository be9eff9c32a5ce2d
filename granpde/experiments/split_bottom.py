r"""Experimental facts of the split-bottom cell, as data, with checks on model numbers.

Five statements of Fenistein & van Hecke (Nature 425, 256, 2003) and Fenistein, van de
Meent & van Hecke (PRL 92, 094301, 2004) about the shear zone of the split-bottom cell,
read on the papers' pages ([V-page]), and one of Unger et al. on the zones' scaling.
Two quantitative laws are only **recollected** ([M]): the band-centre law
:math:`(R_s - R_c)/R_s = (h/R_s)^{5/2}` and the width law :math:`W \propto h^{2/3}`.
They are kept in :data:`GUIDES` to be drawn beside the model curves, marked
"recollected", and are never used by a check.

The checks take the numbers a comparison computes for one family (per fill: the band
centre, the fitted width, the fit's rms, whether the band is clear of the inner
cylinder; the rate change) and return a :class:`~granpde.experiments.Verdict` (yes, no
or not decided, the deciding number, the criterion, the reason). Their thresholds are
keyword arguments; the defaults are conventions stated in each docstring, not
measurements.

    >>> FACTS_BY_ID["wide_zones"].provenance
    '[V-page]'
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from . import Fact, Verdict

FENISTEIN_2003 = ("D. Fenistein and M. van Hecke, Nature 425, 256 (2003): "
                  "Kinematics - Wide shear zones in granular bulk flow")
FENISTEIN_2004 = ("D. Fenistein, J.-W. van de Meent and M. van Hecke, Phys. Rev. Lett. 92, "
                  "094301 (2004): Universal and wide shear zones in granular bulk flow")
UNGER_2004 = ("T. Unger, J. Torok, J. Kertesz and D. E. Wolf, Phys. Rev. Lett. 92, 214301 "
              "(2004): Shear band formation in granular media as a variational problem")
_WHERE = "the paper's page (granpde physics reference: docs/physics/experiments.rst)"

FACTS = (
    Fact("erf_collapse", 1,
         "The surface velocity profiles omega/Omega(r) of all fills collapse onto an error "
         "function of (r - R_c)/W.", FENISTEIN_2003, "[V-page]", _WHERE),
    Fact("inward_shift", 2,
         "The zone moves inward as the fill h grows: above the split when shallow, towards "
         "the inner cylinder when deep (and eventually localised there).",
         f"{FENISTEIN_2003}; {FENISTEIN_2004}", "[V-page]", _WHERE),
    Fact("widening", 3,
         "The zones grow wider with the fill (apparently without bound), sublinearly with the "
         "system size.", f"{FENISTEIN_2003}; {UNGER_2004}", "[V-page]", _WHERE),
    Fact("rate_independence", 4,
         "The flow is proportional to the driving rate Omega: omega/Omega does not depend on "
         "the rate.", FENISTEIN_2003, "[V-page]", _WHERE),
    Fact("wide_zones", 5,
         "The widest zones exceed 50 grain diameters (which width measure is not known "
         "here).", FENISTEIN_2003, "[V-page]", _WHERE),
)
FACTS_BY_ID = {f.id: f for f in FACTS}


@dataclass(frozen=True)
class Guide:
    """A law drawn beside the model curves, never used to decide a fact.

    Attributes:
        id: short key.
        law: the formula as text.
        exponent: its exponent.
        citation: where it is said to come from.
        provenance: ``"[M]"`` (recollected, unchecked) or the tag of a verified model
            result (not a measurement).
        note: how to read it.
    """

    id: str
    law: str
    exponent: float
    citation: str
    provenance: str
    note: str

    def as_dict(self) -> dict:
        return asdict(self)


GUIDES = (
    Guide("centre_law", "(R_s - R_c)/R_s = (h/R_s)^(5/2)", 2.5, FENISTEIN_2004, "[M]",
          "recollected, unchecked: drawn for an informal reading only"),
    Guide("width_law", "W ~ h^(2/3)", 2.0 / 3.0, FENISTEIN_2004, "[M]",
          "recollected, unchecked: drawn for an informal reading only"),
)
GUIDES_BY_ID = {g.id: g for g in GUIDES}


def recollected_centre(fill, r_split: float):
    """R_c of the recollected 5/2 law at the fills ``fill`` [m] (a guide, never a test)."""
    h = np.asarray(fill, dtype=float)
    return r_split * (1.0 - (h / r_split) ** GUIDES_BY_ID["centre_law"].exponent)


def _judged(fact: str, passed: bool, value: float, criterion: str, why: str) -> Verdict:
    return Verdict(fact, bool(passed), float(value), criterion, None if passed else why)


def _undecided(fact: str, criterion: str, why: str) -> Verdict:
    return Verdict(fact, None, None, criterion, why)


def _clear_values(values: Sequence, clear: Sequence[bool]) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    keep = np.asarray(clear, dtype=bool) & np.isfinite(v)
    return v[keep]


def check_erf_collapse(rms: Sequence[float], clear: Sequence[bool], *,
                       max_rms: float = 0.02) -> Verdict:
    """Fact 1: each fill's surface profile is an error function.

    Decided by the largest rms residual of omega/Omega of the error-function fits over the
    fills whose band is clear of the inner cylinder (a band pressed against it is cut, and
    no longer an error function in the experiment either). Default ``max_rms`` = 0.02 of
    Omega: a convention (the experimental scatter is not known here) well above the
    fit error of a resolved erf profile and below the misfit of an exponential or a
    linear profile. Not decided with fewer than two such fits (a collapse needs two).

    Args:
        rms: per fill, the fit's rms residual (NaN where no fit exists).
        clear: per fill, whether the band is clear of the inner cylinder.
        max_rms: largest rms residual.
    """
    criterion = f"rms of the erf fit of omega/Omega <= {max_rms:g} at every clear fill"
    values = _clear_values(rms, clear)
    if values.size < 2:
        return _undecided("erf_collapse", criterion,
                          f"{values.size} fill(s) with a fitted band clear of the inner "
                          "cylinder: a collapse needs two")
    worst = float(values.max())
    return _judged("erf_collapse", worst <= max_rms, worst, criterion,
                   f"largest rms {worst:.3g} > {max_rms:g}")


def check_inward_shift(fill: Sequence[float], centre: Sequence[float],
                       clear: Sequence[bool], *, cell: float = 0.0) -> Verdict:
    """Fact 2: the band centre moves inward as the fill grows.

    Decided by the largest step R_c(h_next) - R_c(h) [m] between successive solved fills
    whose shallower member is clear of the inner cylinder (once pressed against it the
    band cannot move further in); the centre is where the surface omega/Omega crosses 1/2.
    Yes if every such step is negative by more than ``cell`` (default 0: any inward step;
    a comparison passes the radial cell size, below which a step is not resolved). Not
    decided with fewer than two such fills.

    Args:
        fill: the fills [m], increasing.
        centre: per fill, R_c [m] (NaN where the surface profile does not cross 1/2).
        clear: per fill, whether the band is clear of the inner cylinder.
        cell: smallest resolved step [m].
    """
    criterion = (f"R_c(h) decreases by more than {cell * 1e3:g} mm at each step of the fill "
                 "(from fills clear of the inner cylinder)")
    h, rc, ok = (np.asarray(fill, dtype=float), np.asarray(centre, dtype=float),
                 np.asarray(clear, dtype=bool))
    steps = [rc[k + 1] - rc[k] for k in range(h.size - 1)
             if ok[k] and np.isfinite(rc[k]) and np.isfinite(rc[k + 1])]
    if not steps:
        return _undecided("inward_shift", criterion,
                          "no two successive fills with a band centre (the shallower clear "
                          "of the inner cylinder)")
    worst = float(max(steps))
    return _judged("inward_shift", worst < -cell, worst, criterion,
                   f"R_c moves by {worst * 1e3:+.3g} mm at one step (needs < "
                   f"{-cell * 1e3:.3g} mm)")


def width_exponent(fill: Sequence[float], width: Sequence[float],
                   clear: Sequence[bool]) -> float:
    """alpha of W ~ h^alpha (least squares in logs) over the clear fills (NaN with fewer
    than two)."""
    h, w = np.asarray(fill, dtype=float), np.asarray(width, dtype=float)
    keep = np.asarray(clear, dtype=bool) & np.isfinite(w) & (w > 0)
    h, w = h[keep], w[keep]
    if h.size < 2:
        return float("nan")
    return float(np.polyfit(np.log(h), np.log(w), 1)[0])


def check_widening(fill: Sequence[float], width: Sequence[float], clear: Sequence[bool],
                   *, sublinear: bool = True) -> Verdict:
    """Fact 3: the zone widens with the fill, sublinearly.

    Decided by the exponent alpha of W ~ h^alpha over the clear fills (:func:`width_exponent`):
    yes if W grows at every step and 0 < alpha < 1 (``sublinear=False``: alpha > 0 only).
    The recollected 2/3 (:data:`GUIDES`) is not used. Not decided with fewer than two
    clear fills.

    Args:
        fill: the fills [m], increasing.
        width: per fill, the fitted W [m] (NaN where no fit).
        clear: per fill, whether the band is clear of the inner cylinder.
        sublinear: also require alpha < 1.
    """
    upper = " < 1" if sublinear else ""
    criterion = f"W grows at every clear fill and 0 < alpha{upper} for W ~ h^alpha"
    alpha = width_exponent(fill, width, clear)
    if not np.isfinite(alpha):
        return _undecided("widening", criterion,
                          "fewer than two fills with a fitted band clear of the inner cylinder")
    w = _clear_values(width, clear)
    grows = bool(np.all(np.diff(w) > 0))
    passed = grows and alpha > 0 and (alpha < 1 or not sublinear)
    why = (f"W does not grow at every step (alpha = {alpha:.3g})" if not grows else
           f"alpha = {alpha:.3g} outside (0, 1)" if sublinear else f"alpha = {alpha:.3g} <= 0")
    return _judged("widening", passed, alpha, criterion, why)


def check_rate_independence(changes: Sequence[float], *, tolerance: float = 0.05) -> Verdict:
    """Fact 4: omega/Omega does not change with the driving rate.

    Decided by the largest change of omega/Omega over the cell between the reference rate
    and each other rate solved (e.g. Omega x 10 and Omega / 10). Default ``tolerance`` =
    0.05 of Omega, the convention of the Couette comparison's rate fact. Not decided
    without a second rate.

    Args:
        changes: largest |change of omega/Omega| for each other rate (NaN: not solved).
        tolerance: largest allowed change.
    """
    criterion = f"max |change of omega/Omega| under the other rates <= {tolerance:g}"
    values = np.asarray(changes, dtype=float)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return _undecided("rate_independence", criterion, "no second driving rate solved")
    worst = float(values.max())
    return _judged("rate_independence", worst <= tolerance, worst, criterion,
                   f"omega/Omega changes by up to {worst:.3g} > {tolerance:g}")


def check_wide_zones(width: Sequence[float], zone_10_90: Sequence[float],
                     clear: Sequence[bool], diameter: float, *,
                     threshold: float = 50.0) -> Verdict:
    """Fact 5: the widest zone exceeds 50 grain diameters.

    Which width the papers meant is not known here, so two are used: yes if the largest
    erf width W (the narrower measure) exceeds ``threshold`` d, no if even the largest
    10-90 % width (about 1.81 W) does not, not decided in between. Over the fills clear of
    the inner cylinder (a band cut by it has no full width). The value is the largest W in d.

    Args:
        width: per fill, the fitted W [m].
        zone_10_90: per fill, the 10-90 % width [m] (NaN where undefined).
        clear: per fill, whether the band is clear of the inner cylinder.
        diameter: grain diameter [m].
        threshold: the width [d] to exceed.
    """
    criterion = (f"largest W > {threshold:g} d (yes), largest 10-90 % width <= {threshold:g} d "
                 "(no), else not decided")
    w = _clear_values(width, clear) / diameter
    z = _clear_values(zone_10_90, clear) / diameter
    if w.size == 0:
        return _undecided("wide_zones", criterion,
                          "no fill with a fitted band clear of the inner cylinder")
    widest = float(w.max())
    if widest > threshold:
        return _judged("wide_zones", True, widest, criterion, "")
    zone = float(z.max()) if z.size else float("nan")
    if np.isfinite(zone) and zone > threshold:
        return Verdict("wide_zones", None, widest, criterion,
                       f"W = {widest:.3g} d but the 10-90 % width {zone:.3g} d > "
                       f"{threshold:g} d: the papers' width measure decides")
    return _judged("wide_zones", False, widest, criterion,
                   f"widest W = {widest:.3g} d, widest 10-90 % width "
                   f"{zone:.3g} d <= {threshold:g} d")


def check_facts(fill, centre, width, rms, zone_10_90, clear, rate_changes, *,
                diameter: float, cell: float = 0.0) -> dict[str, Verdict]:
    """All five checks with default thresholds, keyed by fact id (per-fill sequences as
    in the single checks; ``rate_changes`` for the other rates)."""
    return {
        "erf_collapse": check_erf_collapse(rms, clear),
        "inward_shift": check_inward_shift(fill, centre, clear, cell=cell),
        "widening": check_widening(fill, width, clear),
        "rate_independence": check_rate_independence(rate_changes),
        "wide_zones": check_wide_zones(width, zone_10_90, clear, diameter),
    }
