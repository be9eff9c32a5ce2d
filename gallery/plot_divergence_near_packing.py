"""
Divergences near random close packing
=====================================

Context: how fast the radial distribution function g0 and the transport coefficients
blow up as the solids fraction approaches random close packing nu_max decides whether
a model can jam and how it localises shear. Enskog-type kinetic theory with a
simple-pole g0 makes pressure, viscosity, conductivity and dissipation all diverge
like (nu_max - nu)^-1, so their ratios stay finite; the viscosity-divergence model of
Bocquet et al. lets only the shear viscosity diverge faster, like (nu_max - nu)^-beta.
This script plots g0 for the registered closures and the dimensionless coefficients
of KTGF and of the divergence model against the distance to packing on log-log axes,
fits the slopes, and checks them, together with the homogeneous-shear exponents that
follow from them.

Equations: g0 = [1 - (nu/nu_max)^(1/3)]^-1 ~ 3 nu_max/(nu_max - nu) (Sinclair-Jackson),
g0 = (1 - nu/nu_max)^(-2.5 nu_max) (Lun-Savage); F_mu ~ g0^beta (form B2);
homogeneous shear with eps = nu_max - nu: T* ~ eps^(1-beta), p* ~ eps^-beta,
tau* ~ eps^(-(3 beta - 1)/2), mu_eff ~ eps^(-(beta - 1)/2).

Expected runtime: ~20 s on 2 cores.

Reference: granpde physics reference, :ref:`physics-radial` (g0),
:ref:`physics-divergence-model`, :ref:`physics-packing`; Bocquet et al., PRE 65, 011307 (2001).
"""

import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from granpde import SimpleShear, check_closure, models, solve_simple_shear
from granpde.scenes.simple_shear import dense_limit_exponents

OUT = Path(os.environ.get("GRANPDE_GALLERY_OUT", Path(__file__).resolve().parent / "output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% Parameters
NU_MAX = 0.63
BETAS = (1.5, 1.75, 2.0)
EPS = NU_MAX * np.geomspace(1e-7, 0.5, 90)  # distance to packing nu_max - nu
FIT = (EPS >= NU_MAX * 1e-7) & (EPS <= NU_MAX * 1e-4)  # asymptotic window of the fits
TOL = 0.002  # tolerance on the fitted slopes
# expected slope of g0 against nu_max - nu (docs/physics/closures.rst, radial distribution)
RADIAL = {
    "sinclair_jackson": -1.0,
    "ding_gidaspow": -1.0,
    "torquato": -1.0,
    "lun_savage": -2.5 * NU_MAX,
    "ma_ahmadi": -0.67802,
    "carnahan_starling": 0.0,
}

# %% Scene
# no geometry: coefficients are evaluated at nu = nu_max - eps, and homogeneous shear
# (SimpleShear, d = 1 mm, rho_s = 2500 kg/m^3, 1/s) at the same fractions
nus = NU_MAX - EPS

# %% Model
radial_models = {name: models.ktgf(nu_max=NU_MAX, radial=name) for name in RADIAL}
ktgf = radial_models["sinclair_jackson"]
divergence = {beta: models.divergence(nu_max=NU_MAX, beta=beta) for beta in BETAS}

# %% Solve
g0 = {name: m.coefficients(nus)["g0"] for name, m in radial_models.items()}
coef_ktgf = ktgf.coefficients(nus)
coef_div = {beta: m.coefficients(nus) for beta, m in divergence.items()}
shear = {beta: [solve_simple_shear(SimpleShear(m, nu, 1.0, 1e-3, 2500.0)) for nu in nus]
         for beta, m in divergence.items()}
shear_ktgf = [solve_simple_shear(SimpleShear(ktgf, nu, 1.0, 1e-3, 2500.0)) for nu in nus]


# %% Analysis
def slope(values):
    """Fitted d ln(values) / d ln(nu_max - nu) on the asymptotic window."""
    return float(np.polyfit(np.log(EPS[FIT]), np.log(np.asarray(values)[FIT]), 1)[0])


found = {}
# 1. g0: simple poles, Lun-Savage's -2.5 nu_max, Ma-Ahmadi's -0.678, CS finite
for name, expected in RADIAL.items():
    found[f"g0 {name}"] = (slope(g0[name]), expected)
# the same number from granpde's closure checks (granpde.testing.check_closure)
report = check_closure("lun_savage", "radial", nu_max=NU_MAX, divergence_exponent=-2.5 * NU_MAX)
assert report.passed, report
# 2. Enskog (KTGF): every coefficient is a simple pole
for key in ("F_p", "F_mu", "F_kappa", "F_gamma"):
    found[f"KTGF {key}"] = (slope(coef_ktgf[key]), -1.0)
# 3. the divergence model: only the viscosity diverges faster, like eps^-beta
for beta, c in coef_div.items():
    found[f"divergence(beta={beta:g}) F_mu"] = (slope(c["F_mu"]), -beta)
    for key in ("F_p", "F_kappa", "F_gamma"):
        found[f"divergence(beta={beta:g}) {key}"] = (slope(c[key]), -1.0)
    found[f"divergence(beta={beta:g}) F_mu/F_kappa"] = (slope(c["F_mu"] / c["F_kappa"]),
                                                       1.0 - beta)
# 4. homogeneous shear: the exponents of docs/physics/exact.rst (homogeneous shear)
for beta, res in shear.items():
    for key, expected in dense_limit_exponents(beta).items():
        found[f"shear(beta={beta:g}) {key}"] = (slope([getattr(r, key) for r in res]), expected)
found["shear KTGF mu_eff"] = (slope([r.mu_eff for r in shear_ktgf]), 0.0)
bad = {k: v for k, v in found.items() if abs(v[0] - v[1]) > TOL}
assert not bad, bad



def fmt(value):
    """Signed, three decimals, no "-0.000"."""
    return f"{round(value, 3) + 0.0:+.3f}"


fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), layout="constrained")
x = EPS / NU_MAX
for i, name in enumerate(RADIAL):
    axes[0].loglog(x, g0[name], color=f"C{i}",
                   label=f"{name}: {fmt(found[f'g0 {name}'][0])} ({fmt(RADIAL[name])})")
