"""Every section and key of the scene files, declared once; the [model] keys read from the
model factories and closure registries."""

from __future__ import annotations

import dataclasses
import functools
import inspect

from .. import models
from .._checks import MAX_ITER, MAX_TOL, MIN_TOL
from ..closures import REGISTRIES
from ..planner.errors import RTOL_RANGE
from ..scenes.couette import (
    MAX_CELLS,
    MAX_RADIUS,
    MAX_SPEED,
    MIN_CELLS,
    SLIP_CONDITIONS,
    TEMPERATURE_CONDITIONS,
    Couette,
    Wall,
)
from ..solvers.steady import ORDERS, TOL, solve_steady
from .cylinder import KINDS as CYLINDER_KINDS
from .limits import (
    MAX_CELLS_HIGH_ORDER,
    MAX_PRESSURE,
    MAX_SHEAR_RATE,
    MIN_NU_MAX,
    cells_hint,
)
from .types import (
    BOOLEAN,
    FRACTION,
    INTEGER,
    NONNEGATIVE,
    NUMBER,
    POSITIVE,
    STRING,
    Key,
    Kind,
    Range,
    Section,
)


def _defaults(cls) -> dict:
    return {f.name: f.default for f in dataclasses.fields(cls)
            if f.default is not dataclasses.MISSING}


FAMILIES = tuple(models.FACTORIES)
KINETIC = models.KINETIC_FAMILIES
#: the families solved by the steady solver (tolerance and iterations apply)
SOLVED = (*KINETIC, "nonlocal")
#: the families of the radial cells (the newtonian fluid lives in the (r, z) cells)
RADIAL = tuple(f for f in FAMILIES if f != "newtonian")
#: the families whose Couette cell may be closed at a fill (nonlocal: uniform packing)
FILLED = tuple(f for f in RADIAL if f != "nonlocal")
_COUETTE = _defaults(Couette)
_WALL = _defaults(Wall)
_SOLVER = {k: p.default for k, p in inspect.signature(solve_steady).parameters.items()}
_RESTITUTION = inspect.signature(models.FACTORIES[KINETIC[0]]).parameters["restitution"].default

# -- the keys --------------------------------------------------------------------------

MATERIAL = Section("material", (
    Key("diameter", NUMBER, "grain diameter d", "m", range=POSITIVE, example=2e-3),
    Key("density", NUMBER, "grain (solid) density rho_s", "kg/m^3", range=POSITIVE,
        example=2500.0),
    Key("restitution", NUMBER, "coefficient of restitution e of grain collisions",
        default=_RESTITUTION, range=FRACTION, families=KINETIC),
), "the grains", required=True, required_keys=("diameter", "density"))

GEOMETRY = Section("geometry", (
    Key("r_inner", NUMBER, "radius of the inner cylinder", "m",
        range=Range(0.0, MAX_RADIUS, low_open=True), example=0.05),
    Key("r_outer", NUMBER, "radius of the outer cylinder (> r_inner)", "m",
        range=Range(0.0, MAX_RADIUS, low_open=True), example=0.07),
), "the annular gap between two coaxial cylinders", required=True,
    required_keys=("r_inner", "r_outer"))

_SPEEDS = Range(-MAX_SPEED, MAX_SPEED)
COUETTE_DRIVE = Section("drive", (
    Key("wall_speed", NUMBER, "surface speed of the inner cylinder (negative: clockwise)",
        "m/s", range=_SPEEDS, example=1.0),
    Key("omega", NUMBER, "angular velocity of the inner cylinder (instead of wall_speed)",
        "1/s", example=20.0),
    Key("outer_speed", NUMBER, "surface speed of the outer cylinder", "m/s",
        default=_COUETTE["outer_speed"], range=_SPEEDS),
), "the moving walls", required=True, one_of=(("wall_speed", "omega"),))

SHEAR_DRIVE = Section("drive", (
    Key("shear_rate", NUMBER, "uniform shear rate", "1/s",
        range=Range(0.0, MAX_SHEAR_RATE, low_open=True), example=10.0),
), "the imposed shear", required=True, required_keys=("shear_rate",))

