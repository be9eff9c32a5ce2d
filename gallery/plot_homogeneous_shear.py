"""
Homogeneous shear and Bagnold scaling
=====================================

Context: in uniform simple shear the kinetic-theory balance of shear heating and
collisional dissipation has an exact solution (:ref:`physics-homogeneous-shear`). Temperature and
stresses then scale with the shear rate as T ~ (d gamma_dot)^2 and
tau, p ~ rho_s d^2 gamma_dot^2 (Bagnold scaling) at every solids fraction, with
dimensionless prefactors set by the closures. This script plots those prefactors
and the effective friction mu_eff = tau/p against the solids fraction for several
radial distribution functions and for the viscosity-divergence model, checks the
values against the reference table of the same section, and shows how a frictional stress
breaks Bagnold scaling below the crossover shear rate.

Equations: T/(d gamma_dot)^2 = F_mu/F_gamma, tau/(rho_s d^2 gamma_dot^2) =
F_mu^(3/2)/F_gamma^(1/2), p/(rho_s d^2 gamma_dot^2) = F_p F_mu/F_gamma,
mu_eff = sqrt(F_mu F_gamma)/F_p; with friction tau = Bagnold + p_f sin(phi) and
gamma_x = sqrt(p_f sin(phi) / (rho_s d^2 tau*)).

Expected runtime: ~10 s on 2 cores.

Reference: granpde physics reference, :ref:`physics-homogeneous-shear` (table for
e = 0.9, dense limits, friction crossover);
Bagnold, Proc. R. Soc. A 225, 49 (1954).
"""

import math
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import ScalarFormatter

from granpde import SimpleShear, models, solve_simple_shear

