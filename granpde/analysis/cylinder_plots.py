"""Figures of an (r, z) solution: maps of omega / Omega, T, nu (the nonlocal family: its
fluidity g) and the inertial number with the shear band (the 10 % and 90 % contours of
omega / Omega), and the surface profile."""

from __future__ import annotations

import numpy as np

#: contours of omega / Omega drawn as the band's edges
BAND = (0.1, 0.9)


def drive_rate(sol) -> float:
    """Omega: the angular velocity of the fastest patch [rad/s] (1 at rest)."""
    omega = max((p.omega for p in sol.scene.patches), key=abs)
    return omega if omega != 0 else 1.0


def plot_cylinder(sol, path=None):
    """Maps over (r, z) in mm and the surface profile of omega / Omega; returns the figure."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    s = sol.scene
    ratio = sol.omega / drive_rate(sol)
    r_mm, z_mm = 1e3 * sol.r, 1e3 * sol.z
    maps = [(ratio, r"$\omega/\Omega$", None)]
    if sol.temperature is not None:
        maps.append((sol.temperature, r"$T$ [m$^2$/s$^2$]", "log"))
    if sol.fluidity is not None:  # its packing is uniform: the fluidity instead of nu
        maps.append((sol.fluidity, r"$g$ [1/s]", "log"))
    else:
        maps.append((sol.nu, r"$\nu$", None))
    maps.append((np.maximum(sol.inertial_number, 1e-300), r"$I$", "log"))
    fig, axes = plt.subplots(1, len(maps) + 1, figsize=(3.6 * (len(maps) + 1), 3.4),
                             constrained_layout=True)
    for ax, (field, label, scale) in zip(axes, maps, strict=False):
        data = field.T
        norm = None
        if scale == "log":
            positive = data[data > 0]
            lo = max(positive.min(), positive.max() * 1e-8) if positive.size else 1e-300
            norm = LogNorm(vmin=lo, vmax=max(positive.max(), lo * 10) if positive.size else 1.0)
        mesh = ax.pcolormesh(r_mm, z_mm, data, shading="nearest", norm=norm, cmap="viridis")
        fig.colorbar(mesh, ax=ax, label=label)
        if np.ptp(ratio) > 0:
            ax.contour(r_mm, z_mm, ratio.T, levels=BAND, colors="w", linewidths=0.9)
        ax.set_xlabel("r [mm]")
        ax.set_ylabel("z [mm]")
        ax.set_aspect("equal")
    ax = axes[-1]
    ax.plot(r_mm, ratio[:, -1], label="surface")
    ax.plot(r_mm, ratio[:, 0], "--", label="floor")
    for level in BAND:
        ax.axhline(level, color="0.7", lw=0.6)
    ax.set_xlabel("r [mm]")
    ax.set_ylabel(r"$\omega/\Omega$")
    ax.legend(frameon=False)
    fig.suptitle(f"{s.kind}, {s.model.family}, Omega = {drive_rate(sol):g} rad/s, "
                 f"{s.cells_r} x {s.cells_z} cells (white: omega/Omega = 0.1, 0.9)")
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
