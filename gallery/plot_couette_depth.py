"""
The Couette cell with depth
===========================

Context: an annular Couette cell of Henann and Kamrin's geometry (radii 60 and 80 mm,
15 mm deep, grains of 1 mm) under gravity, inner cylinder turning, frictionless floor, a
flat lid that carries a small pressure. Gravity makes the pressure grow with depth, so
the shear band changes with depth: for local mu(I), and for the viscosity-divergence
model in a deeper kinetic cell, it is widest under the lid and narrows towards the
floor. Without gravity and with a frictionless floor and lid every layer is the radial
Couette cell, which the (r, z) solver reproduces (pure KTGF).
Equations: (1/r^2) d_r(r^2 tau_r_theta) + d_z tau_z_theta = 0 in torque-flux form,
p = p_top + rho_s phi g (H - z) (mu(I)); kinetic families add conduction of T in r and z
and the column balance d_z p = -rho_s nu g.
Expected runtime: ~30 s on 2 cores (most of it compiling the kernels on first use).
Reference: D. L. Henann, K. Kamrin, PNAS 110, 6730 (2013) (the annular cell).
"""

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from granpde import models
from granpde.analysis.couette import solve_couette
from granpde.analysis.cylinder import solve_cylinder
from granpde.scenes.couette import Couette
from granpde.scenes.cylinder import CellWall, couette_depth

OUT = Path(os.environ.get("GRANPDE_GALLERY_OUT", Path(__file__).parent / "output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% Parameters
OMEGA = 0.5  # rad/s: a band of several cells at d = 1 mm
CELLS = (48, 32)
KINETIC = dict(r_inner=0.05, r_outer=0.07, height=0.01, omega=2.0, diameter=2e-3,
               density=2500.0, p_top=200.0, cells_r=32, cells_z=8)

# %% Scene
henann = couette_depth(models.mu_i(), omega=OMEGA, fraction=0.62, p_top=1.49,
                       cells_r=CELLS[0], cells_z=CELLS[1])
flat = couette_depth(models.ktgf(), gravity=0.0, bottom=CellWall("frictionless"), **KINETIC)
radial = Couette(flat.model, flat.r_inner, flat.r_outer, flat.speed_scale, flat.diameter,
                 flat.density, pressure=flat.p_top, cells=flat.cells_r)
deep = couette_depth(models.divergence(), gravity=9.81, **{**KINETIC, "p_top": 20.0,
                                                     "height": 0.02, "cells_z": 16})

# %% Model
print(f"mu(I): {henann.model.describe()['mu_i']}; lid: {henann.lid_validity()}")
print(f"divergence cell lid (Fr, rise in d): {deep.lid_validity()}")

# %% Solve
mu_i = solve_cylinder(henann)
z_uniform = solve_cylinder(flat)
one_d = solve_couette(radial, tol=1e-10)
kinetic = solve_cylinder(deep)


# %% Analysis
def band(sol):
    """Centre (omega/Omega = 0.5) and 10-90 % width of the band in each layer [mm]."""
    ratio = sol.omega / sol.scene.patches[0].omega
    edges = np.array([[np.interp(q, ratio[::-1, k], sol.r[::-1]) for q in (0.9, 0.5, 0.1)]
                      for k in range(sol.scene.cells_z)])
    return 1e3 * edges[:, 1], 1e3 * (edges[:, 2] - edges[:, 0])


centre, width = band(mu_i)
k_centre, k_width = band(kinetic)
print(f"mu(I) band width {width[0]:.2f} mm at the floor, {width[-1]:.2f} mm under the lid; "
      f"centre {centre[0]:.2f} -> {centre[-1]:.2f} mm")
print(f"divergence band width {k_width[0]:.2f} mm at the floor, {k_width[-1]:.2f} mm under "
      "the lid")
gap_1d = np.abs(z_uniform.u_theta - one_d.u_theta[:, None]).max() / flat.speed_scale
print(f"z-uniform limit against the radial cell: max |u - u_1D| / V = {gap_1d:.1e}")
for sol in (mu_i, z_uniform, kinetic):
    print(f"  {sol.scene.model.family}: torque imbalance {sol.torque_imbalance:.1e}, "
          f"{sol.result.seconds:.2f} s")
    assert abs(sol.torque_imbalance) < 1e-10
assert gap_1d < 1e-8
assert np.all(np.diff(width) > 0)  # mu(I): widest under the lid
assert np.all(np.diff(centre) > 0)
assert np.all(np.diff(k_width) > 0)  # the divergence model's band too
assert k_width[-1] > 1.1 * k_width[0]

mu_i.plot(OUT / "couette_depth_mu_i.png")
kinetic.plot(OUT / "couette_depth.png")
fig, ax = plt.subplots(figsize=(4.5, 3.4), constrained_layout=True)
ax.plot(width, 1e3 * mu_i.z, label="mu(I), Henann's cell")
ax.plot(k_width, 1e3 * kinetic.z, label="divergence, 20 mm deep, V = 0.1 m/s")
ax.set_xlabel("band width (10-90 % of omega/Omega) [mm]")
ax.set_ylabel("z [mm]")
ax.legend(frameon=False)
fig.savefig(OUT / "couette_depth_band.png", dpi=110)
