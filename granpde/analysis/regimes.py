r"""Flow regimes, decay lengths and power-law exponents of any sheared-layer solution.

Everything works from plain arrays. A :class:`Profile` bundles the arrays of
one solution; :meth:`Profile.from_solution` reads any object with the
attributes of :class:`~granpde.analysis.couette.CouetteSolution` (``r``,
``u_theta``, ``temperature``, ``nu``, ``pressure``, ``shear_rate`` and
``scene.diameter``, ``scene.density``, ``scene.speed_scale``), so other
solvers' results plug in by duck typing. The sheared (moving) wall is at the
start of the arrays.

Three kinds of result:

* the inertial number :math:`I=|\dot\gamma|\,d/\sqrt{p/\rho_s}` and a regime
  label per cell (:func:`classify`), with the volume fraction of the layer in
  each regime (:func:`regime_fractions`);
* exponential decay lengths: :math:`\ln q = a - y/\ell` fitted by least squares
  on a tail window (:func:`fit_decay_length`, :func:`decay_length`);
* power-law exponents: :math:`\ln y = a + n\ln x` (:func:`fit_power_law`), e.g.
  :math:`\delta V=\sqrt T` against the local shear rate
  (:func:`fluctuation_exponent`) or the wall stress against the wall speed
  over a sweep (:func:`stress_exponent`).

Every fit returns a :class:`Fit` whose ``value`` is ``None`` (with a
``reason`` and a ``failure`` category from :data:`FAILURES`) when it cannot be
made, so results serialise to JSON without NaN.

The stress-rate exponent of a sweep can also be fitted per regime of the
sheared wall (:func:`stress_exponents_by_regime`): a curve that is flat in one
regime and Bagnold in the next is not one power law.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import KW_ONLY, asdict, dataclass, field, replace

import numpy as np
from scipy import stats

#: regime names, indexed by the codes :func:`classify` returns
REGIMES = ("quasi_static", "dense_liquid", "gas_like")
QUASI_STATIC, DENSE_LIQUID, GAS_LIKE = range(3)
#: the regime names as text
REGIME_LABELS = {"quasi_static": "quasi-static", "dense_liquid": "dense liquid",
                 "gas_like": "gas-like"}
#: quantities :func:`decay_length` fits
DECAY_QUANTITIES = ("velocity", "shear_rate", "fluctuation")
GEOMETRIES = ("cylindrical", "planar")
#: why a fit could not be made (:attr:`Fit.failure`): the data are missing or too few
#: (``"no_data"``), the profile is not resolved by the grid (``"unresolved"``), the tail
#: spans fewer decay lengths than required (``"short_window"``), or the data contradict the
#: law (``"no_decay"``: the profile does not fall off)
FAILURES = ("no_data", "unresolved", "short_window", "no_decay")


@dataclass(frozen=True)
class RegimeThresholds:
    r"""Regime boundaries in inertial number and solids fraction.

    These are **conventions, not measurements**. The inertial-number bounds
    are the orders of magnitude by which the μ(I) literature usually separates
    the regimes (GDR MiDi, Eur. Phys. J. E 14, 341 (2004); Forterre &
    Pouliquen, Annu. Rev. Fluid Mech. 40, 1 (2008); recalled, not checked
    against those texts here [M]): quasi-static below about 1e-3, dense liquid
    up to about 0.1, collisional (gas-like) above. The dilute bound 0.15 sits
    between the solids fractions at which the KTGF collisional pressure
    :math:`2(1+e)\nu^2 g_0 T` equals the kinetic part :math:`\nu T` for
    e = 0.9: 0.114 with the Sinclair-Jackson g0 (ν_max = 0.63) and 0.166 with
    Carnahan-Starling [R, computed here]; below it momentum is carried mainly
    by free flight, as in a gas.

    Rules, in order: ν < ``nu_dilute`` is gas-like; otherwise
    I < ``quasi_static`` is quasi-static; otherwise I < ``gas`` is dense
    liquid, and so is any I when ``nu_dense`` is set and ν ≥ ``nu_dense``;
    the rest is gas-like. At fixed ν the label never moves back down as I
    grows.

    Attributes:
        quasi_static: I below which a cell is quasi-static [-].
        gas: I at or above which a cell is gas-like [-].
        nu_dilute: solids fraction below which a cell is gas-like whatever I [-].
        nu_dense: optional solids fraction at or above which a cell is never
            gas-like (dense liquid however fast it is sheared); ``None``: off.
    """

    quasi_static: float = 1e-3
    gas: float = 0.1
    nu_dilute: float = 0.15
    nu_dense: float | None = None

    def __post_init__(self):
        if not 0.0 < self.quasi_static < self.gas:
            msg = f"need 0 < quasi_static < gas, got {self.quasi_static!r}, {self.gas!r}"
            raise ValueError(msg)
        if not 0.0 <= self.nu_dilute < 1.0:
            msg = f"nu_dilute must lie in [0, 1), got {self.nu_dilute!r}"
            raise ValueError(msg)
        if self.nu_dense is not None and not self.nu_dilute < self.nu_dense < 1.0:
            msg = f"nu_dense must lie in (nu_dilute, 1), got {self.nu_dense!r}"
            raise ValueError(msg)

    def as_dict(self) -> dict:
        return asdict(self)


def inertial_number(shear_rate, pressure, diameter: float, density: float) -> np.ndarray:
    r"""Inertial number :math:`I=|\dot\gamma|\,d/\sqrt{p/\rho_s}`.

    Args:
        shear_rate: local shear rate [1/s] (its sign is ignored).
        pressure: local solids pressure [Pa].
        diameter: grain diameter d [m].
        density: grain material density ρ_s [kg/m^3].

    Returns:
        I per cell [-]; ``inf`` where p ≤ 0 (an unconfined cell is gas-like).
    """
    g = np.abs(np.asarray(shear_rate, dtype=float))
    p = np.asarray(pressure, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = g * diameter / np.sqrt(np.maximum(p, 0.0) / density)
    return np.where(p > 0.0, out, np.inf)


def classify(inertial, nu, thresholds: RegimeThresholds | None = None) -> np.ndarray:
    """Regime code per cell (indices into :data:`REGIMES`).

    Args:
        inertial: inertial number per cell [-].
        nu: solids fraction per cell [-].
        thresholds: regime boundaries; default :class:`RegimeThresholds()`.

    Returns:
        Integer array: 0 quasi-static, 1 dense liquid, 2 gas-like.
    """
    th = thresholds or RegimeThresholds()
    inertial = np.asarray(inertial, dtype=float)
    nu = np.broadcast_to(np.asarray(nu, dtype=float), inertial.shape)
    dense = inertial < th.gas
    if th.nu_dense is not None:
        dense = dense | (nu >= th.nu_dense)
    codes = np.where(inertial < th.quasi_static, QUASI_STATIC,
                     np.where(dense, DENSE_LIQUID, GAS_LIKE))
    return np.where(nu < th.nu_dilute, GAS_LIKE, codes)


def regime_fractions(codes, weights) -> dict[str, float]:
    """Weighted fraction of the layer in each regime (they sum to 1).

    Args:
        codes: regime code per cell, from :func:`classify`.
        weights: cell volumes, e.g. :attr:`Profile.weights` (2πr dr per unit height).
    """
    codes = np.asarray(codes)
    w = np.asarray(weights, dtype=float)
    total = w.sum()
    return {name: float(w[codes == k].sum() / total) for k, name in enumerate(REGIMES)}


@dataclass(frozen=True, eq=False)
class Profile:
    """Profiles across a sheared layer (SI units), the sheared wall at index 0.

    Attributes:
        r: cell-centre positions, radius or wall-normal coordinate [m].
        u_theta: velocity along the walls [m/s].
        temperature: granular temperature T [m^2/s^2]; ``None`` for models
            without one (μ(I)): the √T results then carry a reason instead.
        shear_rate: local shear rate (r d(u/r)/dr, or du/dy in planar) [1/s].
        diameter: grain diameter d [m].
        density: grain material density ρ_s [kg/m^3].
        speed: speed of the sheared wall relative to the other, V [m/s].
        nu: solids fraction (needed for regimes only).
        pressure: solids pressure [Pa] (needed for regimes only).
        wall_stress: |shear stress| at the sheared wall [Pa] (needed for sweeps only).
        wall: position of the sheared wall [m]; default half a cell before ``r[0]``.
        far_wall: position of the other end [m]; default half a cell after ``r[-1]``.
        geometry: ``"cylindrical"`` (cell volumes 2πr dr) or ``"planar"`` (dr).
    """

    r: np.ndarray
    u_theta: np.ndarray
    temperature: np.ndarray | None
    shear_rate: np.ndarray
    _: KW_ONLY
    diameter: float
    density: float
    speed: float
    nu: np.ndarray | None = None
    pressure: np.ndarray | None = None
    wall_stress: float | None = None
    wall: float | None = None
    far_wall: float | None = None
    geometry: str = "cylindrical"
    faces: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        r = np.asarray(self.r, dtype=float)
        if r.ndim != 1 or r.size < 2 or np.any(np.diff(r) <= 0):
            msg = "r must be a 1-D increasing array of at least 2 points"
            raise ValueError(msg)
        for name in ("r", "u_theta", "temperature", "shear_rate", "nu", "pressure"):
            value = getattr(self, name)
            if value is None:
                continue
            arr = np.asarray(value, dtype=float)
            if arr.shape != r.shape:
                msg = f"{name} has shape {arr.shape}, expected {r.shape}"
                raise ValueError(msg)
            object.__setattr__(self, name, arr)
        for name in ("diameter", "density", "speed"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value > 0):
                msg = f"{name} must be finite and > 0, got {value!r}"
                raise ValueError(msg)
            object.__setattr__(self, name, value)
        if self.geometry not in GEOMETRIES:
            msg = f"unknown geometry {self.geometry!r}; known: {', '.join(GEOMETRIES)}"
            raise ValueError(msg)
        faces = np.concatenate(([r[0] - 0.5 * (r[1] - r[0])], 0.5 * (r[1:] + r[:-1]),
                                [r[-1] + 0.5 * (r[-1] - r[-2])]))
        if self.wall is not None:
            faces[0] = self.wall
        if self.far_wall is not None:
            faces[-1] = self.far_wall
        if np.any(np.diff(faces) <= 0):
            msg = "wall and far_wall must enclose the cell centres"
            raise ValueError(msg)
        object.__setattr__(self, "faces", faces)

    @classmethod
    def from_solution(cls, solution) -> Profile:
        """Read a solution by duck typing (see the module docstring)."""
        scene = solution.scene
        return cls(
            solution.r, solution.u_theta, solution.temperature, solution.shear_rate,
            diameter=scene.diameter, density=scene.density, speed=scene.speed_scale,
            nu=solution.nu, pressure=solution.pressure,
            wall_stress=getattr(solution, "shear_stress_inner", None),
            wall=getattr(scene, "r_inner", None), far_wall=getattr(scene, "r_outer", None),
        )

    @property
    def distance(self) -> np.ndarray:
        """Distance of the cell centres from the sheared wall [d]."""
        return (self.r - self.faces[0]) / self.diameter

    @property
    def extent(self) -> float:
        """Wall-to-wall width of the layer [d]."""
        return float(self.faces[-1] - self.faces[0]) / self.diameter

    @property
    def weights(self) -> np.ndarray:
        """Cell volumes per unit height (cylindrical) or per unit area (planar)."""
        f = self.faces
        return math.pi * np.diff(f**2) if self.geometry == "cylindrical" else np.diff(f)

    @property
    def velocity_ratio(self) -> np.ndarray:
        """u/V [-]."""
        return self.u_theta / self.speed

    @property
    def fluctuation(self) -> np.ndarray | None:
        r"""Velocity fluctuation :math:`\delta V=\sqrt T` [m/s]; ``None`` without T."""
        if self.temperature is None:
            return None
        return np.sqrt(np.maximum(self.temperature, 0.0))

    def inertial_number(self) -> np.ndarray:
        """Inertial number per cell (needs ``pressure``)."""
        if self.pressure is None:
            msg = "the inertial number needs the pressure profile"
            raise ValueError(msg)
        return inertial_number(self.shear_rate, self.pressure, self.diameter, self.density)

    def quantity(self, name: str) -> np.ndarray | None:
        """u/V (``"velocity"``), |shear rate| (``"shear_rate"``) or √T (``"fluctuation"``)."""
        if name == "velocity":
            return self.velocity_ratio
        if name == "shear_rate":
            return np.abs(self.shear_rate)
        if name == "fluctuation":
            return self.fluctuation
        msg = f"unknown quantity {name!r}; known: {', '.join(DECAY_QUANTITIES)}"
        raise ValueError(msg)


def as_profile(obj) -> Profile:
    """``obj`` if it is a :class:`Profile`, else :meth:`Profile.from_solution`."""
    return obj if isinstance(obj, Profile) else Profile.from_solution(obj)


@dataclass(frozen=True)
class Fit:
    """A least-squares fit with its uncertainty, or the reason it could not be made.

    Attributes:
        kind: ``"decay_length"`` (value = ℓ in the units of the abscissa, grain
            diameters for profiles) or ``"power_law"`` (value = exponent n).
        quantity: what was fitted, as text.
        value: ℓ or n; ``None`` when no fit could be made.
        stderr: standard error of ``value`` from the least-squares covariance
            (for ℓ = -1/slope by first-order propagation); ``None`` with only
            two points. It measures the scatter about the fitted line: for a
            smooth computed profile it does not bound the bias of a tail that
            is not yet exponential (move the window to see that).
        interval: ``confidence`` interval from Student's t; for ℓ, the slope's
            interval mapped through ℓ = -1/slope (``None`` when it reaches
            slope 0, i.e. ℓ is unbounded).
        confidence: level of ``interval``.
        r_squared: coefficient of determination of the linear fit in log space.
        window: range of the abscissa used (distance for decays, x for power laws).
        points: number of points in the fit.
        intercept: fitted a.
        reason: why ``value`` (or ``stderr``) is missing; ``None`` otherwise.
        failure: category of a missing ``value`` (one of :data:`FAILURES`);
            ``None`` when ``value`` is set.
        provisional: for a ``"short_window"`` refusal, the decay length the
            window gave before it was refused (for reports only); else ``None``.
    """

    kind: str
    quantity: str
    value: float | None = None
    stderr: float | None = None
    interval: tuple[float, float] | None = None
    confidence: float = 0.95
    r_squared: float | None = None
    window: tuple[float, float] | None = None
    points: int = 0
    intercept: float | None = None
    reason: str | None = None
    failure: str | None = None
    provisional: float | None = None

    def __post_init__(self):
        if self.failure is not None and self.failure not in FAILURES:
            msg = f"unknown fit failure {self.failure!r}; known: {', '.join(FAILURES)}"
            raise ValueError(msg)

    @property
    def ok(self) -> bool:
        return self.value is not None

    def as_dict(self) -> dict:
        out = asdict(self)
        for key in ("interval", "window"):
            if out[key] is not None:
                out[key] = list(out[key])
        return out


@dataclass(frozen=True)
class _Line:
    slope: float
    intercept: float
    slope_stderr: float | None
    t: float | None
    r_squared: float | None
    points: int


def _line(x: np.ndarray, y: np.ndarray, confidence: float) -> _Line:
    """Ordinary least squares y = a + b x with the slope's standard error."""
    n = x.size
    xm, ym = x.mean(), y.mean()
    sxx = float(((x - xm) ** 2).sum())
    b = float(((x - xm) * (y - ym)).sum() / sxx)
    a = float(ym - b * xm)
    ssr = float(((y - a - b * x) ** 2).sum())
    sst = float(((y - ym) ** 2).sum())
    r2 = 1.0 - ssr / sst if sst > 0 else None
    if n < 3:
        return _Line(b, a, None, None, r2, n)
    se = math.sqrt(ssr / (n - 2) / sxx)
    return _Line(b, a, se, float(stats.t.ppf(0.5 * (1.0 + confidence), n - 2)), r2, n)


