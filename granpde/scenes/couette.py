r"""The Couette shear cell: granular material between coaxial cylinders (:ref:`physics-couette`).

The inner cylinder (radius ``r_inner``) moves at surface speed ``wall_speed``;
the outer one (``r_outer``) at ``outer_speed`` (default 0). The material is
confined either by its **fill** (mean solids fraction of a closed cell: the
inventory is conserved) or by the **pressure** imposed at the outer wall.
Walls are no-slip or Johnson-Jackson partial slip, with an adiabatic, fixed
or Johnson-Jackson temperature condition. The scene decides which terms the
PDE carries (:attr:`Couette.terms`).

The constructor refuses, with a one-line message naming the argument, what no
unit system makes sensible (the limits are the module constants below): a gap
under ``MIN_GAP_DIAMETERS`` or over ``MAX_GAP_DIAMETERS`` grain diameters,
radii beyond ``MAX_RADIUS`` or ``MAX_RADIUS_RATIO``, more than ``MAX_CELLS``
cells, scales outside ``SCALE_RANGE`` and, for a pressure-confined cell, an
estimated inertial number outside ``INERTIAL_RANGE``. Scene files add checks
on SI magnitudes (:mod:`granpde.schema`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import ClassVar

from .._checks import check_choice, check_integer, check_positive, check_range, check_scalar
from ..models import Model

SLIP_CONDITIONS = ("no_slip", "johnson_jackson")
#: wall speeds beyond this (far beyond any granular flow) are rejected as input errors
MAX_SPEED = 1e4
#: fewest grain diameters across the gap: a continuum needs several grains across; narrower
#: gaps are a few layers of grains (and in a scene file usually a diameter in mm)
MIN_GAP_DIAMETERS = 4.0
#: most grain diameters across the gap: the grain scale sets the width of the shear bands
#: (a few d), which no grid of at most MAX_CELLS cells resolves in a gap 1e5 times wider
#: (at 2e7 d the solver converged with r^2 tau varying by 49 % across the gap)
MAX_GAP_DIAMETERS = 1e5
#: largest radius [m], larger than the Earth's (planar-limit cells use up to 1e6 m)
MAX_RADIUS = 1e7
#: largest r_outer / r_inner: 1/r^2 grows by the square of it across the gap
MAX_RADIUS_RATIO = 1e3
#: smallest gap / r_outer: the cell faces r_inner + k h must stay distinct in double
#: precision (the planar-limit cells of granpde.bench use 2e-8)
MIN_RELATIVE_GAP = 1e-10
#: most cells: 8192 cells converge to the default tolerance on the default scenes (0.1-0.6 s,
#: about 20 MB); at 16384 the residual stalls at its round-off floor (about 1e-6, growing
#: like cells^2) above it, and the second-order error (~cells^-2) is already below what the
#: residual resolves
MAX_CELLS = 8192
#: fewest cells
MIN_CELLS = 8
#: range of the inertial number (|V| / gap) d / sqrt(p / rho_s) that a pressure-confined cell
#: is estimated at before solving: dense flows are 1e-3..1, rapid ones up to ~10; outside
#: this range the speed or the pressure is off by orders of magnitude (a unit mistake)
INERTIAL_RANGE = (1e-9, 1e3)
#: the cell's scales (temperature (d V / gap)^2, stress rho_s (d V / gap)^2, torque
#: r_outer^2 times the stress) must lie within these, far inside the floating-point range
SCALE_RANGE = (1e-150, 1e150)
TEMPERATURE_CONDITIONS = ("adiabatic", "fixed", "johnson_jackson")


@dataclass(frozen=True)
class Wall:
    """Boundary conditions of one cylinder wall.

    Attributes:
        slip: ``"no_slip"`` or ``"johnson_jackson"`` (slip relative to the moving wall).
        temperature: ``"adiabatic"``, ``"fixed"`` (``value`` in m^2/s^2) or
            ``"johnson_jackson"`` (slip heating minus wall dissipation).
        specularity: Johnson-Jackson specularity coefficient, in (0, 1].
        wall_restitution: particle-wall restitution, in (0, 1].
        value: wall temperature for ``temperature = "fixed"``.
    """

    slip: str = "no_slip"
    temperature: str = "adiabatic"
    specularity: float = 0.5
    wall_restitution: float = 0.9
    value: float | None = None
    #: the slip conditions this kind of wall takes
    SLIPS: ClassVar[tuple[str, ...]] = SLIP_CONDITIONS

    def __post_init__(self):
        check_choice("slip", self.slip, self.SLIPS)
        check_choice("temperature", self.temperature, TEMPERATURE_CONDITIONS)
        spec = check_scalar("specularity", self.specularity)
        check_range("specularity", spec, 0.0, 1.0, low_open=True)
        e_w = check_scalar("wall_restitution", self.wall_restitution)
        check_range("wall_restitution", e_w, 0.0, 1.0, low_open=True)
        object.__setattr__(self, "specularity", spec)
        object.__setattr__(self, "wall_restitution", e_w)
        if self.temperature == "fixed":
            if self.value is None:
                msg = "a wall with temperature = 'fixed' needs a value (m^2/s^2)"
                raise ValueError(msg)
            value = check_scalar("value", self.value)
            object.__setattr__(self, "value", float(check_positive("value", value)))
        elif self.value is not None:
            msg = f"value is only used with temperature = 'fixed', not {self.temperature!r}"
            raise ValueError(msg)

    @property
    def slips(self) -> bool:
        return self.slip == "johnson_jackson"

    def describe(self) -> dict:
        out = {"slip": self.slip, "temperature": self.temperature}
        if self.slips or self.temperature == "johnson_jackson":
            out.update(specularity=self.specularity, wall_restitution=self.wall_restitution)
        if self.value is not None:
            out["value"] = self.value
        return out


@dataclass(frozen=True)
class Couette:
    """A Couette cell described by data (SI units)."""

    model: Model
    r_inner: float
    r_outer: float
    wall_speed: float
    diameter: float
    density: float
    fill: float | None = None
    pressure: float | None = None
    inner: Wall = field(default_factory=Wall)
    outer: Wall = field(default_factory=Wall)
    outer_speed: float = 0.0
    centrifugal: bool = False
    cells: int = 128
    radial_mobility: float = 1.0
    conduction: bool = True

    def __post_init__(self):
        if not isinstance(self.model, Model):
            msg = f"model must be a granpde Model (see granpde.models), got {self.model!r}"
            raise ValueError(msg)
        for name in ("r_inner", "r_outer", "wall_speed", "diameter", "density", "outer_speed",
                     "radial_mobility"):
            object.__setattr__(self, name, check_scalar(name, getattr(self, name)))
        for name in ("inner", "outer"):
            if not isinstance(getattr(self, name), Wall):
                msg = f"{name} must be a Wall, got {getattr(self, name)!r}"
                raise ValueError(msg)
        check_range("r_inner", self.r_inner, 0.0, MAX_RADIUS, low_open=True)
        check_range("r_outer", self.r_outer, 0.0, MAX_RADIUS, low_open=True)
        if self.r_inner >= self.r_outer:
            msg = f"r_inner must be < r_outer, got r_inner={self.r_inner}, r_outer={self.r_outer}"
            raise ValueError(msg)
        check_positive("diameter", self.diameter)
        check_positive("density", self.density)
        check_positive("radial_mobility", self.radial_mobility)
        self._check_geometry()
        for name in ("wall_speed", "outer_speed"):
            if abs(getattr(self, name)) > MAX_SPEED:
                msg = f"|{name}| must be <= {MAX_SPEED:g} m/s, got {getattr(self, name)!r}"
                raise ValueError(msg)
        if self.wall_speed == self.outer_speed:
            msg = "wall_speed must differ from outer_speed: the cell must be sheared"
            raise ValueError(msg)
        object.__setattr__(self, "cells", check_integer("cells", self.cells, MIN_CELLS,
                                                        MAX_CELLS))
        if self.model.family == "newtonian":
            msg = ("the newtonian family is solved in the (r, z) cells (kind = "
                   "'couette_depth'), not in the radial Couette cell")
            raise ValueError(msg)
        if not self.model.is_kinetic and (self.inner.slips or self.outer.slips
                                          or self.centrifugal):
            msg = (
                f"the {self.model.family} Couette cell is solved for no-slip walls without "
                "the centrifugal term (set slip = 'no_slip' and centrifugal = false)"
            )
            raise ValueError(msg)
        if not self.model.is_kinetic:
            self._check_no_temperature()
        if (self.fill is None) == (self.pressure is None):
            msg = "give exactly one confinement: fill (mean solids fraction) or pressure (Pa)"
            raise ValueError(msg)
        if self.model.family == "nonlocal" and self.fill is not None:
            msg = ("fill confinement does not apply to the nonlocal family (its packing is "
                   "uniform, the model's packing_fraction): give a pressure (Pa) instead")
            raise ValueError(msg)
        if self.fill is not None:
            fill = check_scalar("fill", self.fill)
            check_range("fill", fill, 0.0, self.model.nu_max, low_open=True, high_open=True)
            object.__setattr__(self, "fill", fill)
        else:
            pressure = check_scalar("pressure", self.pressure)
            object.__setattr__(self, "pressure", float(check_positive("pressure", pressure)))
        for name in ("centrifugal", "conduction"):
            if not isinstance(getattr(self, name), bool):
                msg = f"{name} must be true or false, got {getattr(self, name)!r}"
                raise ValueError(msg)
        self._check_scales()
        if self.model.is_kinetic and self.model.restitution >= 1.0 and not self._has_heat_sink():
            msg = (
                "with restitution = 1 the cell has no heat sink: fix a wall temperature or "
                "use Johnson-Jackson walls with wall_restitution < 1"
            )
            raise ValueError(msg)

    def _check_no_temperature(self) -> None:
        """A family without granular temperature takes no temperature condition."""
        family = self.model.family
        for name in ("inner", "outer"):
            wall = getattr(self, name)
            if wall.temperature != "adiabatic":
                msg = (f"{name}: the {family} family has no granular temperature, so its "
                       f"walls take no temperature condition (got temperature = "
                       f"{wall.temperature!r}; leave the default)")
                raise ValueError(msg)
        if not self.conduction:
            msg = (f"conduction: the {family} family has no granular temperature to conduct "
                   "(leave conduction = true)")
            raise ValueError(msg)

    def _check_geometry(self) -> None:
        """The gap against the grain size and the radii (dimensionless, so the same in
        any unit system)."""
        grains = self.gap / self.diameter
        where = (f"the gap r_outer - r_inner = {self.gap:g} is {grains:.3g} grain diameters "
                 f"(diameter = {self.diameter:g})")
        if grains < 1.0:
            msg = f"{where}: narrower than one grain; are the radii and the diameter in metres?"
            raise ValueError(msg)
        if grains < MIN_GAP_DIAMETERS:
            msg = (f"{where}: a continuum model needs at least {MIN_GAP_DIAMETERS:g}; is the "
                   "diameter in metres?")
            raise ValueError(msg)
        if grains > MAX_GAP_DIAMETERS:
            msg = (f"{where}: more than {MAX_GAP_DIAMETERS:g}, far beyond what a grid resolves "
                   "at the grain scale; are the radii and the diameter in metres?")
            raise ValueError(msg)
        if self.r_outer > MAX_RADIUS_RATIO * self.r_inner:
            msg = (f"r_outer / r_inner must be <= {MAX_RADIUS_RATIO:g}, got r_inner = "
                   f"{self.r_inner:g}, r_outer = {self.r_outer:g}")
            raise ValueError(msg)
        if self.gap < MIN_RELATIVE_GAP * self.r_outer:
            msg = (f"the gap {self.gap:g} is below {MIN_RELATIVE_GAP:g} of r_outer = "
                   f"{self.r_outer:g}: its cells cannot be told apart in double precision")
            raise ValueError(msg)

    def _check_scales(self) -> None:
        """Scales of the solution within the floating-point range, and a plausible inertial
        number for a pressure-confined cell."""
        rate = self.speed_scale / self.gap
        temperature = (self.diameter * rate) ** 2
        stress = self.density * temperature
        low, high = SCALE_RANGE
        for name, value in (("temperature", temperature), ("stress", stress),
                            ("torque", stress * self.r_outer**2)):
            if not low <= value <= high:
                msg = (f"the cell's {name} scale {value:g} (from wall speeds, gap, diameter "
                       f"and density) is outside [{low:g}, {high:g}]: check their units")
                raise ValueError(msg)
        if self.pressure is not None:
            inertial = rate * self.diameter / math.sqrt(self.pressure / self.density)
            if not INERTIAL_RANGE[0] <= inertial <= INERTIAL_RANGE[1]:
                msg = (f"wall speeds, pressure {self.pressure:g} Pa and diameter give an "
                       f"inertial number (|V| / gap) d / sqrt(p / rho_s) = {inertial:.3g}, "
                       f"outside [{INERTIAL_RANGE[0]:g}, {INERTIAL_RANGE[1]:g}]: is the "
                       "pressure in Pa and the speed in m/s?")
                raise ValueError(msg)

    def _has_heat_sink(self) -> bool:
        return any(
            w.temperature == "fixed"
            or (w.temperature == "johnson_jackson" and w.wall_restitution < 1.0)
            for w in (self.inner, self.outer)
        )

    @property
    def gap(self) -> float:
        return self.r_outer - self.r_inner

    @property
    def omega(self) -> float:
        """Angular velocity of the inner cylinder [1/s]."""
        return self.wall_speed / self.r_inner

    @property
    def speed_scale(self) -> float:
        return abs(self.wall_speed - self.outer_speed)

    @property
    def terms(self) -> dict[str, bool]:
        """Which terms the PDE carries for this scene."""
        return {
            "friction": self.model.has_friction,
            "centrifugal": self.centrifugal,
            "conduction": self.conduction,
            "inner_slip": self.inner.slips,
            "outer_slip": self.outer.slips,
            "pressure_outlet": self.pressure is not None,
        }

    def with_(self, **changes) -> Couette:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def describe(self) -> dict:
        out = {
            "kind": "couette",
            "r_inner": self.r_inner,
            "r_outer": self.r_outer,
            "wall_speed": self.wall_speed,
            "outer_speed": self.outer_speed,
            "diameter": self.diameter,
            "density": self.density,
            "centrifugal": self.centrifugal,
            "conduction": self.conduction,
            "cells": self.cells,
            "radial_mobility": self.radial_mobility,
            "walls": {"inner": self.inner.describe(), "outer": self.outer.describe()},
            "model": self.model.describe(),
        }
        out["confinement"] = {"fill": self.fill} if self.fill is not None else {
            "pressure": self.pressure}
        return out

    def gap_in_diameters(self) -> float:
        return self.gap / self.diameter
