r"""The pointwise physics every kernel shares: one place for each formula.

Compiled (numba, cached on disk) functions of a **model vector** and the
closure-function slot addresses ``fns`` of :mod:`granpde.closures.runtime`; kernels, the
readable numpy twins, the ODE form of the benchmark and the conservation
checks all call these, so no formula is typed twice.

The model vector (:func:`pack_model`) holds, as run-time data,

``[e, nu_max, code_0 .. code_{R-1}, offset_0 .. offset_R, customised, frictional_heating,
parameters ...]``

with one code per role of :data:`~granpde.closures.runtime.ROLES`
(:data:`ABSENT` for a role the model does not have), the parameters of
role ``k`` at ``parameters[offset_k:offset_{k+1}]``, ``customised`` 1 where
a role has a user's closure (the registered ones then take a path without
indirect calls) and the term flag ``frictional_heating`` (1: frictional work is a
source of granular temperature).

Contents: the local coefficients of a model at a volume fraction
(:func:`local`), the frictional viscosity and mu(I) (:func:`frictional_viscosity`,
:func:`mu_of_inertial`), the shear rate carrying a given stress
(:func:`shear_rate_at_stress`), the Johnson-Jackson wall stress coefficient and
wall heat flux (:func:`jj_slip_coefficient`, :func:`jj_heat_flux`,
:func:`jj_wall_dissipation`), the volume fraction at a given pressure
(:func:`fraction_at_pressure`) and the bounded-unknown transforms
(:func:`logistic`, :func:`logit`, :func:`to_x`, :func:`to_y`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .closures import dispatch
from .closures.runtime import ROLES, functions

#: pi sqrt(3), the factor of the Johnson-Jackson wall stress and wall heat flux
JJ_FACTOR = math.pi * math.sqrt(3.0)
#: the code of a role a model does not have (e.g. friction in pure KTGF)
ABSENT = -2
(RADIAL, PRESSURE, VISCOSITY, CONDUCTIVITY, DISSIPATION, FRICTIONAL_PRESSURE,
 FRICTIONAL_VISCOSITY, MU_I, NONLOCAL_FLUIDITY) = range(len(ROLES))
_R = len(ROLES)
#: index of the flag "a role has a user's closure" in a model vector
CUSTOMISED = 3 + 2 * _R
#: index of the term flag "frictional work heats" (off in MFiX and OpenFOAM)
FRICTIONAL_HEATING = 4 + 2 * _R
#: index of the first parameter in a model vector
HEADER = 5 + 2 * _R
#: codes of the bounded transforms of the steady solver's unknowns
IDENTITY, LOG, LOGIT = 0, 1, 2


def pack_model(restitution: float, nu_max: float, closures: dict, *,
               frictional_heating: bool = False) -> np.ndarray:
    """The model vector of closures ``{role: (code, parameters)}`` (other roles absent)
    and term flags."""
    codes = np.full(_R, float(ABSENT))
    blocks = [np.zeros(0)] * _R
    for role, (code, par) in closures.items():
        k = ROLES.index(role)
        codes[k] = code
        blocks[k] = np.asarray(par, dtype=float)
    offsets = np.concatenate([[0], np.cumsum([b.size for b in blocks])]).astype(float)
    customised = float(np.any((codes < 0) & (codes != ABSENT)))
    return np.concatenate([[restitution, nu_max], codes, offsets,
                           [customised, float(frictional_heating)], *blocks])


@njit(cache=True)
def closure_parameters(model, role):
    """The parameters of ``role``'s closure (a view of the model vector)."""
    lo = int(model[2 + _R + role])
    hi = int(model[3 + _R + role])
    return model[HEADER + lo:HEADER + hi]


