"""Outputs that survive interrupts: atomic writes with ordinary file modes, output paths
checked before any work, Ctrl-C / SIGTERM as one line (exit 130 / 143) with no temporary
file left, a closed output pipe as a quiet exit."""

from __future__ import annotations

import ctypes
import importlib.abc
import json
import os
import signal
import subprocess
import sys
import time
from io import BytesIO
from pathlib import Path

import matplotlib.pyplot as plt
import pytest

from granpde import _commands, _output, cli, io
from granpde.cli import EXIT_INTERRUPTED, EXIT_PIPE, EXIT_TERMINATED


@pytest.fixture(autouse=True)
def _interruptible():
    """Ctrl-C raises KeyboardInterrupt here and in the processes the tests start, however
    the test run itself was started (a shell's background job inherits SIGINT ignored,
    and so would every process it starts)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)

GALLERY = Path(__file__).parents[1] / "gallery" / "scenes"
COUETTE = GALLERY / "couette_divergence.toml"
#: homogeneous mu(I) shear: exact, and nothing to compile in a fresh process
SHEAR_TEXT = """\
[scene]
kind = "simple_shear"
[drive]
shear_rate = 10.0
[material]
diameter = 1e-3
density = 2500.0
[confinement]
fill = 0.6
[model]
family = "mu_i"
"""
EXE = Path(sys.executable).with_name("granpde")
MODE = 0o666 & ~_output._umask()


def files(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def one_line(err: str, needle: str) -> None:
    assert err.count("\n") == 1, err
    assert needle in err, err
    assert "Traceback" not in err


# -- the atomic writers ----------------------------------------------------------------------
def test_writers_give_ordinary_modes_and_leave_no_temporary_file(tmp_path):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    paths = [_output.write_text(tmp_path / "a.txt", "text\n"),
             _output.write_json(tmp_path / "b.json", {"x": [1, 2.5]}),
             _output.save_figure(fig, tmp_path / "c.png", dpi=50),
             io.write_json(tmp_path / "d.json", {"y": 1.0})]
    with _output.atomic_open(tmp_path / "e.csv", "w", newline="") as fh:
        fh.write("a,b\n")
    assert files(tmp_path) == ["a.txt", "b.json", "c.png", "d.json", "e.csv"]
    for path in [*paths, tmp_path / "e.csv"]:
        assert path.stat().st_mode & 0o777 == MODE, path
    assert json.loads((tmp_path / "b.json").read_text()) == {"x": [1, 2.5]}
    assert (tmp_path / "c.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    buffer = BytesIO()  # a file object is written to directly (notebooks show figures so)
    assert _output.save_figure(fig, buffer, format="png") is buffer
    assert buffer.getvalue()[:8] == b"\x89PNG\r\n\x1a\n"
    assert files(tmp_path) == ["a.txt", "b.json", "c.png", "d.json", "e.csv"]


def test_an_interrupted_write_keeps_the_old_file(tmp_path):
    target = tmp_path / "summary.csv"
    target.write_text("old\n")
    def interrupted():
        with _output.atomic_open(target) as fh:
            fh.write("new, half")
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        interrupted()
    assert target.read_text() == "old\n"
    assert files(tmp_path) == ["summary.csv"]


def test_an_interrupted_figure_leaves_nothing(tmp_path):
    fig, _ = plt.subplots()

    def half_written(fh, **kwargs):
        fh.write(b"\x89PNG partial")
        raise KeyboardInterrupt

    fig.savefig = half_written
    with pytest.raises(KeyboardInterrupt):
        _output.save_figure(fig, tmp_path / "p.png")
    assert files(tmp_path) == []


def test_json_with_nan_is_refused_before_writing(tmp_path):
    with pytest.raises(ValueError, match="non-finite"):
        io.write_json(tmp_path / "r.json", {"x": float("nan")})
    assert files(tmp_path) == []


def test_temporary_names_are_unique(tmp_path, monkeypatch):
    """Two writers of the same file at once do not share a temporary file."""
    names = []
    real = os.replace

    def record(src, dst):
        names.append(Path(src).name)
        real(src, dst)

    monkeypatch.setattr(os, "replace", record)
    for _ in range(3):
        _output.write_text(tmp_path / "x.txt", "a")
    assert len(set(names)) == 3
    assert all(n.startswith(".x.txt.") and n.endswith(".tmp") for n in names)


# -- output paths checked before any work --------------------------------------------------
@pytest.fixture
def no_solve(monkeypatch):
    """Make any solve fail the test: the refusal must come first."""
    def solver(*args):
        pytest.fail("the solve started before the output paths were checked")

    monkeypatch.setitem(_commands.SOLVERS, "couette", solver)
    monkeypatch.setitem(_commands.SOLVERS, "simple_shear", solver)


@pytest.mark.usefixtures("no_solve")
@pytest.mark.parametrize(("outputs", "needle"), [
    (["--json", "{d}/missing/r.json"], "the folder '{d}/missing' does not exist"),
    (["--json", "{d}/file.txt/r.json"], "the folder '{d}/file.txt' is not a folder"),
    (["--json", "{d}"], "output '{d}' is a folder, not a file"),
    (["--json", "{d}/scene.toml"], "refusing to overwrite the input '{d}/scene.toml'"),
    (["--json", "{d}/./scene.toml"], "refusing to overwrite the input"),
    (["--json", "{d}/o.json", "--plot", "{d}/o.json"], "two outputs name the same file"),
    (["--plot", "{d}/missing/p.png"], "does not exist"),
])
def test_bad_output_paths_are_refused_up_front(tmp_path, capsys, outputs, needle):
    scene = tmp_path / "scene.toml"
    scene.write_text(COUETTE.read_text())
    (tmp_path / "file.txt").write_text("")
    argv = ["solve", str(scene), *(o.format(d=tmp_path) for o in outputs)]
    assert cli.main(argv) == 2
    one_line(capsys.readouterr().err, needle.format(d=tmp_path))
    assert scene.read_text() == COUETTE.read_text()
    assert files(tmp_path) == ["file.txt", "scene.toml"]


@pytest.mark.usefixtures("no_solve")
@pytest.mark.skipif(not Path("/sys").is_dir(), reason="needs a read-only /sys")
def test_a_read_only_folder_is_refused_up_front(capsys):
    assert cli.main(["solve", str(COUETTE), "--json", "/sys/granpde.json"]) == 2
    one_line(capsys.readouterr().err, "cannot write into folder '/sys'")


@pytest.mark.usefixtures("no_solve")
@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_folder_without_write_permission_is_refused_up_front(tmp_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o555)
    assert cli.main(["solve", str(COUETTE), "--json", str(locked / "r.json")]) == 2
    one_line(capsys.readouterr().err, "cannot write into folder")


def test_compare_checks_its_folder_first(tmp_path, capsys, monkeypatch):
    from granpde.analysis import comparison

    monkeypatch.setattr(comparison, "run_comparison",
                        lambda *a, **k: pytest.fail("compared before the folder check"))
    (tmp_path / "taken").write_text("")
    assert cli.main(["compare", "--out", str(tmp_path / "taken")]) == 2
    one_line(capsys.readouterr().err, "exists and is not a folder")
    if Path("/sys").is_dir():
        assert cli.main(["compare", "--out", "/sys/granpde-out"]) == 2
        one_line(capsys.readouterr().err, "cannot create output folder '/sys/granpde-out'")


# -- interrupts, in-process ------------------------------------------------------------------
def _scene_in(folder: Path) -> Path:
    scene = folder / "scene.toml"
    scene.write_text(SHEAR_TEXT)
    return scene


@pytest.mark.parametrize(("raise_", "status", "line"), [
    (KeyboardInterrupt, EXIT_INTERRUPTED, "granpde: interrupted\n"),
    (cli.Terminated, EXIT_TERMINATED, "granpde: terminated\n"),
])
def test_an_interrupt_during_the_solve_is_one_line(tmp_path, capsys, monkeypatch, raise_,
                                                   status, line):
    def solver(*args):
        raise raise_

    monkeypatch.setitem(_commands.SOLVERS, "simple_shear", solver)
    argv = ["solve", str(_scene_in(tmp_path)), "--json", str(tmp_path / "r.json")]
    assert cli.main(argv) == status
    assert capsys.readouterr().err == line
    assert files(tmp_path) == ["scene.toml"]


def test_an_interrupt_while_writing_leaves_no_file(tmp_path, capsys, monkeypatch):
    def interrupted(fd):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "fsync", interrupted)  # the temporary file is written by then
    argv = ["solve", str(_scene_in(tmp_path)), "--json", str(tmp_path / "r.json")]
    assert cli.main(argv) == EXIT_INTERRUPTED
    assert capsys.readouterr().err == "granpde: interrupted\n"
    assert files(tmp_path) == ["scene.toml"]


def test_sigterm_is_raised_where_the_program_is(tmp_path, capsys, monkeypatch):
    def solver(*args):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)  # the handler raises before this ends
        pytest.fail("SIGTERM was not delivered")

    monkeypatch.setitem(_commands.SOLVERS, "simple_shear", solver)
    previous = signal.getsignal(signal.SIGTERM)
    assert cli.main(["solve", str(_scene_in(tmp_path))]) == EXIT_TERMINATED
    assert capsys.readouterr().err == "granpde: terminated\n"
    assert signal.getsignal(signal.SIGTERM) is previous  # restored


@pytest.mark.parametrize("afterwards", ["carries on", "fails"])
def test_an_interrupt_swallowed_by_a_callback_from_c_ends_the_run(tmp_path, capsys,
                                                                  monkeypatch, afterwards):
    """Python prints and ignores an exception raised in a ctypes callback (numba's compiler
    runs Python callbacks so): the interrupt is delivered again if the caller carries on,
    and what a caller broken by it raises (numba: "no compiled object yet") is reported
    as the interrupt."""
    swallowing = ctypes.CFUNCTYPE(None)(_raise_interrupt)

    def solver(*args):
        swallowing()
        if afterwards == "fails":
            raise RuntimeError("no compiled object yet for <Library 'momentum_jacobian'>")
        time.sleep(5)
        pytest.fail("the interrupt was not delivered again")

    monkeypatch.setitem(_commands.SOLVERS, "simple_shear", solver)
    assert cli.main(["solve", str(_scene_in(tmp_path))]) == EXIT_INTERRUPTED
    assert capsys.readouterr().err == "granpde: interrupted\n"
    time.sleep(2 * cli.REDELIVER_DELAY)  # no interrupt arrives after main has returned


def _raise_interrupt():
    raise KeyboardInterrupt


def test_an_interrupt_during_the_imports_is_one_line(capsys, monkeypatch):
    class Interrupting(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path, target=None):
            if name == "granpde._commands":
                raise KeyboardInterrupt
            return None

    monkeypatch.delitem(sys.modules, "granpde._commands")
    monkeypatch.setattr(sys, "meta_path", [Interrupting(), *sys.meta_path])
    assert cli.main(["solve", "x.toml"]) == EXIT_INTERRUPTED
    assert capsys.readouterr().err == "granpde: interrupted\n"


# -- real processes: SIGINT, a closed pipe -------------------------------------------------
def interrupt(argv: list[str], ready: str, before=None) -> str:
    """Start ``argv``, wait for a stdout line starting with ``ready``, call ``before()``, send
    SIGINT; the process must end with status 130 and its stderr is returned."""
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert line.startswith(ready), line
        if before is not None:
            before()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == EXIT_INTERRUPTED, err
    return err


def test_sigint_to_a_running_compare(tmp_path):
    out = tmp_path / "out"
    err = interrupt([str(EXE), "compare", "--quick", "--no-progress", "--out", str(out)],
                    "comparison cell",  # printed (and flushed) before the comparison runs
                    lambda: time.sleep(1.0))  # into the first solves (numba compiling)
    assert err == "granpde: interrupted\n"
    # no figure, table or temporary file: only the sweep stores, which --resume finishes
    assert files(out) in ([], ["sweeps"])
    for path in out.rglob("*"):
        if path.is_file():
            part = path.relative_to(out).parts
            assert part[0] == "sweeps", path
            assert part[1].endswith(".sweep"), path
            assert part[2:] == ("granpde-sweep.json",) or part[2] == "records", path


#: a real ``granpde solve`` whose JSON writer stops in the middle (temporary file written,
#: not yet renamed) and says so on stdout
WRITING = """\
import os, sys, time
from granpde import _output, cli
def stalled(fd):
    print("writing", flush=True)
    time.sleep(60)
_output.os.fsync = stalled
sys.exit(cli.main(sys.argv[1:]))
"""


def test_sigint_while_a_real_process_writes_its_result(tmp_path):
    scene, out = _scene_in(tmp_path), tmp_path / "r.json"

    def temporary_file_exists():
        assert any(n.startswith(".r.json.") for n in files(tmp_path))

    err = interrupt([sys.executable, "-c", WRITING, "solve", str(scene), "--json", str(out)],
                    "writing", temporary_file_exists)
    assert err == "granpde: interrupted\n"
    assert files(tmp_path) == ["scene.toml"]


def test_a_closed_pipe_is_a_quiet_exit(tmp_path):
    """``granpde solve ... | head``, the reader gone before anything is printed: no
    message, status 1, and the JSON asked for is written."""
    out, scene = tmp_path / "r.json", _scene_in(tmp_path)
    piped = subprocess.run(["bash", "-c", f"'{EXE}' solve '{scene}' --json '{out}' | head -c0;"
                            " echo status=${PIPESTATUS[0]}"],
                           capture_output=True, text=True, timeout=120, check=False)
    assert piped.stdout == f"status={EXIT_PIPE}\n"
    assert piped.stderr == ""
    assert json.loads(out.read_text())["mu_eff"] > 0
