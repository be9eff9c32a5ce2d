"""CouettePDE as a py-pde PDE: compiled kernel versus numpy twin, discrete conservation,
and py-pde's own solvers, trackers and storage."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from pde import MemoryStorage
from pde.solvers import registered_solvers

from granpde.pdes.couette import FIELDS, CouettePDE
from granpde.pdes.couette_kernel import FACE_ROWS
from granpde.solvers import NewtonImplicitSolver

from . import SCENES, area_weights, inventory, scene


def _structure(s):
    """What distinguishes the scenes' equations (besides numbers)."""
    return (s.model.family, s.inner.slip, s.inner.temperature, s.outer.slip,
            s.outer.temperature, s.fill is None, s.centrifugal)


def _covered(scenes):
    """What the table spans (checked at import, so an edit of SCENES cannot drop a case)."""
    walls = [w for s in scenes for w in (s.inner, s.outer)]
    return (
        {s.model.family for s in scenes},
        {w.slip for w in walls},
        {w.temperature for w in walls},
        {s.fill is None for s in scenes},
        {s.centrifugal for s in scenes},
        len({_structure(s) for s in scenes}),
    )


assert _covered(SCENES.values()) == (
    {"ktgf", "ktgf_friction", "divergence"},
    {"no_slip", "johnson_jackson"},
    {"adiabatic", "fixed", "johnson_jackson"},
    {True, False},
    {True, False},
    len(SCENES),
)


@functools.cache
def _initial(pde: CouettePDE) -> np.ndarray:
    return pde.initial_state().data


def perturbed_state(pde: CouettePDE, seed: int, strength: float = 1.0):
    """A non-uniform state around the initial guess: random u, T over decades, nu in
    (0, nu_max) by a logit perturbation (strength 3 pushes cells to within 1e-3 of nu_max)."""
    rng = np.random.default_rng(seed)
    s, n = pde.scene, pde.scene.cells
    base = _initial(pde)
    u = base[0] + 0.3 * s.speed_scale * rng.standard_normal(n)
    temp = base[1] * np.exp(strength * rng.standard_normal(n))
    nu_max = s.model.nu_max
    z = np.log(base[2] / (nu_max - base[2])) + strength * rng.standard_normal(n)
    nu = nu_max / (1.0 + np.exp(-z))
    return pde.state_from_arrays(u, temp, nu)


# agreement of two implementations of one discretisation: round-off, amplified near packing
# (p_f ~ (nu_max - nu)^-5 turns a relative error of 1e-13 in the gap into 5e-13)
RTOL = 1e-10
STATES = tuple((seed, (0.5, 1.0, 3.0)[seed % 3]) for seed in range(1, 19))
# py-pde's compiled wrapper costs ~1.5 s per scene: check it on four scenes that together
# cover every family, slip and temperature condition, confinement and centrifugal setting
WRAPPED = (
    "ktgf/jj/jj/fill/centrifugal",
    "friction/jj-fixed|fixed/pressure/centrifugal",
    "divergence/no-slip/adiabatic/fill",
    "divergence/fixed|jj-adiabatic/pressure/centrifugal/counter",
)
assert _covered([SCENES[k] for k in WRAPPED])[:5] == _covered(SCENES.values())[:5]


# The JJ wall root with friction (couette_kernel.wall_shear_rate): a Newton step landing
# exactly on the root used to be replaced by the bisection midpoint (wrong wall torque for
# ~1 state in 9 of the friction/JJ scene); 18 states per scene catch it.
@functools.cache
def _case(name):
    pde = CouettePDE(SCENES[name])
    return pde, [perturbed_state(pde, seed, strength) for seed, strength in STATES]


def test_auto_backend_is_numba():
    """py-pde's automatic choice is the compiled path (it compiles make_evolution_rate)."""
    pde, states = _case("ktgf/no-slip/adiabatic/fill")
    assert pde.determine_backend(states[0]).name == "numba"


@pytest.mark.parametrize("name", WRAPPED)
def test_py_pde_compiled_rates_match_numpy(name):
    """py-pde's make_pde_rhs(backend="numba") against the numpy evolution_rate."""
    pde, states = _case(name)
    rhs = pde.make_pde_rhs(states[0], backend="numba")
    for state in states:
        numpy_rate = pde.evolution_rate(state).data
        assert np.all(np.isfinite(numpy_rate))
        pde.check_rhs_consistency(rhs, state)  # py-pde's own check (tol 1e-7)
        # the argument types check_rhs_consistency uses (a view of a copy, t = 0): one compile
        compiled = rhs(state.copy().data, 0)
        for f, field in enumerate(FIELDS):
            scale = np.max(np.abs(numpy_rate[f]))
            assert scale > 0, field
            np.testing.assert_allclose(compiled[f], numpy_rate[f], rtol=0, atol=RTOL * scale,
                                       err_msg=field)


