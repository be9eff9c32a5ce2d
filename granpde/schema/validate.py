"""The validator: a parsed scene file against the declared sections, keys and rules."""

from __future__ import annotations

from dataclasses import dataclass

from .. import models
from .._checks import _short
from .keys import FAMILY, KINDS, model_keys, scene_section, sections
from .limits import (
    MAX_CELLS_HIGH_ORDER,
    MAX_DENSITY,
    MAX_DIAMETER,
    MAX_FILE_SPEED,
    MIN_DENSITY,
    MIN_DIAMETER,
    MM_GAP,
    MM_RADIUS,
)
from .types import NUMBER, Key, Rule, SceneError, Section, _literal


@dataclass
class ValidScene:
    """A scene file whose keys are each valid: ``values[section][key]`` holds the given
    values and the defaults of the used keys ([model]: the given keys only, the factory
    supplies the rest), ``model`` the model they build."""

    kind: str
    family: str
    values: dict[str, dict]
    model: models.Model
    #: (section, key) of every key this scene uses (given or not)
    used: frozenset[tuple[str, str]] = frozenset()

    def get(self, section: str, key: str):
        """A key's value, its default where absent (None where it has none)."""
        value = self.values.get(section, {}).get(key)
        if value is None and section == "model":
            keys = {k.name: k for k in model_keys(self.family)}
            return keys[key].default if key in keys else None
        return value

    def as_data(self) -> dict:
        """The checked values as nested tables (a scene file's data, defaults included)."""
        out: dict = {}
        for name, table in self.values.items():
            head, _, sub = name.partition(".")
            if sub:
                out.setdefault(head, {})[sub] = dict(table)
            else:
                out[head] = dict(table)
        return out


def validate(data: dict, source: str | None = None) -> ValidScene:
    """Check a parsed scene file against the schema.

    Raises:
        SceneError: one line naming the section and key (and ``source``, the file).
    """
    try:
        return _validate(data)
    except SceneError as err:
        if source is None:
            raise
        msg = f"{source}: {err}"
        raise SceneError(msg) from None


def _validate(data) -> ValidScene:
    if not isinstance(data, dict):
        msg = f"a scene file is a table of sections, got {_short(data)}"
        raise SceneError(msg)
    scene = _table("scene", data.get("scene"), required=True)
    kind = _value("[scene]", scene_section().key("kind"), scene.get("kind"), missing=True)
    model_table = _table("model", data.get("model"), required=True)
    family = _value("[model]", FAMILY, model_table.get("family"), missing=True)
    takes = KINDS[kind].families
    if takes is not None and family not in takes:
        msg = (f"[model] family {family!r} has no {kind} scene; families of {kind}: "
               f"{', '.join(takes)}")
        raise SceneError(msg)
    all_sections = sections(kind, family)
    _check_layout(kind, data, all_sections)
    values, used = {}, set()
    for sec in all_sections:
        values[sec.name], names = _section(sec, _lookup(data, sec.name), family)
        used.update((sec.name, n) for n in names)
    model = _build_model(family, values["model"], values["material"])
    valid = ValidScene(kind, family, values, model, frozenset(used))
    for rule in RULES:
        if kind in rule.kinds and (msg := rule.check(valid)):
            raise SceneError(msg)
    return valid


def _table(name: str, value, required: bool = False) -> dict:
    if value is None:
        if required:
            msg = f"missing section [{name}]"
            raise SceneError(msg)
        return {}
    if not isinstance(value, dict):
        msg = f"[{name}] must be a table (a section), got {_shown(value)}"
        raise SceneError(msg)
    return value


def _lookup(data: dict, dotted: str):
    table = data
    for part in dotted.split("."):
        table = table.get(part) if isinstance(table, dict) else None
    return table


def _check_layout(kind: str, data: dict, all_sections) -> None:
    """Every top-level entry a section of ``kind``, every nested table a declared one."""
    names = [s.name for s in all_sections]
    heads = list(dict.fromkeys(n.split(".")[0] for n in names))
    for name, value in data.items():
        if name not in heads:
            what = "section" if isinstance(value, dict) else "key"
            msg = (f"unknown {what} {'[' + name + ']' if what == 'section' else repr(name)} "
                   f"at the top level for kind = \"{kind}\"; valid sections: "
                   + ", ".join(f"[{h}]" for h in heads))
            raise SceneError(msg)
    for head in heads:
        subs = [n.split(".", 1)[1] for n in names if n.startswith(head + ".")]
        if not subs or head not in data:
            continue
        table = _table(head, data[head])
        for sub, value in table.items():
            if sub not in subs:
                msg = (f"unknown section [{head}.{sub}]; valid: "
                       + ", ".join(f"[{head}.{s}]" for s in subs))
                raise SceneError(msg)
            _table(f"{head}.{sub}", value)


