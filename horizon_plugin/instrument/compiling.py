"""Compiling plain-Python functions with numba: ``jit``, the on-disk cache stamped by source, the fallback.

Without numba, or with ``HORIZON_PURE_PYTHON=1``, every function stays plain Python (numba is then
not imported). With it, compilation is cached on disk (``cache=True``): beside the source in
``__pycache__`` when that is writable, else in numba's user-wide directory (``$NUMBA_CACHE_DIR``,
``~/.cache/numba``). numba's own cache keys a function's machine code on its own file's time
stamp only, while the code also bakes in the constants and the compiled callees of the modules it
imports; so every cached function of this package is stamped instead with the contents of its
file and of every module of the package that file imports, directly or through others
(:func:`source_stamp`): a change in any of them recompiles it.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import os
import types
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "COMPILED",
    "PURE_PYTHON_ENV",
    "SourceStampedLocator",
    "compile_functions",
    "jit",
    "source_files",
    "source_stamp",
]

#: Set this environment variable to ``1`` to force plain Python (numba is then not imported).
PURE_PYTHON_ENV = "HORIZON_PURE_PYTHON"

#: The package's folder: the sources whose cached functions :func:`source_stamp` stamps.
_PACKAGE_ROOT = Path(__file__).resolve().parents[1]
_PACKAGE = _PACKAGE_ROOT.name

_FORCED_PURE = os.environ.get(PURE_PYTHON_ENV, "").strip() not in ("", "0")

_njit: Callable[..., Any] | None = None
if not _FORCED_PURE:
    try:
        from numba import njit as _numba_njit

        _njit = _numba_njit
    except ImportError:  # pragma: no cover - numba is a dependency; this is the documented fallback
        _njit = None

#: True when the step runs compiled (numba imported and not switched off by ``HORIZON_PURE_PYTHON``).
COMPILED = _njit is not None


def _module_file(module: str, root: Path) -> Path | None:
    """The source file of a module of the package under ``root``, or None."""
    parts = module.split(".")
    if parts[0] != _PACKAGE:
        return None
    base = root.joinpath(*parts[1:])
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def _imported_files(path: Path, root: Path) -> set[Path]:
    """The package's source files that ``path`` imports (anywhere in it, directly)."""
    rel = path.relative_to(root).with_suffix("").parts
    package = [_PACKAGE, *rel[:-1]]  # a module's package, and an __init__'s own
    found: set[Path] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            module = ".".join([*base, *([node.module] if node.module else [])])
            names = [module, *(f"{module}.{a.name}" for a in node.names)]  # a name may be a submodule
        for name in names:
            file = _module_file(name, root)
            if file is not None and file != path:
                found.add(file)
    return found


def source_files(path: str | Path, root: Path = _PACKAGE_ROOT) -> list[Path]:
    """``path`` and every source file of the package it imports, directly or through others, sorted.

    Parameters
    ----------
    path
        A source file of the package.
    root
        The package's folder (the installed package's by default).
    """
    start = Path(path).resolve()
    seen = {start}
    todo = [start]
    while todo:
        for file in _imported_files(todo.pop(), root):
            if file not in seen:
                seen.add(file)
                todo.append(file)
    return sorted(seen)


@functools.cache
def _file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def source_stamp(path: str | Path, root: Path = _PACKAGE_ROOT, cached: bool = True) -> str:
    """The cache stamp of the functions compiled from ``path``: a hash of :func:`source_files`' contents.

    Parameters
    ----------
    path
        A source file of the package.
    root
        The package's folder (the installed package's by default).
    cached
        Read each file once per process (False: read them again).
    """
    files = source_files(path, root)
    h = hashlib.sha256()
    for file in files:
        digest = _file_digest(file) if cached else hashlib.sha256(file.read_bytes()).hexdigest()
        h.update(f"{file.relative_to(root).as_posix()}\0{digest}\0".encode())
    return h.hexdigest()


