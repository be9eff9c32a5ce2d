"""Output files that survive interrupts.

Every file is written to a unique temporary name in its target folder and renamed over the
target only once complete: an interrupt, a kill or a full disk leaves the old file (or no
file), never a truncated one, and a temporary file only after a kill (SIGKILL cannot be
caught). Files get the mode of an ordinary ``open()`` (0666 less the umask), not the 0600
of :func:`tempfile.mkstemp`. Output paths are checked before any work starts:
:func:`check_target` for a file, :func:`prepare_folder` for an output folder.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path


class OutputError(ValueError):
    """An output path that cannot be written (found before any work is done)."""


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: mode of the files written (what ``open(path, "w")`` would give)
FILE_MODE = 0o666 & ~_umask()


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "w", **kwargs):
    """``open()`` for writing to a temporary file beside ``path``, renamed to ``path`` when
    the block ends without error, and removed if it does not (interrupts included)."""
    if mode not in ("w", "wb"):
        msg = f"atomic_open writes whole files: mode must be 'w' or 'wb', got {mode!r}"
        raise ValueError(msg)
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) atomically."""
    with atomic_open(path, "w", encoding="utf-8") as fh:
        fh.write(text)
    return Path(path)


def write_json(path: str | os.PathLike, data, *, indent: int | None = 2) -> Path:
    """Write ``data`` as JSON atomically (NaN and inf refused, not written as bare NaN)."""
    return write_text(path, json.dumps(data, indent=indent, allow_nan=False) + "\n")


def save_figure(fig, path, **kwargs):
    """``fig.savefig(path, **kwargs)`` atomically; the format follows the suffix. A file
    object (``io.BytesIO``, an open file) is written to directly."""
    if hasattr(path, "write"):
        fig.savefig(path, **kwargs)
        return path
    path = Path(path)
    fmt = kwargs.pop("format", None) or path.suffix.lstrip(".").lower() or "png"
    with atomic_open(path, "wb") as fh:
        fig.savefig(fh, format=fmt, **kwargs)
    return path


def _probe(folder: Path) -> None:
    """Create and remove a temporary file in ``folder`` (the only reliable test that it is
    writable: permission bits say nothing about read-only mounts, ACLs or root)."""
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".granpde-probe.", suffix=".tmp")
    except OSError as err:
        msg = f"cannot write into folder {str(folder)!r}: {err.strerror or err}"
        raise OutputError(msg) from None
    os.close(fd)
    os.unlink(tmp)


def check_target(path: str | os.PathLike, *, protect=()) -> Path:
    """Check, before any work, that the file ``path`` can be written: its folder exists and
    is writable, it is not a folder, and it is none of the files in ``protect`` (the
    inputs). Returns the path."""
    path = Path(path)
    if path.is_dir():
        msg = f"output {str(path)!r} is a folder, not a file"
        raise OutputError(msg)
    folder = path.parent
    if not folder.is_dir():
        what = "is not a folder" if folder.exists() else "does not exist"
        msg = f"cannot write {str(path)!r}: the folder {str(folder)!r} {what}"
        raise OutputError(msg)
    for other in protect:
        if _same_file(path, Path(other)):
            msg = f"refusing to overwrite the input {str(other)!r} with the output {str(path)!r}"
            raise OutputError(msg)
    _probe(folder)
    return path


def check_distinct(*paths) -> None:
    """Refuse two outputs that name the same file."""
    given = [Path(p) for p in paths if p is not None]
    for i, a in enumerate(given):
        for b in given[i + 1:]:
            if _same_file(a, b):
                msg = f"two outputs name the same file {str(a)!r}"
                raise OutputError(msg)


def prepare_folder(path: str | os.PathLike) -> Path:
    """Create the output folder ``path`` (with its parents) and check it is writable."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        msg = f"output folder {str(path)!r} exists and is not a folder"
        raise OutputError(msg) from None
    except OSError as err:
        msg = f"cannot create output folder {str(path)!r}: {err.strerror or err}"
        raise OutputError(msg) from None
    _probe(path)
    return path


def _same_file(a: Path, b: Path) -> bool:
    if a.exists() and b.exists():
        return os.path.samefile(a, b)
    return a.resolve() == b.resolve()