def _check_confidence(confidence: float) -> None:
    if not 0.0 < confidence < 1.0:
        msg = f"confidence must lie in (0, 1), got {confidence!r}"
        raise ValueError(msg)


def _decay_from_line(line: _Line, quantity: str, window, confidence: float) -> Fit:
    base = dict(kind="decay_length", quantity=quantity, confidence=confidence,
                window=window, points=line.points, r_squared=line.r_squared,
                intercept=line.intercept)
    b = line.slope
    if not b < 0.0:
        return Fit(**base, reason=f"{quantity} does not decay in the window (slope {b:.3g})",
                   failure="no_decay")
    value = -1.0 / b
    if line.slope_stderr is None:
        return Fit(**base, value=value, reason="two points: no uncertainty estimate")
    half = line.t * line.slope_stderr
    interval = (-1.0 / (b - half), -1.0 / (b + half)) if b + half < 0.0 else None
    return Fit(**base, value=value, stderr=line.slope_stderr / b**2, interval=interval)


def _auto_window(q: np.ndarray, start: float, stop: float, quantity: str):
    """Indices of the tail where stop <= q/q[0] <= start, or (reason, failure)."""
    if not (q[0] > 0 and math.isfinite(q[0])):
        return f"{quantity} has no positive wall value", "no_data"
    with np.errstate(invalid="ignore"):
        ratio = q / q[0]
    below = np.flatnonzero(ratio <= start)
    if below.size == 0:
        return (f"{quantity} falls only to {np.nanmin(ratio):.3g} of its wall value, "
                f"not to start = {start:g}"), "no_decay"
    i0 = i1 = int(below[0])
    while i1 + 1 < q.size and stop <= ratio[i1 + 1] <= start:
        i1 += 1
    if ratio[i0] < stop:
        return f"{quantity} drops past stop = {stop:g} within one cell", "unresolved"
    return np.arange(i0, i1 + 1)


