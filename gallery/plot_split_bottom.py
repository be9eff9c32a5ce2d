"""
The split-bottom cell: nonlocal fluidity against local mu(I)
============================================================

Context: Fenistein and van Hecke's split-bottom cell (radii 65 and 105 mm, the floor split
at 85 mm, grains of 0.3 mm, Omega = 0.16 rad/s): the outer cylinder and the outer ring of
the floor turn, the inner disc and cylinder rest. The shear zone leaves the split, moves
inward and widens as the fill h grows. Local mu(I) puts its band near the
minimum-dissipation surface (its rate-independent limit, computed here without the flow
solver), with a width the grid sets; the nonlocal fluidity model gives erf-shaped profiles
whose width its cooperativity length sets, and which grow with h.
Equations: (1/r^2) d_r(r^2 tau_r_theta) + d_z tau_z_theta = 0, p = p_top + rho_s phi g (H - z);
mu(I): tau = mu(I) p; nonlocal: gamma_dot = g mu with (A d)^2 lap g = m(mu) (g - g_loc(mu, p)),
zero fluidity flux at the walls.
Expected runtime: ~30 s on 2 cores (most of it compiling the kernels on first use).
Reference: D. Fenistein, M. van Hecke, Nature 425, 256 (2003); D. L. Henann, K. Kamrin,
PNAS 110, 6730 (2013); T. Unger et al., PRL 92, 214301 (2004).
"""

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from granpde import models
from granpde.analysis import split_bottom as zones
from granpde.analysis.cylinder import solve_cylinder
from granpde.analysis.min_dissipation import SplitBottomCell, minimum_dissipation_surface
from granpde.scenes.cylinder import split_bottom

OUT = Path(os.environ.get("GRANPDE_GALLERY_OUT", Path(__file__).parent / "output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% Parameters
OMEGA = 0.16  # rad/s, Fenistein's drive
FILLS = (0.01, 0.02, 0.03, 0.04)  # m: the band stays clear of the inner cylinder
CELLS = (32, 16)

# %% Scene
FAMILIES = {"nonlocal": models.nonlocal_fluidity(), "mu_i": models.mu_i()}
scenes = {(f, h): split_bottom(m, height=h, omega=OMEGA, cells_r=CELLS[0], cells_z=CELLS[1])
          for f, m in FAMILIES.items() for h in FILLS}

# %% Model
for family, model in FAMILIES.items():
    print(family, model.describe())

# %% Solve
solutions = {key: solve_cylinder(scene) for key, scene in scenes.items()}
limits = {}
for h in FILLS:
    s = scenes["mu_i", h]
    lid = s.p_top / (s.hydrostatic_fraction * s.density * s.gravity)
    limits[h] = minimum_dissipation_surface(SplitBottomCell(fill=h, lid_depth=lid), segments=256)

# %% Analysis
fits = {key: zones.erf_fit(sol.r, sol.omega[:, -1] / OMEGA) for key, sol in solutions.items()}
for (family, h), fit in fits.items():
    sol = solutions[family, h]
    print(f"{family:8s} h = {1e3 * h:4.0f} mm: R_c = {1e3 * fit.centre:6.2f} mm, "
          f"W = {1e3 * fit.width:5.2f} mm ({fit.width / sol.scene.diameter:4.1f} d), erf rms "
          f"{fit.rms:.1e}; minimum dissipation R_c = {1e3 * limits[h].centre:6.2f} mm; "
          f"torque imbalance {sol.torque_imbalance:.0e}")
    assert abs(sol.torque_imbalance) < 1e-10
for family in FAMILIES:
    centres = [fits[family, h].centre for h in FILLS]
    assert np.all(np.diff(centres) < 0), (family, centres)  # inward with the fill
nonlocal_widths = [fits["nonlocal", h].width for h in FILLS]
assert np.all(np.diff(nonlocal_widths) > 0)  # wider with the fill
assert max(fits["nonlocal", h].rms for h in FILLS) < 5e-3  # the erf collapse
for h in FILLS:  # mu(I) near its rate-independent limit: within a cell
    cell = scenes["mu_i", h].gap / CELLS[0]
    assert abs(fits["mu_i", h].centre - limits[h].centre) < cell

fig, axes = plt.subplots(1, 4, figsize=(15, 3.6), constrained_layout=True)
for ax, family in zip(axes[:2], FAMILIES, strict=True):
    for h in FILLS:
        sol = solutions[family, h]
        line, = ax.plot(1e3 * sol.r, sol.omega[:, -1] / OMEGA, label=f"h = {1e3 * h:g} mm")
        ax.axvline(1e3 * limits[h].centre, color=line.get_color(), lw=0.6, ls=":")
    ax.set_title(f"{family} (dotted: minimum dissipation)", fontsize=9)
    ax.set_xlabel("r [mm]")
    ax.set_ylabel(r"$\omega/\Omega$ at the surface")
    ax.legend(frameon=False, fontsize=8)
h_mm = 1e3 * np.array(FILLS)
ax = axes[2]
for family, marker in zip(FAMILIES, "os", strict=True):
    ax.plot(h_mm, [1e3 * fits[family, h].centre for h in FILLS], marker, ls="-",
            label=f"R_c {family}")
ax.plot(h_mm, [1e3 * limits[h].centre for h in FILLS], "k:", label="minimum dissipation")
ax.set_xlabel("fill h [mm]")
ax.set_ylabel("R_c [mm]")
twin = ax.twinx()
for family, marker in zip(FAMILIES, "os", strict=True):
    twin.plot(h_mm, [1e3 * fits[family, h].width for h in FILLS], marker, ls="--", mfc="none",
              label=f"W {family}")
twin.set_ylabel("W [mm] (dashed, open)")
ax.legend(frameon=False, fontsize=8, loc="lower left")
twin.legend(frameon=False, fontsize=8, loc="upper right")
ax.set_title("band centre and width", fontsize=9)
ax = axes[3]
deep = solutions["nonlocal", FILLS[-1]]
mesh = ax.pcolormesh(1e3 * deep.r, 1e3 * deep.z, (deep.omega / OMEGA).T, shading="nearest")
ax.contour(1e3 * deep.r, 1e3 * deep.z, (deep.omega / OMEGA).T, levels=(0.1, 0.5, 0.9),
           colors="w", linewidths=0.8)
ax.plot(1e3 * limits[FILLS[-1]].r, 1e3 * limits[FILLS[-1]].z, "r--", lw=1,
        label="minimum dissipation")
fig.colorbar(mesh, ax=ax, label=r"$\omega/\Omega$")
ax.set_aspect("equal")
ax.set_xlabel("r [mm]")
ax.set_ylabel("z [mm]")
ax.legend(frameon=False, fontsize=8, loc="upper right")
ax.set_title(f"nonlocal, h = {1e3 * FILLS[-1]:g} mm (white: 0.1, 0.5, 0.9)", fontsize=9)
fig.savefig(OUT / "split_bottom.png", dpi=110)
