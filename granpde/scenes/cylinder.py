r"""Axisymmetric (r, z) cells: granular material in a cylinder or an annulus, with depth.

The material fills ``r_inner <= r <= r_outer`` (``r_inner = 0``: a full cylinder, the
axis a symmetry line) and ``0 <= z <= height`` under gravity ``gravity`` along -z. Its
boundary is cut into **patches**: each side (``inner``, ``outer`` cylinder, ``bottom``,
``top``) is tiled by patches, and each patch has its own angular velocity and wall
conditions (:class:`CellWall`: no slip, Johnson-Jackson partial slip or frictionless;
adiabatic, fixed or Johnson-Jackson temperature). The top is a flat lid that carries the
pressure ``p_top``; by default it is frictionless and adiabatic (the standard stand-in for a
free surface; :meth:`Cylinder.lid_validity` says how far it holds).

Scene kinds are builders of :class:`Cylinder` registered in :data:`KINDS`:
``couette_depth`` (an annular Couette cell, inner cylinder rotating),
``split_bottom`` (the outer cylinder and the outer bottom ring rotating) and ``bowl`` (a
disc in the floor rotating, the rest of the cell at rest); a new kind is a
builder and a line in the registry. Everything a scene decides reaches the kernels as
run-time data, so a new number or a new patch structure compiles nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import ClassVar

import numpy as np

from .._checks import check_choice, check_positive, check_range, check_scalar
from ..models import Model
from .couette import MAX_SPEED, MIN_GAP_DIAMETERS, SLIP_CONDITIONS, Wall

SIDES = ("inner", "outer", "bottom", "top")
#: wall conditions of the nonlocal family's fluidity: no flux (Henann and Kamrin's) or the
#: wall cell's local fluidity at the wall
FLUIDITY_CONDITIONS = ("zero_flux", "local")
#: the families that use the scene's shear_rate_reg
REGULARISED = ("mu_i", "nonlocal")
#: smallest number of cells in each direction (wall values extrapolate over two cells)
MIN_CELLS = 4


@dataclass(frozen=True)
class CellWall(Wall):
    """Conditions of one wall patch: :class:`~granpde.scenes.couette.Wall` plus
    ``slip = "frictionless"`` (zero shear stress, the lid's condition) and, for the
    nonlocal family, the ``fluidity`` condition (:data:`FLUIDITY_CONDITIONS`)."""

    fluidity: str = "zero_flux"
    SLIPS: ClassVar[tuple[str, ...]] = (*SLIP_CONDITIONS, "frictionless")

    def __post_init__(self):
        super().__post_init__()
        check_choice("fluidity", self.fluidity, FLUIDITY_CONDITIONS)
        if self.slip == "frictionless" and self.temperature == "johnson_jackson":
            msg = ("a frictionless wall has no Johnson-Jackson heat flux (no slip work); use "
                   "temperature = 'adiabatic' or 'fixed'")
            raise ValueError(msg)

    @property
    def kinetic_only(self) -> bool:
        """Whether the conditions need a granular temperature (kinetic families)."""
        return self.slips or self.temperature != "adiabatic"

    def describe(self) -> dict:
        out = super().describe()
        if self.fluidity != "zero_flux":
            out["fluidity"] = self.fluidity
        return out


#: the default lid: zero shear stress, no heat flux
LID = CellWall("frictionless")
#: the walls a kind puts on a side unless told otherwise (others: no slip, adiabatic)
DEFAULT_WALLS = {"couette_depth": {"bottom": CellWall("frictionless"), "top": LID},
                 "split_bottom": {"top": LID}}


def default_wall(kind: str, side: str) -> CellWall:
    """The wall of ``side`` that the builder of ``kind`` uses unless given one."""
    return DEFAULT_WALLS.get(kind, {}).get(side, CellWall())


@dataclass(frozen=True)
class Patch:
    """A part of one side of the cell, from ``start`` to ``stop`` along it (z on the
    cylinders, r on the bottom and the top) [m], turning at ``omega`` [rad/s]."""

    side: str
    start: float
    stop: float
    omega: float = 0.0
    wall: CellWall = field(default_factory=CellWall)
    name: str = ""

    def __post_init__(self):
        if self.side not in SIDES:
            msg = f"unknown side {self.side!r}; known: {', '.join(SIDES)}"
            raise ValueError(msg)
        for key in ("start", "stop", "omega"):
            object.__setattr__(self, key, check_scalar(key, getattr(self, key)))
        if not self.start < self.stop:
            msg = f"patch {self.label!r} needs start < stop, got {self.start}, {self.stop}"
            raise ValueError(msg)
        if not isinstance(self.wall, CellWall):
            msg = f"the wall of patch {self.label!r} must be a CellWall, got {self.wall!r}"
            raise ValueError(msg)

    @property
    def label(self) -> str:
        return self.name or self.side

    def describe(self) -> dict:
        return {"side": self.side, "start": self.start, "stop": self.stop,
                "omega": self.omega, "wall": self.wall.describe()}


@dataclass(frozen=True)
class Cylinder:
    """An (r, z) cell described by data (SI units).

    Attributes:
        model: the material's model (any family, ``newtonian`` included).
        r_inner, r_outer, height: the cell [m] (``r_inner = 0``: a full cylinder).
        diameter, density: grain diameter [m] and density rho_s [kg/m^3].
        patches: the walls, tiling every side (no ``inner`` side on a full cylinder).
        p_top: pressure carried by the lid [Pa] (> 0 for the granular families).
        gravity: g along -z [m/s^2] (0 allowed).
        cells_r, cells_z: grid cells in r and z.
        fraction: solids fraction of the hydrostatic pressure of the mu(I) and Newtonian
            families (default: the model's nu_max; the nonlocal family's is its model's
            packing_fraction, not given here).
        shear_rate_reg: regularisation of the mu(I) viscosity, and the nonlocal flow
            rule's fluidity floor g_min (viscosity p / (g + g_min)) [1/s] (default 1e-3
            of the drive's shear rate, speed_scale / gap).
        radial_mobility: the dimensionless mobility of the solids' column flux (kinetic
            families; sets only how fast the column relaxes, not the steady state).
        kind: the builder that made it (for the record).
    """

    model: Model
    r_inner: float
    r_outer: float
    height: float
    diameter: float
    density: float
    patches: tuple[Patch, ...]
    p_top: float
    gravity: float = 9.81
    cells_r: int = 32
    cells_z: int = 32
    fraction: float | None = None
    shear_rate_reg: float | None = None
    radial_mobility: float = 1.0
    kind: str = "cylinder"

    def __post_init__(self):
        for name in ("r_inner", "r_outer", "height", "diameter", "density", "p_top",
                     "gravity", "radial_mobility"):
            object.__setattr__(self, name, check_scalar(name, getattr(self, name)))
        check_range("r_inner", self.r_inner, 0.0, math.inf)
        if not self.r_outer > self.r_inner:
            msg = f"r_outer must be > r_inner, got r_inner={self.r_inner}, r_outer={self.r_outer}"
            raise ValueError(msg)
        for name in ("height", "diameter", "density", "radial_mobility"):
            check_positive(name, getattr(self, name))
        check_range("gravity", self.gravity, 0.0, math.inf)
        for name, size in (("gap r_outer - r_inner", self.gap), ("height", self.height)):
            if size < MIN_GAP_DIAMETERS * self.diameter:
                msg = (f"the {name} = {size:g} m is {size / self.diameter:.3g} grain diameters "
                       f"(diameter = {self.diameter:g} m): a continuum model needs at least "
                       f"{MIN_GAP_DIAMETERS:g}; is the diameter in metres?")
                raise ValueError(msg)
        check_range("p_top", self.p_top, 0.0, math.inf)
        if self.model.family != "newtonian" and self.p_top <= 0:
            msg = f"p_top must be > 0 [Pa] for the {self.model.family} family, got {self.p_top}"
            raise ValueError(msg)
        for name in ("cells_r", "cells_z"):
            n = getattr(self, name)
            if not isinstance(n, int) or isinstance(n, bool) or n < MIN_CELLS:
                msg = f"{name} must be an integer >= {MIN_CELLS}, got {n!r}"
                raise ValueError(msg)
        if self.fraction is not None and self.model.family == "nonlocal":
            msg = ("fraction does not apply to the nonlocal family: its packing is uniform, "
                   "the model's packing_fraction")
            raise ValueError(msg)
        if self.fraction is not None:
            frac = check_scalar("fraction", self.fraction)
            check_range("fraction", frac, 0.0, self.model.nu_max, low_open=True)
            object.__setattr__(self, "fraction", frac)
        if self.shear_rate_reg is not None:
            object.__setattr__(self, "shear_rate_reg",
                               float(check_positive("shear_rate_reg", self.shear_rate_reg)))
        object.__setattr__(self, "patches", tuple(self.patches))
        self._check_patches()
        self._check_walls()

    def _check_patches(self) -> None:
        labels = [p.label for p in self.patches]
        if len(set(labels)) != len(labels):
            msg = f"patch names must be unique, got {labels}"
            raise ValueError(msg)
        for side in SIDES:
            parts = sorted((p for p in self.patches if p.side == side), key=lambda p: p.start)
            lo, hi = self.extent(side)
            if side == "inner" and self.axis:
                if parts:
                    msg = "a full cylinder (r_inner = 0) has no inner wall: its axis is free"
                    raise ValueError(msg)
                continue
            ends = [lo] + [p.stop for p in parts]
            starts = [p.start for p in parts] + [hi]
            if not parts or not all(math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-15)
                                    for a, b in zip(ends, starts, strict=True)):
                msg = (f"the patches of the {side} side must tile it from {lo:g} to {hi:g} m "
                       f"without gaps or overlaps, got "
                       f"{[(p.label, p.start, p.stop) for p in parts]}")
                raise ValueError(msg)
            for p in parts:
                top_speed = abs(p.omega) * (self.r_outer if side != "inner" else self.r_inner)
                if top_speed > MAX_SPEED:
                    msg = f"patch {p.label!r} moves at {top_speed:g} m/s > {MAX_SPEED:g} m/s"
                    raise ValueError(msg)

    def _check_walls(self) -> None:
        kinetic = self.model.is_kinetic
        for p in self.patches:
            if p.wall.kinetic_only and not kinetic:
                msg = (f"patch {p.label!r}: the {self.model.family} family has no granular "
                       "temperature: its walls are no_slip or frictionless and adiabatic")
                raise ValueError(msg)
            if p.wall.fluidity != "zero_flux" and self.model.family != "nonlocal":
                msg = (f"patch {p.label!r}: fluidity = {p.wall.fluidity!r} needs the nonlocal "
                       f"family (the {self.model.family} family has no fluidity field)")
                raise ValueError(msg)
        if kinetic and self.model.restitution >= 1.0 and not any(
                p.wall.temperature == "fixed" or (p.wall.temperature == "johnson_jackson"
                                                  and p.wall.wall_restitution < 1.0)
                for p in self.patches):
            msg = ("with restitution = 1 the cell has no heat sink: fix a wall temperature or "
                   "use Johnson-Jackson walls with wall_restitution < 1")
            raise ValueError(msg)

    # geometry ---------------------------------------------------------------------------
    @property
    def axis(self) -> bool:
        """Whether the cell is a full cylinder (its r- side the axis)."""
        return self.r_inner == 0.0

    @property
    def gap(self) -> float:
        return self.r_outer - self.r_inner

    @property
    def shape(self) -> tuple[int, int]:
        return self.cells_r, self.cells_z

    def extent(self, side: str) -> tuple[float, float]:
        """The coordinate range along ``side``: z on the cylinders, r on bottom and top."""
        return (0.0, self.height) if side in ("inner", "outer") else (self.r_inner, self.r_outer)

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell centres in r and z."""
        hr, hz = self.gap / self.cells_r, self.height / self.cells_z
        return (self.r_inner + hr * (np.arange(self.cells_r) + 0.5),
                hz * (np.arange(self.cells_z) + 0.5))

    def face_patches(self, side: str) -> np.ndarray:
        """Index into :attr:`patches` of each boundary face of ``side`` (by face centre;
        -1 on the axis)."""
        r, z = self.centres()
        along = z if side in ("inner", "outer") else r
        out = np.full(along.size, -1)
        for k, p in enumerate(self.patches):
            if p.side == side:
                out[(along >= p.start) & (along < p.stop)] = k
                if p.stop == self.extent(side)[1]:
                    out[along >= p.start] = k
        return out

    def wall_radius(self, side: str) -> np.ndarray:
        """Radius of each boundary face of ``side``."""
        r, z = self.centres()
        if side == "inner":
            return np.full(z.size, self.r_inner)
        if side == "outer":
            return np.full(z.size, self.r_outer)
        return r

    # scales -------------------------------------------------------------------------------
    @property
    def speed_scale(self) -> float:
        """The fastest wall speed [m/s]; at rest sqrt(g d) (or sqrt(p_top/rho_s))."""
        v = max(abs(p.omega) * (self.r_inner if p.side == "inner" else
                                self.r_outer if p.side == "outer" else p.stop)
                for p in self.patches)
        if v > 0:
            return v
        if self.gravity > 0:
            return math.sqrt(self.gravity * self.diameter)
        return math.sqrt(max(self.p_top, 1e-300) / self.density)

    @property
    def hydrostatic_fraction(self) -> float:
        """The solids fraction of the mu(I) and Newtonian hydrostatic pressure."""
        return self.fraction if self.fraction is not None else self.model.nu_max

    @property
    def regularisation(self) -> float:
        """The mu(I) viscosity's regularisation shear rate, the nonlocal fluidity floor
        [1/s]."""
        if self.shear_rate_reg is not None:
            return self.shear_rate_reg
        return 1e-3 * self.speed_scale / self.gap

    def lid_validity(self) -> dict:
        """Froude number Omega^2 R / g and rigid-rotation surface rise Omega^2 R^2 / (2 g)
        in grain diameters of the fastest patch: a flat lid needs both << 1."""
        omega = max(abs(p.omega) for p in self.patches)
        if self.gravity == 0:
            return {"froude": math.inf if omega else 0.0, "rise_in_diameters":
                    math.inf if omega else 0.0}
        return {"froude": omega**2 * self.r_outer / self.gravity,
                "rise_in_diameters": omega**2 * self.r_outer**2 / (2 * self.gravity)
                / self.diameter}

    def with_(self, **changes) -> Cylinder:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def describe(self) -> dict:
        return {
            "kind": self.kind, "r_inner": self.r_inner, "r_outer": self.r_outer,
            "height": self.height, "diameter": self.diameter, "density": self.density,
            "gravity": self.gravity, "p_top": self.p_top, "cells_r": self.cells_r,
            "cells_z": self.cells_z, "fraction": self.hydrostatic_fraction,
            "shear_rate_reg": self.regularisation if self.model.family in REGULARISED
            else None,
            "radial_mobility": self.radial_mobility,
            "patches": {p.label: p.describe() for p in self.patches},
            "lid": self.lid_validity(), "model": self.model.describe(),
        }