@njit(cache=True, inline="always")
def _builtin(model, nu, gap):
    """:func:`local` of a model whose closures are all registered ones."""
    e, nu_max = model[0], model[1]
    h, at = HEADER, 2 + _R
    o0, o1, o2, o3 = int(model[at]), int(model[at + 1]), int(model[at + 2]), int(model[at + 3])
    o4, o5, o6 = int(model[at + 4]), int(model[at + 5]), int(model[at + 6])
    g0 = dispatch.radial_g0(int(model[2 + RADIAL]), nu, gap, nu_max, model[h + o0:h + o1])
    code = int(model[2 + FRICTIONAL_PRESSURE])
    p_f = 0.0 if code == ABSENT else dispatch.frictional_pressure(code, nu, gap,
                                                                 model[h + o5:h + o6])
    return (g0,
            dispatch.pressure_coefficient(int(model[2 + PRESSURE]), nu, e, g0,
                                          model[h + o1:h + o2]),
            dispatch.viscosity_coefficient(int(model[2 + VISCOSITY]), nu, e, g0,
                                           model[h + o2:h + o3]),
            dispatch.conductivity_coefficient(int(model[2 + CONDUCTIVITY]), nu, e, g0,
                                              model[h + o3:h + o4]),
            dispatch.dissipation_coefficient(int(model[2 + DISSIPATION]), nu, e, g0,
                                             model[h + o4:h + o5]),
            p_f)


@njit(cache=True)
def _with_custom(model, fns, nu, gap):
    """:func:`local` of a model with a user's closure: its compiled function is called
    where the role's code is CUSTOM, the registered ones are dispatched."""
    e, nu_max = model[0], model[1]
    f = functions(fns)
    out = np.empty(6)
    for k in (RADIAL, PRESSURE, VISCOSITY, CONDUCTIVITY, DISSIPATION, FRICTIONAL_PRESSURE):
        code = int(model[2 + k])
        par = closure_parameters(model, k)
        g0 = out[0]
        if code == ABSENT:
            value = 0.0
        elif code < 0:
            value = (f[2 * k](nu, gap, nu_max, par) if k == RADIAL else
                     f[2 * k](nu, gap, 0.0, par) if k == FRICTIONAL_PRESSURE else
                     f[2 * k](nu, e, g0, par))
        elif k == RADIAL:
            value = dispatch.radial_g0(code, nu, gap, nu_max, par)
        elif k == PRESSURE:
            value = dispatch.pressure_coefficient(code, nu, e, g0, par)
        elif k == VISCOSITY:
            value = dispatch.viscosity_coefficient(code, nu, e, g0, par)
        elif k == CONDUCTIVITY:
            value = dispatch.conductivity_coefficient(code, nu, e, g0, par)
        elif k == DISSIPATION:
            value = dispatch.dissipation_coefficient(code, nu, e, g0, par)
        else:
            value = dispatch.frictional_pressure(code, nu, gap, par)
        out[k] = value
    return out[0], out[1], out[2], out[3], out[4], out[5]


@njit(cache=True, inline="always")
def local(model, fns, nu, gap):
    """``(g0, F_p, F_mu, F_kappa, F_gamma, p_f)`` at volume fraction ``nu`` with packing
    gap ``nu_max - nu`` (given to full precision): p = rho T F_p + p_f, mu = rho d sqrt(T)
    F_mu, kappa = rho d sqrt(T) F_kappa, gamma = rho T^1.5 F_gamma / d."""
    if model[CUSTOMISED] != 0.0:
        return _with_custom(model, fns, nu, gap)
    return _builtin(model, nu, gap)


@njit(cache=True)
def frictional_heating(model):
    """1.0 where frictional work heats the material (a what-if switch), else 0.0."""
    return model[FRICTIONAL_HEATING]


@njit(cache=True)
def has_friction(model):
    """Whether the model carries a frictional viscosity."""
    return int(model[2 + FRICTIONAL_VISCOSITY]) != ABSENT


