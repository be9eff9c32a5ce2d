"""
A user-defined closure, checked and run
=======================================

Context: granpde's closures are plain numba-compilable functions, so a new one is a few
lines of Python. This script writes its own radial distribution function, the simple
pole g0 = 1/(1 - nu/nu_max) (a candidate for the g of Bocquet et al., :ref:`physics-radial`),
wraps it with ``custom_closure``, runs the limiting-case checks of
``granpde.check_closure`` on it (and on a deliberately wrong variant, which they
reject), builds a KTGF model with it and solves the Couette cell, against the built-in
Sinclair-Jackson g0, whose pole is three times stronger. A softer g0 means fewer
collisions: the same fill carries less stress, in the ratio that homogeneous shear
predicts, while the Bagnold scaling of the fill-confined cell is unchanged.

Equations: user g0 = nu_max/(nu_max - nu); built-in g0 = [1 - (nu/nu_max)^(1/3)]^-1
~ 3 nu_max/(nu_max - nu); homogeneous shear tau* = F_mu^(3/2)/F_gamma^(1/2)
(:ref:`physics-homogeneous-shear`), so tau_user/tau_SJ ~ tau*_user(fill)/tau*_SJ(fill).

Expected runtime: ~15 s on 2 cores.

Reference: granpde physics reference, :ref:`physics-radial`,
:ref:`physics-homogeneous-shear`;
granpde.closures.custom_closure and granpde.testing.check_closure.
"""

import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import NullFormatter, ScalarFormatter

from granpde import SimpleShear, check_closure, models, solve_simple_shear
from granpde.analysis import regimes
from granpde.analysis.couette import solve_couette
from granpde.closures import custom_closure
from granpde.scenes.couette import Couette