def fit_decay_length(
    distance,
    q,
    *,
    window: tuple[float, float] | None = None,
    start: float = 0.1,
    stop: float = 1e-6,
    far_margin: float = 0.0,
    end: float | None = None,
    min_points: int = 5,
    min_span: float = 2.0,
    confidence: float = 0.95,
    quantity: str = "q",
) -> Fit:
    r"""Exponential decay length: least squares of :math:`\ln q = a - y/\ell`.

    The window is ``window`` (a distance range, used as given), or chosen
    automatically: the contiguous cells from where q first falls to
    ``start`` times its wall value ``q[0]`` for as long as
    ``stop <= q/q[0] <= start``. Near its wall value a decaying profile is
    not yet exponential (e.g. the cosh core of :ref:`physics-dense-limit`), and far
    below it round-off dominates, hence the two bounds. With ``far_margin``
    > 0 the automatic window then drops the cells within ``far_margin``
    fitted decay lengths of ``end`` (a far wall bends the tail: a no-slip
    wall pulls u to zero, an adiabatic one flattens √T) and is fitted again,
    once. A window shorter than ``min_span`` fitted decay lengths is refused:
    over a fraction of an e-folding any smooth profile looks exponential.

    Args:
        distance: abscissa y, increasing away from the wall (e.g. in grain diameters).
        q: positive profile values.
        window: explicit (low, high) range of ``distance`` to fit.
        start: upper bound of q/q[0] for the automatic window.
        stop: lower bound of q/q[0] for the automatic window.
        far_margin: far-wall margin in fitted decay lengths (automatic window only).
        end: position of the far wall; default the last point of ``distance``.
        min_points: fewest points a fit may use (≥ 3 for an uncertainty).
        min_span: shortest window, in fitted decay lengths.
        confidence: level of the confidence interval.
        quantity: name of q, for messages and the result.

    Returns:
        A :class:`Fit` of kind ``"decay_length"``: ℓ in the units of ``distance``.
    """
    _check_confidence(confidence)
    if not 0.0 < stop < start <= 1.0:
        msg = f"need 0 < stop < start <= 1, got start={start!r}, stop={stop!r}"
        raise ValueError(msg)
    if min_points < 2:
        msg = f"min_points must be >= 2, got {min_points!r}"
        raise ValueError(msg)
    x = np.asarray(distance, dtype=float)
    q = np.asarray(q, dtype=float)
    if x.shape != q.shape or x.ndim != 1:
        msg = f"distance and q must be 1-D of equal length, got {x.shape} and {q.shape}"
        raise ValueError(msg)
    if np.any(np.diff(x) <= 0):
        msg = "distance must increase strictly away from the wall"
        raise ValueError(msg)
    if window is not None:
        lo, hi = window
        with np.errstate(invalid="ignore"):
            idx = np.flatnonzero((x >= lo) & (x <= hi) & (q > 0) & np.isfinite(q))
    else:
        idx = _auto_window(q, start, stop, quantity)
        if isinstance(idx, tuple):
            return Fit("decay_length", quantity, confidence=confidence, reason=idx[0],
                       failure=idx[1])

    def fit(sel: np.ndarray) -> Fit:
        if sel.size < min_points:
            return Fit("decay_length", quantity, confidence=confidence, points=int(sel.size),
                       reason=f"{sel.size} points in the window, fewer than {min_points}",
                       failure="unresolved")
        span = (float(x[sel[0]]), float(x[sel[-1]]))
        out = _decay_from_line(_line(x[sel], np.log(q[sel]), confidence), quantity, span,
                               confidence)
        if out.ok and span[1] - span[0] < min_span * out.value:
            return replace(out, value=None, stderr=None, interval=None, failure="short_window",
                           provisional=out.value, reason=(
                               f"the fitting window of {quantity} ({span[0]:.3g} to "
                               f"{span[1]:.3g}) spans {(span[1] - span[0]) / out.value:.3g} "
                               f"decay lengths of {out.value:.3g}, fewer than the "
                               f"{min_span:g} required (min_span)"))
        return out

    result = fit(idx)
    if window is None and far_margin > 0.0 and result.ok:
        cut = (x[-1] if end is None else end) - far_margin * result.value
        result = fit(idx[x[idx] <= cut])
    return result