axes[0].set_ylabel(r"radial distribution $g_0$ [-]")
axes[0].set_title(r"$g_0$: fitted slope (expected)", fontsize=10)
ax = axes[1]
ax.loglog(x, coef_ktgf["F_mu"], "k--", label=rf"KTGF $F_\mu$: {fmt(found['KTGF F_mu'][0])}")
c = coef_div[1.75]
for key, tex, ls in (("F_p", "p", "-"), ("F_kappa", r"\kappa", "-."),
                    ("F_gamma", r"\gamma", ":")):
    ax.loglog(x, c[key], "C7", ls=ls,
              label=f"divergence $F_{tex}$: {fmt(found[f'divergence(beta=1.75) {key}'][0])}")
for i, beta in enumerate(BETAS):
    ax.loglog(x, coef_div[beta]["F_mu"], color=f"C{i}",
              label=rf"divergence $F_\mu$, $\beta$ = {beta:g}: "
                    f"{fmt(found[f'divergence(beta={beta:g}) F_mu'][0])}")
ax.set_ylabel("dimensionless coefficient [-]")
ax.set_title(r"coefficients ($p=\rho_s T F_p$, $\mu=\rho_s d\sqrt{T} F_\mu$, ...): "
             "fitted slopes", fontsize=10)
ax = axes[2]
labels = {"temperature_scaled": r"$T/(d\dot\gamma)^2$", "pressure_scaled": r"$p^*$",
          "shear_stress_scaled": r"$\tau^*$", "mu_eff": r"$\mu_{eff}$"}
for i, (key, label) in enumerate(labels.items()):
    n, expected = found[f"shear(beta=1.75) {key}"]
    ax.loglog(x, [getattr(r, key) for r in shear[1.75]], color=f"C{i}",
              label=f"{label}: {fmt(n)} ({fmt(expected)})")
ax.loglog(x, [r.mu_eff for r in shear_ktgf], "k--",
          label=rf"KTGF $\mu_{{eff}}$: {fmt(found['shear KTGF mu_eff'][0])} (+0.000)")
ax.set_ylabel("scaled homogeneous-shear quantity [-]")
ax.set_title(r"homogeneous shear, $\beta$ = 1.75: fitted slope (expected)", fontsize=10)
for ax in axes:
    ax.set_xlabel(r"distance to packing $(\nu_{max}-\nu)/\nu_{max}$ [-]")
    ax.axvspan(x[FIT].min(), x[FIT].max(), color="grey", alpha=0.12, lw=0)
    ax.legend(fontsize=7, loc="upper right")
fig.suptitle(rf"divergence near random close packing, $\nu_{{max}}$ = {NU_MAX:g}, e = 0.9 "
             "(grey band: window of the slope fits)")
path = OUT / "divergence_near_packing.png"
fig.savefig(path, dpi=110)
plt.close(fig)

worst = max(found, key=lambda k: abs(found[k][0] - found[k][1]))
print(f"{len(found)} slopes checked against the physics reference to within {TOL:g}; "
      f"worst {worst}: {found[worst][0]:+.4f} vs {found[worst][1]:+.4f}")
for beta in BETAS:
    print(f"beta = {beta:g}: F_mu slope {found[f'divergence(beta={beta:g}) F_mu'][0]:+.4f}, "
          f"mu_eff slope {found[f'shear(beta={beta:g}) mu_eff'][0]:+.4f} "
          f"(expected {-(beta - 1) / 2:+.4f})")
print(f"wrote {path}")

# sphinx_gallery_thumbnail_path = "../gallery/images/divergence_near_packing.png"
