r"""Limiting-case checks of a closure, in one call.

:func:`check_closure` runs, on a deterministic grid over the closure's validity
range, the checks its family calls for and returns a :class:`ClosureReport`
with the number that decides each check:

=====================  ========================================================
check                  families and criterion
=====================  ========================================================
``finite_positive``    all: finite and > 0 (frictional pressure: >= 0)
``derivative``         all: ``deriv`` against central finite differences
                       (coefficient families: total derivative with the g0 used;
                       nonlocal fluidity: both components, off the kink at mu_s)
``monotonic``          increasing in nu: radial (g0), pressure, dissipation,
                       frictional pressure (non-decreasing); mu(I) non-decreasing
                       in I; the local fluidity non-decreasing in mu; frictional
                       viscosity decreasing in the shear rate.
                       Viscosity, conductivity and bulk viscosity are not
                       checked: the kinetic part of Gidaspow's viscosity falls
                       with nu at low nu for a Sinclair-Jackson g0
``g0_at_zero``         radial: g0(0) finite and > 0 (the value is reported)
``divergence``         nu families: fitted log-log slope of the closure against
                       (nu_max - nu) near the upper end; compared with
                       ``divergence_exponent`` when given, reported otherwise
``elastic_limit``      dissipation: vanishes at e = 1 (and continuously);
                       other coefficient families: finite and continuous at e = 1
``zero_below_onset``   frictional pressure with a ``nu_min`` parameter: zero
                       for nu <= nu_min and continuous at nu_min
``coulomb``            frictional viscosity: the stress mu_f * shear_rate is
                       rate-independent (log-log slope near 0) at shear rates
                       >= 0.1 1/s
``static_branch``      nonlocal fluidity: the local fluidity is zero for
                       mu <= mu_s and continuous there, the cooperativity
                       weight (A d / xi)^2 finite at mu_s (no pole)
=====================  ========================================================

The module needs neither hypothesis nor pytest.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from .._checks import check_range, check_scalar
from ..closures import REGISTRIES, Closure, custom_closure
from ..closures.radial import RADIAL
from ..models import NU_MAX_BOUND

COEFFICIENT_FAMILIES = ("pressure", "viscosity", "conductivity", "dissipation", "bulk_viscosity")
NU_FAMILIES = ("radial", *COEFFICIENT_FAMILIES, "frictional_pressure")
FAMILIES = (*NU_FAMILIES, "frictional_viscosity", "mu_i", "nonlocal_fluidity")
#: families that must increase (+1) or decrease (-1) in their main variable
MONOTONIC = {
    "radial": 1,
    "pressure": 1,
    "dissipation": 1,
    "frictional_pressure": 1,
    "mu_i": 1,
    "nonlocal_fluidity": 1,
    "frictional_viscosity": -1,
}

_N_GRID = 61
_OFFSET = 0.381966  # golden-ratio grid offset: points avoid round values such as kinks
_EPS = np.finfo(float).eps
_ELASTIC_STEP = 1e-9
_DIVERGENCE_GAPS = np.array([1e-6, 3e-6, 1e-5, 3e-5, 1e-4])


@dataclass(frozen=True)
class CheckResult:
    """Outcome of one check.

    Attributes:
        name: check name (see the module table).
        passed: whether the criterion holds.
        value: the number that decides.
        criterion: the criterion, in words (e.g. ``"<= 1e-05"``).
        detail: what the value is.
    """

    name: str
    passed: bool
    value: float
    criterion: str
    detail: str

    def __str__(self) -> str:
        status = "PASS" if self.passed else "FAIL"
        return f"{status} {self.name:<17s} {self.value:< 12.5g} {self.criterion:<18s} {self.detail}"


@dataclass(frozen=True)
class ClosureReport:
    """All checks of one closure.

    Attributes:
        closure: closure name.
        family: closure family.
        domain: interval of the main variable that was checked.
        checks: the individual results.
    """

    closure: str
    family: str
    domain: tuple[float, float]
    checks: tuple[CheckResult, ...]

    @property
    def passed(self) -> bool:
        """True if every check passed."""
        return all(c.passed for c in self.checks)

    @property
    def failures(self) -> tuple[CheckResult, ...]:
        """The checks that failed."""
        return tuple(c for c in self.checks if not c.passed)

    def names(self) -> list[str]:
        """Names of the checks, in the order they ran."""
        return [c.name for c in self.checks]

    def __getitem__(self, name: str) -> CheckResult:
        for check in self.checks:
            if check.name == name:
                return check
        msg = f"no check {name!r} in this report; checks: {', '.join(self.names())}"
        raise KeyError(msg)

    def __str__(self) -> str:
        low, high = self.domain
        head = f"{self.family} closure {self.closure!r} on [{low:g}, {high:g}]: " + (
            "all checks passed" if self.passed else f"{len(self.failures)} check(s) failed"
        )
        return "\n".join([head, *(f"  {c}" for c in self.checks)])


class ClosureCheckError(AssertionError):
    """Raised by ``check_closure(..., raise_on_failure=True)``; carries the report."""

    def __init__(self, report: ClosureReport):
        super().__init__(str(report))
        self.report = report


def _grid(low: float, high: float) -> np.ndarray:
    return low + (high - low) * (np.arange(_N_GRID) + _OFFSET) / _N_GRID


def _fd_error(f: Callable[[float], float], df: Callable[[float], float], xs, steps) -> float:
    """Largest relative deviation of ``df`` from central differences of ``f``."""
    worst = 0.0
    for x, h in zip(xs, steps, strict=True):
        f_plus, f_minus = f(x + h), f(x - h)
        fd, exact = (f_plus - f_minus) / (2.0 * h), df(x)
        if not (math.isfinite(fd) and math.isfinite(exact)):
            return math.inf
        rounding = 10.0 * _EPS * max(abs(f_plus), abs(f_minus)) / h
        deviation = abs(fd - exact)
        if deviation > rounding:
            worst = max(worst, deviation / max(abs(exact), abs(fd)))
    return worst


def _positive(values: np.ndarray, *, allow_zero: bool = False) -> CheckResult:
    value = float(np.min(values)) if np.all(np.isfinite(values)) else math.nan
    ok = math.isfinite(value) and (value >= 0.0 if allow_zero else value > 0.0)
    return CheckResult(
        "finite_positive",
        ok,
        value,
        ">= 0" if allow_zero else "> 0",
        "minimum over the grid (nan: a non-finite value)",
    )


def _monotonic(values: np.ndarray, sign: int, variable: str) -> CheckResult:
    steps = sign * np.diff(values)
    scale = np.maximum(np.abs(values[1:]), np.abs(values[:-1]))
    with np.errstate(divide="ignore", invalid="ignore"):
        relative = np.where(scale > 0, steps / np.where(scale > 0, scale, 1.0), 0.0)
    value = float(np.min(relative))
    word = "increasing" if sign > 0 else "decreasing"
    return CheckResult(
        "monotonic",
        value >= -1e-12,
        value,
        ">= -1e-12",
        f"smallest relative step between neighbouring grid points ({word} in {variable})",
    )


def _derivative(f, df, xs, steps, rtol, variable) -> CheckResult:
    value = _fd_error(f, df, xs, steps)
    return CheckResult(
        "derivative",
        value <= rtol,
        value,
        f"<= {rtol:g}",
        f"largest relative error of deriv against central differences in {variable}",
    )


def _divergence(f, high, expected, tol) -> CheckResult:
    gaps = high * _DIVERGENCE_GAPS
    values = np.array([f(high - g) for g in gaps])
    detail = f"fitted d ln F / d ln (nu_max - nu) for nu_max - nu in [1e-6, 1e-4] * {high:g}"
    if np.all(values == 0.0):  # a switched-off closure: nothing diverges
        slope, detail = 0.0, "the closure is zero near nu_max"
    elif np.all(np.isfinite(values)) and np.all(values > 0):
        slope = float(np.polyfit(np.log(gaps), np.log(values), 1)[0])
    else:
        slope = math.nan
    if expected is None:
        return CheckResult("divergence", math.isfinite(slope), slope, "reported", detail)
    ok = math.isfinite(slope) and abs(slope - expected) <= tol
    return CheckResult("divergence", ok, slope, f"== {expected:g} +- {tol:g}", detail)


def _resolve(closure, family: str | None) -> Closure:
    if isinstance(closure, Closure):
        if family is not None and family != closure.family:
            msg = f"family {family!r} given for a closure of family {closure.family!r}"
            raise ValueError(msg)
        return closure
    if family not in FAMILIES:
        msg = f"family must be one of {', '.join(FAMILIES)}, got {family!r}"
        raise ValueError(msg)
    if isinstance(closure, str):
        if family not in REGISTRIES:
            msg = f"no registry for family {family!r}; pass the Closure itself"
            raise ValueError(msg)
        return REGISTRIES[family].get(closure)
    return custom_closure(family, closure)


def check_closure(
    closure: Closure | Callable | str,
    family: str | None = None,
    *,
    nu_max: float = 0.63,
    restitution: float = 0.9,
    radial: str | Closure = "sinclair_jackson",
    params: Mapping[str, float] | None = None,
    divergence_exponent: float | None = None,
    exponent_tol: float = 0.02,
    rtol: float = 1e-5,
    raise_on_failure: bool = False,
) -> ClosureReport:
    """Run the limiting-case checks of the closure's family (see the module table).

    Monotonicity is required of g0, the pressure, the dissipation and the
    frictional pressure (increasing in nu), of mu(I) (increasing in I) and of the
    frictional viscosity (decreasing in the shear rate); not of the viscosity
    and conductivity.

    Args:
        closure: a :class:`~granpde.closures.Closure`, a registry name, or a plain
            function with the family's signature (wrapped by
            :func:`~granpde.closures.custom_closure`).
        family: the closure family; required for names and functions.
        nu_max: packing limit [-] passed to g0 (and to a frictional pressure
            with a ``nu_max`` parameter); the checked interval is the closure's
            ``nu_range`` below it.
        restitution: restitution coefficient in (0, 1) used for the coefficient
            families (the elastic limit is checked at e = 1 as well).
        radial: g0 used by the coefficient families.
        params: closure parameters overriding the defaults.
        divergence_exponent: expected slope of ln F against ln(nu_max - nu)
            (e.g. -1 for a simple pole, 0 for a finite value at nu_max).
        exponent_tol: tolerance on that slope.
        rtol: tolerance on the relative derivative error.
        raise_on_failure: raise :class:`ClosureCheckError` if a check fails.

    Returns:
        The :class:`ClosureReport`.

    Raises:
        ValueError: on invalid arguments.
        ClosureCheckError: with ``raise_on_failure`` when a check fails.
    """
    cl = _resolve(closure, family)
    if cl.family not in FAMILIES:
        msg = f"cannot check closures of family {cl.family!r}; known: {', '.join(FAMILIES)}"
        raise ValueError(msg)
    nu_max = check_scalar("nu_max", nu_max)
    check_range("nu_max", nu_max, 0.0, NU_MAX_BOUND, low_open=True)
    e = check_scalar("restitution", restitution)
    check_range("restitution", e, 0.0, 1.0, low_open=True, high_open=True)
    rtol = check_scalar("rtol", rtol)
    check_range("rtol", rtol, 0.0, 1.0, low_open=True)
    if divergence_exponent is not None:
        divergence_exponent = check_scalar("divergence_exponent", divergence_exponent)
    overrides = dict(params or {})
    if "nu_max" in cl.params:
        overrides.setdefault("nu_max", nu_max)
    par = cl.par(**overrides)

    if cl.family == "mu_i":
        checks, domain = _check_mu_i(cl, par, rtol)
    elif cl.family == "frictional_viscosity":
        checks, domain = _check_frictional_viscosity(cl, par, rtol)
    elif cl.family == "nonlocal_fluidity":
        checks, domain = _check_nonlocal_fluidity(cl, par, rtol)
    else:
        checks, domain = _check_nu_family(
            cl, par, nu_max, e, RADIAL.get(radial), divergence_exponent, exponent_tol, rtol
        )
    report = ClosureReport(cl.name, cl.family, domain, tuple(checks))
    if raise_on_failure and not report.passed:
        raise ClosureCheckError(report)
    return report


def _check_nu_family(cl, par, nu_max, e, radial, expected, tol, rtol):
    low = cl.nu_range[0]
    high = cl.nu_upper(nu_max)
    coefficient = cl.family in COEFFICIENT_FAMILIES
    if coefficient:
        low, high = max(low, radial.nu_range[0]), min(high, radial.nu_upper(nu_max))
    nus = _grid(low, high)
    steps = 1e-5 * np.minimum(np.minimum(nus - low, high - nus), 1.0)
    g0_par = radial.par()

    if cl.family == "radial":

        def f(nu, e=e):
            return cl.func(nu, nu_max, par)

        def df(nu):
            return cl.deriv(nu, nu_max, par)

    elif coefficient:

        def f(nu, e=e):
            return cl.func(nu, e, radial.func(nu, nu_max, g0_par), par)

        def df(nu):
            g0 = radial.func(nu, nu_max, g0_par)
            return cl.deriv(nu, e, g0, radial.deriv(nu, nu_max, g0_par), par)

    else:  # frictional pressure

        def f(nu, e=e):
            return cl.func(nu, par)

        def df(nu):
            return cl.deriv(nu, par)

    values = np.array([f(nu) for nu in nus])
    checks = [
        _positive(values, allow_zero=cl.family == "frictional_pressure"),
        _derivative(f, df, nus, steps, rtol, "nu"),
    ]
    if cl.family in MONOTONIC:
        checks.append(_monotonic(values, MONOTONIC[cl.family], "nu"))
    if cl.family == "radial":
        g0_zero = float(cl.func(0.0, nu_max, par))
        ok = math.isfinite(g0_zero) and g0_zero > 0
        checks.append(CheckResult("g0_at_zero", ok, g0_zero, "finite, > 0", "g0(0)"))
    checks.append(_divergence(f, high, expected, tol))
    if coefficient:
        checks.append(_elastic_limit(cl, f, nus, e))
    if cl.family == "frictional_pressure" and "nu_min" in cl.params:
        checks.append(_zero_below_onset(f, nus, par[cl.params.index("nu_min")], values))
    return checks, (float(low), float(high))


def _elastic_limit(cl, f, nus, e) -> CheckResult:
    at_e = np.array([f(nu, e) for nu in nus])
    at_one = np.array([f(nu, 1.0) for nu in nus])
    near_one = np.array([f(nu, 1.0 - _ELASTIC_STEP) for nu in nus])
    if cl.family == "dissipation":
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.maximum(np.abs(at_one), np.abs(near_one)) / np.abs(at_e)
        value = float(np.max(ratio)) if np.all(np.isfinite(ratio)) else math.inf
        return CheckResult(
            "elastic_limit",
            value <= 1e-6,
            value,
            "<= 1e-06",
            f"max |F(nu, e)| / |F(nu, {e:g})| for e = 1 and e = 1 - {_ELASTIC_STEP:g}",
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        jump = np.abs(at_one - near_one) / np.abs(at_one)
    finite = np.all(np.isfinite(jump)) and np.all(at_one > 0)
    value = float(np.max(jump)) if finite else math.inf
    return CheckResult(
        "elastic_limit",
        value <= 1e-6,
        value,
        "<= 1e-06",
        f"max relative change of F between e = 1 - {_ELASTIC_STEP:g} and e = 1 (F(e=1) > 0)",
    )


def _zero_below_onset(f, nus, nu_min, values) -> CheckResult:
    below = [abs(f(nu)) for nu in nus if nu <= nu_min]
    just_above = abs(f(nu_min * (1.0 + 1e-9) + 1e-12))
    scale = float(np.max(np.abs(values)))
    value = max([*below, abs(f(nu_min)), just_above]) / scale if scale > 0 else math.inf
    return CheckResult(
        "zero_below_onset",
        value <= 1e-9,
        value,
        "<= 1e-09",
        f"max |p_f| for nu <= nu_min = {nu_min:g} and just above it, over max |p_f|",
    )


def _check_mu_i(cl, par, rtol):
    xs = np.logspace(-6.0, 2.0, 33)

    def f(x):
        return cl.func(x, par)

    def df(x):
        return cl.deriv(x, par)

    values = np.array([f(x) for x in xs])
    checks = [
        _positive(values),
        _derivative(f, df, xs, 1e-5 * xs, rtol, "I"),
        _monotonic(values, MONOTONIC["mu_i"], "I"),
    ]
    return checks, (float(xs[0]), float(xs[-1]))


def _check_frictional_viscosity(cl, par, rtol):
    rates = np.logspace(-3.0, 3.0, 25)
    p_f = 1.0

    def f(rate):
        return cl.func(p_f, rate, par)

    def df(rate):
        return cl.deriv(p_f, rate, par)

    values = np.array([f(r) for r in rates])
    fast = rates >= 0.1
    stress = values[fast] * rates[fast]
    if np.all(np.isfinite(stress)) and np.all(stress > 0):
        slope = float(np.polyfit(np.log(rates[fast]), np.log(stress), 1)[0])
    else:
        slope = math.nan
    checks = [
        _positive(values),
        _derivative(f, df, rates, 1e-5 * rates, rtol, "shear rate"),
        _monotonic(values, MONOTONIC["frictional_viscosity"], "shear rate"),
        CheckResult(
            "coulomb",
            abs(slope) <= 0.01,
            slope,
            "|slope| <= 0.01",
            "log-log slope of mu_f * shear_rate against shear rate in [0.1, 1000] 1/s "
            "at p_f = 1 Pa",
        ),
    ]
    return checks, (float(rates[0]), float(rates[-1]))


def _check_nonlocal_fluidity(cl, par, rtol):
    mu_s = par[0]
    mus = _grid(0.0, 3.0 * mu_s)
    steps = 1e-5 * np.minimum(np.minimum(mus, np.abs(mus - mu_s)), 1.0)
    pairs = np.array([cl.func(mu, par) for mu in mus])
    errors = [
        _fd_error(lambda mu, k=k: cl.func(mu, par)[k], lambda mu, k=k: cl.deriv(mu, par)[k],
                  mus, steps)
        for k in (0, 1)
    ]
    value = max(errors)
    local = pairs[:, 0]
    scale = float(np.max(np.abs(local)))
    static = [abs(g) for mu, g in zip(mus, local, strict=True) if mu <= mu_s]
    jump = max([*static, abs(cl.func(mu_s, par)[0]), abs(cl.func(mu_s * (1 + 1e-9), par)[0])])
    weight_at_onset = float(cl.func(mu_s, par)[1])
    onset = jump / scale if scale > 0 else math.inf
    checks = [
        _positive(pairs.ravel(), allow_zero=True),
        CheckResult("derivative", value <= rtol, value, f"<= {rtol:g}",
                    "largest relative error of both components of deriv against central "
                    "differences in mu"),
        _monotonic(local, MONOTONIC["nonlocal_fluidity"], "mu"),
        CheckResult("static_branch", onset <= 1e-8 and math.isfinite(weight_at_onset), onset,
                    "<= 1e-08, finite m", "max |G| for mu <= mu_s and just above, over max |G|; "
                    f"m(mu_s) = {weight_at_onset:g}"),
    ]
    return checks, (float(mus[0]), float(mus[-1]))