def fit_power_law(x, y, *, confidence: float = 0.95, min_points: int = 2,
                  quantity: str = "y vs x") -> Fit:
    r"""Power-law exponent: least squares of :math:`\ln y = a + n \ln x`.

    Pairs where x or y is not positive and finite are left out.

    Args:
        x: abscissa values.
        y: ordinate values.
        confidence: level of the confidence interval.
        min_points: fewest usable pairs (two give n but no uncertainty).
        quantity: name of the relation, for messages and the result.

    Returns:
        A :class:`Fit` of kind ``"power_law"``; ``window`` is the range of x used.
    """
    _check_confidence(confidence)
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        msg = f"x and y must be 1-D of equal length, got {x.shape} and {y.shape}"
        raise ValueError(msg)
    with np.errstate(invalid="ignore"):
        keep = (x > 0) & (y > 0) & np.isfinite(x) & np.isfinite(y)
    xs, ys = x[keep], y[keep]
    n = int(xs.size)
    base = dict(kind="power_law", quantity=quantity, confidence=confidence, points=n)
    if n < max(min_points, 2):
        return Fit(**base, reason=f"{n} usable points, fewer than {max(min_points, 2)}",
                   failure="no_data")
    if np.ptp(np.log(xs)) == 0.0:
        return Fit(**base, reason="all x values are equal", failure="no_data")
    line = _line(np.log(xs), np.log(ys), confidence)
    base.update(value=line.slope, intercept=line.intercept, r_squared=line.r_squared,
                window=(float(xs.min()), float(xs.max())))
    if line.slope_stderr is None:
        return Fit(**base, reason="two points: no uncertainty estimate")
    half = line.t * line.slope_stderr
    return Fit(**base, stderr=line.slope_stderr,
               interval=(line.slope - half, line.slope + half))