_FILL = Key("fill", NUMBER, "mean solids fraction (below the model's nu_max)",
            range=Range(0.0, models.NU_MAX_BOUND, low_open=True, high_open=True),
            example=0.55)
SHEAR_CONFINEMENT = Section("confinement", (_FILL,), "the solids fraction of the sheared "
                            "material", required=True, required_keys=("fill",))
COUETTE_CONFINEMENT = Section("confinement", (
    dataclasses.replace(_FILL, families=FILLED),
    Key("pressure", NUMBER, "pressure imposed at the outer wall (material free to dilate)",
        "Pa", range=Range(0.0, MAX_PRESSURE, low_open=True), example=100.0),
), "closed cell at a fill, or open to a pressure", required=True,
    one_of=(("fill", "pressure"),))


def _wall(side: str) -> Section:
    jj = (("slip", ("johnson_jackson",)), ("temperature", ("johnson_jackson",)))
    return Section(f"walls.{side}", (
        Key("slip", STRING, "no slip, or Johnson-Jackson partial slip (mu_i: always no slip)",
            default=_WALL["slip"], choices=SLIP_CONDITIONS, families=KINETIC),
        Key("temperature", STRING, "granular-temperature condition: zero flux, a fixed "
            "value, or Johnson-Jackson slip heating minus wall dissipation",
            default=_WALL["temperature"], choices=TEMPERATURE_CONDITIONS, families=KINETIC),
        Key("specularity", NUMBER, "Johnson-Jackson specularity coefficient",
            default=_WALL["specularity"], range=FRACTION, families=KINETIC, when=jj),
        Key("wall_restitution", NUMBER, "particle-wall restitution",
            default=_WALL["wall_restitution"], range=FRACTION, families=KINETIC, when=jj),
        Key("value", NUMBER, "the fixed wall temperature", "m^2/s^2", range=POSITIVE,
            families=KINETIC, when=(("temperature", ("fixed",)),), example=1e-3),
    ), f"boundary conditions of the {side} cylinder (default: no slip, adiabatic)")


PHYSICS = Section("physics", (
    Key("centrifugal", BOOLEAN, "keep the centrifugal term rho nu u^2 / r of the radial "
        "balance", default=_COUETTE["centrifugal"], families=KINETIC),
    Key("conduction", BOOLEAN, "conduct the granular temperature (false: the algebraic "
        "local balance, shear heating = dissipation in every cell, as MFiX's and OpenFOAM's "
        "algebraic/equilibrium option)", default=_COUETTE["conduction"], families=KINETIC),
), "optional terms")

NUMERICS = Section("numerics", (
    Key("cells", INTEGER, "number of finite-volume cells across the gap",
        default=_COUETTE["cells"], range=Range(MIN_CELLS, MAX_CELLS), hint=cells_hint),
    Key("radial_mobility", NUMBER, "scale of the radial solids flux (pseudo-time only; "
        "the steady state does not depend on it)", default=_COUETTE["radial_mobility"],
        range=POSITIVE, families=KINETIC),
    Key("tol", NUMBER, "steady residual threshold (max |rate| x time scale)",
        default=TOL, range=Range(MIN_TOL, MAX_TOL), families=SOLVED),
    Key("max_iter", INTEGER, "most pseudo-time steps", default=_SOLVER["max_iter"],
        range=Range(1, MAX_ITER), families=SOLVED),
    Key("order", INTEGER, "order of the steady discretisation (4 and 6: kinetic models "
        f"without friction, at most {MAX_CELLS_HIGH_ORDER} cells)",
        default=_SOLVER["order"],
        choices=ORDERS, families=KINETIC),
    Key("rtol", NUMBER, "planned solve: granpde picks the physics, the order and the cells "
        "for this relative tolerance of the inner-wall stress and the profiles, and proves it "
        "(order and cells are then the planner's)", range=Range(*RTOL_RANGE),
        families=KINETIC, example=1e-4),
), "grid and steady solver")

