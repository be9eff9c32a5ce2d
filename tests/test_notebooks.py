"""The notebooks in notebooks/ run from top to bottom and are stored without outputs.

Each notebook is executed with nbclient in a fresh kernel of *this* interpreter: a
``python3`` kernelspec pointing at ``sys.executable`` is written to a temporary directory
put first on ``JUPYTER_PATH``, so the test works in a fresh venv where only
``pip install -e '.[test,notebooks]'`` was run, and a user-level ``python3`` kernelspec that
points at another Python cannot be picked up instead. Figures use the Agg backend. The
execution is a separate process on conftest's background worker, started at collection.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

NOTEBOOK_DIR = Path(__file__).resolve().parent.parent / "notebooks"
EXPECTED = ("tutorial.ipynb", "paper_comparison.ipynb", "couette_depth.ipynb")
NOTEBOOKS = [NOTEBOOK_DIR / name for name in EXPECTED]
KERNEL_NAME = "python3"
CELL_TIMEOUT = 300  # seconds per cell


def _ids(path: Path) -> str:
    return path.stem


#: executes one notebook and writes it back with its outputs (argv: in, out, kernel, timeout)
RUNNER = """
import sys, nbclient, nbformat
nb = nbformat.read(sys.argv[1], as_version=4)
client = nbclient.NotebookClient(nb, kernel_name=sys.argv[3], timeout=int(sys.argv[4]),
                                 startup_timeout=120, resources={"metadata": {"path": "."}})
try:
    client.execute()
finally:
    nbformat.write(nb, sys.argv[2])
"""
_RUNS: dict = {}  # notebook -> future of (process, executed notebook path, seconds)


def _kernel_env(root: Path) -> dict:
    """A python3 kernelspec for sys.executable, first on JUPYTER_PATH; Agg backend."""
    spec_dir = root / "jupyter" / "kernels" / KERNEL_NAME
    spec_dir.mkdir(parents=True)
    spec = {
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": f"Python 3 ({sys.executable})",
        "language": "python",
        "metadata": {"debugger": False},
    }
    (spec_dir / "kernel.json").write_text(json.dumps(spec))
    return {**os.environ, "JUPYTER_PATH": str(root / "jupyter"), "JUPYTER_PLATFORM_DIRS": "1",
            "MPLBACKEND": "Agg", "PYDEVD_DISABLE_FILE_VALIDATION": "1"}


def _execute(path: Path, root: Path):
    work = root / "work"
    work.mkdir()
    out = root / path.name
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", RUNNER, str(path), str(out), KERNEL_NAME,
                           str(CELL_TIMEOUT)], cwd=work, env=_kernel_env(root),
                          capture_output=True, text=True, check=False)
    return proc, out, time.perf_counter() - start


def start_background(submit):
    """Every notebook on conftest's background worker (at collection)."""
    for path in NOTEBOOKS:
        _RUNS[path] = submit(path.stem, _execute, path)


def test_notebooks_exist():
    missing = [p.name for p in NOTEBOOKS if not p.is_file()]
    assert not missing, f"missing notebooks in {NOTEBOOK_DIR}: {missing}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids)
def test_notebook_is_valid_and_stripped(path):
    nb = nbformat.read(path, as_version=nbformat.NO_CONVERT)
    assert nb.nbformat == 4
    nbformat.validate(nb)
    assert nb.metadata.get("kernelspec", {}).get("name") == KERNEL_NAME
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, f"{path.name} has no code cells"
    dirty = [
        i
        for i, c in enumerate(nb.cells)
        if c.cell_type == "code" and (c.outputs or c.execution_count is not None)
    ]
    assert not dirty, f"{path.name}: cells {dirty} have outputs or an execution count"
    assert "widgets" not in nb.metadata, f"{path.name} stores widget state"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids)
def test_notebook_runs(path):
    proc, out, elapsed = _RUNS[path].result()
    assert proc.returncode == 0, f"{path.name}: a cell raised\n{proc.stderr[-4000:]}"
    nb = nbformat.read(out, as_version=4)
    errors = [
        (i, o.get("ename"), o.get("evalue"))
        for i, c in enumerate(nb.cells)
        if c.cell_type == "code"
        for o in c.outputs
        if o.output_type == "error"
    ]
    assert not errors, f"{path.name}: cells raised {errors}"
    unrun = [
        i for i, c in enumerate(nb.cells) if c.cell_type == "code" and c.execution_count is None
    ]
    assert not unrun, f"{path.name}: cells {unrun} did not run"
    print(f"{path.name} executed in {elapsed:.1f} s")
