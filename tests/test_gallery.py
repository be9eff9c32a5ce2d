"""The gallery: every ``gallery/*.py`` script follows the template, runs, asserts its
physics and writes its figure."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

GALLERY = Path(__file__).resolve().parent.parent / "gallery"
SCRIPTS = sorted(GALLERY.glob("*.py"))
SECTIONS = ("# %% Parameters", "# %% Scene", "# %% Model", "# %% Solve", "# %% Analysis")
FIELDS = ("Context:", "Equations:", "Expected runtime:", "Reference:")
TIMEOUT = 120  # s per script (each is written to take under a minute on 2 cores)


def test_gallery_has_scripts():
    assert len(SCRIPTS) >= 6, [s.name for s in SCRIPTS]


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.stem for s in SCRIPTS])
def test_script_follows_the_template(script):
    text = script.read_text(encoding="utf-8")
    doc = ast.get_docstring(ast.parse(text), clean=False)
    assert doc is not None, "no module docstring"
    lines = doc.strip("\n").splitlines()
    assert len(lines) >= 2, lines
    assert lines[1] == "=" * len(lines[0]), "title must be underlined with '=' of its length"
    positions = [doc.find(f) for f in FIELDS]
    assert all(p >= 0 for p in positions), dict(zip(FIELDS, positions, strict=True))
    assert positions == sorted(positions), "docstring fields out of order"
    assert "on 2 cores" in doc
    found = [text.find(f"\n{s}\n") for s in SECTIONS]
    assert all(p >= 0 for p in found), dict(zip(SECTIONS, found, strict=True))
    assert found == sorted(found), "sections out of order"
    for s in SECTIONS:
        assert text.count(f"\n{s}\n") == 1, s
    analysis = text[found[-1]:]
    assert "assert " in analysis, "the Analysis section must assert what it shows"
    assert "GRANPDE_GALLERY_OUT" in text
    assert ".png" in analysis


def test_readme_lists_every_script():
    readme = (GALLERY / "README.md").read_text(encoding="utf-8")
    for script in SCRIPTS:
        assert f"`{script.name}`" in readme, script.name


_RUNS: dict = {}  # script -> future of (folder, process or the output a timeout left)


def _run(script: Path, root: Path):
    """``script`` run as a user would: ``python script.py`` in an empty folder, output into
    ``GRANPDE_GALLERY_OUT``."""
    env = {**os.environ, "MPLBACKEND": "Agg", "GRANPDE_GALLERY_OUT": str(root / "output")}
    try:
        return root, subprocess.run([sys.executable, str(script)], cwd=root, env=env,
                                    capture_output=True, text=True, timeout=TIMEOUT, check=False)
    except subprocess.TimeoutExpired as err:
        return root, err.stdout.decode() if isinstance(err.stdout, bytes) else err.stdout or ""


def start_background(submit):
    """Every script on conftest's background worker (at collection)."""
    for script in SCRIPTS:
        _RUNS[script] = submit(script.stem, _run, script)


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.stem for s in SCRIPTS])
def test_script_runs_and_writes_its_figure(script):
    root, proc = _RUNS[script].result()
    if isinstance(proc, str):
        pytest.fail(f"{script.name} ran past {TIMEOUT} s:\n{proc[-2000:]}")
    out = root / "output"
    assert proc.returncode == 0, (
        f"{script.name} exited with {proc.returncode}\n--- stdout\n{proc.stdout[-3000:]}"
        f"\n--- stderr\n{proc.stderr[-3000:]}")
    pngs = sorted(out.glob("*.png"))
    assert pngs, f"{script.name} wrote no PNG into GRANPDE_GALLERY_OUT"
    for png in pngs:
        assert png.stat().st_size > 0, png
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
    assert proc.stdout.strip(), "the script should print a short result"
    assert list(root.iterdir()) == [out], "the script wrote outside its output folder"