# -- model keys, read from the factories and closure registries -------------------------
#: option values the factories check themselves (no registry lists them)
OPTION_CHOICES = {"form": ("B1", "B2", "B3")}
#: units of model keys (the rest are dimensionless)
MODEL_UNITS = {"friction_angle_deg": "deg", "shear_rate_reg": "1/s", "fr": "Pa",
               "coefficient": "Pa"}
#: allowed ranges of model keys, by name (the models check these and more; a key not
#: listed here is any finite number, checked by its model)
MODEL_RANGES = {
    "nu_max": Range(MIN_NU_MAX, models.NU_MAX_BOUND),
    "dilatancy": POSITIVE,
    "friction_angle_deg": Range(0.0, 90.0, low_open=True, high_open=True),
    "shear_rate_reg": POSITIVE,
    "beta": Range(1.0, 10.0),
    "mu_s": POSITIVE, "mu_2": POSITIVE, "i_0": POSITIVE,
    "fr": POSITIVE, "coefficient": POSITIVE, "c_eta": POSITIVE, "g0_ref": POSITIVE,
    "alpha": NONNEGATIVE, "n": NONNEGATIVE, "p": NONNEGATIVE, "exponent": NONNEGATIVE,
    "delta": NONNEGATIVE,
    "nu_min": Range(0.0, models.NU_MAX_BOUND, high_open=True),
    "b": POSITIVE, "A": NONNEGATIVE, "xi_cap": POSITIVE,
    "packing_fraction": Range(0.0, models.NU_MAX_BOUND, low_open=True),
    "nu_freeze": Range(0.0, models.NU_MAX_BOUND, high_open=True),
}
MODEL_DESCRIPTIONS = {
    "family": "the model family",
    "nu_max": "packing limit (random close packing)",
    "form": "form of the divergent viscosity (physics reference: Bocquet et al. 2001)",
    "dilatancy": "slope a of the dilatancy law nu = nu_max - a I",
    "friction_angle_deg": "internal friction angle",
    "shear_rate_reg": "regularisation of the frictional viscosity (Coulomb limit at 0)",
    "packing_fraction": "uniform packing fraction of the load",
    "frictional_heating": "frictional work as a source of granular temperature (a what-if; "
                          "off in MFiX and OpenFOAM)",
}


#: [model] family, the first key of every [model] section
FAMILY = Key("family", STRING, MODEL_DESCRIPTIONS["family"], choices=FAMILIES)


def _role(family: str, keyword: str, default) -> str | None:
    """The closure registry a string keyword of a factory chooses from, if any."""
    if keyword in REGISTRIES:
        return keyword
    owners = [role for role, reg in REGISTRIES.items() if default in reg.items]
    return owners[0] if len(owners) == 1 else None


def _settable(family: str, choice: dict, name: str, value: float) -> bool:
    try:
        models.build(family, **choice, **{name: value})
    except ValueError:
        return False
    return True


@functools.cache
def model_keys(family: str) -> tuple[Key, ...]:
    """The ``[model]`` keys of ``family``: its factory's keywords and the settable
    parameters of every closure a file can choose (each used when that closure is)."""
    params = inspect.signature(models.FACTORIES[family]).parameters
    options = {k: p.default for k, p in params.items()
               if p.kind is not p.VAR_KEYWORD and k != "restitution"}
    keys = [FAMILY]
    strings = {}
    for name, default in options.items():
        if isinstance(default, str):
            role = _role(family, name, default)
            choices = REGISTRIES[role].names() if role else OPTION_CHOICES.get(name)
            if choices is not None:
                choices = tuple(c for c in choices if _settable(family, {}, name, c))
                strings[name] = choices
            what = (f"{role} closure (granpde.closures)" if role else
                    MODEL_DESCRIPTIONS.get(name, f"option of the {family} model"))
            keys.append(Key(name, STRING, what, default=default, choices=choices))
        elif isinstance(default, bool):
            keys.append(Key(name, BOOLEAN, MODEL_DESCRIPTIONS.get(name, f"switch of the "
                                                                    f"{family} model"),
                            default=default))
        else:
            keys.append(Key(name, NUMBER, MODEL_DESCRIPTIONS.get(name, f"option of the "
                                                                   f"{family} model"),
                            MODEL_UNITS.get(name, "-"), default=default,
                            range=MODEL_RANGES.get(name)))
    keys += _closure_keys(family, strings, set(options))
    return tuple(keys)