def _shown(value) -> str:
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return f"a list {_short(value)}"
    return _short(value)


def _value(ref: str, key: Key, value, missing: bool = False):
    if value is None and missing:
        msg = f"{ref} needs {key.name} ({key.expected()})"
        raise SceneError(msg)
    if not key.accepts(value):
        hint = key.hint(value) if key.hint else ""
        msg = f"{ref} {key.name} must be {key.expected()}, got {_shown(value)}{hint}"
        raise SceneError(msg)
    return float(value) if key.type == NUMBER else value


def _section(sec: Section, table, family: str) -> tuple[dict, list[str]]:
    """The checked values of one section and the names of the keys it uses; ``context``
    holds the defaults too (the conditions of conditional keys read it)."""
    ref = f"[{sec.name}]"
    table = _table(sec.name, table, required=sec.required)
    keys = {k.name: k for k in sec.keys}
    values, context = {}, {}
    for key in [k for k in sec.keys if not k.when] + [k for k in sec.keys if k.when]:
        used = _used(key, family, context)
        if key.name in table:
            if not used:
                raise SceneError(_unused(sec, key, family, context))
            values[key.name] = context[key.name] = _value(ref, key, table[key.name])
        elif used and key.default is not None:
            context[key.name] = key.default
            if sec.name != "model":  # the model factory fills its own defaults
                values[key.name] = key.default
        elif used and key.when:
            msg = f"{ref} needs {key.name} ({key.expected()}) with {key.condition()}"
            raise SceneError(msg)
    for name in table:
        if name not in keys:
            note = f" for family {family}" if sec.name == "model" else ""
            msg = (f"unknown key {name!r} in {ref}{note}; valid: "
                   + (", ".join(_valid_here(sec, family, context)) or "none"))
            raise SceneError(msg)
    for name in sec.required_keys:
        if name not in table:
            msg = f"{ref} needs {name} ({keys[name].expected()})"
            raise SceneError(msg)
    for group in sec.one_of:
        given = [k for k in group if k in table]
        if len(given) != 1:
            msg = f"{ref} needs exactly one of {' or '.join(group)}" + (
                f", got {' and '.join(given)}" if given else "")
            raise SceneError(msg)
    return values, _valid_here(sec, family, context)


def _used(key: Key, family: str, context: dict) -> bool:
    if key.families is not None and family not in key.families:
        return False
    return not key.when or any(context.get(k) in vals for k, vals in key.when)


def _valid_here(sec: Section, family: str, context: dict) -> list[str]:
    return [k.name for k in sec.keys if _used(k, family, context)]


def _unused(sec: Section, key: Key, family: str, context: dict) -> str:
    ref = f"[{sec.name}] {key.name}"
    valid = ", ".join(_valid_here(sec, family, context)) or "none"
    if key.families is not None and family not in key.families:
        return (f"{ref} is not used by the {family} family (only by "
                f"{', '.join(key.families)}); valid here: {valid}")
    now = ", ".join(f"{k} = {_literal(context.get(k))}" for k, _ in key.when)
    return f"{ref} is not used with {now} (only with {key.condition()}); valid here: {valid}"


def _build_model(family: str, table: dict, material: dict) -> models.Model:
    options = {k: v for k, v in table.items() if k != "family"}
    if "restitution" in material:
        options["restitution"] = material["restitution"]
    try:
        return models.build(family, **options)
    except ValueError as err:
        msg = f"[model] {err}"
        raise SceneError(msg) from None


# -- rules across keys ------------------------------------------------------------------
def _diameter(v: ValidScene) -> str | None:
    d = v.get("material", "diameter")
    if d > MAX_DIAMETER:
        return (f"[material] diameter = {d:g} m is larger than any grain (at most "
                f"{MAX_DIAMETER:g} m): diameters are in metres, {d:g} mm is {d / 1e3:g}")
    if d < MIN_DIAMETER:
        return (f"[material] diameter = {d:g} m is below {MIN_DIAMETER:g} m (1 um): powders "
                "that fine are cohesive, outside these dry-grain models; diameters are in "
                "metres")
    return None


