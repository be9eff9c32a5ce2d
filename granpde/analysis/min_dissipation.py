r"""Minimum-dissipation shear surface of the split-bottom cell (Unger et al., PRL 92, 214301, 2004).

In the rate-independent local limit (:math:`I \to 0`, prescribed pressure p(z)) the
dissipation :math:`2\pi\mu_s\Omega\int p\,r^2|\nabla\omega|\,dA` of an azimuthal flow
is a weighted total variation of :math:`\omega`; its minimisers put the whole jump of
:math:`\omega` on one curve, the one that minimises

.. math:: F[r] = \int w(z)\,r^2\,ds, \qquad w = H - z + \lambda \ \text{(hydrostatic)}
          \quad\text{or}\quad w = 1 \ \text{(uniform pressure)},

from the split :math:`(R_s, 0)` to the surface (a *trumpet*, band centre
:math:`R_c = r(H)`) or to the axis or the inner cylinder below the surface (a
*covered* band: the surface turns with the outer part over a resting core; the band
runs up the inner cylinder, which is as rough as the bulk and so costs the same
weight). :math:`\lambda` is the lid pressure as a depth of grains.

Method: r(z) piecewise linear on a uniform z grid (r(0) = R_s, r(H) free), bounds
:math:`R_i \le r \le R_o` (:math:`R_i = 0` without an inner cylinder). F is integrated
*exactly* along each straight segment (w and r are linear there), so the discrete
F is the functional itself on a polygon: an upper bound that converges at second
order in the segment length where r(z) is smooth. L-BFGS-B with the analytic
gradient finds the minimum on a coarse grid from two starts (a trumpet and a
dome); each is refined by doubling the segments, interpolating, and polishing with
a projected Newton iteration on the analytic tridiagonal Hessian (L-BFGS-B alone
stalls at about 1e-7 in r on fine grids: the Hessian's condition grows as the
square of the segment number). The lower of the two minima is kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import LinAlgError, solveh_banded
from scipy.optimize import brentq, minimize
from threadpoolctl import threadpool_limits

from .._checks import check_nonnegative, check_positive
from .._output import save_figure

__all__ = [
    "FENISTEIN_FILLS",
    "MinimumDissipationSurface",
    "SplitBottomCell",
    "band_centres",
    "critical_dome_fill",
    "minimum_dissipation_surface",
    "plot_surfaces",
    "wall_contact_fill",
]

#: Fenistein & van Hecke's fill heights [m] (Nature 425, 256, 2003)
FENISTEIN_FILLS = (0.010, 0.020, 0.030, 0.040, 0.050)
_COARSE = 16
#: fills (in units of R_s) searched for the dome transition
_DOME_SCAN = tuple(np.round(np.arange(0.5, 1.0001, 0.02), 2))
#: distance from the lower bound (in units of R_s) that counts as contact
_TOUCH = 1e-12


@dataclass(frozen=True)
class SplitBottomCell:
    """Geometry of the variational problem (SI units; Fenistein's radii by default).

    ``inner_radius = 0`` is a cell without an inner cylinder. ``pressure`` is
    ``"hydrostatic"`` (weight H - z + lid_depth) or ``"uniform"`` (weight 1).
    """

    fill: float
    split_radius: float = 0.085
    inner_radius: float = 0.065
    outer_radius: float = 0.105
    pressure: str = "hydrostatic"
    lid_depth: float = 0.0

    def __post_init__(self):
        for name in ("fill", "split_radius", "outer_radius"):
            object.__setattr__(self, name, float(check_positive(name, getattr(self, name))))
        for name in ("inner_radius", "lid_depth"):
            object.__setattr__(self, name, float(check_nonnegative(name, getattr(self, name))))
        if not self.inner_radius < self.split_radius < self.outer_radius:
            msg = (f"need inner_radius < split_radius < outer_radius, got {self.inner_radius:g}, "
                   f"{self.split_radius:g}, {self.outer_radius:g} m")
            raise ValueError(msg)
        if self.pressure not in ("hydrostatic", "uniform"):
            msg = f"pressure must be 'hydrostatic' or 'uniform', got {self.pressure!r}"
            raise ValueError(msg)

    def weight(self, z: np.ndarray) -> np.ndarray:
        """w(z): the pressure in units of the grains' weight per area (or 1)."""
        if self.pressure == "uniform":
            return np.ones_like(z)
        return self.fill - z + self.lid_depth

    def with_(self, **changes) -> SplitBottomCell:
        return replace(self, **changes)


@dataclass(frozen=True)
class MinimumDissipationSurface:
    """The minimising curve r(z) of a :class:`SplitBottomCell`.

    Attributes:
        cell: the cell.
        z, r: nodes of the curve [m].
        dissipation: F = integral of w r^2 ds [m^4 hydrostatic, m^3 uniform].
        centre: surface radius where omega jumps [m]: r(H) for a trumpet, the inner
            radius (0 without a cylinder) for a covered band.
        covered: the band meets the axis or the inner cylinder below the surface.
        top: height where it meets them [m] (the fill for a trumpet).
        start: ``"trumpet"`` or ``"dome"``, the start that gave the lower F.
        other: F of the other start's minimum (equal when both found the same).
    """

    cell: SplitBottomCell
    z: np.ndarray
    r: np.ndarray
    dissipation: float
    centre: float
    covered: bool
    top: float
    start: str
    other: float

    @property
    def segments(self) -> int:
        return self.z.size - 1


# the discrete functional: exact integral of w r^2 along each straight segment ----------


def _segments(r, dz, w):
    ra, rb = r[:-1], r[1:]
    wa, dw = w[:-1], np.diff(w)
    delta = rb - ra
    length = np.hypot(dz, delta)
    cost = wa * (ra * ra + ra * rb + rb * rb) / 3 + dw * (ra * ra + 2 * ra * rb + 3 * rb * rb) / 12
    cost_a = wa * (2 * ra + rb) / 3 + dw * (ra + rb) / 6
    cost_b = wa * (ra + 2 * rb) / 3 + dw * (ra + 3 * rb) / 6
    return length, delta, cost, cost_a, cost_b, wa, dw


def _energy(x, dz, w, r0):
    """F and dF/dr at the free nodes r_1..r_N (r_0 = r0 fixed)."""
    r = np.concatenate([[r0], x])
    length, delta, cost, cost_a, cost_b, _, _ = _segments(r, dz, w)
    slope = delta / length
    grad = np.zeros_like(r)
    grad[:-1] += length * cost_a - cost * slope
    grad[1:] += length * cost_b + cost * slope
    return float(np.sum(length * cost)), grad[1:]


def _hessian(x, dz, w, r0):
    """Diagonal and super-diagonal of the tridiagonal Hessian at the free nodes."""
    r = np.concatenate([[r0], x])
    length, delta, cost, cost_a, cost_b, wa, dw = _segments(r, dz, w)
    slope, curvature = delta / length, dz * dz / length**3
    aa = length * (2 * wa / 3 + dw / 6) - 2 * slope * cost_a + curvature * cost
    bb = length * (2 * wa / 3 + dw / 2) + 2 * slope * cost_b + curvature * cost
    ab = length * (wa / 3 + dw / 6) + slope * (cost_a - cost_b) - curvature * cost
    diag = np.zeros_like(r)
    diag[:-1] += aa
    diag[1:] += bb
    return diag[1:], ab[1:]


def _polish(x, dz, w, r0, low, high, iterations=200):
    """Projected Newton iteration (active bounds held) with a backtracking line search."""
    energy, grad = _energy(x, dz, w, r0)
    for _ in range(iterations):
        held = ((x <= low) & (grad > 0)) | ((x >= high) & (grad < 0))
        free = np.flatnonzero(~held)
        if free.size == 0:
            break
        diag, upper = _hessian(x, dz, w, r0)
        neighbours = np.diff(free) == 1
        bands = np.zeros((2, free.size))
        bands[1] = diag[free]
        bands[0, 1:] = np.where(neighbours, upper[free[:-1]], 0.0)
        step = np.zeros_like(x)
        try:
            step[free] = -solveh_banded(bands, grad[free])
        except LinAlgError:  # not convex here: a gradient step
            step[free] = -grad[free] / np.maximum(np.abs(diag[free]), 1e-300)
        alpha = 1.0
        while alpha > 1e-12:
            trial = np.clip(x + alpha * step, low, high)
            new_energy, new_grad = _energy(trial, dz, w, r0)
            if new_energy <= energy + 1e-4 * float(grad @ (trial - x)):
                break
            alpha *= 0.5
        else:
            break
        moved = float(np.max(np.abs(trial - x)))
        x, energy, grad = trial, new_energy, new_grad
        if moved <= 1e-14:
            break
    return x, energy


def _starts(cell: SplitBottomCell, z):
    """Trumpet and dome initial curves (lengths scaled by R_s)."""
    low, h = cell.inner_radius / cell.split_radius, z[-1]
    trumpet = 1.0 - 0.3 * min(1.0, h) * (1.0 - low) * (z / h) ** 2
    apex = 0.6 * min(h, 1.0 - low)
    dome = low + (1.0 - low) * np.sqrt(np.clip(1.0 - (z / apex) ** 2, 0.0, 1.0))
    return {"trumpet": trumpet[1:], "dome": dome[1:]}


def _branches(cell: SplitBottomCell, segments: int) -> dict[str, tuple[float, np.ndarray]]:
    """Minimum F and curve r(z) (in units of R_s) reached from each start."""
    if isinstance(segments, bool) or not isinstance(segments, int) or segments < _COARSE:
        msg = f"segments must be an integer >= {_COARSE}, got {segments!r}"
        raise ValueError(msg)
    scale = cell.split_radius
    low, high = cell.inner_radius / scale, cell.outer_radius / scale
    levels = [segments]
    while levels[-1] // 2 >= _COARSE:
        levels.append(levels[-1] // 2)
    levels.reverse()
    height = cell.fill / scale
    scaled = cell.with_(fill=height, split_radius=1.0, inner_radius=low, outer_radius=high,
                        lid_depth=cell.lid_depth / scale)
    found = {}
    z = np.linspace(0.0, height, levels[0] + 1)
    with threadpool_limits(1, user_api="blas"):  # threaded BLAS: 30x slower on busy cores
        for name, x0 in _starts(scaled, z).items():
            found[name] = _descend(scaled, x0, z, levels, low, high)
    return found


def _descend(scaled, x0, z, levels, low, high):
    """L-BFGS-B on the coarse grid, then refinement with the Newton polish."""
    x = minimize(_energy, x0, args=(z[1] - z[0], scaled.weight(z), 1.0), jac=True,
                 method="L-BFGS-B", bounds=[(low, high)] * x0.size,
                 options={"maxiter": 5000, "ftol": 1e-12, "gtol": 1e-10}).x
    previous, energy = z, math.nan
    for n in levels:
        fine = np.linspace(0.0, scaled.fill, n + 1)
        x = np.interp(fine, previous, np.concatenate([[1.0], x]))[1:]
        x, energy = _polish(x, fine[1] - fine[0], scaled.weight(fine), 1.0, low, high)
        previous = fine
    return energy, np.concatenate([[1.0], x])


def _surface(cell, segments, energy, r, start, other) -> MinimumDissipationSurface:
    scale = cell.split_radius
    r = r * scale
    z = np.linspace(0.0, cell.fill, segments + 1)
    on_bound = np.flatnonzero(r <= cell.inner_radius + _TOUCH * scale)
    covered = bool(on_bound.size) and on_bound[-1] == segments
    power = 3 if cell.pressure == "uniform" else 4
    return MinimumDissipationSurface(
        cell, z, r, energy * scale**power, cell.inner_radius if covered else float(r[-1]),
        covered, float(z[on_bound[0]]) if covered else cell.fill, start, other * scale**power,
    )


def minimum_dissipation_surface(cell: SplitBottomCell, *, segments: int = 512
                                ) -> MinimumDissipationSurface:
    """The minimum-dissipation curve of ``cell`` with ``segments`` z intervals (>= 16)."""
    found = _branches(cell, segments)
    best = min(found, key=lambda k: found[k][0])  # a tie keeps the trumpet
    other = "dome" if best == "trumpet" else "trumpet"
    return _surface(cell, segments, *found[best], best, found[other][0])


def band_centres(fills=FENISTEIN_FILLS, cell: SplitBottomCell | None = None, *,
                 segments: int = 512) -> list[MinimumDissipationSurface]:
    """Minimum-dissipation surfaces at each fill [m] (Fenistein's cell by default)."""
    base = SplitBottomCell(fill=1.0) if cell is None else cell
    return [minimum_dissipation_surface(base.with_(fill=h), segments=segments) for h in fills]


def critical_dome_fill(cell: SplitBottomCell | None = None, *, segments: int = 512,
                       scan=_DOME_SCAN) -> float:
    """Fill [m] above which the covered band beats the trumpet (no inner cylinder).

    ``scan`` (fills in units of R_s) is searched, with 64 segments, for neighbours
    where a covered and an open minimum coexist and F_covered - F_open changes sign;
    brentq refines the crossing with ``segments``.
    """
    base = SplitBottomCell(fill=1.0, inner_radius=0.0) if cell is None else cell
    if base.inner_radius != 0.0:
        msg = "critical_dome_fill needs a cell without inner cylinder (inner_radius = 0)"
        raise ValueError(msg)

    def difference(ratio, segments=segments):
        found = _branches(base.with_(fill=ratio * base.split_radius), segments)
        covered = {name: value[1][-1] <= _TOUCH for name, value in found.items()}
        if covered["trumpet"] == covered["dome"]:
            return math.nan  # one kind of minimum only
        open_f, covered_f = (found[k][0] for k in sorted(found, key=covered.get))
        return (covered_f - open_f) / open_f

    values = [difference(x, min(segments, 64)) for x in scan]
    for a, b, fa, fb in zip(scan[:-1], scan[1:], values[:-1], values[1:], strict=True):
        if fa > 0.0 > fb:
            return brentq(difference, a, b, xtol=1e-10) * base.split_radius
    msg = f"no dome transition found for fills {scan[0]:g}..{scan[-1]:g} R_s"
    raise ValueError(msg)


def wall_contact_fill(cell: SplitBottomCell | None = None, *, segments: int = 512) -> float:
    """Smallest fill [m] at which the band touches the inner cylinder.

    The root of a signed distance that is continuous through the contact: the
    band's closest approach to the cylinder before it, minus the height of the
    contact (fill - top) after it.
    """
    base = SplitBottomCell(fill=1.0) if cell is None else cell
    if base.inner_radius == 0.0:
        msg = "wall_contact_fill needs an inner cylinder (inner_radius > 0)"
        raise ValueError(msg)

    def distance(fill):
        s = minimum_dissipation_surface(base.with_(fill=fill), segments=segments)
        return s.top - s.cell.fill if s.covered else float(np.min(s.r)) - base.inner_radius

    low = high = 0.25 * (base.split_radius - base.inner_radius)
    while distance(high) > 0.0:
        low, high = high, 2.0 * high
    return brentq(distance, low, high, xtol=1e-10 * base.split_radius)


def plot_surfaces(surfaces, path=None):
    """Curves r(z) and R_c against the fill; returns the figure (saved to ``path``).

    A covered band is drawn up to where it meets the axis (or, with an inner
    cylinder, along the cylinder to the surface); open markers in the right panel.
    """
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    cell, mm = surfaces[0].cell, 1e3
    for s in surfaces:
        shown = s.z <= s.top if s.cell.inner_radius == 0.0 else slice(None)
        label = f"h = {s.cell.fill * mm:.3g} mm" + (" (covered)" if s.covered else "")
        (line,) = left.plot(s.r[shown] * mm, s.z[shown] * mm, label=label)
        left.hlines(s.cell.fill * mm, cell.inner_radius * mm, cell.outer_radius * mm,
                    colors=line.get_color(), linestyles=":", lw=0.6)
    for radius in (cell.inner_radius, cell.outer_radius):
        if radius > 0:
            left.axvline(radius * mm, color="k", lw=1.0)
    left.plot(cell.split_radius * mm, 0.0, "k^", ms=6, label="split R_s")
    left.set(xlabel="r [mm]", ylabel="z [mm]", xlim=(0.0 if cell.inner_radius == 0 else None,
                                                    None),
             title="minimum-dissipation band (dotted: fill)")
    left.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fills = np.array([s.cell.fill for s in surfaces]) * mm
    centres = np.array([s.centre for s in surfaces]) * mm
    covered = np.array([s.covered for s in surfaces])
    right.plot(fills, centres, "-", color="C0")
    right.plot(fills[~covered], centres[~covered], "o", color="C0", label="surface band")
    if covered.any():
        right.plot(fills[covered], centres[covered], "o", mfc="none", color="C0",
                   label="covered (the surface turns with the outer part)")
    right.set(xlabel="fill h [mm]", ylabel="band centre R_c [mm]",
              title="surface band centre (local limit)")
    right.legend(fontsize=7)
    if path is not None:
        save_figure(fig, path, dpi=120)
    return fig