def _lid_pressure(p_top, model, fraction, density, gravity, diameter) -> float:
    """Henann and Kamrin's small lid pressure 0.1 phi rho_s g d unless given."""
    if p_top is not None:
        return p_top
    phi = fraction if fraction is not None else model.nu_max
    return 0.1 * phi * density * gravity * diameter


def couette_depth(model: Model, *, r_inner: float = 0.060, r_outer: float = 0.080,
                  height: float = 0.015, omega: float = 1.651e-3, diameter: float = 1e-3,
                  density: float = 2450.0, p_top: float | None = None, gravity: float = 9.81,
                  inner: CellWall | None = None, outer: CellWall | None = None,
                  bottom: CellWall | None = None, top: CellWall = LID,
                  **numerics) -> Cylinder:
    """An annular Couette cell with depth, the inner cylinder turning at ``omega``.

    The defaults are Henann and Kamrin's annular shear cell (radii 60 and 80 mm, 15 mm
    deep, d = 1 mm, rho_s = 2450 kg/m^3, Omega = 1e-3 sqrt(g d) / R_i, a frictionless
    floor, the lid pressure 0.1 phi rho_s g d); walls no-slip. ``numerics``: cells_r,
    cells_z, fraction, shear_rate_reg, radial_mobility.
    """
    lid = _lid_pressure(p_top, model, numerics.get("fraction"), density, gravity, diameter)
    walls = {side: given or default_wall("couette_depth", side) for side, given in
             (("inner", inner), ("outer", outer), ("bottom", bottom), ("top", top))}
    patches = (Patch("inner", 0.0, height, omega, walls["inner"]),
               Patch("outer", 0.0, height, 0.0, walls["outer"]),
               Patch("bottom", r_inner, r_outer, 0.0, walls["bottom"]),
               Patch("top", r_inner, r_outer, 0.0, walls["top"]))
    return Cylinder(model, r_inner, r_outer, height, diameter, density, patches, lid, gravity,
                    kind="couette_depth", **numerics)