_NO_TEMPERATURE = "the solution has no granular temperature"
_QUANTITY_LABELS = {"velocity": "u/V", "shear_rate": "|shear rate|", "fluctuation": "sqrt(T)"}


def decay_length(solution, quantity: str = "velocity", *, far_margin: float = 2.0,
                 **options) -> Fit:
    """Decay length of u/V, |γ̇| or √T from the sheared wall, in grain diameters.

    Args:
        solution: a :class:`Profile` or a solution-like object.
        quantity: ``"velocity"``, ``"shear_rate"`` or ``"fluctuation"``.
        far_margin: far-wall margin in decay lengths (the layer ends at a wall).
        **options: passed to :func:`fit_decay_length` (window, start, stop, ...).
    """
    prof = as_profile(solution)
    q = prof.quantity(quantity)
    if q is None:
        return Fit("decay_length", _QUANTITY_LABELS[quantity], reason=_NO_TEMPERATURE,
                   failure="no_data")
    return fit_decay_length(prof.distance, q, far_margin=far_margin,
                            end=prof.extent, quantity=_QUANTITY_LABELS[quantity], **options)


def fluctuation_exponent(solution, *, window: tuple[float, float] | None = None,
                         confidence: float = 0.95) -> Fit:
    r"""Exponent n of :math:`\delta V=\sqrt T \propto |\dot\gamma|^n` across the layer.

    Args:
        solution: a :class:`Profile` or a solution-like object.
        window: distance range from the sheared wall [d] of the cells to use;
            default all cells.
        confidence: level of the confidence interval.
    """
    prof = as_profile(solution)
    g, w = np.abs(prof.shear_rate), prof.fluctuation
    if w is None:
        return Fit("power_law", "sqrt(T) vs |shear rate|", confidence=confidence,
                   reason=_NO_TEMPERATURE, failure="no_data")
    if window is not None:
        keep = (prof.distance >= window[0]) & (prof.distance <= window[1])
        g, w = g[keep], w[keep]
    return fit_power_law(g, w, confidence=confidence, min_points=3,
                         quantity="sqrt(T) vs |shear rate|")


