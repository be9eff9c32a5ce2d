"""
Spin-up of a Couette cell from rest
===================================

Context: the steady Couette states of the other scripts come from a Newton solver; here
the same cell is integrated in time from rest, with py-pde's ``solve`` and granpde's
stiff implicit stepper (``solver="granpde-implicit"``: adaptive backward Euler with
Newton iterations on banded Jacobians), with the history kept in a py-pde
``MemoryStorage``. The inner cylinder starts moving at t = 0; momentum and
fluctuation energy diffuse into the gap, the sheared layer dilates and the cell
relaxes to the steady state, which must be the one ``solve_couette`` finds, while
the closed cell conserves its solids inventory exactly.

Equations: rho_s nu du/dt = (1/r^2) d/dr (r^2 tau_r_theta);
(3/2) rho_s nu dT/dt = (1/r) d/dr (r kappa dT/dr) + mu gamma_dot^2 - gamma;
dnu/dt = -(1/r) d/dr (r nu w) with a radial mobility flux w driven by dp/dr;
inventory int nu 2 pi r dr is conserved (closed cell).

Expected runtime: ~15 s on 2 cores.

Reference: granpde physics reference, :ref:`physics-equations`, :ref:`physics-couette`;
py-pde
(Zwicker, J. Open Source Softw. 5, 2158 (2020)) for PDEBase.solve, trackers and storage.
"""

import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from pde import MemoryStorage

from granpde import models
from granpde.analysis.couette import solve_couette
from granpde.pdes.couette import CouettePDE
from granpde.scenes.couette import Couette

OUT = Path(os.environ.get("GRANPDE_GALLERY_OUT", Path(__file__).resolve().parent / "output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% Parameters
SPEED = 1.0  # inner wall speed [m/s]
DIAMETER, DENSITY = 2e-3, 2500.0  # m, kg/m^3
FILL = 0.5
CELLS = 40
T_REST = 1e-4  # initial granular temperature [m^2/s^2] (dV = 1 cm/s): grains at rest
T_END = 10.0  # s
TIMES = [0.0, *np.geomspace(1e-3, T_END, 13)]  # stored frames [s]

# %% Scene
# a gap of 10 grain diameters between cylinders of 50 and 70 mm, no-slip adiabatic walls
scene = Couette(models.ktgf(), r_inner=0.05, r_outer=0.07, wall_speed=SPEED,
                diameter=DIAMETER, density=DENSITY, fill=FILL, cells=CELLS)

# %% Model
print("model:", {k: v["name"] for k, v in scene.model.describe().items()
                 if isinstance(v, dict)})

# %% Solve
steady = solve_couette(scene)
pde = CouettePDE(scene)
start = pde.state_from_arrays(np.zeros(CELLS), np.full(CELLS, T_REST), np.full(CELLS, FILL))
storage = MemoryStorage()
final = pde.solve(start, t_range=T_END, dt=1e-6, solver="granpde-implicit", rtol=1e-4,
                  atol=1e-9, tracker=[storage.tracker(TIMES)])
info = pde.diagnostics["solver"]

# %% Analysis
times = np.array(storage.times)
frames = [np.asarray(f.data) for f in storage]
w = pde.r * pde.h  # cell volumes per unit height and angle
inventory = np.array([w @ f[2] for f in frames])
u_s, t_s, nu_s = steady.u_theta, steady.temperature, steady.nu
deviation = np.array([max(np.max(np.abs(f[0] - u_s)) / SPEED, np.max(np.abs(f[1] / t_s - 1)),
                          np.max(np.abs(f[2] - nu_s))) for f in frames])

# 1. the late-time state is the steady solution of the Newton solver
assert np.allclose(times, TIMES, rtol=1e-12, atol=0), times
assert deviation[-1] < 1e-6, deviation[-1]
# 2. the closed cell conserves its solids inventory to round-off
drift = float(np.max(np.abs(inventory / inventory[0] - 1.0)))
assert drift < 1e-12, drift
assert abs(steady.inventory() - FILL) < 1e-10, steady.inventory()
# 3. momentum diffuses in from the moving wall: the layer with u > V/10 thickens with time
#    while the cell spins up, and the approach to steady is monotone at late times
depth = np.array([np.interp(0.1, (f[0] / SPEED)[::-1], steady.distance[::-1]) for f in frames])
spin = slice(1, int(np.argmax(depth)) + 1)
assert np.all(np.diff(depth[spin]) > 0), depth
late = times >= 0.1
assert np.all(np.diff(deviation[late]) < 0), deviation[late]

fig, axes = plt.subplots(1, 3, figsize=(14, 4.4), layout="constrained")
shown = [k for k in range(1, len(times)) if k % 2 == 1]
cmap = plt.get_cmap("viridis")
for j, k in enumerate(shown):
    color = cmap(j / max(len(shown) - 1, 1))
    axes[0].plot(steady.distance, frames[k][0] / SPEED, color=color, label=f"t = {times[k]:.3g} s")
    axes[1].semilogy(steady.distance, np.sqrt(frames[k][1]) / SPEED, color=color)
for ax, y in ((axes[0], u_s / SPEED), (axes[1], np.sqrt(t_s) / SPEED)):
    ax.plot(steady.distance, y, "k--", label="steady (solve_couette)")
    ax.set_xlabel("distance from the moving wall [d]")
axes[0].set_ylabel(r"$u_\theta/V$ [-]")
axes[1].set_ylabel(r"$\sqrt{T}/V$ [-]")
axes[0].set_title("velocity", fontsize=10)
axes[1].set_title("velocity fluctuations", fontsize=10)
axes[0].legend(fontsize=7)
axes[1].legend(fontsize=7)
ax = axes[2]
ax.loglog(times[1:], deviation[1:], "o-", label="max deviation from steady")
ax.loglog(times[1:], np.maximum(np.abs(inventory[1:] / inventory[0] - 1), 1e-17), "s--",
          label=r"solids inventory drift $|I/I_0 - 1|$")
ax.axhline(1e-6, color="grey", ls=":", label="1e-6")
ax.set_xlabel("time t [s]")
ax.set_ylabel("relative deviation [-]")
ax.set_title(f"granpde-implicit: {info['steps']} steps", fontsize=10)
ax.legend(fontsize=8)
fig.suptitle(f"spin-up from rest: KTGF, fill {FILL:g}, gap {scene.gap_in_diameters():g} d, "
             f"V = {SPEED:g} m/s, {CELLS} cells")
path = OUT / "spin_up.png"
fig.savefig(path, dpi=110)
plt.close(fig)

print(f"{info['steps']} implicit steps ({info['rejected']} rejected) to t = {T_END:g} s")
print(f"deviation from the steady solution at t = {T_END:g} s: {deviation[-1]:.2e}; "
      f"inventory drift {drift:.1e}")
print("u > V/10 layer [d]: " + ", ".join(f"{d:.2f}" for d in depth[1:]))
print(f"wrote {path}")

# sphinx_gallery_thumbnail_path = "../gallery/images/spin_up.png"
