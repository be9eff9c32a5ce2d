"""Dispatch on the stable closure codes: one compiled function per family.

Kernels receive a closure's code and parameters as run-time data and call the
functions here, so one compilation serves every registered closure and every
parameter value. Each function returns NaN for a code it does not know (a
user's closure, code :data:`~granpde.closures._registry.CUSTOM`, is called
through its compiled function instead: :mod:`granpde.closures.runtime`).
Registering a closure means adding its branch here; a test checks every
registered code against the closure's own function.
"""

from __future__ import annotations

import math

from numba import njit

from . import (
    conductivity,
    dissipation,
    divergence,
    friction,
    mu_i,
    nonlocal_fluidity,
    pressure,
    radial,
    viscosity,
)


@njit(cache=True, inline="always")
def radial_g0(code, nu, gap, nu_max, par):
    """g0 (the packing gap ``nu_max - nu`` given to full precision)."""
    if code == 0:
        return radial.carnahan_starling(nu, nu_max, par)
    if code == 1:
        return radial.lun_savage_gap(nu, gap, nu_max, par)
    if code == 2:
        return radial.sinclair_jackson_gap(nu, gap, nu_max, par)
    if code == 3:
        return radial.ding_gidaspow_gap(nu, gap, nu_max, par)
    if code == 4:
        return radial.ma_ahmadi_gap(nu, gap, nu_max, par)
    if code == 5:
        return radial.torquato_gap(nu, gap, nu_max, par)
    return math.nan


@njit(cache=True, inline="always")
def pressure_coefficient(code, nu, e, g0, par):
    if code == 0:
        return pressure.lun(nu, e, g0, par)
    if code == 1:
        return pressure.syamlal_rogers_obrien(nu, e, g0, par)
    return math.nan


@njit(cache=True, inline="always")
def viscosity_coefficient(code, nu, e, g0, par):
    if code == 0:
        return viscosity.gidaspow(nu, e, g0, par)
    if code == 1:
        return viscosity.lun(nu, e, g0, par)
    if code == 2:
        return viscosity.syamlal_obrien(nu, e, g0, par)
    if code == 3:
        return divergence.bocquet_b1(nu, e, g0, par)
    if code == 4:
        return divergence.bocquet_b2(nu, e, g0, par)
    if code == 5:
        return divergence.bocquet_b3(nu, e, g0, par)
    return math.nan


@njit(cache=True, inline="always")
def conductivity_coefficient(code, nu, e, g0, par):
    if code == 0:
        return conductivity.gidaspow(nu, e, g0, par)
    if code == 1:
        return conductivity.lun(nu, e, g0, par)
    return math.nan


@njit(cache=True, inline="always")
def dissipation_coefficient(code, nu, e, g0, par):
    if code == 0:
        return dissipation.lun(nu, e, g0, par)
    return math.nan


@njit(cache=True, inline="always")
def frictional_pressure(code, nu, gap, par):
    """p_f [Pa] (the packing gap given to full precision)."""
    if code == 0:
        return friction.johnson_jackson_gap(nu, gap, par)
    if code == 1:
        return friction.schaeffer(nu, par)
    if code == 2:
        return 0.0
    return math.nan


@njit(cache=True, inline="always")
def frictional_viscosity(code, p_f, rate, par):
    """mu_f [Pa s] of the frictional closure ``code`` (NaN for any other code: callers ask
    :func:`granpde.core.has_friction` first)."""
    if code == 0:
        return friction.schaeffer_viscosity(p_f, rate, par)
    return math.nan


@njit(cache=True, inline="always")
def frictional_viscosity_slope(code, p_f, rate, par):
    """d mu_f / d shear rate."""
    if code == 0:
        return friction.schaeffer_viscosity_prime(p_f, rate, par)
    return math.nan


@njit(cache=True, inline="always")
def mu_of_inertial(code, inertial, par):
    if code == 0:
        return mu_i.jop_forterre_pouliquen(inertial, par)
    return math.nan


@njit(cache=True, inline="always")
def mu_of_inertial_slope(code, inertial, par):
    if code == 0:
        return mu_i.jop_forterre_pouliquen_prime(inertial, par)
    return math.nan


@njit(cache=True)
def fluidity_pair(code, mu, par):
    """(G, m) of a nonlocal fluidity closure: the dimensionless local fluidity and the
    weight (A d / xi)^2 at stress ratio mu."""
    if code == 0:
        return nonlocal_fluidity.henann_kamrin(mu, par)
    if code == 1:
        return nonlocal_fluidity.henann_kamrin_capped(mu, par)
    return math.nan, math.nan
