"""Compile once per installation: numba's disk cache stays right, and no number, closure
choice or wall structure of a model or a scene triggers a compilation."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

from granpde import _numba_cache


def _run(code: str, cwd) -> str:
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=cwd,
                         capture_output=True, text=True, timeout=600, check=False)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout.strip().splitlines()[-1]


@pytest.fixture
def package(tmp_path):
    """A package whose cached function ``a.f`` calls the cached ``b.g`` of another module."""
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "b.py").write_text("from numba import njit\n\n\n@njit(cache=True)\ndef g():\n"
                              "    return 1\n")
    (pkg / "a.py").write_text("from numba import njit\n\nfrom .b import g\n\n\n"
                              "@njit(cache=True)\ndef f():\n    return g()\n")
    return tmp_path


def _edit_callee(root):
    b = root / "pkg" / "b.py"
    b.write_text(b.read_text().replace("return 1", "return 2"))


def test_numba_alone_returns_a_stale_callee(package):
    """The bug the locator fixes: after an edit of b.py, a.f still returns the old g."""
    code = "from pkg.a import f; from pkg.b import g; print(f(), g())"
    assert _run(code, package) == "1 1"
    _edit_callee(package)
    assert _run(code, package) == "1 2"


def test_package_locator_sees_an_edited_callee(package):
    code = """
        from granpde import _numba_cache
        _numba_cache.install("pkg", "pkg")
        from pkg.a import f; from pkg.b import g; print(f(), g())
    """
    assert _run(code, package) == "1 1"
    _edit_callee(package)
    assert _run(code, package) == "2 2"
    assert _run(code, package) == "2 2"  # and the new entries are used


def test_fingerprint_follows_imports_only():
    """An edit of the command line or the analysis does not invalidate the kernels'
    entries; an edit of a closure does."""
    from pathlib import Path

    import granpde

    root = Path(granpde.__file__).parent
    files = _numba_cache.dependencies(str(root / "pdes" / "couette_kernel.py"))
    names = {str(f.relative_to(root)) for f in files}
    assert {"core.py", "closures/dispatch.py", "closures/radial.py"} <= names
    assert not names & {"cli.py", "io.py", "analysis/regimes.py", "analysis/report.py"}


VARIATIONS = """
    import math
    import numpy as np
    from granpde import models
    from granpde.analysis.couette import solve_couette
    from granpde.compile import counting_compilations, warm
    from granpde.scenes.couette import Couette, Wall
    from granpde.scenes.simple_shear import SimpleShear, solve_simple_shear

    first = warm()["compiled"]
    base = Couette(models.ktgf(), r_inner=0.05, r_outer=0.06, wall_speed=1.0, diameter=1e-3,
                   density=2500.0, fill=0.55, cells=32)
    jj = Wall("johnson_jackson", "johnson_jackson", specularity=0.3, wall_restitution=0.8)
    scenes = [
        base.with_(model=models.ktgf(restitution=0.8)),
        base.with_(model=models.ktgf(nu_max=0.64, radial="lun_savage", viscosity="lun")),
        base.with_(model=models.divergence(beta=2.0), wall_speed=0.3),
        base.with_(model=models.divergence(form="B3", c_eta=0.5)),
        base.with_(inner=jj, outer=Wall("no_slip", "fixed", value=1e-3)),
        base.with_(fill=None, pressure=200.0, centrifugal=True, outer=jj),
        base.with_(model=models.ktgf_friction(friction_angle_deg=20.0), fill=0.57),
        base.with_(cells=48, outer_speed=-0.2),
    ]
    with counting_compilations() as counter:
        for scene in scenes:
            solve_couette(scene).to_dict()
        solve_couette(base.with_(model=models.divergence(beta=1.6)), order=6).to_dict()
        solve_couette(base.with_(model=models.ktgf(restitution=0.7)), order=4).to_dict()
        solve_simple_shear(SimpleShear(models.divergence(beta=2.2), 0.5, 3.0, 2e-3, 2000.0))
    builtin = counter.count

    def g0(nu, nu_max, par):
        return 1.0 / (1.0 - nu / nu_max) ** par[0]

    with counting_compilations() as counter:
        solve_couette(base.with_(model=models.ktgf(radial=models.custom_closure(
            "radial", g0, params=("k",), defaults=(1.0,)))))
    custom_first = counter.count
    with counting_compilations() as counter:
        solve_couette(base.with_(model=models.ktgf(restitution=0.85, radial=models.custom_closure(
            "radial", g0, params=("k",), defaults=(1.2,)))))
    print(json.dumps({"warm": first, "builtin": builtin, "custom_first": custom_first,
                      "custom_again": counter.count}))
"""


def test_new_numbers_closures_and_walls_compile_nothing(tmp_path):
    """After the kernels are compiled (``granpde compile``), solving scenes with other
    parameters, closures, wall conditions, confinements, orders and grids compiles
    nothing; a user's own closure compiles its adapter once, and nothing for new
    numbers."""
    code = "import json\n" + textwrap.dedent(VARIATIONS)
    result = json.loads(_run(code, tmp_path))
    assert result["builtin"] == 0, result
    assert 0 < result["custom_first"] <= 3, result
    assert result["custom_again"] == 0, result


def test_the_compile_command_reports_what_it_did(capsys):
    from granpde.cli import main

    assert main(["compile"]) == 0
    out = capsys.readouterr().out
    assert "kernels ready" in out
    assert "functions compiled" in out