def split_bottom(model: Model, *, r_inner: float = 0.065, r_outer: float = 0.105,
                 r_split: float = 0.085, height: float = 0.03, omega: float = 0.16,
                 diameter: float = 3e-4, density: float = 2500.0, p_top: float | None = None,
                 gravity: float = 9.81, wall: CellWall | None = None, top: CellWall = LID,
                 **numerics) -> Cylinder:
    """A split-bottom cell (Fenistein and van Hecke's geometry by default): the outer
    cylinder and the bottom ring ``r > r_split`` turn at ``omega``; the inner cylinder
    (none if ``r_inner = 0``) and the inner disc rest. All walls ``wall`` (no slip)."""
    if not r_inner < r_split < r_outer:
        msg = (f"r_split must lie between r_inner and r_outer, got r_split={r_split}, "
               f"r_inner={r_inner}, r_outer={r_outer}")
        raise ValueError(msg)
    w = wall or CellWall()
    lid = _lid_pressure(p_top, model, numerics.get("fraction"), density, gravity, diameter)
    patches = [Patch("outer", 0.0, height, omega, w),
               Patch("bottom", r_inner, r_split, 0.0, w, "bottom_inner"),
               Patch("bottom", r_split, r_outer, omega, w, "bottom_outer"),
               Patch("top", r_inner, r_outer, 0.0, top)]
    if r_inner > 0:
        patches.insert(0, Patch("inner", 0.0, height, 0.0, w))
    return Cylinder(model, r_inner, r_outer, height, diameter, density, tuple(patches), lid,
                    gravity, kind="split_bottom", **numerics)


