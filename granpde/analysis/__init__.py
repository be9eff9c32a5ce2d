"""Layer 6: solutions, regimes, fits and reports."""

from .couette import CouetteSolution, solve_couette
from .regimes import (
    REGIMES,
    Fit,
    Profile,
    RegimeAnalysis,
    RegimeThresholds,
    analyze,
    as_profile,
    classify,
    decay_length,
    fit_decay_length,
    fit_power_law,
    fluctuation_exponent,
    inertial_number,
    regime_fractions,
    stress_exponent,
    stress_sweep,
)

__all__ = [
    "REGIMES",
    "CouetteSolution",
    "Fit",
    "Profile",
    "RegimeAnalysis",
    "RegimeThresholds",
    "analyze",
    "as_profile",
    "classify",
    "decay_length",
    "fit_decay_length",
    "fit_power_law",
    "fluctuation_exponent",
    "inertial_number",
    "regime_fractions",
    "solve_couette",
    "stress_exponent",
    "stress_sweep",
]
