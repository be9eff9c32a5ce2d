"""The schema as text: ``granpde schema`` (:func:`describe`), the epilog of ``granpde solve
--help`` (:func:`epilog`) and reStructuredText tables for the documentation
(:func:`to_rst`)."""

from __future__ import annotations

import re
import textwrap

from ..scenes import couette
from . import limits
from .keys import FAMILIES, KINDS, KINETIC, model_section, sections
from .types import Key, Section, _literal
from .validate import RULES

#: the limits the scene classes enforce whatever the units (the Python API too)
SCENE_LIMITS = (
    ("MIN_GAP_DIAMETERS", couette.MIN_GAP_DIAMETERS, "fewest grain diameters across the gap"),
    ("MAX_GAP_DIAMETERS", couette.MAX_GAP_DIAMETERS, "most grain diameters across the gap"),
    ("MAX_RADIUS", couette.MAX_RADIUS, "largest radius [m]"),
    ("MAX_RADIUS_RATIO", couette.MAX_RADIUS_RATIO, "largest r_outer / r_inner"),
    ("MAX_CELLS", couette.MAX_CELLS, "most cells"),
    ("MAX_SPEED", couette.MAX_SPEED, "largest |wall speed| [m/s]"),
    ("INERTIAL_RANGE", couette.INERTIAL_RANGE, "estimated inertial number of a "
     "pressure-confined cell, (|V| / gap) d / sqrt(p / rho_s)"),
)
#: the file-level thresholds on SI magnitudes (granpde.schema.limits)
FILE_LIMITS = (
    ("MIN_DIAMETER", limits.MIN_DIAMETER, "smallest grain diameter [m]: finer powders are "
     "cohesive"),
    ("MAX_DIAMETER", limits.MAX_DIAMETER, "largest grain diameter [m]: diameter = 1 is a "
     "diameter in mm"),
    ("MIN_DENSITY", limits.MIN_DENSITY, "smallest grain density [kg/m^3]: 2.5 is g/cm^3"),
    ("MAX_DENSITY", limits.MAX_DENSITY, "largest grain density [kg/m^3]"),
    ("MAX_FILE_SPEED", limits.MAX_FILE_SPEED, "fastest wall [m/s]: 1000 is mm/s"),
    ("MM_RADIUS", limits.MM_RADIUS, "a radius above this [m] with a gap above MM_GAP reads "
     "as millimetres"),
    ("MM_GAP", limits.MM_GAP, "see MM_RADIUS [m]"),
    ("MAX_SHEAR_RATE", limits.MAX_SHEAR_RATE, "largest homogeneous shear rate [1/s]"),
    ("MAX_PRESSURE", limits.MAX_PRESSURE, "largest pressure [Pa]: grains crush far below"),
    ("MAX_CELLS_HIGH_ORDER", limits.MAX_CELLS_HIGH_ORDER, "most cells at order 4 or 6: "
     "finer, the error is below round-off at 2-3x the cost"),
    ("MIN_NU_MAX", limits.MIN_NU_MAX, "smallest packing limit nu_max"),
)


def _families(key: Key) -> str:
    if key.families is None:
        return ""
    return "kinetic families" if key.families == KINETIC else ", ".join(key.families)


def _status(sec: Section, key: Key) -> str:
    """The default, or why there is none."""
    if key.name in sec.required_keys:
        return "required"
    for group in sec.one_of:
        if key.name in group:
            return "exactly one of " + " / ".join(group)
    if key.default is not None:
        return _literal(key.default)
    return "required when used" if key.when else "optional"


def _rows(sec: Section) -> list[tuple[str, str, str, str, str]]:
    """(key, allowed, default, used by, description) per key."""
    rows = []
    for key in sec.keys:
        used = "; ".join(t for t in (_families(key), key.condition() and
                                     f"with {key.condition()}") if t) or "always"
        rows.append((key.name, key.expected(), _status(sec, key), used, key.description))
    return rows


def _title(sec: Section) -> str:
    return f"[{sec.name}]{' (required)' if sec.required else ''}: {sec.description}"


