"""The building blocks of the schema: ranges, keys, sections, kinds and rules."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .validate import ValidScene

NUMBER, INTEGER, STRING, BOOLEAN = "number", "integer", "string", "boolean"


class SceneError(ValueError):
    """A scene file that cannot be turned into a scene (one line, naming the key)."""


@dataclass(frozen=True)
class Range:
    """An interval of numbers; ``None`` is unbounded."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False

    def __contains__(self, value: float) -> bool:
        if self.low is not None and (value <= self.low if self.low_open else value < self.low):
            return False
        return self.high is None or (value < self.high if self.high_open else value <= self.high)

    def __str__(self) -> str:
        if self.low is None and self.high is None:
            return "any"
        if self.high is None:
            return f"{'>' if self.low_open else '>='} {self.low:g}"
        if self.low is None:
            return f"{'<' if self.high_open else '<='} {self.high:g}"
        return (f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}"
                f"{')' if self.high_open else ']'}")


POSITIVE = Range(0.0, None, low_open=True)
NONNEGATIVE = Range(0.0, None)
FRACTION = Range(0.0, 1.0, low_open=True)


@dataclass(frozen=True)
class Key:
    """One key of a section.

    Attributes:
        name: the key as written in the file.
        type: ``"number"`` (a finite float; an integer is read as one), ``"integer"``,
            ``"string"`` or ``"boolean"``.
        description: one line.
        unit: SI unit (``"-"``: dimensionless).
        default: the value when the key is absent; ``None``: none (the key is required,
            one of an exactly-one group, or optional with nothing in its place).
        range: allowed numbers (``None``: any finite number).
        choices: allowed values (strings or integers).
        families: the model families that use it (``None``: all).
        when: ``((key, values), ...)``: the key is used when any of these keys of its
            section has one of the values (absent keys count with their defaults); a used
            conditional key without a default is required.
        hint: more words for the message of a refused value (``hint(value)``).
        example: a typical value, for the documentation and :func:`example_data`.
    """

    name: str
    type: str
    description: str
    unit: str = "-"
    default: object = None
    range: Range | None = None
    choices: tuple | None = None
    families: tuple[str, ...] | None = None
    when: tuple[tuple[str, tuple], ...] = ()
    #: ``hint(value) -> str`` appended to the message of a refused value
    hint: Callable[[object], str] | None = None
    #: a typical value (documentation, minimal example files)
    example: object = None

    def expected(self) -> str:
        """What a valid value looks like (for messages and tables)."""
        if self.choices is not None:
            return "one of " + ", ".join(_literal(c) for c in self.choices)
        if self.type == BOOLEAN:
            return "true or false"
        if self.type == STRING:
            return "a string"
        noun = "an integer" if self.type == INTEGER else "a number"
        unit = "" if self.unit == "-" else f" {self.unit}"
        if self.range is None:
            return f"{noun}{unit}"
        if self.range.low is not None and self.range.high is not None:
            return f"{noun} in {self.range}{unit}"
        return f"{noun} {self.range}" + ("" if self.unit == "-" else f" ({self.unit})")

    def accepts(self, value) -> bool:
        if self.type == BOOLEAN:
            return isinstance(value, bool)
        if self.type == STRING:
            ok = isinstance(value, str)
        elif self.type == INTEGER:
            ok = isinstance(value, int) and not isinstance(value, bool)
        else:
            ok = (isinstance(value, int | float) and not isinstance(value, bool)
                  and math.isfinite(value))
        if ok and self.choices is not None:
            return value in self.choices
        return ok and (self.range is None or self.type == STRING or value in self.range)

    def condition(self) -> str:
        """The ``when`` conditions in words (empty if unconditional)."""
        return " or ".join(f"{k} = {' | '.join(_literal(v) for v in vals)}"
                           for k, vals in self.when)


@dataclass(frozen=True)
class Section:
    """One section (a TOML table; dotted names are nested tables, ``walls.inner``)."""

    name: str
    keys: tuple[Key, ...]
    description: str
    required: bool = False
    required_keys: tuple[str, ...] = ()
    #: groups of keys of which exactly one must be given
    one_of: tuple[tuple[str, ...], ...] = ()

    def key(self, name: str) -> Key:
        return {k.name: k for k in self.keys}[name]


@dataclass(frozen=True)
class Rule:
    """A check across keys, run on a scene file whose keys are each valid; ``check``
    returns the one-line message of a failure, or ``None``."""

    name: str
    description: str
    kinds: tuple[str, ...]
    check: Callable[[ValidScene], str | None]


@dataclass(frozen=True)
class Kind:
    """A scene kind: its sections (``[model]`` is added by :func:`sections`), example and
    the model families it takes (None: every family)."""

    name: str
    description: str
    sections: tuple[Section, ...]
    example: str
    families: tuple[str, ...] | None = None


def _literal(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return f'"{value}"' if isinstance(value, str) else f"{value:g}" if isinstance(
        value, float) else str(value)
