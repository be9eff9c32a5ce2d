"""numba's disk cache, made safe across modules.

numba stamps a cached function with the hash of *its own* source file. A cached
function that calls a cached function of another module has the callee compiled
into it, so after an edit of the callee's module it returns the old callee's
result until its own file changes (tests/test_compile_once.py reproduces this).
:func:`install` registers a cache locator for the files of a package that stamps
each cache entry with the hash of its module *and of every module of the package
it imports*, directly or not: an edit invalidates exactly the entries that may
have compiled the edited code in. Nothing else changes (where the entries live,
``NUMBA_CACHE_DIR``, how numba caches other packages).
"""

from __future__ import annotations

import hashlib
import os
import re
from functools import cache
from pathlib import Path

from numba.core import caching, config
from numba.misc.appdirs import AppDirs

#: registered package roots (absolute paths) -> package name
_PACKAGES: dict[str, str] = {}
#: ``from X import (a, b)``, ``from X import a, b`` and ``import X`` statements
_IMPORT = re.compile(r"^[ \t]*(?:from[ \t]+([\w.]+)[ \t]+import[ \t]+(?:\(([^)]*)\)|([^\n#]+))"
                     r"|import[ \t]+([\w.]+))", re.MULTILINE)


def _module_file(root: Path, parts: list[str]) -> Path | None:
    base = root.joinpath(*parts)
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def _imports(root: Path, name: str, path: Path) -> set[Path]:
    """Files of the package whose code ``path`` (a module of package ``name``) may call:
    the modules it imports names from, or the submodules it imports."""
    package = list(path.relative_to(root).parts[:-1])
    out = set()
    for source, grouped, listed, plain in _IMPORT.findall(path.read_text(encoding="utf-8")):
        target, names = source or plain, grouped or listed
        if target.startswith("."):
            dots = len(target) - len(target.lstrip("."))
            rest = [p for p in target.lstrip(".").split(".") if p]
            parts = package[:len(package) - dots + 1] + rest
        elif target.split(".")[0] == name:
            parts = target.split(".")[1:]
        else:
            continue
        whole = _module_file(root, parts) if parts else None
        items = [item.split()[0] for item in names.split(",") if item.strip()] or [""]
        for item in items:
            sub = _module_file(root, [*parts, item]) if item else None
            if sub is not None:
                out.add(sub)
            elif whole is not None:
                out.add(whole)
    return out


def dependencies(path: str) -> set[Path]:
    """The module at ``path`` and the package modules it imports, transitively."""
    root = next(r for r in _PACKAGES if path.startswith(r + os.sep))
    base, name = Path(root), _PACKAGES[root]
    seen, todo = set(), [Path(path)]
    while todo:
        file = todo.pop()
        if file in seen:
            continue
        seen.add(file)
        todo.extend(_imports(base, name, file) - seen)
    return seen


@cache
def fingerprint(path: str) -> str:
    """The hash of the contents of :func:`dependencies`."""
    root = Path(next(r for r in _PACKAGES if path.startswith(r + os.sep)))
    digest = hashlib.sha256()
    for file in sorted(dependencies(path)):
        digest.update(file.relative_to(root).as_posix().encode())
        digest.update(file.read_bytes())
    return digest.hexdigest()


class PackageCacheLocator(caching._CacheLocator):
    """Entries of a registered package's functions, stamped by :func:`fingerprint`."""

    def __init__(self, py_func, py_file: str, path: Path):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(path)

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return fingerprint(self._py_file)

    def get_disambiguator(self):
        return str(self._lineno)

    def ensure_cache_path(self):
        _ensure_writable(self._cache_path)

    @classmethod
    def from_function(cls, py_func, py_file):
        path = os.path.abspath(py_file)
        if not any(path.startswith(r + os.sep) for r in _PACKAGES):
            return None
        sub = cls.get_suitable_cache_subpath(path)
        if config.CACHE_DIR:  # where numba would put them: NUMBA_CACHE_DIR, next to the
            places = [Path(config.CACHE_DIR) / sub]  # sources, or the user's cache folder
        else:
            places = [Path(path).parent / "__pycache__",
                      Path(AppDirs(appname="numba", appauthor=False).user_cache_dir) / sub]
        for place in places:
            self = cls(py_func, path, place)
            try:
                self.ensure_cache_path()
            except OSError:
                continue
            return self
        return None


@cache
def _ensure_writable(path: str) -> None:
    """numba's check that a cache folder exists and is writable, once per folder."""
    caching._CacheLocator.ensure_cache_path(_Folder(path))


class _Folder:
    def __init__(self, path: str):
        self.path = path

    def get_cache_path(self):
        return self.path


def install(root: str | os.PathLike, name: str) -> None:
    """Stamp the numba cache entries of package ``name`` at ``root`` by
    :func:`fingerprint` (call before the package defines its cached functions)."""
    _PACKAGES[os.path.abspath(root)] = name
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl  # renamed in numba 0.62
    locators = impl._locator_classes
    if PackageCacheLocator not in locators:
        locators.insert(0, PackageCacheLocator)