@pytest.mark.parametrize("name", list(SCENES))
def test_kernel_rates_match_numpy(name):
    """``Kernel.rates`` (what solve_steady and granpde-implicit evaluate) equals the twin."""
    pde, states = _case(name)
    for state in states:
        numpy_rate = pde.evolution_rate(state).data
        out = np.empty_like(numpy_rate)
        pde.kernel.rates(np.ascontiguousarray(state.data), out)
        for f, field in enumerate(FIELDS):
            scale = np.max(np.abs(numpy_rate[f]))
            np.testing.assert_allclose(out[f], numpy_rate[f], rtol=0, atol=RTOL * scale,
                                       err_msg=field)


def _kernel_fluxes(pde, data):
    """Kernel face fluxes, wall values as rows (slip speed, T, nu, ...) per side, pressure.

    The kernel writes a fixed number of values per wall (3, or 4 with the packing gap);
    the buffer is oversized and the layout read off what was written.
    """
    faces = np.empty((len(FACE_ROWS), pde.scene.cells + 1))
    walls = np.full(32, np.nan)
    p = pde.kernel.fluxes(np.ascontiguousarray(data), faces, walls)
    written = int(np.count_nonzero(~np.isnan(walls)))
    assert written in (6, 8)
    assert np.all(np.isfinite(walls[:written]))
    return faces, walls[:written].reshape(2, written // 2), p


@pytest.mark.parametrize("name", list(SCENES))
def test_kernel_fluxes_match_numpy(name):
    pde, states = _case(name)
    s = pde.scene
    for state in states:
        faces, walls, p = _kernel_fluxes(pde, state.data)
        ref_faces, ref_walls, ref_p = pde.numpy_fluxes(*state.data)
        for k, row in enumerate(FACE_ROWS):
            scale = max(np.max(np.abs(ref_faces[row])), 1e-300)
            np.testing.assert_allclose(faces[k], ref_faces[row], rtol=0, atol=RTOL * scale,
                                       err_msg=row)
        np.testing.assert_allclose(p, ref_p, rtol=RTOL)
        for k, side in enumerate(("inner", "outer")):
            ref = ref_walls[side]
            np.testing.assert_allclose(walls[k, :3],
                                       [ref["slip_speed"], ref["temperature"], ref["nu"]],
                                       rtol=RTOL, atol=1e-14 * s.speed_scale, err_msg=side)
        # the states exercise the terms the scene carries
        if s.model.has_friction:
            assert np.max(np.abs(ref_faces["friction_work"])) > 0
        for side, wall in (("inner", s.inner), ("outer", s.outer)):
            if wall.slips:
                assert ref_walls[side]["slip_speed"] > 0
            if wall.temperature == "fixed":
                assert ref_walls[side]["temperature"] == wall.value


JJ_SCENES = [k for k, v in SCENES.items() if v.inner.slips or v.outer.slips]


@pytest.mark.parametrize("name", JJ_SCENES)
def test_jj_wall_stress_obeys_the_slip_law(name):
    """At a Johnson-Jackson wall the kernel's wall stress is k_jj times the slip velocity,
    k_jj = pi sqrt(3) phi' rho nu g0 sqrt(T) / (6 nu_max) (docs/physics/couette.rst), with the slip
    extrapolated from the wall cell: tau = k_jj (s - h/2 rate)."""
    pde, _ = _case(name)
    s, m = pde.scene, pde.scene.model
    n, h, rf, rc = s.cells, pde.h, pde.r_faces, pde.r
    states = [perturbed_state(pde, seed, strength) for seed in range(40) for strength in (1, 3)]
    checked = 0
    for state in states:
        u = state.data[0]
        faces, walls, _ = _kernel_fluxes(pde, state.data)
        for wall, k, slip_arg, values in (
            (s.inner, 0, rf[0] * u[0] / rc[0] - s.wall_speed, walls[0]),
            (s.outer, n, s.outer_speed - rf[n] * u[n - 1] / rc[n - 1], walls[1]),
        ):
            if not wall.slips:
                continue
            t_w, nu_w = values[1], values[2]
            g0 = float(m.coefficients(nu_w)["g0"])
            k_jj = (np.pi * np.sqrt(3) * wall.specularity * s.density * nu_w * g0
                    * np.sqrt(t_w) / (6 * m.nu_max))
            tau = faces[0, k] / rf[k] ** 2
            slip = slip_arg - 0.5 * h * faces[4, k]
            assert tau == pytest.approx(k_jj * slip, rel=1e-9, abs=1e-12 * k_jj * abs(slip_arg))
            assert values[0] == pytest.approx(abs(slip), rel=1e-9)
            checked += 1
    assert checked >= len(states)


@pytest.mark.parametrize("name", list(SCENES))
def test_discrete_conservation_of_torque_and_solids(name):
    """Flux form: the cell rates telescope to the wall fluxes (kernel rates and fluxes)."""
    pde, states = _case(name)
    s = pde.scene
    w = area_weights(pde)
    for state in states:
        rate = np.empty_like(state.data)
        pde.kernel.rates(np.ascontiguousarray(state.data), rate)
        faces, _, _ = _kernel_fluxes(pde, state.data)
        torque, solids_flux = faces[FACE_ROWS.index("torque")], faces[
            FACE_ROWS.index("solids_flux")]
        # d/dt of the angular momentum sum r^2 h rho nu u = G_outer - G_inner
        ang = np.sum(pde.r**2 * pde.h * s.density * state.data[2] * rate[0])
        np.testing.assert_allclose(ang, torque[-1] - torque[0],
                                   atol=1e-12 * np.sum(np.abs(torque)))
        # d/dt of the inventory = -(solids flux through the outer wall); zero when closed
        solids = w @ rate[2]
        bound = 1e-13 * (np.abs(w) @ np.abs(rate[2]))
        if s.fill is not None:
            assert abs(solids) <= bound
        else:
            assert solids_flux[-1] != 0
            np.testing.assert_allclose(solids, -solids_flux[-1], atol=bound)


# py-pde integration --------------------------------------------------------------------


@pytest.fixture(scope="module")
def transient():
    """A 32-cell ktgf cell with a non-uniform start, and py-pde's BDF reference at t_end."""
    pde = CouettePDE(scene("ktgf", cells=32))
    x = np.linspace(0.0, 1.0, 32)
    base = pde.initial_state().data
    start = pde.state_from_arrays(base[0], base[1] * np.exp(0.3 * np.sin(6 * x)),
                                  base[2] * (1 + 0.05 * np.cos(9 * x)))
    t_end = 5e-4
    ref = pde.solve(start, t_range=t_end, dt=1e-7, solver="scipy", method="BDF",
                    rtol=1e-10, atol=1e-12, tracker=None)
    assert pde.diagnostics["solver"]["class"] == "ScipySolver"
    return pde, start, t_end, ref


def test_py_pde_euler_with_trackers_and_storage(transient):
    pde, start, t_end, ref = transient
    inv0 = inventory(pde, start.data[2])
    errors = []
    for dt in (2e-7, 1e-7):
        storage = MemoryStorage()
        out = pde.solve(start, t_range=t_end, dt=dt, solver="euler", backend="numba",
                        tracker=["progress", storage.tracker(1e-4)])
        assert pde.diagnostics["solver"]["backend"]["name"] == "numba"
        assert pde.diagnostics["solver"]["steps"] == pytest.approx(t_end / dt, rel=1e-6)
        np.testing.assert_allclose(storage.times, np.arange(6) * 1e-4, atol=1e-12)
        for frame in storage:
            assert np.all(np.isfinite(frame.data))
            assert np.all(frame.data[1] > 0)
            assert inventory(pde, frame.data[2]) == pytest.approx(inv0, rel=1e-13, abs=0)
        np.testing.assert_array_equal(storage[-1].data, out.data)
        scale = np.max(np.abs(ref.data), axis=1)
        errors.append(np.max(np.abs(out.data - ref.data), axis=1) / scale)
    # the transient did something, and explicit Euler converges to it at first order
    change = np.max(np.abs(ref.data - start.data), axis=1) / np.max(np.abs(ref.data), axis=1)
    assert np.all(change > 1e-3)
    assert np.all(errors[1] < 1e-4 * change)
    ratio = errors[0] / errors[1]
    assert np.all((ratio > 1.8) & (ratio < 2.2)), ratio


def test_granpde_implicit_is_a_py_pde_solver(transient):
    pde, start, t_end, ref = transient
    assert "granpde-implicit" in registered_solvers()
    storage = MemoryStorage()
    out = pde.solve(start, t_range=t_end, dt=1e-7, solver="granpde-implicit", rtol=1e-6,
                    atol=1e-12, tracker=[storage.tracker(1e-4)])
    info = pde.diagnostics["solver"]
    assert info["class"] == NewtonImplicitSolver.__name__
    assert info["steps"] > 0
    assert len(storage) == 6
    change = np.max(np.abs(ref.data - start.data), axis=1)
    err = np.max(np.abs(out.data - ref.data), axis=1)
    assert np.all(err < 1e-2 * change), err / change
    assert inventory(pde, out.data[2]) == pytest.approx(inventory(pde, start.data[2]), rel=1e-13)

