"""Valid Couette scene files drawn over the documented input space.

:func:`scene_data` draws one scene file (the nested tables of a TOML file, numbers
rounded to the four significant digits a user writes) from a source of random choices,
:class:`NumpyDraws` (a fixed-seed sample: :func:`sample`) or a hypothesis ``draw``
(``tests/robustness``), so the benchmark and the property tests draw from one
definition. Every drawn file passes :func:`granpde.schema.validate` and builds a scene;
a draw the scene constructor refuses (an inertial-number estimate outside its range) is
drawn again.

The space (each independently unless said):

* family: ktgf, ktgf_friction, divergence, mu_i; closures from their registries
  (defaults half of the time), divergence form B1/B2/B3 with beta 1-3, friction angles
  15-40 deg, nu_max 0.60-0.66 (the default 0.63 half of the time);
* restitution 0.3-0.99; grains 0.2-5 mm, 500-8000 kg/m^3;
* gap 4-200 grain diameters (log-uniform), inner radius 1 cm - 0.5 m;
* wall speed 1e-3-10 m/s (log-uniform, either sense, given as omega a fifth of the
  time), the outer wall at rest or counter-moving;
* fill 0.05-0.55 or 0.55 .. nu_max - 0.005 (uniform, each half of the time), or a
  pressure from an inertial number (|V| / gap) d / sqrt(p / rho_s) log-uniform in
  1e-5 .. 1 (at most half the largest pressure a file may give), written in Pa;
* each wall: no slip or Johnson-Jackson slip, adiabatic, fixed or Johnson-Jackson
  temperature (specularity 1e-3-1, wall restitution 0.5-1, a fixed temperature
  1e-2-10 times (d V / gap)^2);
* centrifugal term on or off, conduction off a tenth of the time;
* order 2, 4 or 6 (4 and 6 without friction), 32-256 cells, a tolerance 1e-10-1e-6 a
  tenth of the time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .. import io, schema
from ..closures import REGISTRIES
from ..schema.limits import MAX_PRESSURE

#: family weights of the sample
FAMILY_WEIGHTS = {"ktgf": 0.3, "ktgf_friction": 0.25, "divergence": 0.3, "mu_i": 0.15}
RESTITUTION = (0.3, 0.99)
GAP_DIAMETERS = (4.0, 200.0)
WALL_SPEED = (1e-3, 10.0)
INERTIAL = (1e-5, 1.0)
CELLS = (32, 64, 128, 256)
#: how often a draw is redrawn before giving up (the scene constructor's own range checks)
ATTEMPTS = 20


class NumpyDraws:
    """Random choices from a numpy generator (a reproducible sample)."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng

    def uniform(self, low: float, high: float) -> float:
        return float(self.rng.uniform(low, high))

    def log_uniform(self, low: float, high: float) -> float:
        return float(math.exp(self.rng.uniform(math.log(low), math.log(high))))

    def choice(self, options: Sequence, weights: Sequence[float] | None = None):
        p = None if weights is None else np.asarray(weights, dtype=float) / np.sum(weights)
        return options[int(self.rng.choice(len(options), p=p))]

    def chance(self, p: float) -> bool:
        return bool(self.rng.random() < p)


def _sig(x: float, digits: int = 4) -> float:
    """``x`` as a user writes it: ``digits`` significant digits."""
    return float(f"{x:.{digits}g}")


def _model(draw, family: str) -> dict:
    table: dict = {"family": family}
    if family == "mu_i":
        if draw.chance(0.5):
            table["mu_s"] = _sig(draw.uniform(0.25, 0.45))
            table["mu_2"] = _sig(table["mu_s"] + draw.uniform(0.1, 0.4))
        return table
    if draw.chance(0.5):
        table["nu_max"] = _sig(draw.uniform(0.60, 0.66))
    roles = ["radial", "pressure", "conductivity"]
    if family != "divergence":
        roles.append("viscosity")
    for role in roles:
        if draw.chance(0.5):
            names = [n for n in REGISTRIES[role].names() if not n.startswith("bocquet")]
            table[role] = draw.choice(names)
    if family == "divergence":
        table["form"] = draw.choice(("B1", "B2", "B3"))
        table["beta"] = _sig(draw.uniform(1.0, 3.0))
    if family == "ktgf_friction":
        table["friction_angle_deg"] = _sig(draw.uniform(15.0, 40.0))
        table["frictional_pressure"] = draw.choice(("johnson_jackson", "schaeffer", "none"),
                                                   (0.6, 0.2, 0.2))
    return table


def _wall(draw, temperature_scale: float) -> dict:
    wall = {"slip": draw.choice(("no_slip", "johnson_jackson")),
            "temperature": draw.choice(("adiabatic", "fixed", "johnson_jackson"),
                                       (0.4, 0.3, 0.3))}
    if "johnson_jackson" in wall.values():
        wall["specularity"] = _sig(draw.log_uniform(1e-3, 1.0))
        wall["wall_restitution"] = _sig(draw.uniform(0.5, 1.0))
    if wall["temperature"] == "fixed":
        wall["value"] = _sig(temperature_scale * draw.log_uniform(1e-2, 10.0))
    return wall


