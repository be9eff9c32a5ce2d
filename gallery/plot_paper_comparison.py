"""
The paper comparison in miniature
=================================

Context: the paper *On the continuum modeling of dense granular flow in high shear
granulation*, Powder Technol. (2014) (authors unverified, :ref:`physics-seed-paper`),
compares three continuum models of dense granular flow in a Couette shear cell: pure
kinetic theory (KTGF), KTGF with a Johnson-Jackson/Schaeffer frictional stress, and the
viscosity-divergence model of Bocquet et al. This script solves the default comparison
cell (a gap of 20 grain diameters, fill 0.6, no-slip adiabatic walls) for the three
families at four wall speeds over three decades, and shows the profiles at 1 m/s and the
inner-wall stress against wall speed: KTGF is Bagnold (tau ~ V^2), friction gives a
rate-independent plateau at low speed, the divergence model localises the shear in a band
a grain diameter wide with fluctuations dV ~ shear_rate^(1/(2 beta - 1)).

Equations: tau = rho_s d^2 gamma_dot^2 F_mu^(3/2) F_gamma^(-1/2) (Bagnold,
:ref:`physics-homogeneous-shear`); tau_f = p_f sin(phi) (Coulomb,
:ref:`physics-friction`); dV = sqrt(T) ~ gamma_dot^(1/(2 beta - 1)) and
V(y) ~ exp(-(2 beta - 1) y / l) with l = d sqrt(2 F_kappa / F_gamma)
(:ref:`physics-divergence-exponent`, :ref:`physics-dense-limit`).

Expected runtime: ~25 s on 2 cores.

Reference: Powder Technol. (2014), see :ref:`physics-seed-paper`; Bocquet et al., PRE 65,
011307 (2001); granpde physics reference, :ref:`physics-models`.
"""

import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from granpde import experiments
from granpde.analysis import regimes
from granpde.analysis.comparison import ComparisonSetup, run_sweep
from granpde.analysis.report import COLOURS, LABELS

