r"""Shear zones of a split-bottom cell from the angular velocity field omega(r, z).

The measured surface profiles of Fenistein & van Hecke (Nature 425, 256, 2003) collapse
onto an error function, :math:`\omega/\Omega = \tfrac12 + \tfrac12\,
\mathrm{erf}((r - R_c)/W)` (the rotating part outside, the resting part inside), which
defines the zone's centre :math:`R_c` and width :math:`W`. These functions take the
field on a grid (``r`` of the cell centres, ``z`` of the layers, ``ratio`` = omega/Omega
of shape (len(r), len(z)), the bottom at z[0] and the surface at z[-1]) and return:

* :func:`erf_fit`: R_c and W of a profile with standard errors (least squares);
* :func:`zone_width`: the distance between the 10 % and 90 % crossings (for the erf
  form :math:`2\,\mathrm{erfinv}(0.8)\,W \approx 1.81\,W`);
* :func:`band_trajectory`: where omega/Omega = 1/2 in each layer (the band's path
  through the depth);
* :func:`strain_rate_path`: the radius of the largest strain rate r |d omega/dr| in
  each layer;
* :func:`rate_change`: the largest change of the normalised profile between two
  driving rates (rate independence: 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import curve_fit
from scipy.special import erf, erfinv

#: the 10-90 % width of an erf profile in units of its W
ERF_ZONE = 2.0 * float(erfinv(0.8))


@dataclass(frozen=True)
class ErfFit:
    """An error-function fit: centre and width [m] with standard errors, and the rms
    residual of omega/Omega."""

    centre: float
    width: float
    centre_error: float
    width_error: float
    rms: float

    def as_dict(self) -> dict:
        return {"centre": self.centre, "width": self.width,
                "centre_error": self.centre_error, "width_error": self.width_error,
                "rms": self.rms}


def _profile(r, centre, width):
    return 0.5 + 0.5 * erf((r - centre) / width)


def _check(r, ratio):
    r = np.asarray(r, dtype=float)
    ratio = np.asarray(ratio, dtype=float)
    if r.ndim != 1 or r.size < 4 or np.any(np.diff(r) <= 0):
        msg = "r must be at least four increasing radii"
        raise ValueError(msg)
    if ratio.shape[0] != r.size:
        msg = f"the profile has {ratio.shape[0]} values for {r.size} radii"
        raise ValueError(msg)
    return r, ratio


def erf_fit(r, ratio) -> ErfFit:
    """Fit omega/Omega(r) (one layer) with the error-function profile.

    Raises:
        ValueError: if the profile does not rise through 1/2 (no zone to fit).
    """
    r, ratio = _check(r, ratio)
    if not (ratio.min() < 0.5 < ratio.max()):
        msg = (f"omega/Omega spans [{ratio.min():.3g}, {ratio.max():.3g}]: no shear zone "
               "crossing 1/2 to fit")
        raise ValueError(msg)
    centre0 = float(np.interp(0.5, *_rising(r, ratio)))
    width0 = zone_width(r, ratio) / ERF_ZONE
    if not math.isfinite(width0):  # a zone cut off by a wall: no 10 % or 90 % crossing
        width0 = 0.25 * (r[-1] - r[0])
    width0 = max(width0, r[1] - r[0])
    (centre, width), cov = curve_fit(_profile, r, ratio, p0=(centre0, width0),
                                     bounds=((r[0] - (r[-1] - r[0]), 1e-12),
                                             (r[-1] + (r[-1] - r[0]), 10 * (r[-1] - r[0]))))
    errors = np.sqrt(np.diag(cov))
    rms = float(np.sqrt(np.mean((_profile(r, centre, width) - ratio) ** 2)))
    return ErfFit(float(centre), float(width), float(errors[0]), float(errors[1]), rms)


def _rising(r, ratio):
    """(ratio, r) ordered for interpolation in the ratio (made monotone)."""
    monotone = np.maximum.accumulate(ratio)
    keep = np.concatenate([[True], np.diff(monotone) > 0])
    return monotone[keep], r[keep]


def crossing(r, ratio, level: float) -> float:
    """The radius where omega/Omega first rises through ``level`` (NaN if it does not)."""
    r, ratio = _check(r, ratio)
    if not (ratio.min() <= level <= ratio.max()):
        return math.nan
    return float(np.interp(level, *_rising(r, ratio)))


def zone_width(r, ratio) -> float:
    """The distance between the 10 % and 90 % crossings of one layer's profile [m]."""
    return crossing(r, ratio, 0.9) - crossing(r, ratio, 0.1)


def band_trajectory(r, ratio) -> np.ndarray:
    """Where omega/Omega = 1/2 in each layer (``ratio`` of shape (len(r), len(z))); NaN
    in layers it does not cross."""
    r, ratio = _check(r, ratio)
    return np.array([crossing(r, ratio[:, j], 0.5) for j in range(ratio.shape[1])])


def strain_rate_path(r, ratio) -> np.ndarray:
    """The radius of the largest r |d omega/dr| in each layer (on the cell faces)."""
    r, ratio = _check(r, ratio)
    faces = 0.5 * (r[1:] + r[:-1])
    rate = faces[:, None] * np.abs(np.diff(ratio, axis=0)) / np.diff(r)[:, None]
    return faces[np.argmax(rate, axis=0)]


def rate_change(ratio_a, ratio_b) -> float:
    """The largest change of omega/Omega between two solutions of one scene at two
    driving rates (0: rate independent)."""
    a, b = np.asarray(ratio_a, dtype=float), np.asarray(ratio_b, dtype=float)
    if a.shape != b.shape:
        msg = f"the profiles differ in shape: {a.shape} and {b.shape}"
        raise ValueError(msg)
    return float(np.max(np.abs(a - b)))