def bowl(model: Model, *, r_inner: float = 0.0, r_outer: float = 0.08,
         r_disc: float = 0.06, height: float = 0.04, omega: float = 1.0,
         diameter: float = 1e-3, density: float = 1500.0, p_top: float | None = None,
         gravity: float = 9.81, inner: CellWall | None = None, outer: CellWall | None = None,
         bottom: CellWall | None = None, top: CellWall = LID, **numerics) -> Cylinder:
    """A disc-impeller bowl: a disc of radius ``r_disc`` in the floor turns at ``omega``;
    the floor ring beyond it, the outer cylinder and the inner one (none if
    ``r_inner = 0``) rest. ``bottom`` serves the disc (``bottom_disc``) and the ring
    (``bottom_ring``; none if ``r_disc = r_outer``); walls no-slip by default. The
    defaults are a free choice (a lab granulator's size at a low Froude number), not a
    reproduction of one."""
    if not r_inner < r_disc <= r_outer:
        msg = (f"r_disc must lie in (r_inner, r_outer], got r_disc={r_disc}, "
               f"r_inner={r_inner}, r_outer={r_outer}")
        raise ValueError(msg)
    if r_inner == 0 and inner is not None:
        msg = "a full cylinder (r_inner = 0) has no inner wall: drop its conditions"
        raise ValueError(msg)
    floor = bottom or CellWall()
    lid = _lid_pressure(p_top, model, numerics.get("fraction"), density, gravity, diameter)
    whole = math.isclose(r_disc, r_outer, rel_tol=1e-12)
    patches = [Patch("outer", 0.0, height, 0.0, outer or CellWall()),
               Patch("bottom", r_inner, r_outer if whole else r_disc, omega, floor,
                     "bottom_disc"),
               Patch("top", r_inner, r_outer, 0.0, top)]
    if not whole:
        patches.insert(2, Patch("bottom", r_disc, r_outer, 0.0, floor, "bottom_ring"))
    if r_inner > 0:
        patches.insert(0, Patch("inner", 0.0, height, 0.0, inner or CellWall()))
    return Cylinder(model, r_inner, r_outer, height, diameter, density, tuple(patches), lid,
                    gravity, kind="bowl", **numerics)


#: scene kinds: name -> builder of a Cylinder
KINDS = {"couette_depth": couette_depth, "split_bottom": split_bottom, "bowl": bowl}
