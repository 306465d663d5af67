"""``numba.njit`` with an on-disk cache that no edit of the package's sources can leave stale.

numba's own cache (``njit(cache=True)``) stamps a compiled function with a hash of the one file that
defines it. A kernel's machine code also holds everything it calls or reads from other modules, inlined
helpers and global constants alike, so an edit of, say, ``coefficients.py``'s ``CD90`` would leave the
cached kernels computing with the old value (numba issue #1833). :func:`njit_cached` stamps the cache
entry instead with a hash of the defining file *and every module of the same top-level package that it
imports*, directly or through the others (:func:`source_closure`; found by parsing the ``import``
statements, function-level ones included). A kernel is then recompiled on the next import whenever any
file it can reach has changed, and its cache is reused while none has. Files it does not import (for the
flight kernels: ``flight.py``, ``result.py``, the envs) do not count, so editing them costs no compile.

The entries live where numba puts its own (``__pycache__`` beside the file, or ``NUMBA_CACHE_DIR``, or
the user-wide cache), as ``.nbi`` / ``.nbc`` files; an entry with another stamp is overwritten by the next
compile, so stale ones do not pile up.

Module state: the one piece is :func:`_parse`'s memo (``functools.cache``) of each source file's hash
and imports, keyed on its path, size and modification time, so that the sixty-odd jitted functions of
the flight core and the arm read and parse each file once per process. It holds facts about files, never
compiled code; a file that changes gets a new key.

numba has no public hook for a dispatcher's cache class: ``Dispatcher.enable_caching`` (what
``cache=True`` calls) sets ``dispatcher._cache = FunctionCache(py_func)``; :func:`njit_cached` does the
same with a subclass whose locators add the closure's hash to numba's stamp (numba 0.68; the test
``tests/test_kernel_cache.py`` fails if a numba release changes that). Setting
``NUMBA_CACHE_LOCATOR_CLASSES`` overrides these locators, as it overrides numba's.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib.util
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from numba import njit
from numba.core.caching import (
    CompileResultCacheImpl,
    FunctionCache,
    InTreeCacheLocator,
    UserProvidedCacheLocator,
    UserWideCacheLocator,
)


def njit_cached(**options: Any) -> Callable[[Callable[..., Any]], Any]:
    """``numba.njit(**options)`` cached on disk under a hash of every source the function can reach.

    Use it as ``@njit_cached()``, ``@njit_cached(inline="always")``, ``@njit_cached(parallel=True)``: any
    ``njit`` option except ``cache``, which this decorator sets.

    Raises:
        ValueError: ``cache`` among the options.
    """
    if "cache" in options:
        raise ValueError("njit_cached always caches; drop the cache option")

    def decorate(fn: Callable[..., Any]) -> Any:
        dispatcher = njit(**options)(fn)
        dispatcher._cache = _ClosureFunctionCache(fn)  # what enable_caching() does, with this cache class
        return dispatcher

    return decorate


def source_closure(path: str | os.PathLike[str], module: str | None) -> tuple[Path, ...]:
    """The source file ``path`` of module ``module`` and every module of the same top-level package that it
    imports, directly or through the others, sorted.

    ``from pkg import name`` counts the submodule ``pkg/name.py`` where there is one, else ``pkg`` itself
    (its ``__init__.py``). Without a dotted package name (``module`` None or ``"__main__"``) the closure is
    the file alone.
    """
    return tuple(sorted(_closure(Path(path).resolve(), module)))


def source_digest(path: str | os.PathLike[str], module: str | None) -> str:
    """sha256 over the files of :func:`source_closure`, their paths relative to the package and their
    contents: what :func:`njit_cached` adds to numba's stamp."""
    path = Path(path).resolve()
    top_dir, closure = _top_dir(path, module), _closure(path, module)
    files = sorted(closure)
    base = Path(os.path.commonpath(files)) if len(files) > 1 else path.parent
    h = hashlib.sha256()
    for f in files:
        h.update(f.relative_to(base).as_posix().encode())
        h.update(_file_facts(f, closure[f], top_dir)[0])
    return h.hexdigest()


def _top_dir(path: Path, module: str | None) -> str:
    """The directory of the top-level package of module ``module`` in file ``path`` ("" if none)."""
    if not module or module == "__main__":
        return ""
    depth = module.count(".") + (path.name == "__init__.py")  # directories from the file up to the package
    return str(path.parents[depth - 1]) if depth else ""