@njit(cache=True)
def frictional_viscosity(model, fns, p_f, rate):
    """mu_f(p_f, shear rate) [Pa s] and its derivative in the shear rate (0, 0 without
    friction)."""
    code = int(model[2 + FRICTIONAL_VISCOSITY])
    if code == ABSENT or p_f == 0.0:
        return 0.0, 0.0
    par = closure_parameters(model, FRICTIONAL_VISCOSITY)
    k = 2 * FRICTIONAL_VISCOSITY
    if code < 0:
        f = functions(fns)
        return f[k](p_f, rate, 0.0, par), f[k + 1](p_f, rate, 0.0, par)
    return (dispatch.frictional_viscosity(code, p_f, rate, par),
            dispatch.frictional_viscosity_slope(code, p_f, rate, par))


@njit(cache=True)
def mu_of_inertial(model, fns, inertial):
    """The friction coefficient mu(I) of a mu(I) model and its derivative dmu/dI."""
    code = int(model[2 + MU_I])
    par = closure_parameters(model, MU_I)
    k = 2 * MU_I
    if code < 0:
        f = functions(fns)
        return f[k](inertial, 0.0, 0.0, par), f[k + 1](inertial, 0.0, 0.0, par)
    return (dispatch.mu_of_inertial(code, inertial, par),
            dispatch.mu_of_inertial_slope(code, inertial, par))


@njit(cache=True)
def fluidity(model, p, rho, d, mu):
    """(g_loc, m) of a nonlocal model at stress ratio ``mu`` and pressure ``p``: the local
    fluidity [1/s] and the weight (A d / xi)^2 of the steady fluidity equation
    (A d)^2 lap g = m (g - g_loc); the nonlocal amplitude A is the closure's third
    parameter."""
    par = closure_parameters(model, NONLOCAL_FLUIDITY)
    scaled, m = dispatch.fluidity_pair(int(model[2 + NONLOCAL_FLUIDITY]), mu, par)
    return math.sqrt(p / rho) / d * scaled, m


@njit(cache=True)
def shear_rate_at_stress(stress, mu, p_f, extra, model, fns):
    """The shear rate x with ``(mu + extra + mu_f(p_f, x)) x = stress``: ``mu`` the
    kinetic-collisional viscosity, ``extra`` a linear term (a wall stencil's share of the
    slip). Without friction ``stress / (mu + extra)``; with it, |x| lies between
    |stress| / (mu + extra + mu_f(0)) and |stress| / (mu + extra) (mu_f falls with the
    shear rate's magnitude), and Newton's steps are safeguarded by bisection in log |x|
    (the plug's rates sit many decades below the flow's)."""
    return shear_rate_from(stress, mu, p_f, extra, math.nan, model, fns)


@njit(cache=True)
def shear_rate_from(stress, mu, p_f, extra, start, model, fns):
    """:func:`shear_rate_at_stress` with Newton started at the rate ``start`` where it lies
    in the bracket (a nearby solution's: fewer steps)."""
    lin = mu + extra
    if not has_friction(model) or p_f == 0.0 or stress == 0.0:
        return stress / lin
    target = abs(stress)
    lo = target / (lin + frictional_viscosity(model, fns, p_f, 0.0)[0])
    hi = target / lin if lin > 0.0 else math.inf
    x = abs(start)
    if not lo < x < hi:
        x = lo if hi == math.inf else math.sqrt(lo * hi)
    for _ in range(200):
        mf, dmf = frictional_viscosity(model, fns, p_f, x)
        x, lo, hi, done = bracketed_newton(x, (lin + mf) * x - target, lin + mf + x * dmf,
                                           lo, hi, True)
        if done:
            break
    return math.copysign(x, stress)


@njit(cache=True)
def bracketed_newton(x, f, slope, lo, hi, geometric):
    """One step of Newton's method on an increasing function, safeguarded by its bracket
    [lo, hi]: ``(next x, lo, hi, done)`` from the value ``f`` and ``slope`` at x (a step
    leaving the bracket bisects it, in log x where ``geometric``)."""
    if f == 0.0:
        return x, lo, hi, True
    if f > 0.0:
        hi = x
    else:
        lo = x
    if hi - lo <= 1e-15 * abs(hi):
        return x, lo, hi, True
    step = x - f / slope if slope > 0.0 else math.nan
    if lo < step < hi:
        return step, lo, hi, False
    if not geometric:
        return 0.5 * (lo + hi), lo, hi, False
    return (math.sqrt(lo * hi) if hi < math.inf else 2.0 * lo), lo, hi, False


