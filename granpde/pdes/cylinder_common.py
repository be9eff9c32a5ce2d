r"""What the (r, z) kernels share: run-time data of a scene, the torque-flux divergence and
the wall faces' slip arguments.

Cells are flattened in C order (index ``i * N_z + j``, i along r, j along z). A kernel
receives four 1-D arrays:

* ``a`` (:func:`geometry`): cell centres and faces in r, then in z;
* ``b`` (:func:`scene_parameters`): :data:`PARAMS`, then the model vector of
  :func:`granpde.core.pack_model`;
* ``c`` (:func:`wall_table`): one row of :data:`WALL_COLUMNS` per boundary face, the
  faces of the inner side (N_z), the outer side (N_z), the bottom (N_r) and the top (N_r)
  in this order: the patch structure is data;
* ``w``: work space (the kinetic kernel's coefficient memo).

Momentum is in torque-flux form: through an r-face flows :math:`G = r^2\tau_{r\theta}`,
through a z-face :math:`F = \tau_{z\theta}` (its torque ``r_c^2 h_r F``), and a cell's rate
is :math:`[\Delta_r G/(r_c^2 h_r) + \Delta_z F/h_z]/\rho`: weighted by ``r_c^2 h_r h_z``
the rates of all cells telescope to the torques on the patches, so the torque balance of
a steady state holds to round-off for any rheology.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..scenes.cylinder import SIDES, Cylinder

#: the scene's entries of ``b``; the model vector follows
PARAMS = ("cells_r", "cells_z", "h_r", "h_z", "rho", "d", "g", "p_top", "c_m", "fraction",
          "viscosity", "reg", "height")
MODEL = len(PARAMS)
#: columns of the boundary-face table ``c``
WALL_COLUMNS = ("speed", "slip", "specularity", "loss", "temperature", "value")
NC = len(WALL_COLUMNS)
NO_SLIP, JOHNSON_JACKSON, FRICTIONLESS, AXIS = 0, 1, 2, 3
SLIP_CODES = {"no_slip": NO_SLIP, "johnson_jackson": JOHNSON_JACKSON,
              "frictionless": FRICTIONLESS}
ADIABATIC, FIXED, JJ_HEAT = 0, 1, 2
TEMPERATURE_CODES = {"adiabatic": ADIABATIC, "fixed": FIXED, "johnson_jackson": JJ_HEAT}


def geometry(scene: Cylinder) -> np.ndarray:
    """``a``: r centres (N_r), r faces (N_r + 1), z centres (N_z), z faces (N_z + 1)."""
    nr, nz = scene.shape
    hr, hz = scene.gap / nr, scene.height / nz
    r_f = scene.r_inner + hr * np.arange(nr + 1)
    z_f = hz * np.arange(nz + 1)
    return np.concatenate([0.5 * (r_f[1:] + r_f[:-1]), r_f, 0.5 * (z_f[1:] + z_f[:-1]), z_f])


def scene_parameters(scene: Cylinder) -> np.ndarray:
    """``b``: :data:`PARAMS`, then the model vector."""
    nr, nz = scene.shape
    reg = scene.regularisation if scene.model.family == "mu_i" else 0.0
    return np.concatenate([[
        nr, nz, scene.gap / nr, scene.height / nz, scene.density, scene.diameter,
        scene.gravity, scene.p_top, scene.radial_mobility, scene.hydrostatic_fraction,
        scene.model.viscosity, reg, scene.height], scene.model.runtime[0]])


def boundary_faces(scene: Cylinder) -> list[tuple[str, np.ndarray]]:
    """Side and patch index per face of each side, in the order of the table ``c``."""
    return [(side, scene.face_patches(side)) for side in SIDES]


def wall_table(scene: Cylinder) -> np.ndarray:
    """``c``: one row of :data:`WALL_COLUMNS` per boundary face (a face on the axis has
    slip code :data:`AXIS`)."""
    rows = []
    for side, index in boundary_faces(scene):
        radius = scene.wall_radius(side)
        for k, r in zip(index, radius, strict=True):
            if k < 0:
                rows.append((0.0, AXIS, 0.0, 0.0, ADIABATIC, 0.0))
                continue
            p = scene.patches[k]
            w = p.wall
            rows.append((p.omega * r, SLIP_CODES[w.slip], w.specularity,
                         1.0 - w.wall_restitution**2, TEMPERATURE_CODES[w.temperature],
                         w.value if w.value is not None else 0.0))
    return np.array(rows, dtype=float).ravel()


def patch_torques(scene: Cylinder, g_r: np.ndarray, f_z: np.ndarray) -> dict[str, float]:
    """Torque [N m] of the material on each patch (positive: dragged forward), from the
    r-face torque fluxes ``g_r`` (N_r + 1, N_z) and z-face stresses ``f_z`` (N_r, N_z + 1)."""
    nr, nz = scene.shape
    hr, hz = scene.gap / nr, scene.height / nz
    r_c = scene.centres()[0]
    flux = {"inner": hz * g_r[0], "outer": -hz * g_r[nr],
            "bottom": r_c**2 * hr * f_z[:, 0], "top": -(r_c**2) * hr * f_z[:, nz]}
    out = {p.label: 0.0 for p in scene.patches}
    for side, index in boundary_faces(scene):
        for k, value in zip(index, flux[side], strict=True):
            if k >= 0:
                out[scene.patches[k].label] += 2.0 * math.pi * float(value)
    return out


@njit(cache=True)
def unpack(a, b):
    """``(nr, nz, hr, hz, r_c, r_f)`` from the geometry and parameter vectors."""
    nr, nz = int(b[0]), int(b[1])
    return nr, nz, b[2], b[3], a[:nr], a[nr:2 * nr + 1]


@njit(cache=True)
def wall_row(c, side, k, nr, nz):
    """The table row of face ``k`` of ``side`` (0 inner, 1 outer, 2 bottom, 3 top)."""
    start = side * nz if side < 2 else 2 * nz + (side - 2) * nr
    return c[NC * (start + k):NC * (start + k + 1)]


@njit(cache=True)
def slip_argument(side, u, r_c, r_f, i, j, speed):
    """The wall face's difference ``s`` between the material next to it and the wall,
    taken in the +r or +z direction (the face's shear rate is 2 s / h at no slip): on the
    cylinders of the rigidly rotated cell value, on bottom and top of the cell value."""
    nr, nz = u.shape
    if side == 0:
        return r_f[0] * u[0, j] / r_c[0] - speed
    if side == 1:
        return speed - r_f[nr] * u[nr - 1, j] / r_c[nr - 1]
    if side == 2:
        return u[i, 0] - speed
    return speed - u[i, nz - 1]


@njit(cache=True)
def r_face_rate(u, c, r_c, r_f, hr, i, j):
    """The own shear rate r d(u/r)/dr of r-face (i, j): between its cells, or the half-cell
    rate 2 s / h_r at a no-slip wall (0 at a frictionless wall or the axis)."""
    nr, nz = u.shape
    if 0 < i < nr:
        return r_f[i] * (u[i, j] / r_c[i] - u[i - 1, j] / r_c[i - 1]) / hr
    side = 0 if i == 0 else 1
    row = wall_row(c, side, j, nr, nz)
    if int(row[1]) != NO_SLIP:
        return 0.0
    return 2.0 * slip_argument(side, u, r_c, r_f, 0, j, row[0]) / hr


@njit(cache=True)
def z_face_rate(u, c, r_c, r_f, hz, i, j):
    """The own shear rate du/dz of z-face (i, j), as :func:`r_face_rate`."""
    nr, nz = u.shape
    if 0 < j < nz:
        return (u[i, j] - u[i, j - 1]) / hz
    side = 2 if j == 0 else 3
    row = wall_row(c, side, i, nr, nz)
    if int(row[1]) != NO_SLIP:
        return 0.0
    return 2.0 * slip_argument(side, u, r_c, r_f, i, 0, row[0]) / hz


@njit(cache=True)
def cell_rates(u, r_c, hr, hz, rate_r, rate_z):
    """Cell-centred shear rates r d(u/r)/dr and du/dz (central, one-sided at the edges):
    the transverse rate a face's rate-dependent viscosity sees."""
    nr, nz = u.shape
    for i in range(nr):
        lo, hi = max(i - 1, 0), min(i + 1, nr - 1)
        for j in range(nz):
            rate_r[i, j] = r_c[i] * (u[hi, j] / r_c[hi] - u[lo, j] / r_c[lo]) / (
                (hi - lo) * hr)
    for i in range(nr):
        for j in range(nz):
            lo, hi = max(j - 1, 0), min(j + 1, nz - 1)
            rate_z[i, j] = (u[i, hi] - u[i, lo]) / ((hi - lo) * hz)


@njit(cache=True)
def across_r_face(rate_z, i, j):
    """The z-rate at r-face (i, j): the mean of the cells beside it (one at a wall)."""
    nr = rate_z.shape[0]
    if i == 0:
        return rate_z[0, j]
    if i == nr:
        return rate_z[nr - 1, j]
    return 0.5 * (rate_z[i - 1, j] + rate_z[i, j])


@njit(cache=True)
def across_z_face(rate_r, i, j):
    """The r-rate at z-face (i, j): the mean of the cells beside it (one at a wall)."""
    nz = rate_r.shape[1]
    if j == 0:
        return rate_r[i, 0]
    if j == nz:
        return rate_r[i, nz - 1]
    return 0.5 * (rate_r[i, j - 1] + rate_r[i, j])


@njit(cache=True)
def momentum_rates(g_r, f_z, r_c, hr, hz, inertia, out):
    """``out[i, j] = [(G[i+1, j] - G[i, j]) / (r_c^2 h_r) + (F[i, j+1] - F[i, j]) / h_z]
    / inertia[i, j]``."""
    nr, nz = out.shape
    for i in range(nr):
        w = r_c[i] ** 2 * hr
        for j in range(nz):
            out[i, j] = ((g_r[i + 1, j] - g_r[i, j]) / w
                         + (f_z[i, j + 1] - f_z[i, j]) / hz) / inertia[i, j]
