"""
Johnson-Jackson walls in the Couette cell
=========================================

Context: real cylinder walls are neither perfectly rough nor perfectly smooth. The
Johnson-Jackson boundary conditions let the grains slip along the wall with a shear
stress proportional to the specularity coefficient phi' (the fraction of collisions
that transfer tangential momentum), and balance the slip heating against collisional
dissipation at the wall. This script puts such a wall at the sheared inner cylinder
of the comparison cell (viscosity-divergence model, fill 0.6, V = 1 m/s), sweeps the
specularity over three decades and compares slip speed and inner-wall stress with the
no-slip cell; then, with the pressure imposed at the outer wall, it compares the
rate dependence of the wall stress ratio sigma/p with JJ and no-slip walls.

Equations: tau_w = pi sqrt(3) phi' rho_s nu g0 sqrt(T) u_sl / (6 nu_max), opposing the
slip u_sl; q_in = pi sqrt(3) phi' rho_s nu g0 sqrt(T) u_sl^2 / (6 nu_max) -
pi sqrt(3) (1 - e_w^2) rho_s nu g0 T^(3/2) / (4 nu_max). For phi' -> 0 the wall barely
drags the grains (u_sl -> V); the heat input ~ phi' sqrt(T) V^2 balances losses
~ T^(3/2), so T_w ~ phi' V^2 and tau_w ~ phi' sqrt(T_w) V ~ phi'^(3/2) V^2.

Expected runtime: ~40 s on 2 cores.

Reference: Johnson & Jackson, J. Fluid Mech. 176, 67 (1987); granpde physics reference,
:ref:`physics-walls` and :ref:`physics-jj-mechanism` (sketch: JJ walls and a
rate-independent sigma/p).
"""

import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import ScalarFormatter

from granpde.analysis import regimes
from granpde.analysis.comparison import ComparisonSetup, run_sweep
from granpde.analysis.couette import solve_couette
from granpde.scenes.couette import Wall