@njit(cache=True)
def stress_slope(mu, p_f, rate, model, fns):
    """d tau / d shear rate of tau = (mu + mu_f(p_f, rate)) rate."""
    mf, dmf = frictional_viscosity(model, fns, p_f, rate)
    return mu + mf + rate * dmf


@njit(cache=True)
def jj_slip_coefficient(specularity, rho, nu, g0, sqrt_t, nu_max):
    """k of the Johnson-Jackson partial-slip condition |tau_w| = k |u_slip| [Pa s/m]."""
    return JJ_FACTOR * specularity * rho * nu * g0 * sqrt_t / (6.0 * nu_max)


@njit(cache=True)
def jj_wall_dissipation(loss, rho, nu, g0, t, nu_max):
    """The wall's collisional dissipation of the Johnson-Jackson energy condition [W/m^2]
    (``loss`` = 1 - e_w^2)."""
    return JJ_FACTOR * loss * rho * nu * g0 * t * math.sqrt(t) / (4.0 * nu_max)


@njit(cache=True)
def jj_heat_flux(specularity, loss, rho, nu, g0, t, nu_max, u_slip):
    """Heat flux from a Johnson-Jackson wall into the material: slip heating minus wall
    dissipation [W/m^2]."""
    k = jj_slip_coefficient(specularity, rho, nu, g0, math.sqrt(t), nu_max)
    return k * u_slip * u_slip - jj_wall_dissipation(loss, rho, nu, g0, t, nu_max)


@njit(cache=True)
def logistic(z, upper):
    """``(x, upper - x)`` for z = logit(x / upper), each to full precision."""
    q = math.exp(-abs(z))
    small, large = upper * q / (1.0 + q), upper / (1.0 + q)
    return (large, small) if z > 0.0 else (small, large)


@njit(cache=True)
def logit(x, rest):
    """z = log(x / (upper - x)) from x and ``rest`` = upper - x."""
    return math.log(x / rest)


@njit(cache=True)
def log_extrapolate(t0, t1):
    """The wall value of a positive field whose log is extrapolated linearly from the
    first two cell centres (t0 next to the wall)."""
    return t0 * math.sqrt(t0 / t1)


@njit(cache=True)
def logit_extrapolate(nu0, gap0, nu1, gap1, nu_max):
    """Wall fraction and packing gap, logit(nu/nu_max) extrapolated like
    :func:`log_extrapolate`."""
    return logistic(1.5 * logit(nu0, gap0) - 0.5 * logit(nu1, gap1), nu_max)


@njit(cache=True)
def fraction_at_pressure(model, fns, rho, t, target):
    """``(nu, nu_max - nu)`` with p(nu, T) = rho T F_p + p_f = target, by bisection on
    logit(nu / nu_max) (p increases with nu)."""
    nu_max = model[1]
    lo, hi = -40.0, 40.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        nu, gap = logistic(mid, nu_max)
        c = local(model, fns, nu, gap)
        if rho * t * c[1] + c[5] > target:
            hi = mid
        else:
            lo = mid
        if hi - lo < 1e-13 * max(1.0, abs(mid)):
            break
    return logistic(0.5 * (lo + hi), nu_max)