def _closure(path: Path, module: str | None) -> dict[Path, str | None]:
    """:func:`source_closure` as {file: module name}."""
    top_dir = _top_dir(path, module)
    if not top_dir:
        return {path: module}
    seen: dict[Path, str | None] = {path: module}
    todo = [path]
    while todo:
        file = todo.pop()
        for dep, name in _file_facts(file, seen[file], top_dir)[1]:
            if dep not in seen:
                seen[dep] = name
                todo.append(dep)
    return seen


def _file_facts(path: Path, module: str | None, top_dir: str) -> tuple[bytes, tuple[tuple[Path, str], ...]]:
    """sha256 of the file's bytes and the (file, name) of each module of the package in ``top_dir`` that
    it imports (:func:`_parse`)."""
    st = path.stat()
    return _parse(str(path), module, top_dir, st.st_size, st.st_mtime_ns)


@functools.cache
def _parse(path: str, module: str | None, top_dir: str, size: int,
           mtime_ns: int) -> tuple[bytes, tuple[tuple[Path, str], ...]]:
    """:func:`_file_facts` of the file ``path`` of module ``module`` (None: no imports are read). ``size``
    and ``mtime_ns`` only key the memo, so that an edited file is read again."""
    data = Path(path).read_bytes()
    digest = hashlib.sha256(data).digest()
    if module is None or not top_dir:
        return digest, ()
    package = module if Path(path).name == "__init__.py" else module.rpartition(".")[0]
    choices: list[tuple[str, ...]] = []  # per imported name, the modules it may be, the likeliest first
    for node in _import_statements(ast.parse(data, filename=path)):
        if isinstance(node, ast.Import):
            choices.extend((alias.name,) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = importlib.util.resolve_name("." * node.level + (node.module or ""), package) \
                if node.level else node.module
            choices.extend((f"{base}.{alias.name}", base) for alias in node.names)
    deps: dict[Path, str] = {}
    for names in choices:
        for name in names:  # the first that is a module of this package
            dep = _module_file(name, Path(top_dir))
            if dep is not None:
                deps.setdefault(dep, name)
                break
    return digest, tuple(deps.items())


def _import_statements(tree: ast.Module) -> Iterator[ast.Import | ast.ImportFrom]:
    """Every ``import`` and ``from ... import`` statement of the module, at any depth (functions, classes,
    ``if`` and ``try`` blocks): a walk over statement lists only, not expressions."""
    todo: list[ast.AST] = [tree]
    while todo:
        node = todo.pop()
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        for name in ("body", "orelse", "finalbody", "handlers", "cases"):
            block = getattr(node, name, None)
            if isinstance(block, list):
                todo.extend(block)


def _module_file(name: str, top_dir: Path) -> Path | None:
    """The source file of module ``name`` if it belongs to the package in ``top_dir``, else None (also
    for a name that is no module, such as an imported function or constant)."""
    parts = name.split(".")
    if parts[0] != top_dir.name:
        return None
    stem = top_dir.joinpath(*parts[1:])
    for f in (stem.parent / f"{stem.name}.py", stem / "__init__.py"):
        if f.is_file():
            return f.resolve()
    return None


class _ClosureStamp:
    """Locator mixin: numba's stamp of the file, paired with :func:`source_digest` of its closure."""

    _py_file: str

    def __init__(self, py_func: Callable[..., Any], py_file: str) -> None:
        super().__init__(py_func, py_file)  # type: ignore[call-arg]
        self._module = py_func.__module__

    def get_source_stamp(self) -> Any:
        return super().get_source_stamp(), source_digest(self._py_file, self._module)  # type: ignore[misc]


class _UserProvided(_ClosureStamp, UserProvidedCacheLocator):
    pass


class _InTree(_ClosureStamp, InTreeCacheLocator):
    pass


class _UserWide(_ClosureStamp, UserWideCacheLocator):
    pass


class _ClosureCacheImpl(CompileResultCacheImpl):
    _locator_classes = [_UserProvided, _InTree, _UserWide]


class _ClosureFunctionCache(FunctionCache):
    _impl_class = _ClosureCacheImpl


__all__ = ["njit_cached", "source_closure", "source_digest"]
