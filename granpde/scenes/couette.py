r"""The Couette shear cell: granular material between coaxial cylinders (:ref:`physics-couette`).

The inner cylinder (radius ``r_inner``) moves at surface speed ``wall_speed``;
the outer one (``r_outer``) at ``outer_speed`` (default 0). The material is
confined either by its **fill** (mean solids fraction of a closed cell: the
inventory is conserved) or by the **pressure** imposed at the outer wall.
Walls are no-slip or Johnson-Jackson partial slip, with an adiabatic, fixed
or Johnson-Jackson temperature condition. The scene decides which terms the
PDE carries (:attr:`Couette.terms`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from .._checks import check_positive, check_range, check_scalar
from ..models import Model

SLIP_CONDITIONS = ("no_slip", "johnson_jackson")
#: wall speeds beyond this (far beyond any granular flow) are rejected as input errors
MAX_SPEED = 1e4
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

    def __post_init__(self):
        if self.slip not in SLIP_CONDITIONS:
            msg = f"unknown wall slip condition {self.slip!r}; known: {', '.join(SLIP_CONDITIONS)}"
            raise ValueError(msg)
        if self.temperature not in TEMPERATURE_CONDITIONS:
            msg = (
                f"unknown wall temperature condition {self.temperature!r}; known: "
                f"{', '.join(TEMPERATURE_CONDITIONS)}"
            )
            raise ValueError(msg)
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
            object.__setattr__(self, "value", float(check_positive("value", self.value)))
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

    def __post_init__(self):
        for name in ("r_inner", "r_outer", "wall_speed", "diameter", "density", "outer_speed",
                     "radial_mobility"):
            object.__setattr__(self, name, check_scalar(name, getattr(self, name)))
        check_positive("r_inner", self.r_inner)
        check_positive("r_outer", self.r_outer)
        if self.r_inner >= self.r_outer:
            msg = f"r_inner must be < r_outer, got r_inner={self.r_inner}, r_outer={self.r_outer}"
            raise ValueError(msg)
        check_positive("diameter", self.diameter)
        check_positive("density", self.density)
        check_positive("radial_mobility", self.radial_mobility)
        for name in ("wall_speed", "outer_speed"):
            if abs(getattr(self, name)) > MAX_SPEED:
                msg = f"|{name}| must be <= {MAX_SPEED:g} m/s, got {getattr(self, name)!r}"
                raise ValueError(msg)
        if self.wall_speed == self.outer_speed:
            msg = "wall_speed must differ from outer_speed: the cell must be sheared"
            raise ValueError(msg)
        if not isinstance(self.cells, int) or isinstance(self.cells, bool) or self.cells < 8:
            msg = f"cells must be an integer >= 8, got {self.cells!r}"
            raise ValueError(msg)
        if not self.model.is_kinetic and (self.inner.slips or self.outer.slips
                                          or self.centrifugal):
            msg = (
                f"the {self.model.family} Couette cell is solved for no-slip walls without "
                "the centrifugal term (set slip = 'no_slip' and centrifugal = false)"
            )
            raise ValueError(msg)
        if (self.fill is None) == (self.pressure is None):
            msg = "give exactly one confinement: fill (mean solids fraction) or pressure (Pa)"
            raise ValueError(msg)
        if self.fill is not None:
            fill = check_scalar("fill", self.fill)
            check_range("fill", fill, 0.0, self.model.nu_max, low_open=True, high_open=True)
            object.__setattr__(self, "fill", fill)
        else:
            object.__setattr__(self, "pressure", float(check_positive("pressure", self.pressure)))
        if not isinstance(self.centrifugal, bool):
            msg = f"centrifugal must be true or false, got {self.centrifugal!r}"
            raise ValueError(msg)
        if self.model.is_kinetic and self.model.restitution >= 1.0 and not self._has_heat_sink():
            msg = (
                "with restitution = 1 the cell has no heat sink: fix a wall temperature or "
                "use Johnson-Jackson walls with wall_restitution < 1"
            )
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