@njit(cache=True)
def to_x(y, kinds, scale, upper, x, dxdy):
    """Field values x(y) and dx/dy of the unknowns ``y`` (rows: fields); rows of ``x``
    beyond those of ``y`` receive ``upper - x`` of the logit fields in order, to full
    precision (kernels that take complements use them)."""
    nf, nc = y.shape
    extra = nf
    for f in range(nf):
        for i in range(nc):
            if kinds[f] == IDENTITY:
                x[f, i] = scale[f] * y[f, i]
                dxdy[f, i] = scale[f]
            elif kinds[f] == LOG:
                x[f, i] = math.exp(y[f, i])
                dxdy[f, i] = x[f, i]
            else:
                x[f, i], rest = logistic(y[f, i], upper[f])
                dxdy[f, i] = x[f, i] * rest / upper[f]
                if extra < x.shape[0]:
                    x[extra, i] = rest
        if kinds[f] == LOGIT and extra < x.shape[0]:
            extra += 1


@njit(cache=True)
def to_y(x, kinds, scale, upper, y):
    """The unknowns y of field values ``x`` (the inverse of :func:`to_x`)."""
    nf, nc = y.shape
    for f in range(nf):
        for i in range(nc):
            if kinds[f] == IDENTITY:
                y[f, i] = x[f, i] / scale[f]
            elif kinds[f] == LOG:
                y[f, i] = math.log(x[f, i])
            else:
                y[f, i] = logit(x[f, i], upper[f] - x[f, i])


@njit(cache=True)
def kinetic_pressure(rho, t, f_p, p_f):
    """p = rho_s T F_p + p_f [Pa] of a kinetic model (coefficients of :func:`local`)."""
    return rho * t * f_p + p_f


@njit(cache=True)
def hydrostatic_pressure(p_top, rho, fraction, g, depth):
    """p = p_top + rho_s phi g depth [Pa]: a column of constant solids fraction ``fraction``
    at ``depth`` below a lid that carries ``p_top``."""
    return p_top + rho * fraction * g * depth


@njit(cache=True)
def inertial_number(rate, diameter, rho, pressure):
    """I = |shear rate| d / sqrt(p / rho_s) (scalars or arrays)."""
    return np.abs(rate) * diameter / np.sqrt(pressure / rho)


@njit(cache=True)
def mu_i_viscosity(model, fns, pressure, rate, diameter, rho, reg):
    """The regularised mu(I) viscosity eta = mu(I) p / sqrt(rate^2 + reg^2) [Pa s] and its
    derivative in ``rate`` (the shear-rate magnitude, >= 0; ``reg`` [1/s] > 0 bounds eta by
    mu_s p / reg where the material is nearly at rest: the stress eta rate tends to the
    Coulomb value mu(I) p for rate >> reg)."""
    big = math.sqrt(rate * rate + reg * reg)
    scale = diameter / math.sqrt(pressure / rho)
    mu, dmu = mu_of_inertial(model, fns, rate * scale)
    eta = mu * pressure / big
    return eta, (dmu * scale * pressure - eta * rate / big) / big


@njit(cache=True)
def shear_rate_at_stress_across(stress, mu, p_f, extra, across, model, fns):
    """:func:`shear_rate_at_stress` on a face of an (r, z) cell that also carries the rate
    ``across`` in the other direction: the frictional viscosity sees the magnitude
    sqrt(x^2 + across^2). The left side stays increasing in |x| (mu_f x falls slower than
    1/x), so the same bracket and safeguarded Newton steps (in log |x|) apply."""
    lin = mu + extra
    if not has_friction(model) or p_f == 0.0 or stress == 0.0:
        return stress / lin
    target = abs(stress)
    lo = target / (lin + frictional_viscosity(model, fns, p_f, abs(across))[0])
    hi = target / lin if lin > 0.0 else math.inf
    x = lo if hi == math.inf else math.sqrt(lo * hi)
    for _ in range(200):
        size = math.sqrt(x * x + across * across)
        mf, dmf = frictional_viscosity(model, fns, p_f, size)
        x, lo, hi, done = bracketed_newton(x, (lin + mf) * x - target,
                                           lin + mf + x * x * dmf / size, lo, hi, True)
        if done:
            break
    return math.copysign(x, stress)
