"""Layer 6: solutions, regimes, fits and reports.

Names are imported on first use, so that solving a scene does not pay for the
fitting and plotting libraries (scipy.stats, matplotlib) it does not need.
"""

from __future__ import annotations

import importlib

_WHERE = {
    "CouetteSolution": "couette",
    "solve_couette": "couette",
    **dict.fromkeys(
        ("REGIMES", "Fit", "Profile", "RegimeAnalysis", "RegimeThresholds", "analyze",
         "as_profile", "classify", "decay_length", "fit_decay_length", "fit_power_law",
         "fluctuation_exponent", "inertial_number", "regime_fractions", "stress_exponent",
         "stress_sweep"),
        "regimes"),
}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
    msg = f"module {__name__!r} has no attribute {name!r}"
    raise AttributeError(msg)


def __dir__():
    return __all__