def stress_sweep(solutions: Iterable) -> tuple[np.ndarray, np.ndarray]:
    """Wall speeds V and wall shear stresses of a sweep.

    Args:
        solutions: profiles with ``wall_stress`` or solution-like objects
            (``scene.speed_scale``, ``shear_stress_inner``).
    """
    profs = [as_profile(s) for s in solutions]
    if any(p.wall_stress is None for p in profs):
        msg = "a stress sweep needs the wall stress of every profile"
        raise ValueError(msg)
    pairs = np.array([(p.speed, p.wall_stress) for p in profs], dtype=float).reshape(-1, 2)
    return pairs[:, 0], pairs[:, 1]


def stress_exponent(speeds: Sequence[float], stresses: Sequence[float], *,
                    confidence: float = 0.95) -> Fit:
    r"""Exponent n of :math:`\tau\propto V^n` over a wall-speed sweep.

    n = 2 is Bagnold scaling, n = 1 Newtonian, n ≈ 0 rate-independent.
    """
    return fit_power_law(speeds, stresses, confidence=confidence,
                         quantity="shear stress vs wall speed")


def wall_regime(solution, thresholds: RegimeThresholds | None = None) -> str:
    """Regime (a name of :data:`REGIMES`) of the cell next to the sheared wall.

    Args:
        solution: a :class:`Profile` (with ``nu`` and ``pressure``) or a solution-like object.
        thresholds: regime boundaries; default :class:`RegimeThresholds()`.
    """
    prof = as_profile(solution)
    if prof.nu is None:
        msg = "the wall regime needs the solids-fraction profile nu"
        raise ValueError(msg)
    code = classify(prof.inertial_number()[:1], prof.nu[:1], thresholds)[0]
    return REGIMES[int(code)]