OUT = Path(os.environ.get("GRANPDE_GALLERY_OUT", Path(__file__).resolve().parent / "output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% Parameters
NU_MAX = 0.63
FILL = 0.5
SPEEDS = (0.3, 1.0, 3.0)  # inner wall speed [m/s]
REF = 1  # index of the speed of the profiles and the stress ratio
DIAMETER, DENSITY = 2e-3, 2500.0  # m, kg/m^3
CELLS = 60


def simple_pole(nu, nu_max, par):
    """g0 = 1/(1 - nu/nu_max), written so that it stays accurate next to the pole."""
    return nu_max / (nu_max - nu)


def wrong_pole(nu, nu_max, par):
    """A typo'd variant (+ for -): no pole, and g0 falls with nu."""
    return nu_max / (nu_max + nu)


# %% Scene
def cell(model, speed):
    """A gap of 10 d (50-70 mm), fill 0.5, no-slip adiabatic walls."""
    return Couette(model, r_inner=0.05, r_outer=0.07, wall_speed=speed, diameter=DIAMETER,
                   density=DENSITY, fill=FILL, cells=CELLS)


# %% Model
mine = custom_closure("radial", simple_pole, name="simple_pole",
                      reference="1/(1 - nu/nu_max), a candidate g0 of Bocquet et al. [M]")
report = check_closure(mine, nu_max=NU_MAX, divergence_exponent=-1.0)
print(report)
wrong = check_closure(wrong_pole, "radial", nu_max=NU_MAX, divergence_exponent=-1.0)
print(wrong)
family = {"user simple pole": models.ktgf(nu_max=NU_MAX, radial=mine),
          "built-in Sinclair-Jackson": models.ktgf(nu_max=NU_MAX)}

# %% Solve
sols = {}
for name, model in family.items():
    previous = None
    for speed in SPEEDS:
        previous = sols[name, speed] = solve_couette(cell(model, speed), initial=previous)
homog = {name: solve_simple_shear(SimpleShear(m, FILL, 1.0, DIAMETER, DENSITY))
         for name, m in family.items()}

# %% Analysis
user, builtin = family
# 1. the checks pass for the closure and catch the typo
assert report.passed, report
assert {c.name for c in wrong.failures} == {"monotonic", "divergence"}, wrong
# 2. the user pole is a third of Sinclair-Jackson's next to packing, and softer everywhere
nus = np.linspace(0.01, NU_MAX * (1 - 1e-6), 200)
g_user = family[user].coefficients(nus)["g0"]
g_sj = family[builtin].coefficients(nus)["g0"]
assert np.all(g_user < g_sj)
assert abs(g_user[-1] / g_sj[-1] - 1 / 3) < 1e-5, g_user[-1] / g_sj[-1]
# 3. fewer collisions: the same fill carries less stress, in the homogeneous-shear ratio
tau = {name: np.array([sols[name, v].shear_stress_inner for v in SPEEDS]) for name in family}
ratio = tau[user][REF] / tau[builtin][REF]
predicted = homog[user].shear_stress_scaled / homog[builtin].shear_stress_scaled
assert ratio < 0.6, ratio
assert abs(ratio / predicted - 1) < 0.2, (ratio, predicted)
# 4. whatever the g0, a fill-confined KTGF cell is Bagnold: tau ~ V^2
n = {name: regimes.stress_exponent(SPEEDS, tau[name]).value for name in family}
assert all(abs(v - 2) < 0.01 for v in n.values()), n

fig, axes = plt.subplots(1, 4, figsize=(17, 4.4), layout="constrained")
ax = axes[0]
show = nus <= 0.62
ax.semilogy(nus[show], g_user[show], "C1", label="user: $1/(1-\\nu/\\nu_{max})$")
ax.semilogy(nus[show], g_sj[show], "C0", label="built-in: Sinclair-Jackson")
ax.axvline(FILL, color="grey", ls="--", label=f"cell fill {FILL:g}")
ax.set_xlabel(r"solids fraction $\nu$ [-]")
ax.set_ylabel(r"radial distribution $g_0$ [-]")
ax.set_title("check_closure(user g0): " + ("all checks passed" if report.passed else "FAILED"),
             fontsize=10)
ax.legend(fontsize=8)
for name, color in ((user, "C1"), (builtin, "C0")):
    sol = sols[name, SPEEDS[REF]]
    axes[1].plot(sol.distance, sol.u_theta / SPEEDS[REF], color=color, label=name)
    axes[2].semilogy(sol.distance, np.sqrt(sol.temperature) / SPEEDS[REF], color=color,
                     label=name)
    axes[3].loglog(SPEEDS, tau[name], "o-", color=color, label=f"{name}: n = {n[name]:.3f}")
axes[1].set_ylabel(r"$u_\theta/V$ [-]")
axes[2].set_ylabel(r"$\sqrt{T}/V$ [-]")
for ax in axes[1:3]:
    ax.set_xlabel("distance from the moving wall [d]")
    ax.legend(fontsize=8)
axes[1].set_title(f"velocity at V = {SPEEDS[REF]:g} m/s, fill {FILL:g}", fontsize=10)
axes[2].set_title("fluctuations: fewer collisions, hotter", fontsize=10)
axes[3].set_xlabel("inner wall speed V [m/s]")
axes[3].set_ylabel(r"inner-wall shear stress $|\tau_{r\theta}|$ [Pa]")
axes[3].set_title(f"stress ratio {ratio:.3f} (homogeneous shear: {predicted:.3f})",
                  fontsize=10)
axes[3].set_xticks(SPEEDS, [f"{v:g}" for v in SPEEDS])
axes[3].xaxis.set_minor_formatter(NullFormatter())
axes[2].yaxis.set_major_formatter(ScalarFormatter())
axes[2].yaxis.set_minor_formatter(ScalarFormatter())
axes[3].legend(fontsize=8)
fig.suptitle("a user-defined radial distribution function in the KTGF Couette cell "
             f"(gap 10 d, d = {DIAMETER * 1e3:g} mm)")
path = OUT / "user_closure.png"
fig.savefig(path, dpi=110)
plt.close(fig)

print("check_closure: the user closure passes; the typo fails "
      f"{sorted(c.name for c in wrong.failures)}")
print(f"inner-wall stress at V = {SPEEDS[REF]:g} m/s: user {tau[user][REF]:.4g} Pa, "
      f"built-in {tau[builtin][REF]:.4g} Pa, ratio {ratio:.3f} (homogeneous shear {predicted:.3f})")
print("Bagnold exponents: " + ", ".join(f"{k} {v:.4f}" for k, v in n.items()))
print(f"wrote {path}")

# sphinx_gallery_thumbnail_path = "../gallery/images/user_closure.png"