def scene_data(draw, cells: tuple[int, ...] = CELLS) -> dict:
    """One valid Couette scene file (nested tables) from ``draw``'s choices (``cells``: the
    grids to draw from, the first four weighted as :data:`CELLS`)."""
    for _ in range(ATTEMPTS):
        data = _one(draw, cells)
        try:
            io.couette_from_dict(data)
        except schema.SceneError as err:
            if "inertial number" in str(err):
                continue  # the constructor's estimate: draw another pressure
            raise
        return data
    msg = f"no valid scene in {ATTEMPTS} draws"
    raise RuntimeError(msg)


def _one(draw, cells: tuple[int, ...]) -> dict:
    family = draw.choice(tuple(FAMILY_WEIGHTS), tuple(FAMILY_WEIGHTS.values()))
    kinetic = family != "mu_i"
    d = _sig(draw.log_uniform(2e-4, 5e-3))
    rho = _sig(draw.log_uniform(500.0, 8000.0))
    r_in = _sig(draw.log_uniform(0.01, 0.5))
    grains = draw.log_uniform(*GAP_DIAMETERS)
    r_out = _sig(r_in + grains * d, 6)
    if (r_out - r_in) / d < GAP_DIAMETERS[0]:  # rounding below the smallest gap
        r_out = _sig(r_in + GAP_DIAMETERS[0] * d * 1.001, 8)
    speed = _sig(draw.log_uniform(*WALL_SPEED))
    if kinetic and draw.chance(0.2):
        speed = -speed
    drive: dict = {}
    outer = 0.0
    if draw.chance(0.3):
        outer = _sig(draw.uniform(-0.5, 0.5) * speed if kinetic else
                     -draw.uniform(0.0, 0.5) * abs(speed))
        drive["outer_speed"] = outer
    if draw.chance(0.2):
        drive["omega"] = _sig(speed / r_in)
    else:
        drive["wall_speed"] = speed
    data = {"scene": {"kind": "couette", "name": "robustness sample"},
            "geometry": {"r_inner": r_in, "r_outer": r_out},
            "drive": drive,
            "material": {"diameter": d, "density": rho},
            "model": _model(draw, family)}
    if kinetic:
        data["material"]["restitution"] = _sig(draw.uniform(*RESTITUTION), 3)
    nu_max = data["model"].get("nu_max", 0.63)
    rate = abs(speed - outer) / (r_out - r_in)
    if draw.chance(0.5):
        dense = draw.chance(0.5)
        fill = draw.uniform(0.55, nu_max - 0.005) if dense else draw.uniform(0.05, 0.55)
        data["confinement"] = {"fill": _sig(fill)}
    else:
        low = max(INERTIAL[0], rate * d / math.sqrt(0.5 * MAX_PRESSURE / rho))
        inertial = draw.log_uniform(low, INERTIAL[1])
        data["confinement"] = {"pressure": _sig(rho * (rate * d / inertial) ** 2)}
    numerics: dict = {"cells": draw.choice(cells, (0.15, 0.35, 0.35, 0.15)[:len(cells)])}
    if kinetic:
        data["walls"] = {side: _wall(draw, (d * rate) ** 2) for side in ("inner", "outer")}
        data["physics"] = {"centrifugal": draw.chance(0.5)}
        if draw.chance(0.1):
            data["physics"]["conduction"] = False
        if family != "ktgf_friction":
            numerics["order"] = draw.choice((2, 4, 6), (0.5, 0.25, 0.25))
        if draw.chance(0.1):
            numerics["tol"] = _sig(draw.log_uniform(1e-10, 1e-6), 2)
    data["numerics"] = numerics
    return data


def sample(n: int = 400, seed: int = 2024) -> list[dict]:
    """``n`` valid scene files, the same for the same seed."""
    draw = NumpyDraws(np.random.default_rng(seed))
    return [scene_data(draw) for _ in range(n)]


def regions(data: dict) -> list[str]:
    """The regions of the input space a scene file belongs to (the rows of the
    benchmark's table)."""
    model, conf = data["model"], data["confinement"]
    family = model["family"]
    geom, mat, drive = data["geometry"], data["material"], data["drive"]
    out = [f"family {family}", "fill" if "fill" in conf else "pressure"]
    if family == "divergence" and "pressure" in conf:
        out.append("pressure-confined divergence")
    e = mat.get("restitution")
    if e is not None and e <= 0.5:
        out.append("restitution 0.3-0.5")
    grains = (geom["r_outer"] - geom["r_inner"]) / mat["diameter"]
    if grains >= 60:
        out.append("gap 60-200 d")
    elif grains >= 25:
        out.append("gap 25-60 d")
    speed = drive["wall_speed"] if "wall_speed" in drive else drive["omega"] * geom["r_inner"]
    if abs(speed - drive.get("outer_speed", 0.0)) < 1e-2:
        out.append("wall speed < 1 cm/s")
    if data["numerics"].get("order", 2) > 2:
        out.append("order 4 and 6")
    if conf.get("fill", 0.0) >= 0.58:
        out.append("fill >= 0.58")
    walls = data.get("walls", {})
    if any(w["slip"] == "johnson_jackson" for w in walls.values()):
        out.append("Johnson-Jackson slip")
    if any(w["temperature"] == "fixed" for w in walls.values()):
        out.append("fixed wall temperature")
    if data.get("physics", {}).get("centrifugal"):
        out.append("centrifugal")
    return out