def _density(v: ValidScene) -> str | None:
    rho = v.get("material", "density")
    if rho < MIN_DENSITY:
        return (f"[material] density = {rho:g} kg/m^3 is below {MIN_DENSITY:g}: densities "
                f"are in kg/m^3, {rho:g} g/cm^3 is {rho * 1e3:g}")
    if rho > MAX_DENSITY:
        return f"[material] density = {rho:g} kg/m^3 is above any solid ({MAX_DENSITY:g})"
    return None


def _radii(v: ValidScene) -> str | None:
    r_in, r_out = v.get("geometry", "r_inner"), v.get("geometry", "r_outer")
    if r_out > MM_RADIUS and r_out - r_in > MM_GAP:
        return (f"[geometry] r_inner = {r_in:g} m and r_outer = {r_out:g} m look like "
                f"millimetres: radii are in metres, {r_out:g} mm is {r_out / 1e3:g}")
    return None


def _speeds(v: ValidScene) -> str | None:
    drive = v.values["drive"]
    speeds = {k: drive[k] for k in ("wall_speed", "outer_speed") if k in drive}
    if "omega" in drive:
        speeds["omega * r_inner"] = drive["omega"] * v.get("geometry", "r_inner")
    for name, speed in speeds.items():
        if abs(speed) > MAX_FILE_SPEED:
            return (f"[drive] {name} = {speed:g} m/s is faster than any granular shear flow "
                    f"(|speed| <= {MAX_FILE_SPEED:g} m/s): speeds are in m/s, {speed:g} mm/s "
                    f"is {speed / 1e3:g}")
    return None


def _mu_i_drive(v: ValidScene) -> str | None:
    if v.family != "mu_i":
        return None
    r_in, r_out = v.get("geometry", "r_inner"), v.get("geometry", "r_outer")
    drive = v.values["drive"]
    omega = drive["omega"] if "omega" in drive else drive["wall_speed"] / r_in
    if omega <= drive["outer_speed"] / r_out:
        return ("[drive] the mu_i Couette solution needs the inner cylinder turning faster "
                "than the outer one (wall_speed / r_inner > outer_speed / r_outer): reverse "
                "both speeds, the flow is its mirror image")
    return None


def _mu_i_ratio(v: ValidScene) -> str | None:
    if v.family != "mu_i":
        return None
    mu_s, mu_2 = v.get("model", "mu_s"), v.get("model", "mu_2")
    if not mu_2 > mu_s:
        return f"[model] mu_2 must be > mu_s (no flow is possible otherwise), got " \
               f"mu_s = {mu_s:g}, mu_2 = {mu_2:g}"
    return None


def _high_order(v: ValidScene) -> str | None:
    order, cells = v.get("numerics", "order"), v.get("numerics", "cells")
    if order is None or order == 2:
        return None
    if v.model.has_friction:
        return (f"[numerics] order = {order} is for models without frictional stress (the "
                "regularised Coulomb term is too steep for its Jacobian); use order = 2")
    if cells > MAX_CELLS_HIGH_ORDER:
        return (f"[numerics] order = {order} is limited to cells <= {MAX_CELLS_HIGH_ORDER} "
                f"(got {cells}): finer, its error is below round-off at 2-3x the cost of "
                "order = 2; use order = 2 there")
    return None


_BOTH = ("simple_shear", "couette")
#: every kind with grains ((r, z) cells included)
_GRAINS = (*_BOTH, "couette_depth", "split_bottom", "bowl")
RULES = (
    Rule("diameter", f"the grain diameter lies in [{MIN_DIAMETER:g}, {MAX_DIAMETER:g}] m",
         _GRAINS, _diameter),
    Rule("density", f"the grain density lies in [{MIN_DENSITY:g}, {MAX_DENSITY:g}] kg/m^3",
         _GRAINS, _density),
    Rule("radii", f"radii above {MM_RADIUS:g} m with a gap above {MM_GAP:g} m are taken "
         "for millimetres", ("couette",), _radii),
    Rule("speeds", f"wall speeds are at most {MAX_FILE_SPEED:g} m/s", ("couette",), _speeds),
    Rule("mu_i drive", "mu_i: the inner cylinder turns faster than the outer one",
         ("couette",), _mu_i_drive),
    Rule("mu_i ratio", "mu_i: mu_2 > mu_s", _GRAINS, _mu_i_ratio),
    Rule("high order", "order 4 and 6: models without friction, at most "
         f"{MAX_CELLS_HIGH_ORDER} cells", ("couette",), _high_order),
)