OUT = Path(os.environ.get("GRANPDE_GALLERY_OUT", Path(__file__).resolve().parent / "output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% Parameters
FAMILIES = ("ktgf", "ktgf_friction", "divergence")
SPEEDS = (0.01, 0.1, 1.0, 10.0)  # inner wall speed [m/s]
CELLS = 60
BETA = 1.75  # divergence exponent of models.divergence() (docs/physics/models.rst)

# %% Scene
# the comparison's default cell (r 50-70 mm, d = 1 mm, rho_s = 2500 kg/m^3, e = 0.9,
# fill 0.6), smaller: fewer speeds and cells, fill confinement and no-slip walls only
setup = ComparisonSetup(speeds=SPEEDS, cells=CELLS, families=FAMILIES)

# %% Model
# ComparisonSetup.model(family) builds models.build(family, restitution=0.9):
# ktgf(), ktgf_friction() (phi = 28.5 deg, Fr = 0.05 Pa) and divergence(beta=1.75)
for family in FAMILIES:
    print(f"{LABELS[family]:>22s}: {setup.model(family).describe()['viscosity']}")

# %% Solve
# each sweep starts at the reference speed 1 m/s and warm-starts outwards
sweeps = {family: run_sweep(setup, family, "fill", "no_slip") for family in FAMILIES}
for family, sweep in sweeps.items():
    assert not sweep.failures, (family, sweep.failures)

# %% Analysis
stress = {family: sweep.stresses() for family, sweep in sweeps.items()}
ref = {family: sweep.solutions[setup.reference_speed] for family, sweep in sweeps.items()}

# 1. pure KTGF under fill confinement is Bagnold at every speed: tau ~ V^2
n_ktgf = regimes.stress_exponent(*stress["ktgf"]).value
assert abs(n_ktgf - 2.0) < 0.05, n_ktgf

# 2. KTGF + friction: a rate-independent (Coulomb) plateau at the two lowest speeds,
#    steepening towards Bagnold at the highest
v, tau = stress["ktgf_friction"]
n_low = regimes.stress_exponent(v[:2], tau[:2]).value
n_high = regimes.stress_exponent(v[-2:], tau[-2:]).value
assert abs(n_low) < 0.2, n_low
assert n_high > 0.5, n_high

# 3. the divergence model: a shear band a few grains wide, fluctuations dV ~ rate^(1/(2b-1)),
#    and the velocity decaying 2 beta - 1 times faster than sqrt(T)
div = regimes.analyze(ref["divergence"])
l_u = div.decays["velocity"].value
l_t = div.decays["fluctuation"].value
n_dv = div.exponent.value
assert l_u is not None, div.decays["velocity"]
assert l_u < 3.0, l_u
assert abs(n_dv - 1.0 / (2.0 * BETA - 1.0)) < 0.1, n_dv
assert abs(l_t / l_u - (2.0 * BETA - 1.0)) < 0.3, (l_t, l_u)
verdicts = experiments.check_facts(sweeps["divergence"].ordered(setup.reference_speed))

fig, axes = plt.subplot_mosaic([["u", "T", "nu"], ["tau", "tau", "dv"]], figsize=(12, 7.6),
                               layout="constrained")
for family in FAMILIES:
    sol = ref[family]
    kw = {"color": COLOURS[family], "label": LABELS[family]}
    vw = sol.scene.speed_scale
    axes["u"].semilogy(sol.distance, np.maximum(sol.u_theta / vw, 1e-12), **kw)
    axes["T"].semilogy(sol.distance, np.sqrt(sol.temperature) / vw, **kw)
    axes["nu"].plot(sol.distance, sol.nu, **kw)
    axes["tau"].loglog(*stress[family], "o-", **kw)
    rate, dv = np.abs(sol.shear_rate), np.sqrt(sol.temperature)
    keep = rate > 0
    axes["dv"].loglog(rate[keep], dv[keep], ".", ms=4, **kw)
axes["u"].set_ylim(1e-8, 2)
axes["u"].set_ylabel(r"$u_\theta/V$ [-]")
axes["T"].set_ylabel(r"$\sqrt{T}/V$ [-]")
axes["nu"].set_ylabel(r"solids fraction $\nu$ [-]")
for key in ("u", "T", "nu"):
    axes[key].set_xlabel("distance from the moving wall [d]")
axes["u"].set_title("velocity", fontsize=10)
axes["T"].set_title("velocity fluctuations", fontsize=10)
axes["nu"].set_title("solids fraction", fontsize=10)
fig.suptitle(f"Couette cell, gap {setup.describe()['gap_in_diameters']:g} d, fill {setup.fill:g}, "
             f"no-slip adiabatic walls; profiles at V = {setup.reference_speed:g} m/s")
axes["u"].legend(fontsize=8)
x = np.geomspace(min(SPEEDS), max(SPEEDS), 20)
mid = np.exp(np.mean(np.log([np.interp(1.0, *stress[f]) for f in FAMILIES])))
axes["tau"].loglog(x, mid * x**2, ":", color="grey", label="Bagnold, slope 2")
axes["tau"].loglog(x, mid * np.ones_like(x), "-.", color="grey", label="rate independent, slope 0")
axes["tau"].set_xlabel("inner wall speed V [m/s]")
axes["tau"].set_ylabel(r"inner-wall shear stress $|\tau_{r\theta}|$ [Pa]")
axes["tau"].set_title(
    f"stress vs speed: KTGF n = {n_ktgf:.3f}, friction n(low) = {n_low:.3f}, "
    f"divergence n = {regimes.stress_exponent(*stress['divergence']).value:.3f}", fontsize=10)
axes["tau"].legend(fontsize=8)
sol = ref["divergence"]
rate = np.abs(sol.shear_rate)
x0, y0 = float(np.median(rate)), float(np.median(np.sqrt(sol.temperature)))
xs = np.geomspace(rate[rate > 0].min(), rate.max(), 20)
axes["dv"].loglog(xs, y0 * (xs / x0) ** (1 / (2 * BETA - 1)), "k--",
                  label=rf"slope $1/(2\beta-1)$ = {1 / (2 * BETA - 1):.2f}")
axes["dv"].set_xlabel(r"local shear rate $|\dot\gamma|$ [1/s]")
axes["dv"].set_ylabel(r"$\delta V = \sqrt{T}$ [m/s]")
axes["dv"].set_title(f"divergence: fitted n = {n_dv:.3f}", fontsize=10)
axes["dv"].legend(fontsize=8)
path = OUT / "paper_comparison.png"
fig.savefig(path, dpi=110)
plt.close(fig)

print(f"KTGF Bagnold exponent n = {n_ktgf:.4f} (expected 2)")
print(f"KTGF+friction exponents: n = {n_low:.4f} at low speed, {n_high:.3f} at high speed")
print(f"divergence: l_u = {l_u:.3f} d, l_T = {l_t:.3f} d, l_T/l_u = {l_t / l_u:.3f} "
      f"(2 beta - 1 = {2 * BETA - 1:g}), dV exponent {n_dv:.3f} (1/(2 beta - 1) = 0.4)")
print("divergence vs the experimental facts: "
      + ", ".join(f"{k} {v.answer}" for k, v in verdicts.items()))
print(f"wrote {path}")

# sphinx_gallery_thumbnail_path = "../gallery/images/paper_comparison.png"
