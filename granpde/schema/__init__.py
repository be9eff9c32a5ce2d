"""The scene-file schema, as data.

A scene file (TOML, SI units) is a set of sections of keys. This module declares every
section and key once: type, unit, default, allowed range or choices, the scene kinds and
model families that use it, and a one-line description. Everything else is generated from
the declaration: the validator (:func:`validate`, used by :mod:`granpde.io`), ``granpde
schema [KIND]`` (:func:`describe`), the epilog of ``granpde solve --help``
(:func:`epilog`), the documentation's tables (:func:`to_rst`) and the error messages.

A key is *used* by a scene when its kind has it, the scene's model family is among its
``families`` and, for a conditional key, one of its ``when`` conditions on the other keys
of its section holds (``specularity`` needs a Johnson-Jackson wall). A key that is
unknown, or known but unused by the scene, is an error that names the valid keys.

The ``[model]`` keys are read from the model factories and the closure registries
(:func:`model_keys`): the factory keywords (``nu_max``, the closure choices, ...) and the
parameters of the closures a file can choose, each used when its closure is chosen.

Adding a scene kind is adding one :class:`Kind` to :data:`KINDS` (its sections, reusing the
keys declared here and declaring new ones beside them), its builder in
:data:`granpde.io.BUILDERS` and its solver in :data:`granpde._commands.SOLVERS`.
"""

from .keys import (
    FAMILIES,
    KINDS,
    KINETIC,
    example_data,
    model_keys,
    model_section,
    scene_section,
    sections,
)
from .render import describe, epilog, to_rst
from .types import BOOLEAN, INTEGER, NUMBER, STRING, Key, Kind, Range, Rule, SceneError, Section
from .validate import RULES, ValidScene, validate

__all__ = [
    "BOOLEAN", "FAMILIES", "INTEGER", "KINDS", "KINETIC", "NUMBER", "RULES", "STRING", "Key",
    "Kind", "Range", "Rule", "SceneError", "Section", "ValidScene", "describe", "epilog",
    "example_data", "model_keys", "model_section", "scene_section", "sections", "to_rst",
    "validate",
]
