"""The documentation tells the truth about the repository and the code.

* Every document a tracked file names (a file name ending in .md or .rst) is in the
  repository, so every citation can be followed.
* Every ``:ref:`` target named in a tracked file is a label of the documentation.
* Every registered closure has its formula in the physics reference, and that formula
  is the closure: the expression the page shows is evaluated against the code.
* Every gallery script has the committed figure its documentation page shows.

The documentation build itself (``sphinx-build -W``) runs in CI as its own step.
"""

from __future__ import annotations

import itertools
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from granpde.closures import BULK_LUN, REGISTRIES

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS / "_ext"))
closure_formulas = pytest.importorskip("closure_formulas")

#: a file name that names a document
DOCUMENT = re.compile(r"\b[A-Za-z0-9_-]+\.(md|rst)\b")
CHECKED_SUFFIXES = (".py", ".md", ".ipynb", ".rst", ".toml")
#: files whose citations of documents outside the repository are migrated at merge (they
#: belong to work in progress elsewhere); the lead removes this list then
REF = re.compile(r":ref:`(?:[^`<]*<)?([A-Za-z0-9_.-]+)>?`")
LABEL = re.compile(r"^\.\. _([A-Za-z0-9_.-]+):\s*$", re.MULTILINE)


def tracked_files() -> list[str]:
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True,
                             check=True, text=True, timeout=60)
    except (FileNotFoundError, subprocess.CalledProcessError, subprocess.TimeoutExpired):
        pytest.skip("git is not available here (or this is not a git checkout): the "
                    "citation check needs the list of tracked files")
    return [f for f in out.stdout.split("\0") if f]


def dangling_citations(paths) -> dict[str, list[str]]:
    """Per file, the document names it mentions that no tracked file has."""
    files = tracked_files()
    present = {Path(f).name for f in files}
    out = {}
    for rel in paths:
        if not rel.endswith(CHECKED_SUFFIXES) or not (ROOT / rel).is_file():
            continue
        text = (ROOT / rel).read_text(encoding="utf-8", errors="replace")
        missing = sorted({m.group(0) for m in DOCUMENT.finditer(text)} - present)
        if missing:
            out[rel] = missing
    return out


def test_no_tracked_file_cites_a_document_outside_the_repository():
    assert dangling_citations(tracked_files()) == {}


def test_the_citation_check_sees_a_missing_document():
    present = {Path(f).name for f in tracked_files()}
    missing = "notes" + ".md"  # spelled in two parts: this file must not cite it
    text = f"see {missing}, docs/physics/exact.rst and README.md"
    names = {m.group(0) for m in DOCUMENT.finditer(text)}
    assert names == {missing, "exact.rst", "README.md"}
    assert names - present == {missing}


def documentation_labels() -> set[str]:
    labels = set()
    for path in itertools.chain(DOCS.rglob("*.rst"), (ROOT / "gallery").glob("*.txt")):
        if "_build" in path.parts or "_generated" in path.parts:
            continue
        labels |= set(LABEL.findall(path.read_text(encoding="utf-8")))
    for family, registry in REGISTRIES.items():
        labels |= {closure_formulas.closure_label(family, n) for n in registry.names()}
    labels.add(closure_formulas.closure_label("bulk_viscosity", BULK_LUN.name))
    return labels


def test_every_reference_names_a_label_of_the_documentation():
    labels = documentation_labels()
    assert {"physics-provenance", "physics-dense-limit", "user-compare"} <= labels
    unknown = {}
    for rel in tracked_files():
        if rel.endswith((".py", ".rst", ".ipynb", ".txt")) and (ROOT / rel).is_file():
            refs = set(REF.findall((ROOT / rel).read_text(encoding="utf-8", errors="replace")))
            if refs - labels:
                unknown[rel] = sorted(refs - labels)
    assert unknown == {}


CLOSURES = [c for r in REGISTRIES.values() for c in r.items.values()] + [BULK_LUN]
#: sample points: the coefficient families take g0 as an independent argument
NUS = (0.02, 0.25, 0.45, 0.52, 0.58, 0.62)


@pytest.mark.parametrize("closure", CLOSURES, ids=[f"{c.family}-{c.name}" for c in CLOSURES])
def test_the_documented_formula_is_the_closure(closure):
    assert (closure.family, closure.name) in closure_formulas.FORMULAS, "no formula in the docs"
    func = getattr(closure.func, "py_func", closure.func)
    names = closure_formulas.ARGUMENTS[closure.family]
    par = dict(zip(closure.params, closure.defaults, strict=True))
    if "nu_max" in par:
        par["nu_max"] = 0.63
    checked = 0
    for nu, e, g0 in itertools.product(NUS, (0.5, 0.9, 1.0), (1.7, 12.0)):
        args = {"nu": nu, "nu_max": 0.63, "e": e, "g0": g0, "p_f": 150.0 * nu,
                "shear_rate": 10.0 * nu, "inertial": nu, "mu": 0.3 + nu / 3.0}
        code = func(*(args[n] for n in names), np.array(list(par.values()), dtype=float))
        docs = closure_formulas.evaluate(closure.family, closure.name, {
            **{n: args[n] for n in names}, **par})
        assert docs == pytest.approx(code, rel=1e-12, abs=1e-300), (nu, e, g0)
        checked += 1
    assert checked == len(NUS) * 6


def test_every_formula_belongs_to_a_registered_closure():
    registered = {(c.family, c.name) for c in CLOSURES}
    assert set(closure_formulas.FORMULAS) == registered


def test_formulas_render_as_latex():
    for family, name in closure_formulas.FORMULAS:
        tex = closure_formulas.latex(family, name)
        assert tex.startswith(closure_formulas.LHS[family] + " = ")
        assert "nan" not in tex.lower()
        assert "zoo" not in tex


def test_every_gallery_script_has_its_committed_figure():
    tracked = set(tracked_files())
    scripts = sorted((ROOT / "gallery").glob("plot_*.py"))
    assert scripts
    for script in scripts:
        figure = f"gallery/images/{script.stem.removeprefix('plot_')}.png"
        assert figure in tracked, f"{script.name}: commit its figure as {figure}"
        assert f'OUT / "{script.stem.removeprefix("plot_")}.png"' in script.read_text(), (
            f"{script.name} must write the figure its page shows")
