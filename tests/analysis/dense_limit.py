r"""The planar dense-limit solution (docs/physics/exact.rst) [R] [V-calc], as test data.

With y the distance from the moving wall, x = (β-1)(y + y0)/ℓ and m = (2β-1)/(β-1):

* √T = w_max cosh(x)^(-1/(β-1));
* the shear rate, ∝ T^(β-1/2) at uniform p and σ, is γ̇_max cosh(x)^(-m);
* u(y) = ∫_y^∞ γ̇ dy' = γ̇_max ℓ/(β-1) · 2^m e^(-m x)/m · 2F1(m, m/2; 1 + m/2; -e^(-2x))
  (substitute t = e^(-2s) in ∫ cosh(s)^(-m) ds).

The tail of √T decays over ℓ, that of u and γ̇ over ℓ/(2β-1), and
√T ∝ γ̇^(1/(2β-1)) holds exactly at every point.
"""

import numpy as np
from scipy.special import hyp2f1

from granpde.analysis import Profile


def planar_profiles(beta: float, ell: float, y0: float, y: np.ndarray):
    """Dimensionless (√T/w_max, γ̇/γ̇_max, u/γ̇_max) at distances ``y`` (units of ℓ's)."""
    k = beta - 1.0
    m = (2.0 * beta - 1.0) / k
    x = k * (y + y0) / ell
    w = np.cosh(x) ** (-1.0 / k)
    g = np.cosh(x) ** (-m)
    u = ell / k * 2.0**m * np.exp(-m * x) / m * hyp2f1(m, m / 2.0, 1.0 + m / 2.0, -np.exp(-2.0 * x))
    return w, g, u


def planar_profile(beta: float = 1.75, ell: float = 2.4, y0: float = 0.0, *, cells: int = 400,
                   width: float = 60.0, speed: float = 1.0) -> Profile:
    """A :class:`Profile` of the §6.3 solution, in grain diameters d = 2 mm, ρ_s = 2500.

    The pressure is uniform and ν = ν_c - ρ_s c_p T / p with ν_c = 0.63, c_p = 1,
    scaled so that ν = 0.55 at the wall.
    """
    d, rho, nu_c = 2e-3, 2500.0, 0.63
    y = (np.arange(cells) + 0.5) * width / cells
    w, g, u = planar_profiles(beta, ell, y0, y)
    u0 = planar_profiles(beta, ell, y0, np.zeros(1))[2][0]
    scale = speed / (u0 * d)  # shear rate [1/s] per unit of g; u(0) = speed
    temperature = (0.3 * speed * w) ** 2
    pressure = rho * temperature[0] / (nu_c - 0.55)
    return Profile(
        y * d, u * d * scale, temperature, -g * scale,
        diameter=d, density=rho, speed=speed,
        nu=nu_c - rho * temperature / pressure, pressure=np.full(cells, pressure),
        wall=0.0, far_wall=width * d, geometry="planar",
    )