OUT = Path(os.environ.get("GRANPDE_GALLERY_OUT", Path(__file__).resolve().parent / "output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% Parameters
DIAMETER = 1e-3  # m
DENSITY = 2500.0  # kg/m^3
RESTITUTION = 0.9
NUS = np.linspace(0.02, 0.62, 121)  # solids fractions of the curves
RATES = (0.1, 10.0, 1000.0)  # shear rates [1/s] of the Bagnold-collapse markers
# docs/physics/exact.rst, e = 0.9: T/(d g)^2 | tau/(rho d^2 g^2) | p/(rho d^2 g^2) | mu_eff
TABLE = {  # as printed, so each value carries its number of digits
    "CS + Gidaspow": {
        0.10: "7.052 0.3139 1.054 0.298", 0.30: "1.287 0.4188 1.477 0.284",
        0.50: "0.926 1.720 5.742 0.300", 0.55: "0.898 2.633 8.703 0.303",
        0.60: "0.878 4.167 13.66 0.305"},
    "CS + Lun": {
        0.10: "6.597 0.2840 0.986 0.288", 0.30: "1.210 0.3820 1.389 0.275",
        0.50: "0.883 1.602 5.477 0.293", 0.55: "0.858 2.460 8.318 0.296",
        0.60: "0.840 3.903 13.08 0.298"},
    "Sinclair-Jackson + Gidaspow": {
        0.10: "3.483 0.1823 0.637 0.286", 0.30: "1.049 0.5679 1.953 0.291",
        0.50: "0.877 3.562 11.67 0.305", 0.55: "0.860 7.014 22.81 0.307",
        0.60: "0.847 22.39 72.37 0.309"},
    "Lun-Savage + Gidaspow": {
        0.10: "6.973 0.3110 1.045 0.298", 0.30: "1.227 0.4358 1.530 0.285",
        0.50: "0.882 3.196 10.50 0.305", 0.55: "0.858 7.975 25.91 0.308",
        0.60: "0.844 43.45 140.2 0.310"},
}
DOUBLE_ROUNDED = {("Sinclair-Jackson + Gidaspow", 0.30, "1.953"),
                  ("Lun-Savage + Gidaspow", 0.50, "0.305")}
# friction crossover (docs/physics/exact.rst example: d = 3 mm, Fr = 0.05 Pa, phi = 28.5 deg)
FRICTION_DIAMETER = 3e-3  # m
CROSSOVER = {0.52: 2.4, 0.55: 10.7, 0.58: 42.0, 0.60: 140.0}  # nu: gamma_x [1/s]

# %% Scene
# homogeneous simple shear has no geometry: a SimpleShear scene is (model, nu, rate, d, rho)


def shear(model, nu, rate=1.0, diameter=DIAMETER):
    return solve_simple_shear(SimpleShear(model, nu, rate, diameter, DENSITY))


# %% Model
e = RESTITUTION
families = {
    "CS + Gidaspow": models.ktgf(restitution=e, radial="carnahan_starling"),
    "CS + Lun": models.ktgf(restitution=e, radial="carnahan_starling", viscosity="lun",
                            conductivity="lun"),
    "Sinclair-Jackson + Gidaspow": models.ktgf(restitution=e),
    "Lun-Savage + Gidaspow": models.ktgf(restitution=e, radial="lun_savage"),
    r"divergence B2, $\beta$ = 1.75": models.divergence(restitution=e, beta=1.75),
}
friction = models.ktgf_friction(restitution=e)

# %% Solve
curves = {name: [shear(m, nu) for nu in NUS] for name, m in families.items()}
markers = {name: {rate: [shear(m, nu, rate) for nu in NUS[::12]] for rate in RATES}
           for name, m in families.items()}
rates = np.geomspace(0.01, 1e4, 121)
flow = {nu: [shear(friction, nu, g, FRICTION_DIAMETER) for g in rates] for nu in CROSSOVER}

# %% Analysis
# 1. Bagnold collapse: the scaled values do not depend on the shear rate (to round-off)
spread = 0.0
for name in families:
    for res in zip(*markers[name].values(), strict=True):
        for key in ("temperature_scaled", "shear_stress_scaled", "pressure_scaled", "mu_eff"):
            vals = np.array([getattr(r, key) for r in res])
            spread = max(spread, float(np.ptp(vals) / np.mean(vals)))
assert spread < 1e-12, spread

# 2. the reference table, to its printed digits (half a unit of the last digit)
checked = 0
for name, rows in TABLE.items():
    for nu, printed in rows.items():
        r = shear(families[name], nu)
        got = (r.temperature_scaled, r.shear_stress_scaled, r.pressure_scaled, r.mu_eff)
        for g, text in zip(got, printed.split(), strict=True):
            half_unit = 0.5 * 10.0 ** -len(text.partition(".")[2])
            # two printed values were double-rounded (1.95249 -> 1.9525 -> 1.953 and
            # 0.304487 -> 0.3045 -> 0.305): for them the last digit may be one off
            tol = 2 * half_unit if (name, nu, text) in DOUBLE_ROUNDED else half_unit
            assert abs(g - float(text)) <= tol * (1 + 1e-9), (name, nu, g, text)
            checked += 1
sj = shear(families["Sinclair-Jackson + Gidaspow"], 0.5)

# 3. dense limit of KTGF: mu_eff -> sqrt(F_mu F_gamma)/F_p of the collisional parts
c_mu = 0.8 / math.sqrt(math.pi) + math.sqrt(math.pi) / 15.0  # Gidaspow, per nu^2 g0 (1+e)
mu_dense = math.sqrt(c_mu * (1 + e) * 12 * (1 - e * e) / math.sqrt(math.pi)) / (2 * (1 + e))
near = shear(families["Sinclair-Jackson + Gidaspow"], 0.63 * (1 - 1e-9))
assert abs(near.mu_eff - mu_dense) < 1e-6, (near.mu_eff, mu_dense)

# 4. friction: rate-independent stress p_f sin(phi) below the crossover, Bagnold above
for nu, gx in CROSSOVER.items():
    res = flow[nu]
    assert abs(res[0].crossover_shear_rate - gx) <= 0.05 * gx, (nu, res[0].crossover_shear_rate)
    tau = np.array([r.shear_stress for r in res])
    slope = np.gradient(np.log(tau), np.log(rates))
    low, high = rates < 0.03 * gx, rates > 30 * gx
    assert np.all(np.abs(slope[low]) < 0.01), (nu, slope[low].max())
    assert np.all(np.abs(slope[high] - 2) < 0.01), (nu, slope[high].min())

fig, axes = plt.subplots(2, 2, figsize=(11, 8.5), layout="constrained")
keys = (("temperature_scaled", r"$T/(d\dot\gamma)^2$ [-]"),
        ("shear_stress_scaled", r"$\tau/(\rho_s d^2\dot\gamma^2)$ [-]"),
        ("mu_eff", r"$\mu_{eff} = \tau/p$ [-]"))
symbols = dict(zip(RATES, ("o", "s", "^"), strict=True))
sizes = dict(zip(RATES, (8, 5.5, 3), strict=True))  # nested, so all three stay visible
for ax, (key, label) in zip(axes.flat, keys, strict=False):
    for i, name in enumerate(families):
        ax.plot(NUS, [getattr(r, key) for r in curves[name]], color=f"C{i}", label=name)
        for rate, res in markers[name].items():
            ax.plot(NUS[::12], [getattr(r, key) for r in res], symbols[rate], color=f"C{i}",
                    mfc="none", ms=sizes[rate])
    for rows in TABLE.values():
        pos = ("temperature_scaled", "shear_stress_scaled", "pressure_scaled", "mu_eff")
        ax.plot(list(rows), [float(v.split()[pos.index(key)]) for v in rows.values()], "k+",
                ms=8)
    ax.set_xlabel(r"solids fraction $\nu$ [-]")
    ax.set_ylabel(label)
axes[0, 0].set_yscale("log")
axes[0, 1].set_yscale("log")
dilute = NUS < 0.3
axes[0, 0].plot(NUS[dilute], 0.072 / NUS[dilute] ** 2, "k:",
                label=r"Lun dilute limit $0.072/\nu^2$")
axes[1, 0].axhline(mu_dense, color="grey", ls="--", label=f"KTGF dense limit {mu_dense:.4f}")
axes[1, 0].set_yscale("log")
axes[1, 0].set_ylim(0.25, 3.0)
axes[1, 0].yaxis.set_major_formatter(ScalarFormatter())
axes[1, 0].yaxis.set_minor_formatter(ScalarFormatter())
for rate, sym in symbols.items():
    axes[0, 1].plot([], [], sym, color="k", mfc="none", ms=sizes[rate],
                    label=rf"$\dot\gamma$ = {rate:g} 1/s")
axes[0, 1].plot([], [], "k+", label="reference table [V-calc]")
axes[0, 0].legend(fontsize=7)
axes[0, 1].legend(fontsize=7)
axes[1, 0].legend(fontsize=7)
axes[0, 0].set_title("granular temperature", fontsize=10)
axes[0, 1].set_title("shear stress (Bagnold prefactor)", fontsize=10)
axes[1, 0].set_title("effective friction", fontsize=10)
ax = axes[1, 1]
for i, (nu, res) in enumerate(flow.items()):
    ax.loglog(rates, [r.shear_stress for r in res], color=f"C{i}", label=rf"$\nu$ = {nu:g}")
    gx = res[0].crossover_shear_rate
    ax.loglog(gx, np.interp(gx, rates, [r.shear_stress for r in res]), "o", color=f"C{i}")
ax.plot([], [], "ko", label=r"crossover $\dot\gamma_\times$")
ax.set_xlabel(r"shear rate $\dot\gamma$ [1/s]")
ax.set_ylabel(r"shear stress $\tau$ [Pa]")
ax.set_title(f"KTGF + friction, d = {FRICTION_DIAMETER * 1e3:g} mm: Coulomb plateau, then "
             "Bagnold", fontsize=10)
ax.legend(fontsize=8)
fig.suptitle(f"homogeneous simple shear, e = {e:g}: lines nu-sweeps, open symbols three shear "
             "rates (Bagnold collapse)")
path = OUT / "homogeneous_shear.png"
fig.savefig(path, dpi=110)
plt.close(fig)

print(f"Bagnold collapse over shear rates {RATES} 1/s: max relative spread {spread:.1e}")
print(f"reference table: {checked} values agree to printed digits; nu = 0.5 "
      f"Sinclair-Jackson + Gidaspow: T* = {sj.temperature_scaled:.3f}, "
      f"tau* = {sj.shear_stress_scaled:.3f}, p* = {sj.pressure_scaled:.2f}, "
      f"mu_eff = {sj.mu_eff:.3f}")
print(f"KTGF dense-limit mu_eff = {near.mu_eff:.5f} (analytic {mu_dense:.5f})")
print("friction crossover [1/s]: " + ", ".join(
    f"nu={nu:g}: {flow[nu][0].crossover_shear_rate:.3g}" for nu in CROSSOVER))
print(f"wrote {path}")

# sphinx_gallery_thumbnail_path = "../gallery/images/homogeneous_shear.png"