def stress_exponents_by_regime(solutions: Iterable, *,
                               thresholds: RegimeThresholds | None = None,
                               confidence: float = 0.95) -> dict[str, Fit]:
    r"""Exponent n of :math:`\tau\propto V^n` fitted separately in each regime of the sheared wall.

    The wall stress is set by the material at the sheared wall, so the speeds of a
    sweep are grouped by the regime of that cell (:func:`wall_regime`) and each group
    gets its own power law. A sweep that is rate independent while the wall is
    dense-liquid and Bagnold once it is gas-like is two laws, not one mean exponent.

    Args:
        solutions: profiles (with ``nu``, ``pressure`` and ``wall_stress``) or
            solution-like objects of a sweep.
        thresholds: regime boundaries; default :class:`RegimeThresholds()`.
        confidence: level of the confidence intervals.

    Returns:
        One :class:`Fit` per regime that occurs, in the order of :data:`REGIMES`;
        ``window`` is the speed range of the group. A regime met at a single speed
        gets a fit without value (``failure = "no_data"``).
    """
    profs = [as_profile(s) for s in solutions]
    speeds, stresses = stress_sweep(profs)
    names = np.array([wall_regime(p, thresholds) for p in profs])
    out = {}
    for name in REGIMES:
        keep = names == name
        if keep.any():
            out[name] = stress_exponent(speeds[keep], stresses[keep], confidence=confidence)
    return out


