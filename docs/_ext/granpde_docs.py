"""Sphinx extension: pages generated from granpde's own metadata.

Directives:

* ``.. granpde-closures:: FAMILY`` — every closure of a registry of
  :data:`granpde.closures.REGISTRIES` (or ``bulk_viscosity``): a summary table,
  then per closure its formula (:mod:`closure_formulas`), reference, provenance
  tag, validity range, parameters with defaults and notes, under the label
  ``closure-FAMILY-NAME`` (underscores as hyphens). A registered closure
  without a formula is an error, so a new closure cannot go undocumented.
* ``.. granpde-facts::`` — the experimental facts of :mod:`granpde.experiments`.
* ``.. granpde-thresholds::`` — the defaults of
  :class:`granpde.analysis.regimes.RegimeThresholds`.

Docstrings are plain text with ``|x|`` for absolute values: the
``autodoc-process-docstring`` hook escapes every bar outside backquoted spans (roles,
literals, math), so reStructuredText does not read them as substitutions.

It also puts the committed figure ``gallery/images/NAME.png`` of every gallery
script ``gallery/plot_NAME.py`` on its rendered page (the gallery is not
executed during the build).
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import closure_formulas
from closure_formulas import closure_label
from docutils.statemachine import StringList
from sphinx.errors import ExtensionError
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles

ROOT = Path(__file__).resolve().parents[2]
LOGGER = logging.getLogger(__name__)
GALLERY_IMAGES = ROOT / "gallery" / "images"
_SPECIAL = re.compile(r"([\\*`|_])")
_QUOTED = re.compile(r"(``.*?``|`[^`]*`)")
_ENUMERATOR = re.compile(r"^(\(?[A-Za-z0-9]{1,3})([.)])")


def escape(text: str) -> str:
    """Plain text as reStructuredText that shows exactly that text (an initial "N." or
    "(a)" would start an enumerated list: its punctuation is escaped too)."""
    return _ENUMERATOR.sub(r"\1\\\2", _SPECIAL.sub(r"\\\1", text))


def escape_bars(line: str) -> str:
    """``line`` with each ``|`` outside backquoted spans escaped."""
    parts = _QUOTED.split(line)
    return "".join(part if k % 2 else part.replace("|", "\\|") for k, part in enumerate(parts))


def _plain_bars(app, what, name, obj, options, lines: list[str]) -> None:
    lines[:] = [escape_bars(line) for line in lines]


#: the docstrings of data and attributes before napoleon read them, by name
_ORIGINAL: dict[str, list[str]] = {}


def _keep_original(app, what, name, obj, options, lines: list[str]) -> None:
    if what in ("data", "attribute") and lines:
        _ORIGINAL[name] = list(lines)


def _no_prose_type(app, what, name, obj, options, lines: list[str]) -> None:
    """Undo napoleon's reading of a data comment whose first line has a colon (``#: the
    code of a user's closure: kernels call ...``) as ``type: description``: the words
    before the colon are prose, not a type."""
    original = _ORIGINAL.pop(name, None)
    if original is None or not lines or not lines[-1].startswith(":type: "):
        return
    prose = lines[-1].removeprefix(":type: ").strip()
    if original[0].strip().startswith(prose + ":"):
        lines[:] = [escape_bars(line) for line in original]


def _closures(family: str) -> list:
    from granpde.closures import BULK_LUN, REGISTRIES

    if family == "bulk_viscosity":
        return [BULK_LUN]
    if family not in REGISTRIES:
        msg = f"unknown closure family {family!r}; known: {', '.join(REGISTRIES)}"
        raise ExtensionError(msg)
    return [REGISTRIES[family].get(name) for name in REGISTRIES[family].names()]


def _validity(closure) -> str:
    low, high = closure.nu_range
    rate_like = {"frictional_viscosity": "any shear rate", "mu_i": "I ≥ 0",
                 "nonlocal_fluidity": "any stress ratio μ ≥ 0"}
    if closure.family in rate_like:
        return rate_like[closure.family]
    top = r":math:`\nu_{\max}` (the model's packing limit)" if high is None else f"{high:g}"
    return f":math:`{low:g} \\le \\nu <` {top}"


def _parameters(closure) -> str:
    if not closure.params:
        return "none"
    return ", ".join(f"``{p} = {v:g}``" for p, v in zip(closure.params, closure.defaults,
                                                       strict=True))


def _table(header: list[str], rows: list[list[str]], widths: str) -> list[str]:
    lines = [".. list-table::", "   :header-rows: 1", f"   :widths: {widths}", ""]
    for row in [header, *rows]:
        lines.append(f"   * - {row[0]}")
        lines.extend(f"     - {cell}" for cell in row[1:])
    return [*lines, ""]


class _Generated(SphinxDirective):
    def _parse(self, lines: list[str]):
        from docutils import nodes

        node = nodes.container()
        nested_parse_with_titles(self.state, StringList(lines, source=self.get_source_info()[0]),
                                 node)
        return node.children


class ClosuresDirective(_Generated):
    """``.. granpde-closures:: FAMILY``"""

    required_arguments = 1

    def run(self):
        family = self.arguments[0]
        closures = _closures(family)
        missing = [c.name for c in closures
                   if (family, c.name) not in closure_formulas.FORMULAS]
        if missing:
            msg = (f"{family} closures without a formula in docs/_ext/closure_formulas.py: "
                   f"{', '.join(missing)}")
            raise self.error(msg)
        rows = [[f":ref:`{c.name} <{closure_label(family, c.name)}>`", f"[{c.provenance}]",
                 _validity(c), _parameters(c)] for c in closures]
        lines = _table(["closure", "tag", "validity", "parameters (defaults)"], rows,
                       "25 10 35 30")
        for c in closures:
            lines += [f".. _{closure_label(family, c.name)}:", "", f"``{c.name}``",
                      "~" * (len(c.name) + 4), "", ".. math::", "",
                      f"   {closure_formulas.latex(family, c.name)}", "",
                      f":reference: {escape(c.reference)}",
                      f":provenance: [{c.provenance}] (:ref:`physics-provenance`)",
                      f":validity: {_validity(c)}",
                      f":parameters: {_parameters(c)}"]
            if c.notes:
                lines.append(f":notes: {escape(c.notes)}")
            lines.append("")
        return self._parse(lines)


class SchemaDirective(_Generated):
    """``.. granpde-schema::``: every section and key of the scene files, from the schema
    the validator and ``granpde solve --help`` are built from."""

    def run(self):
        from granpde import schema

        return self._parse(schema.to_rst(underline="~", subline="^").splitlines())


class FactsDirective(_Generated):
    """``.. granpde-facts::``"""

    def run(self):
        from granpde.experiments import FACTS

        rows = []
        for f in FACTS:
            measured = "-" if f.measured is None else (
                f"{f.measured.value:g} ± {f.measured.uncertainty:g}")
            rows.append([str(f.number), f"``{f.id}``", escape(f.statement), measured,
                         escape(f.provenance), escape(f.citation)])
        return self._parse(_table(["#", "id", "statement", "measured", "tag", "source"], rows,
                                  "4 14 40 10 8 24"))


class ThresholdsDirective(_Generated):
    """``.. granpde-thresholds::``"""

    def run(self):
        from granpde.analysis.regimes import RegimeThresholds

        rows = [[f"``{f.name}``", f"{getattr(RegimeThresholds(), f.name)!s}"]
                for f in dataclasses.fields(RegimeThresholds)]
        return self._parse(_table(["threshold", "default"], rows, "50 50"))


def _gallery_image(app, docname: str, source: list[str]) -> None:
    """Put ``gallery/images/NAME.png`` on the page of ``gallery/plot_NAME.py``."""
    match = re.fullmatch(r"_generated/gallery/plot_(\w+)", docname)
    if not match:
        return
    image = GALLERY_IMAGES / f"{match.group(1)}.png"
    if not image.is_file():
        LOGGER.warning("gallery script plot_%s.py has no committed figure %s",
                       match.group(1), image, location=docname)
        return
    rel = Path("/", "..", image.relative_to(ROOT)).as_posix()
    figure = (f"\n.. figure:: {rel}\n   :alt: figure of plot_{match.group(1)}.py\n\n"
              "   The figure the script writes (committed in ``gallery/images``; the "
              "documentation build does not run the script).\n\n")
    text = source[0]
    at = text.find("\n.. code-block::")
    source[0] = text + figure if at < 0 else text[:at] + figure + text[at:]


def setup(app):
    app.add_directive("granpde-closures", ClosuresDirective)
    app.add_directive("granpde-schema", SchemaDirective)
    app.add_directive("granpde-facts", FactsDirective)
    app.add_directive("granpde-thresholds", ThresholdsDirective)
    app.connect("source-read", _gallery_image)
    app.connect("autodoc-process-docstring", _plain_bars)
    app.connect("autodoc-process-docstring", _keep_original, priority=400)  # before napoleon
    app.connect("autodoc-process-docstring", _no_prose_type, priority=600)  # after it
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
