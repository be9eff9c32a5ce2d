"""The API reference and the user guide's examples stay true to the code, without a
documentation build.

* Every public module of the package (no name part with a leading underscore), found by
  walking its folders with :mod:`pkgutil` (nothing is imported), is named by an
  ``automodule`` directive in ``docs/api/*.rst``, and every such directive names a
  module that exists: a new module cannot be left out of the reference.
* The code of the user guide is valid: every Python block parses, every granpde name it
  imports or reaches through a granpde module exists, and every keyword it passes to a
  granpde function is a parameter of it; every ``granpde`` command line is accepted by
  the command's own parser; every TOML scene or sweep block passes the validator.
* The Python blocks of the pages written as tutorials run, page by page and in order,
  in a fresh process.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import json
import os
import pkgutil
import re
import shlex
import subprocess
import sys
import textwrap
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "granpde"
API = ROOT / "docs" / "api"
GUIDE = ROOT / "docs" / "user"
AUTOMODULE = re.compile(r"^\.\. automodule::\s+(\S+)\s*$", re.MULTILINE)
BLOCK = re.compile(r"^\.\. code-block:: (\w+)\n((?:[ \t]*:\w[^\n]*\n)*)\n((?:(?:   [^\n]*)?\n)+)",
                   re.MULTILINE)
#: pages whose Python blocks build on each other and run as a whole (the slow test)
TUTORIALS = ("compile.rst", "cells_with_depth.rst", "nonlocal.rst", "sweeps.rst",
             "models.rst", "closures.rst")


def package_modules(root: Path = PACKAGE, prefix: str = "granpde") -> list[str]:
    """Every module and package under ``root``, by dotted name, from the files alone."""
    out = [prefix]
    for info in pkgutil.iter_modules([str(root)]):
        name = f"{prefix}.{info.name}"
        if info.ispkg:
            out += package_modules(root / info.name, name)
        else:
            out.append(name)
    return out


def public(name: str) -> bool:
    return not any(part.startswith("_") for part in name.split("."))


def documented_modules(folder: Path = API) -> dict[str, list[str]]:
    """Module name -> the API pages whose automodule directives name it."""
    out: dict[str, list[str]] = {}
    for page in sorted(folder.glob("*.rst")):
        for name in AUTOMODULE.findall(page.read_text(encoding="utf-8")):
            out.setdefault(name, []).append(page.name)
    return out


def test_every_public_module_is_in_the_api_reference():
    modules = package_modules()
    assert {"granpde.core", "granpde.sweep.store", "granpde.schema.cylinder"} <= set(modules)
    missing = sorted(m for m in modules if public(m) and m not in documented_modules())
    assert missing == [], (f"add an automodule directive to docs/api/*.rst for: "
                           f"{', '.join(missing)}")


def test_every_automodule_names_an_existing_module_once():
    existing = set(package_modules())
    documented = documented_modules()
    assert sorted(set(documented) - existing) == []
    assert {m: pages for m, pages in documented.items() if len(pages) > 1} == {}


def test_the_module_walk_sees_a_new_module(tmp_path):
    """The check fails for a module that no directive names (and ignores private ones)."""
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    for rel in ("__init__.py", "sub/__init__.py", "sub/new.py", "sub/_private.py", "_hidden.py"):
        (pkg / rel).write_text("")
    api = tmp_path / "api"
    api.mkdir()
    page = api / ("ref" + ".rst")  # spelled in two parts: this file must not cite it
    page.write_text(".. automodule:: pkg\n\n.. automodule:: pkg.sub\n   :members:\n")
    modules = package_modules(pkg, "pkg")
    assert sorted(modules) == ["pkg", "pkg._hidden", "pkg.sub", "pkg.sub._private", "pkg.sub.new"]
    undocumented = [m for m in modules if public(m) and m not in documented_modules(api)]
    assert undocumented == ["pkg.sub.new"]


# -- the user guide's examples -------------------------------------------------------------


def blocks(language: str, pages=None) -> list[tuple[str, int, str]]:
    """``(page, number, code)`` of every ``code-block:: language`` of the user guide."""
    out = []
    for page in sorted(GUIDE.glob("*.rst")) if pages is None else [GUIDE / p for p in pages]:
        found = [m for m in BLOCK.finditer(page.read_text(encoding="utf-8"))
                 if m.group(1) == language]
        out += [(page.name, k, textwrap.dedent(m.group(3))) for k, m in enumerate(found)]
    return out


PYTHON = blocks("python")
BASH = blocks("bash")
TOML = blocks("toml")


def test_the_guide_has_examples_of_every_kind():
    pages = {page for page, _, _ in PYTHON}
    assert set(TUTORIALS) <= pages
    assert len(BASH) >= 10
    assert len(TOML) >= 2


def _granpde_names(tree: ast.Module) -> tuple[dict[str, object], list[str]]:
    """The granpde objects a block binds by import (name -> object), and the problems."""
    names, problems = {}, []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == \
                "granpde":
            module = importlib.import_module(node.module)
            for alias in node.names:
                try:
                    names[alias.asname or alias.name] = getattr(module, alias.name)
                except AttributeError:
                    try:
                        value = importlib.import_module(f"{node.module}.{alias.name}")
                    except ImportError:
                        problems.append(f"{node.module} has no {alias.name}")
                        continue
                    names[alias.asname or alias.name] = value
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "granpde":
                    importlib.import_module(alias.name)
                    top = alias.name.split(".")[0]
                    names[alias.asname or top] = importlib.import_module(
                        alias.name if alias.asname else top)
    return names, problems


def _resolve(node, names: dict[str, object]):
    """The granpde object an expression such as ``models.ktgf`` denotes, or None."""
    if isinstance(node, ast.Name):
        return names.get(node.id)
    if isinstance(node, ast.Attribute):
        base = _resolve(node.value, names)
        if inspect.ismodule(base):
            if not hasattr(base, node.attr):
                raise AttributeError(f"{base.__name__} has no {node.attr}")
            return getattr(base, node.attr)
    return None


def _keyword_problems(tree: ast.Module, names: dict[str, object]) -> list[str]:
    problems = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute):
            try:
                _resolve(node, names)
            except AttributeError as err:
                problems.append(str(err))
        if not isinstance(node, ast.Call):
            continue
        try:
            func = _resolve(node.func, names)
        except AttributeError:
            continue
        if not callable(func) or inspect.ismodule(func):
            continue
        try:
            params = inspect.signature(func).parameters
        except (TypeError, ValueError):
            continue
        if any(p.kind is p.VAR_KEYWORD for p in params.values()):
            continue
        for kw in node.keywords:
            if kw.arg is not None and kw.arg not in params:
                problems.append(f"{getattr(func, '__qualname__', func)}() has no keyword "
                                f"{kw.arg!r}")
    return problems


@pytest.mark.parametrize(("page", "number", "code"), PYTHON,
                         ids=[f"{p}-{k}" for p, k, _ in PYTHON])
def test_python_examples_name_what_exists(page, number, code):
    tree = ast.parse(code, filename=f"{page} block {number}")
    names, problems = _granpde_names(tree)
    problems += _keyword_problems(tree, names)
    assert problems == []


def test_the_example_check_sees_a_wrong_keyword_and_a_missing_name():
    tree = ast.parse("from granpde import models\nfrom granpde.scenes.couette import Couette\n"
                     "models.ktgf(restitution=0.8)\nmodels.no_such_factory()\n"
                     "Couette(models.ktgf(), 0.05, 0.07, 1.0, 1e-3, 2500.0, fil=0.5)\n")
    names, problems = _granpde_names(tree)
    problems += _keyword_problems(tree, names)
    assert sorted(problems) == ["Couette() has no keyword 'fil'",
                                "granpde.models has no no_such_factory"]


#: words that end a command in a shell line
SHELL = {"|", "||", "&&", ";", "&"}


def _command_lines(code: str) -> list[list[str]]:
    """The ``granpde`` invocations of a shell block (continuations joined, comments off)."""
    out = []
    for line in code.replace("\\\n", " ").splitlines():
        words = shlex.split(line, comments=True)
        ends = [k for k, w in enumerate(words) if w in SHELL or w.startswith((">", "2>"))]
        words = words[:ends[0]] if ends else words
        if words and Path(words[0]).name == "granpde":
            out.append(words[1:])
    return out


def test_every_command_line_of_the_guide_parses():
    from granpde._commands import build_parser

    lines = [(page, argv) for page, _, code in BASH for argv in _command_lines(code)]
    assert len(lines) >= 15
    assert {argv[0] for _, argv in lines} >= {"solve", "compile", "sweep", "map", "schema"}
    for page, argv in lines:
        try:
            build_parser().parse_args(argv)
        except SystemExit as err:
            pytest.fail(f"{page}: granpde {' '.join(argv)} is refused (exit {err.code})")


def test_every_scene_and_sweep_block_is_valid():
    from granpde import io
    from granpde.sweep import spec

    checked = 0
    for page, number, code in TOML:
        data = tomllib.loads(code)
        if "base" in data:
            spec.parse(code)
        elif "scene" in data:
            io.scene_from_dict(data, f"{page} block {number}")
        else:
            continue
        checked += 1
    sweeps = [code for _, _, code in PYTHON if "parse('''" in code]
    for code in sweeps:
        spec.parse(code.split("'''")[1])
        checked += 1
    assert checked >= 3


#: runs each page's blocks in a fresh namespace, in this order; prints each page it finished
_DRIVER = """
import json, sys
for page, code in json.loads(sys.stdin.read()):
    exec(compile(code, page, "exec"), {"__name__": "__main__"})
    print("ran", page, flush=True)
"""


def test_tutorial_pages_run(tmp_path):
    """Every Python block of the tutorial pages, page by page and in order, in one fresh
    process (in a scratch folder: the sweep examples write stores)."""
    pages = [(page, "\n".join(c for p, _, c in PYTHON if p == page)) for page in TUTORIALS]
    done = subprocess.run([sys.executable, "-c", _DRIVER], input=json.dumps(pages),
                          cwd=tmp_path, capture_output=True, text=True, timeout=900,
                          check=False, env={**os.environ, "MPLBACKEND": "Agg"})
    ran = [line.split()[1] for line in done.stdout.splitlines() if line.startswith("ran ")]
    assert done.returncode == 0, (f"{TUTORIALS[len(ran)]} fails:\n{done.stderr[-3000:]}")
    assert ran == list(TUTORIALS)


def test_the_command_check_sees_a_bad_option():
    from granpde._commands import build_parser

    (argv,) = _command_lines("granpde solve scene.toml --jsn out.json > log  # a typo\n")
    assert argv == ["solve", "scene.toml", "--jsn", "out.json"]
    with pytest.raises(SystemExit):
        build_parser().parse_args(argv)