OUT = Path(os.environ.get("GRANPDE_GALLERY_OUT", Path(__file__).resolve().parent / "output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% Parameters
SPECULARITIES = tuple(float(v) for v in np.geomspace(1.0, 1e-3, 7))  # from rough to smooth
WALL_RESTITUTION = 0.9
SPEED = 1.0  # m/s, inner wall, for the specularity sweep
SPEEDS = (0.316, 1.0, 3.16, 10.0)  # m/s, for the pressure-confined sweeps
CELLS = 60

# %% Scene
# the comparison cell (gap 20 d, d = 1 mm, fill 0.6 or outer pressure 1 kPa) with a JJ
# inner wall (slip and temperature condition); the outer wall stays no-slip, adiabatic
setup = ComparisonSetup(speeds=SPEEDS, cells=CELLS, families=("divergence",),
                        specularity=0.5, wall_restitution=WALL_RESTITUTION)
no_slip = setup.scene("divergence", SPEED, "fill", "no_slip")


def jj_scene(specularity):
    wall = Wall("johnson_jackson", "johnson_jackson", specularity=specularity,
                wall_restitution=WALL_RESTITUTION)
    return no_slip.with_(inner=wall)


# %% Model
print("model:", no_slip.model.describe()["viscosity"])

# %% Solve
reference = solve_couette(no_slip)
sols, previous = {}, None
for spec in SPECULARITIES:  # continuation from the rough wall towards the smooth one
    previous = sols[spec] = solve_couette(jj_scene(spec), initial=previous)
pressure = {walls: run_sweep(setup, "divergence", "pressure", walls)
            for walls in ("johnson_jackson", "no_slip")}
for sweep in pressure.values():
    assert not sweep.failures, sweep.failures

# %% Analysis
spec = np.array(SPECULARITIES[::-1])  # increasing
slip = np.array([sols[s].slip_speed[0] for s in spec]) / SPEED
tau = np.array([sols[s].shear_stress_inner for s in spec])
t_wall = np.array([sols[s].temperature[0] for s in spec])
tau_ns = reference.shear_stress_inner

# 1. a rougher wall slips less and transmits more stress, monotonically
assert np.all(np.diff(slip) < 0), slip
assert np.all(np.diff(tau) > 0), tau
# 2. smooth-wall limit: full slip, T_w ~ phi' V^2 and tau_w ~ phi'^(3/2)
assert slip[0] > 0.99, slip[0]
low = slice(0, 3)
n_tau = regimes.fit_power_law(spec[low], tau[low]).value
assert abs(n_tau - 1.5) < 0.1, n_tau
scaled_t = t_wall / (spec * SPEED**2)
assert np.ptp(scaled_t[low]) / scaled_t[low].mean() < 0.05, scaled_t[low]
# 3. even the roughest JJ wall (phi' = 1) is not a no-slip wall in this cell: report it
ratio_rough = tau[-1] / tau_ns
# 4. pressure confinement: JJ walls make sigma/p nearly rate independent (the sketch in
#    docs/physics/exact.rst, JJ walls), no-slip adiabatic walls do not
exps = {}
for walls, sweep in pressure.items():
    v = np.array(sweep.speeds)
    ratio = np.array([sweep.solutions[s].shear_stress_inner / sweep.solutions[s].pressure[0]
                      for s in v])
    exps[walls] = (v, ratio, regimes.stress_exponent(v, ratio).value)
n_jj, n_ns = exps["johnson_jackson"][2], exps["no_slip"][2]
assert abs(n_jj) < 0.2, n_jj
assert abs(n_jj) < 0.5 * abs(n_ns), (n_jj, n_ns)

fig, axes = plt.subplots(2, 2, figsize=(11, 8.5), layout="constrained")
ax = axes[0, 0]
ax.semilogx(spec, slip, "o-", label=r"slip speed $u_{sl}/V$")
ax.semilogx(spec, scaled_t / scaled_t[0], "s--",
            label=r"$T_w/(\varphi' V^2)$, relative to $\varphi'$ = 1e-3")
ax.axhline(0.0, color="grey", lw=0.8)
ax.set_xlabel(r"specularity coefficient $\varphi'$ [-]")
ax.set_ylabel("[-]")
ax.set_title(f"inner JJ wall, fill {setup.fill:g}, V = {SPEED:g} m/s", fontsize=10)
ax.legend(fontsize=8)
ax = axes[0, 1]
ax.loglog(spec, tau, "o-", label="Johnson-Jackson inner wall")
ax.axhline(tau_ns, color="k", ls="--", label="no-slip inner wall")
ax.loglog(spec[:4], tau[0] * (spec[:4] / spec[0]) ** 1.5, "k:", label=r"slope 3/2")
ax.set_xlabel(r"specularity coefficient $\varphi'$ [-]")
ax.set_ylabel(r"inner-wall shear stress $|\tau_{r\theta}|$ [Pa]")
ax.set_title(rf"fitted slope {n_tau:.3f} at small $\varphi'$; at $\varphi'$ = 1: "
             f"{ratio_rough:.2f} of no-slip", fontsize=10)
ax.legend(fontsize=8)
ax = axes[1, 0]
for i, s in enumerate(SPECULARITIES[::2]):
    sol = sols[s]
    ax.semilogy(sol.distance, np.maximum(sol.u_theta / SPEED, 1e-12), color=f"C{i}",
                label=rf"$\varphi'$ = {s:.3g}")
ax.semilogy(reference.distance, np.maximum(reference.u_theta / SPEED, 1e-12), "k--",
            label="no slip")
ax.set_ylim(1e-8, 2)
ax.set_xlabel("distance from the moving wall [d]")
ax.set_ylabel(r"$u_\theta/V$ [-]")
ax.set_title("velocity profiles", fontsize=10)
ax.legend(fontsize=8)
ax = axes[1, 1]
for walls, style in (("johnson_jackson", "o-"), ("no_slip", "s--")):
    v, ratio, n = exps[walls]
    label = (rf"JJ, $\varphi'$ = {setup.specularity:g}" if walls == "johnson_jackson"
             else "no slip") + f": n = {n:.3f}"
    ax.loglog(v, ratio, style, label=label)
ax.set_xlabel("inner wall speed V [m/s]")
ax.set_ylabel(r"stress ratio $|\tau_{r\theta}|/p$ at the inner wall [-]")
ax.set_title(f"pressure {setup.pressure:g} Pa at the outer wall: $\\sigma/p \\propto V^n$",
             fontsize=10)
ax.set_ylim(0.3, 1.2)
ax.yaxis.set_major_formatter(ScalarFormatter())
ax.yaxis.set_minor_formatter(ScalarFormatter())
ax.legend(fontsize=8)
fig.suptitle("viscosity-divergence model in the Couette cell (gap 20 d) with a "
             "Johnson-Jackson inner wall")
path = OUT / "johnson_jackson_walls.png"
fig.savefig(path, dpi=110)
plt.close(fig)

print("specularity  slip/V   tau_w [Pa]")
for s, u, t in zip(spec, slip, tau, strict=True):
    print(f"{s:10.3g}  {u:7.4f}  {t:10.4g}")
print(f"no-slip: tau_w = {tau_ns:.4g} Pa; phi' = 1 gives {ratio_rough:.3f} of it "
      f"(slip {slip[-1]:.3f} V)")
print(f"small-specularity slope of tau_w: {n_tau:.3f} (expected 3/2)")
print(f"pressure confinement, sigma/p ~ V^n: JJ n = {n_jj:.3f}, no slip n = {n_ns:.3f}")
print(f"wrote {path}")

# sphinx_gallery_thumbnail_path = "../gallery/images/johnson_jackson_walls.png"