def _finite_list(values: np.ndarray) -> list:
    return [float(v) if math.isfinite(v) else None for v in np.asarray(values, dtype=float)]


@dataclass(frozen=True, eq=False)
class RegimeAnalysis:
    """Regimes, decay lengths and the fluctuation exponent of one solution.

    Attributes:
        thresholds: the regime boundaries used.
        distance: cell distances from the sheared wall [d].
        inertial: inertial number per cell (``inf`` where p ≤ 0).
        codes: regime code per cell (indices into :data:`REGIMES`).
        fractions: volume fraction of the layer in each regime.
        decays: decay-length fits of u/V, |γ̇| and √T, keyed as :data:`DECAY_QUANTITIES`.
        exponent: fit of √T against |γ̇| over the layer.
    """

    thresholds: RegimeThresholds
    distance: np.ndarray
    inertial: np.ndarray
    codes: np.ndarray
    fractions: dict[str, float]
    decays: dict[str, Fit]
    exponent: Fit

    @property
    def regimes(self) -> list[str]:
        """Regime name per cell."""
        return [REGIMES[k] for k in self.codes]

    @property
    def decay_ratio(self) -> tuple[float, float | None] | None:
        """ℓ(√T)/ℓ(u/V) and its first-order standard error (fits taken as independent).

        Equals 2β - 1 in the dense-limit solution (:ref:`physics-dense-limit`); ``None``
        when either fit failed.
        """
        lt, lu = self.decays["fluctuation"], self.decays["velocity"]
        if not (lt.ok and lu.ok):
            return None
        ratio = lt.value / lu.value
        if lt.stderr is None or lu.stderr is None:
            return ratio, None
        return ratio, ratio * math.hypot(lt.stderr / lt.value, lu.stderr / lu.value)

    def as_dict(self) -> dict:
        ratio = self.decay_ratio
        return {
            "thresholds": self.thresholds.as_dict(),
            "distance": _finite_list(self.distance),
            "inertial_number": _finite_list(self.inertial),
            "regime": self.regimes,
            "fractions": dict(self.fractions),
            "decay_lengths": {k: f.as_dict() for k, f in self.decays.items()},
            "fluctuation_exponent": self.exponent.as_dict(),
            "decay_ratio": None if ratio is None else {"value": ratio[0], "stderr": ratio[1]},
        }


def analyze(solution, *, thresholds: RegimeThresholds | None = None,
            far_margin: float = 2.0, confidence: float = 0.95, **options) -> RegimeAnalysis:
    """Regime map, decay lengths and fluctuation exponent of one solution.

    Args:
        solution: a :class:`Profile` (with ``nu`` and ``pressure``) or a
            solution-like object.
        thresholds: regime boundaries; default :class:`RegimeThresholds()`.
        far_margin: far-wall margin of the decay fits, in decay lengths.
        confidence: level of the confidence intervals.
        **options: passed to :func:`fit_decay_length` (start, stop, min_points).
    """
    prof = as_profile(solution)
    if prof.nu is None:
        msg = "regime analysis needs the solids-fraction profile nu"
        raise ValueError(msg)
    th = thresholds or RegimeThresholds()
    inertial = prof.inertial_number()
    codes = classify(inertial, prof.nu, th)
    decays = {q: decay_length(prof, q, far_margin=far_margin, confidence=confidence, **options)
              for q in DECAY_QUANTITIES}
    return RegimeAnalysis(
        thresholds=th,
        distance=prof.distance,
        inertial=inertial,
        codes=codes,
        fractions=regime_fractions(codes, prof.weights),
        decays=decays,
        exponent=fluctuation_exponent(prof, confidence=confidence),
    )
