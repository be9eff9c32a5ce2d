"""The minimum-dissipation band against a second formulation: its Euler-Lagrange equation.

For F = integral of W ds with W = w(z) r^2, the extremals in arclength form are
r' = cos psi, z' = sin psi, psi' = (grad W . n) / W = -2 sin psi / r + (w'/w) cos psi.
They are shot here from their regular singular ends (series starts) with DOP853:

* trumpet: from the surface point (R_c, H) with a vertical tangent (the natural
  condition r'(H) = 0), psi = -pi/2 + s / R_c near it when w(H) = 0;
* dome: from the axis (0, z*) with a horizontal tangent, psi = -r / (3 (H - z*));
* wall contact: from (R_i, z*) tangent to the inner cylinder;

and the free end is adjusted until the curve reaches the split (R_s, 0). With uniform
pressure (w = 1) the first integral r^2 / sqrt(1 + r'^2) = R_c^2 gives the curve in
closed form: z(r) = H - (R_c / sqrt 2) F(arccos(R_c / r) | 1/2).
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq
from scipy.special import ellipkinc

from granpde.analysis import min_dissipation as md

FENISTEIN = md.SplitBottomCell(fill=0.03)
NO_CYLINDER = md.SplitBottomCell(fill=0.8, split_radius=1.0, inner_radius=0.0, outer_radius=1.5)


# the Euler-Lagrange formulation


def _rhs(s, y, cell):
    r, z, psi, _ = y
    w = cell.weight(np.array(z))
    log_slope = 0.0 if cell.pressure == "uniform" else -1.0 / w
    return [math.cos(psi), math.sin(psi), -2.0 * math.sin(psi) / r + log_slope * math.cos(psi),
            w * r * r]


def _floor(s, y, cell):
    return y[1]


_floor.terminal, _floor.direction = True, -1


def shoot(cell, start, s0=1e-6):
    """Integrate an extremal down to z = 0; returns (r(0), F, solution)."""
    sol = solve_ivp(_rhs, (0.0, 20.0 * cell.outer_radius), start, args=(cell,), events=_floor,
                    rtol=1e-12, atol=1e-15 * cell.outer_radius, method="DOP853",
                    dense_output=True)
    end = sol.y_events[0]
    return (end[0][0], end[0][3], sol) if end.size else (math.nan, math.nan, sol)


def trumpet(cell, centre, s0=1e-6):
    lid = cell.lid_depth if cell.pressure == "hydrostatic" else 1.0
    if cell.pressure == "hydrostatic" and lid == 0.0:
        start = [centre + s0 * s0 / (2 * centre), cell.fill - s0, -math.pi / 2 + s0 / centre,
                 0.5 * s0 * s0 * centre * centre]
    else:  # w(H) > 0: psi' = 2 / R_c at the surface
        start = [centre + s0 * s0 / centre, cell.fill - s0, -math.pi / 2 + 2 * s0 / centre,
                 lid * s0 * centre * centre]
    return shoot(cell, start)


def dome(cell, top, s0=1e-6):
    c = -1.0 / (3.0 * (cell.fill - top + cell.lid_depth))
    return shoot(cell, [s0, top + 0.5 * c * s0 * s0, c * s0, 0.0])


def wall(cell, top, s0=1e-6):
    r_i = cell.inner_radius
    r, f, sol = shoot(cell, [r_i + s0 * s0 / r_i, top - s0, -math.pi / 2 + 2 * s0 / r_i, 0.0])
    depth = cell.fill - top
    return r, f + r_i * r_i * depth * depth / 2.0, sol


def el_trumpet(cell, guess=None):
    """The trumpet through (R_s, 0): its surface radius bracketed around ``guess``, or
    (no guess) the first root scanning down from R_s, the stable (outer) branch."""
    def miss(c):
        return trumpet(cell, c)[0] - cell.split_radius

    top = cell.split_radius * (1 - 1e-9)
    if guess is None:
        grid = np.linspace(top, 0.05 * cell.split_radius, 96)
        values = [miss(c) for c in grid]
        k = next(i for i in range(95) if values[i] * values[i + 1] < 0)
        low, high = grid[k + 1], grid[k]
    else:
        width = 0.02 * cell.split_radius
        low, high = guess - width, min(guess + width, top)
    centre = brentq(miss, low, high, xtol=1e-14 * cell.split_radius)
    return centre, trumpet(cell, centre)


def el_dome(cell, guess):
    def miss(top):
        return dome(cell, top)[0] - cell.split_radius

    top = brentq(miss, 0.9 * guess, 1.1 * guess, xtol=1e-14 * cell.split_radius)
    return top, dome(cell, top)


def curve_error(surface, sol):
    """max |r_discrete(z) - r_EL(z)| at the nodes (the trumpet is a graph r(z))."""
    s = np.linspace(0.0, sol.t_events[0][0], 20001)
    r, z = sol.sol(s)[:2]
    order = np.argsort(z)
    return float(np.max(np.abs(np.interp(surface.z, z[order], r[order]) - surface.r)))


def observed_orders(errors):
    errors = np.abs(np.asarray(errors))
    return np.log2(errors[:-1] / errors[1:])


# uniform pressure: closed form


def uniform_height(centre, split):
    return centre / math.sqrt(2.0) * ellipkinc(math.acos(centre / split), 0.5)


def test_uniform_closed_form_is_the_first_integral():
    # z(r) from dz = dr / sqrt(r^4 / a^4 - 1) by quadrature, against the elliptic form
    a, r = 0.8, 0.95
    by_quadrature = quad(lambda x: 1.0 / math.sqrt((x / a) ** 4 - 1.0), a, r)[0]
    assert uniform_height(a, r) == pytest.approx(by_quadrature, rel=1e-9)
    # and the extremal of the ODE formulation reaches the split exactly there
    cell = md.SplitBottomCell(fill=uniform_height(a, 1.0), split_radius=1.0, inner_radius=0.0,
                              outer_radius=1.5, pressure="uniform")
    assert trumpet(cell, a)[0] == pytest.approx(1.0, abs=1e-10)


def test_uniform_pressure_band_converges_at_second_order_to_the_closed_form():
    # a = 0.9 R_s: the trumpet (F = 0.274 R_s^3) beats the floor band (R_s^3 / 3)
    a = 0.9
    cell = md.SplitBottomCell(fill=uniform_height(a, 1.0), split_radius=1.0, inner_radius=0.0,
                              outer_radius=1.5, pressure="uniform")
    exact_f = trumpet(cell, a)[1]
    centres, curves, energies = [], [], []
    for n in (32, 64, 128, 256):
        s = md.minimum_dissipation_surface(cell, segments=n)
        assert s.start == "trumpet"
        assert not s.covered
        centres.append(s.centre - a)
        r_exact = [brentq(lambda r, z=z: cell.fill - uniform_height(a, r) - z, a, 1.0)
                   if z < cell.fill else a for z in s.z]
        curves.append(np.max(np.abs(s.r - r_exact)))
        energies.append(s.dissipation - exact_f)
    assert np.all(np.array(energies) > 0)  # the polygon's F is an upper bound
    for errors in (centres, curves, energies):
        assert np.all(np.abs(observed_orders(errors) - 2.0) < 0.1), (errors,
                                                                     observed_orders(errors))
    assert abs(centres[-1]) < 1e-5


# hydrostatic pressure: Fenistein's cell and the cell without an inner cylinder


def test_fenistein_band_converges_to_the_euler_lagrange_trumpet():
    coarse = md.minimum_dissipation_surface(FENISTEIN, segments=64)
    centre, (_, exact_f, sol) = el_trumpet(FENISTEIN, coarse.centre)
    centres, curves, energies = [], [], []
    for n in (64, 128, 256, 512):
        s = md.minimum_dissipation_surface(FENISTEIN, segments=n)
        assert not s.covered
        assert s.dissipation == pytest.approx(s.other, rel=1e-12)  # both starts agree
        centres.append(s.centre - centre)
        curves.append(curve_error(s, sol))
        energies.append(s.dissipation - exact_f)
    assert np.all(np.array(energies) > 0)
    # w = H - z vanishes at the surface, which leaves a slowly rising order there
    orders = observed_orders(centres)
    assert np.all((orders > 1.75) & (orders < 2.05)), orders
    assert np.all(np.diff(orders) > 0), orders
    assert np.all(np.abs(observed_orders(curves) - 2.0) < 0.2), observed_orders(curves)
    assert np.all(np.abs(observed_orders(energies) - 2.0) < 0.1), observed_orders(energies)
    assert abs(centres[-1]) < 5e-8  # [m]


def test_lid_pressure_gives_a_clean_second_order():
    cell = FENISTEIN.with_(lid_depth=0.005)
    centre = el_trumpet(cell, md.minimum_dissipation_surface(cell, segments=64).centre)[0]
    errors = [md.minimum_dissipation_surface(cell, segments=n).centre - centre
              for n in (64, 128, 256)]
    assert np.all(np.abs(observed_orders(errors) - 2.0) < 0.05), observed_orders(errors)


def test_covered_dome_matches_the_euler_lagrange_dome():
    # H / R_s = 0.8 without an inner cylinder: only a dome exists
    s = md.minimum_dissipation_surface(NO_CYLINDER, segments=512)
    assert s.covered
    assert s.centre == 0.0
    top, (r_end, exact_f, _) = el_dome(NO_CYLINDER, s.top)
    assert r_end == pytest.approx(1.0, abs=1e-10)
    dz = NO_CYLINDER.fill / s.segments
    assert abs(s.top - top) <= 2 * dz
    assert 0.0 < s.dissipation - exact_f < 1e-6 * exact_f
    # and no trumpet reaches the split: every surface radius overshoots it
    reach = [trumpet(NO_CYLINDER, c)[0] for c in np.linspace(0.02, 0.999, 50)]
    assert min(reach) > 1.05


def test_small_fills_approach_the_split():
    # h -> 0: R_c -> R_s with (R_s - R_c) / R_s -> (H / R_s)^2 / 2 (hydrostatic: the
    # regular surface series r = R_c + (H - z)^2 / (2 R_c)) and (H / R_s)^2 (uniform:
    # r'' = 2 (1 + r'^2) / r); the corrections are O(H^2) relative
    for pressure, coefficient in (("hydrostatic", 0.5), ("uniform", 1.0)):
        deviations = []
        for ratio in (0.02, 0.01):
            cell = md.SplitBottomCell(fill=ratio, split_radius=1.0, inner_radius=0.0,
                                      outer_radius=1.5, pressure=pressure)
            s = md.minimum_dissipation_surface(cell, segments=256)
            deviations.append(abs((1.0 - s.centre) / (coefficient * ratio**2) - 1.0))
        assert deviations[1] < 2e-4
        assert deviations[1] < 0.5 * deviations[0]


@pytest.mark.slow
def test_fenistein_table_against_euler_lagrange():
    surfaces = md.band_centres(segments=512)
    for s in surfaces:
        centre = el_trumpet(s.cell, s.centre)[0]
        assert abs(s.centre - centre) < 2e-7, (s.cell.fill, s.centre, centre)
    centres = [s.centre for s in surfaces]
    assert np.all(np.diff(centres) < 0)  # the band moves inward with the fill


def el_wall_contact_fill(cell):
    # the trumpet whose surface point is on the cylinder, r'(H) = 0 there
    def miss(fill):
        return trumpet(cell.with_(fill=fill), cell.inner_radius)[0] - cell.split_radius

    return brentq(miss, 0.5 * cell.split_radius, 0.8 * cell.split_radius,
                  xtol=1e-14 * cell.split_radius)


def test_wall_contact_fill_converges_to_euler_lagrange():
    exact = el_wall_contact_fill(FENISTEIN)
    errors = [md.wall_contact_fill(segments=n) - exact for n in (64, 128)]
    assert np.all(np.array(errors) < 0)
    assert 1.7 < observed_orders(errors)[0] < 2.05
    assert abs(errors[-1]) < 2e-6  # [m]
    # just below it the band stays off the cylinder; just above it hugs it from below
    # the surface, so the transition is continuous (a single minimum at both fills)
    below = md.minimum_dissipation_surface(FENISTEIN.with_(fill=exact - 5e-4), segments=128)
    above = md.minimum_dissipation_surface(FENISTEIN.with_(fill=exact + 5e-4), segments=128)
    assert not below.covered
    assert above.covered
    assert above.centre == FENISTEIN.inner_radius
    assert above.top < above.cell.fill
    for s in (below, above):
        assert s.dissipation == pytest.approx(s.other, rel=1e-12)


def el_critical_ratio():
    def difference(ratio):
        cell = NO_CYLINDER.with_(fill=ratio)
        top_guess = md.minimum_dissipation_surface(cell, segments=64)
        dome_f = el_dome(cell, top_guess.top if top_guess.covered else 0.4)[1][1]
        return dome_f - el_trumpet(cell)[1][1]

    return brentq(difference, 0.72, 0.73, xtol=1e-12)


@pytest.mark.slow
def test_critical_dome_fill_against_euler_lagrange():
    exact = el_critical_ratio()
    errors = [md.critical_dome_fill(segments=n) / 0.085 - exact for n in (128, 256)]
    assert abs(errors[-1]) < 5e-7
    assert abs(errors[-1]) < abs(errors[0])


def test_critical_dome_fill_coarse():
    # coexisting minima cross near H / R_s = 0.7256 (Euler-Lagrange: 0.72563435)
    ratio = md.critical_dome_fill(segments=64) / 0.085
    assert ratio == pytest.approx(0.72563435, abs=5e-6)
    below = md.minimum_dissipation_surface(NO_CYLINDER.with_(fill=ratio - 0.005), segments=64)
    above = md.minimum_dissipation_surface(NO_CYLINDER.with_(fill=ratio + 0.005), segments=64)
    assert not below.covered
    assert below.other > below.dissipation
    assert above.covered
    assert above.other > above.dissipation


# input and output


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"fill": 0.0}, "fill must be > 0"),
        ({"inner_radius": 0.09}, "need inner_radius < split_radius < outer_radius"),
        ({"lid_depth": -1.0}, "lid_depth must be >= 0"),
        ({"pressure": "janssen"}, "pressure must be 'hydrostatic' or 'uniform'"),
    ],
)
def test_bad_cells_are_refused(changes, match):
    with pytest.raises(ValueError, match=match):
        FENISTEIN.with_(**changes)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="segments must be an integer >= 16"):
        md.minimum_dissipation_surface(FENISTEIN, segments=8)
    with pytest.raises(ValueError, match="needs an inner cylinder"):
        md.wall_contact_fill(NO_CYLINDER)
    with pytest.raises(ValueError, match="without inner cylinder"):
        md.critical_dome_fill(FENISTEIN)


def test_figure(tmp_path):
    surfaces = md.band_centres((0.01, 0.03, 0.05), segments=64)
    path = tmp_path / "bands.png"
    fig = md.plot_surfaces(surfaces, path)
    assert path.stat().st_size > 10_000
    assert len(fig.axes[0].lines) >= 2 * len(surfaces)
