r"""Order-of-magnitude scales of a split-bottom shear band of width W.

For the error-function profile :math:`\omega/\Omega = \tfrac12 + \tfrac12\,
\mathrm{erf}((r - R_c)/W)` the largest shear rate is
:math:`\dot\gamma_{max} = r\Omega/(\sqrt\pi W)` (at the centre, r = R_c). With the
hydrostatic pressure :math:`p = \phi\rho_s g\,\mathrm{depth}` the inertial number is
:math:`I = \dot\gamma d/\sqrt{p/\rho_s}`, and the nonlocal fluidity model's
cooperativity length at the stress ratio of the local law,
:math:`\mu - \mu_s = bI`, is :math:`\xi = A d/\sqrt{bI}`. The ratio :math:`\xi/W`
says whether nonlocality can set the width: the band is as wide as a cooperativity
length where it is of order one. The defaults are Fenistein & van Hecke's cell
(Omega = 0.16 rad/s, d = 0.3 mm glass beads) and the glass-bead constants of the
nonlocal closure; W has to come from the user (the measured widths are not data
here).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._checks import check_positive, check_range
from ..closures.nonlocal_fluidity import GLASS_BEADS, PACKING_FRACTION

__all__ = ["BandScales", "band_scales"]


@dataclass(frozen=True)
class BandScales:
    """Scales at one depth of a band (SI units)."""

    shear_rate: float
    pressure: float
    inertial_number: float
    cooperativity_length: float
    width: float

    @property
    def length_ratio(self) -> float:
        """xi / W."""
        return self.cooperativity_length / self.width


def band_scales(width: float, *, fill: float = 0.03, radius: float = 0.085,
                depth_fraction: float = 0.5, omega: float = 0.16, diameter: float = 3e-4,
                density: float = 2450.0, packing_fraction: float = PACKING_FRACTION,
                gravity: float = 9.81, b: float = GLASS_BEADS[1],
                A: float = GLASS_BEADS[2]) -> BandScales:
    """Shear rate, inertial number and cooperativity length of a band of width ``width``.

    Args:
        width: erf width W [m].
        fill: fill height [m]; the scales are taken at ``depth_fraction * fill`` below
            the surface, at radius ``radius`` [m].
        omega: rotation rate [rad/s]; diameter [m]; density [kg/m^3]; gravity [m/s^2].
        packing_fraction: of the pressure load, in (0, 1).
        b, A: constants of the local law and of the cooperativity length.
    """
    values = {name: float(check_positive(name, v)) for name, v in dict(
        width=width, fill=fill, radius=radius, omega=omega, diameter=diameter, density=density,
        gravity=gravity, b=b, A=A).items()}
    fraction = float(check_range("depth_fraction", depth_fraction, 0.0, 1.0, low_open=True))
    phi = float(check_range("packing_fraction", packing_fraction, 0.0, 1.0, low_open=True,
                            high_open=True))
    rate = values["radius"] * values["omega"] / (math.sqrt(math.pi) * values["width"])
    pressure = phi * values["density"] * values["gravity"] * fraction * values["fill"]
    inertial = rate * values["diameter"] / math.sqrt(pressure / values["density"])
    xi = values["A"] * values["diameter"] / math.sqrt(values["b"] * inertial)
    return BandScales(rate, pressure, inertial, xi, values["width"])