def describe(kind: str | None = None, family: str | None = None) -> str:
    """The sections and keys of one scene kind (or of all), as plain text; the [model] keys
    of ``family`` (or, without it, their names for every family)."""
    if kind is not None and kind not in KINDS:
        msg = f"unknown scene kind {kind!r}; known: {', '.join(KINDS)}"
        raise ValueError(msg)
    if family is not None and family not in FAMILIES:
        msg = f"unknown model family {family!r}; known: {', '.join(FAMILIES)}"
        raise ValueError(msg)
    out = ["Scene files are TOML in SI units. A key not listed for a section, or listed but "
           "not used by the scene (its model family or its condition), is an error."]
    for name in [kind] if kind else KINDS:
        k = KINDS[name]
        out += ["", f'kind = "{name}": {k.description} (example: gallery/scenes/{k.example})']
        for sec in sections(name, family or FAMILIES[0]):
            if sec.name == "model" and family is None:
                out += ["", f"[model] (required): the model; keys by family (granpde schema "
                        f"{name} --family F for their units, defaults and ranges):"]
                out += [textwrap.fill(f"{f}: " + ", ".join(k.name for k in model_section(
                    f).keys), 92, initial_indent="  ", subsequent_indent="      ")
                        for f in FAMILIES]
                continue
            out += ["", _title(sec)]
            for key, allowed, status, used, text in _rows(sec):
                out.append(f"  {key} = {status}  ({allowed}; {used})")
                out.append(f"      {text}")
    out += ["", "Checks across keys:"] + [f"  - {r.description}" for r in RULES]
    return "\n".join(out) + "\n"


def epilog() -> str:
    """Sections and keys of every kind in a few lines (``granpde solve --help``)."""
    out = ["scene file (TOML, SI units; 'granpde schema KIND' lists every key with its unit, "
           "default and range):"]
    for name, kind in KINDS.items():
        out.append(f'  kind = "{name}" (example gallery/scenes/{kind.example}):')
        for sec in sections(name, FAMILIES[0])[:-1]:
            out.append(f"    [{sec.name}] " + ", ".join(k.name for k in sec.keys))
        out.append("    [model] family and its closures and parameters "
                   f"('granpde schema {name} --family F')")
    return "\n".join(out)


_RST_SPECIAL = re.compile(r"([\\*`|])")


def _rst(text: str) -> str:
    """Plain text safe in reStructuredText (no markup from *, |, ` or a trailing _)."""
    return re.sub(r"(\w)_(?=\W|$)", r"\1\\_", _RST_SPECIAL.sub(r"\\\1", text))


def _list_table(caption: str, header: tuple, rows: list[tuple], widths: str) -> list[str]:
    out = [f".. list-table:: {caption}", "   :header-rows: 1", f"   :widths: {widths}", ""]
    for row in [header, *rows]:
        out.append(f"   * - {row[0]}")
        out += [f"     - {cell}" for cell in row[1:]]
    return [*out, ""]


def _section_table(sec: Section) -> list[str]:
    rows = [(f"``{key}``", _rst(allowed), _rst(status), _rst(used), _rst(text))
            for key, allowed, status, used, text in _rows(sec)]
    return _list_table(_rst(_title(sec)), ("key", "allowed", "default", "used", "meaning"),
                       rows, "14 26 14 20 26")


def to_rst(underline: str = "-", subline: str = "~") -> str:
    """The whole schema as reStructuredText: one titled part per scene kind (titles
    underlined with ``underline``) with a table per section, the [model] keys of each
    family (``subline``), the checks across keys and the thresholds. No document title:
    include it under one."""
    out = []
    for name, kind in KINDS.items():
        title = f'Scene kind ``"{name}"``'
        out += [title, underline * len(title), "",
                f"{_rst(kind.description)}. Example: ``gallery/scenes/{kind.example}``.", ""]
        for sec in sections(name, FAMILIES[0])[:-1]:
            out += _section_table(sec)
    title = "Model keys"
    out += [title, underline * len(title), "",
            "The ``[model]`` section of every kind: ``family`` and the keys of that family "
            "(the keywords of its factory in ``granpde.models`` and the parameters of the "
            "closures it can choose).", ""]
    for family in FAMILIES:
        out += [f"``{family}``", subline * (len(family) + 4), ""]
        out += _section_table(model_section(family))
    title = "Checks across keys"
    out += [title, underline * len(title), ""]
    out += [f"* {_rst(r.description)} (kinds: {', '.join(r.kinds)})" for r in RULES] + [""]
    out += ["Thresholds of the scene classes (any units, the Python API too):", ""]
    out += [f"* ``{n}`` = {_rst(_value(v))}: {_rst(t)}" for n, v, t in SCENE_LIMITS] + [""]
    out += ["Thresholds on SI magnitudes in scene files (``granpde.schema.limits``):", ""]
    out += [f"* ``{n}`` = {_rst(_value(v))}: {_rst(t)}" for n, v, t in FILE_LIMITS] + [""]
    return "\n".join(out)


def _value(value) -> str:
    if isinstance(value, tuple):
        return "[" + ", ".join(f"{v:g}" for v in value) + "]"
    return f"{value:g}"