class SourceStampedLocator:
    """A numba cache locator: numba's own for the function's file, stamped by :func:`source_stamp`.

    Only for the functions of this package (:meth:`from_function` returns None for any other);
    numba asks its locator classes in turn, and this one comes first.
    """

    def __init__(self, inner: Any, stamp: str) -> None:
        self._inner = inner
        self._stamp = stamp

    def ensure_cache_path(self) -> None:
        """Make the cache's folder (numba's locator's)."""
        self._inner.ensure_cache_path()

    def get_cache_path(self) -> str:
        """The cache's folder (numba's locator's)."""
        return str(self._inner.get_cache_path())

    def get_source_stamp(self) -> str:
        """The stamp a cached function is valid for: :func:`source_stamp` of its file."""
        return self._stamp

    def get_disambiguator(self) -> str:
        """numba's locator's disambiguator (the function's first line)."""
        return str(self._inner.get_disambiguator())

    @classmethod
    def from_function(cls, py_func: Any, py_file: str) -> SourceStampedLocator | None:
        """The locator of a function of this package, or None (numba then asks its own)."""
        path = Path(py_file).resolve()
        if _PACKAGE_ROOT not in path.parents or not path.is_file():
            return None
        for other in _locator_classes():
            if other is not cls:
                inner = other.from_function(py_func, py_file)
                if inner is not None:
                    return cls(inner, source_stamp(path))
        return None


def _locator_classes() -> list[Any]:
    """numba's list of cache locator classes, asked in turn for each cached function."""
    from numba.core import caching

    try:
        impl = caching.CacheImpl
    except AttributeError:  # pragma: no cover - numba before 0.66 names it _CacheImpl
        impl = caching._CacheImpl
    return impl._locator_classes  # type: ignore[no-any-return]


if COMPILED and SourceStampedLocator not in _locator_classes():
    _locator_classes().insert(0, SourceStampedLocator)


def jit(*sig: str, error_model: str = "python") -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """``numba.njit(sig, cache=True)`` when numba is available, else the function itself.

    Parameters
    ----------
    *sig
        Numba signatures to compile eagerly (none: lazily, on the first call).
    error_model
        Numba's: ``"python"`` raises on a float division by zero; ``"numpy"`` (the batch's
        vectorised loop only) gives inf or NaN instead, so that LLVM can vectorise the loop.
    """

    def deco(fn: Callable[..., Any]) -> Callable[..., Any]:
        if _njit is None:
            return fn
        if sig:
            return _njit(list(sig), cache=True, error_model=error_model)(fn)  # type: ignore[no-any-return]
        return _njit(cache=True, error_model=error_model)(fn)  # type: ignore[no-any-return]

    return deco


def compile_functions(
    functions: Sequence[Callable[..., Any]], signatures: dict[str, str] | None = None
) -> dict[str, Callable[..., Any]]:
    """Compiled versions of plain-Python functions that call one another, by name.

    Each function is compiled from its own code with its module's globals, except that a call of
    another of ``functions`` calls that one's compiled version; the plain functions are left as they
    are. Without numba the functions themselves are returned.

    Parameters
    ----------
    functions
        The functions, each with a distinct name.
    signatures
        Numba signatures to compile eagerly, by function name (others compile on their first call).

    Returns
    -------
    dict
        Each function's name and its compiled version.
    """
    if _njit is None:
        return {fn.__name__: fn for fn in functions}
    by_id: dict[int, Any] = {}
    namespaces = []
    out: dict[str, Callable[..., Any]] = {}
    for fn in functions:
        namespace = dict(fn.__globals__)
        clone = types.FunctionType(fn.__code__, namespace, fn.__name__, fn.__defaults__, fn.__closure__)
        clone.__qualname__, clone.__doc__ = fn.__qualname__, fn.__doc__
        compiled = _njit(cache=True)(clone)
        by_id[id(fn)] = compiled
        namespaces.append(namespace)
        out[fn.__name__] = compiled
    for namespace in namespaces:
        for name, value in namespace.items():
            if id(value) in by_id and callable(value):
                namespace[name] = by_id[id(value)]
    for name, sig in (signatures or {}).items():
        out[name].compile(sig)  # type: ignore[attr-defined]
        out[name].disable_compile()  # type: ignore[attr-defined]
    return out