def _closure_keys(family: str, strings: dict, options: set) -> list[Key]:
    """Closure parameters: ``{name: Key}`` with the choices of the string keywords under
    which each is settable (the others at their defaults)."""
    def present(choice: dict) -> dict:
        model = models.build(family, **choice)
        out = {}
        for role, ch in model.choices.items():
            for name, value in zip(ch.closure.params, ch.par, strict=True):
                if name not in options and _settable(family, choice, name, value):
                    out[name] = (value, role, ch.closure.name)
        return out

    base = present({})
    found: dict[str, dict] = {}
    for keyword, choices in strings.items():
        for choice in choices:
            for name, info in present({keyword: choice}).items():
                found.setdefault(name, {"info": info, "by": {}})
                found[name]["by"].setdefault(keyword, []).append(choice)
    keys = []
    for name, entry in found.items():
        by = entry["by"]
        if name in base:  # conditional only on keywords whose other choices drop it
            when = tuple((k, tuple(v)) for k, v in by.items() if len(v) < len(strings[k]))
            when = when if len(when) == 1 else ()
            value, role, closure = base[name]
        else:
            when = tuple((k, tuple(v)) for k, v in by.items())
            value, role, closure = entry["info"]
        owner = "closures" if when and len(when[0][1]) > 1 else f"closure {closure}"
        keys.append(Key(name, NUMBER, f"parameter of the {role} {owner}",
                        MODEL_UNITS.get(name, "-"), default=value,
                        range=MODEL_RANGES.get(name), when=when))
    return keys


def model_section(family: str) -> Section:
    return Section("model", model_keys(family), f"the {family} model: closures and "
                   "parameters", required=True, required_keys=("family",))


# -- the kinds ----------------------------------------------------------------------------
KINDS: dict[str, Kind] = {k.name: k for k in (
    Kind("simple_shear", "homogeneous simple shear: the exact steady state",
         (SHEAR_DRIVE, MATERIAL, SHEAR_CONFINEMENT), "simple_shear.toml", FILLED),
    Kind("couette", "the Couette cell: granular material between coaxial cylinders",
         (GEOMETRY, COUETTE_DRIVE, MATERIAL, COUETTE_CONFINEMENT, _wall("inner"),
          _wall("outer"), PHYSICS, NUMERICS), "couette_divergence.toml", RADIAL),
    *CYLINDER_KINDS,
)}
def scene_section() -> Section:
    """[scene], the first section of every kind (its kind choices are :data:`KINDS`)."""
    return Section("scene", (
        Key("kind", STRING, "the scene kind", choices=tuple(KINDS)),
        Key("name", STRING, "a free label (not used by the solver)",
            example="my scene"),
    ), "what the file describes", required=True, required_keys=("kind",))


def sections(kind: str, family: str) -> tuple[Section, ...]:
    """Every section of ``kind``: [scene], the kind's own, and [model] with the keys of
    ``family``."""
    return (scene_section(), *KINDS[kind].sections, model_section(family))


def example_data(kind: str, family: str) -> dict:
    """A minimal valid scene file of ``kind`` and ``family`` as data: the required sections
    with their required keys (the first of each exactly-one group) at their example values."""
    out: dict = {}
    for sec in sections(kind, family):
        if not sec.required:
            continue
        names = [*sec.required_keys, *(next(k for k in group if sec.key(k).families is None
                                            or family in sec.key(k).families)
                                       for group in sec.one_of)]
        table = {n: sec.key(n).example for n in names}
        if sec.name == "scene":
            table["kind"] = kind
        elif sec.name == "model":
            table["family"] = family
        out[sec.name] = table
    return out
