"""Numba options in one place: every compiled kernel uses ``jit``.

``fastmath`` stays off so that compiled and ``NUMBA_DISABLE_JIT=1`` runs give
the same floating-point numbers; ``cache`` avoids recompiling in each process.

Numba's on-disk cache is keyed on the source file of each kernel only, so a
cached kernel that calls a kernel of another module (``learn_episode`` calls
``nac_update``, which calls nothing cached of its own file) would keep running
the old callee after that module is edited.  Unless the user sets
``NUMBA_CACHE_DIR``, the cache therefore lives in a folder named after a hash
of the *kernel sources* (:func:`kernel_sources`): every module that compiles a
kernel (it imports this module) and every package module those import, at any
depth -- the globals a kernel reads at compile time can only come from there.
An edit to one of them starts a fresh cache; an edit to a figure, a command or
the pipeline, which no kernel imports, keeps it.  Folders of other hashes
untouched for a day are removed (not sooner: another process may still be
running, and writing to, an older one).
"""
import hashlib
import os
import re
import shutil
import time
from pathlib import Path

import numba

_PACKAGE = Path(__file__).resolve().parents[1]


def source_hash(root: Path = _PACKAGE, files=None) -> str:
    """SHA-256 (16 hex digits) over the relative paths and bytes of ``files`` (default: every
    ``.py`` file under ``root``)."""
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py") if files is None else files):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


#: ``from hydrotheory.a.b import c`` / ``import hydrotheory.a.b``: the dotted module path.
_IMPORT = re.compile(r"^[ \t]*(?:from[ \t]+hydrotheory((?:\.\w+)*)[ \t]+import[ \t]+(\([^)]*\)|[^\n#]*)"
                     r"|import[ \t]+hydrotheory((?:\.\w+)*))", re.MULTILINE)


def _module_file(root: Path, dotted: str):
    """The file of package module ``dotted`` (``"sim.step"``), or None."""
    base = root.joinpath(*dotted.split(".")) if dotted else root
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def _imports(root: Path, path: Path) -> set:
    """Package files that ``path`` imports (a ``from X import name`` counts name when it is a module)."""
    out = set()
    for m in _IMPORT.finditer(path.read_text()):
        dotted = (m.group(1) or m.group(3) or "").lstrip(".")
        found = _module_file(root, dotted)
        if found is not None:
            out.add(found)
        for name in (m.group(2) or "").strip("() \n").split(","):
            name = name.split(" as ")[0].strip()
            sub = _module_file(root, f"{dotted}.{name}".lstrip(".")) if name else None
            if sub is not None:
                out.add(sub)
    return out


def kernel_sources(root: Path = _PACKAGE) -> list:
    """The files that compiled kernels are built from: the modules importing ``core/jit.py`` and
    their package imports, transitively (this file included)."""
    this = root / "core" / "jit.py"
    todo = [p for p in root.rglob("*.py") if p == this or this in _imports(root, p)]
    seen = set()
    while todo:
        path = todo.pop()
        if path not in seen:
            seen.add(path)
            todo.extend(_imports(root, path) - seen)
    return sorted(seen)


def _package_cache_dir() -> None:
    """Point numba's cache at ``__pycache__/numba-<source hash>`` (module docstring)."""
    if os.environ.get("NUMBA_CACHE_DIR") or numba.config.DISABLE_JIT:
        return
    base = _PACKAGE / "__pycache__"
    try:
        base.mkdir(exist_ok=True)
    except OSError:
        return                                   # read-only install: numba's own locators apply
    if not os.access(base, os.W_OK):
        return
    name = f"numba-{source_hash(_PACKAGE, kernel_sources())}"
    for old in base.glob("numba-*"):
        try:
            stale = old.name != name and time.time() - old.stat().st_mtime > 86400
        except OSError:
            continue
        if stale:
            shutil.rmtree(old, ignore_errors=True)
    numba.config.CACHE_DIR = str(base / name)


_package_cache_dir()


def is_cached(dispatcher) -> bool:
    """Whether numba's on-disk cache holds a compiled version of ``dispatcher`` (any signature):
    its index file, named by numba after the module and the function, in the cache folder."""
    func = dispatcher.py_func
    name = f"{func.__module__.rsplit('.', 1)[-1]}.{func.__qualname__}-*.nbi"
    return any(Path(numba.config.CACHE_DIR or ".").glob(f"*/{name}")) if numba.config.CACHE_DIR else False
#: ``error_model="numpy"``: a float division by zero gives inf or nan as in numpy instead of raising.
#: With Python's error model every call between compiled functions carries the exception
#: machinery, which costs more than the dipole formula itself (``benchmarks/throughput.py``).
jit = numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy")
#: The small kernels called once per swimmer pair, substep or decision: numba does not let LLVM
#: inline a call into a cached kernel of another module, and such a call costs several times the
#: dipole formula itself; ``inline="always"`` inlines the callee's Numba IR into every caller.
leaf_jit = numba.njit(cache=True, fastmath=False, nogil=True, inline="always", error_model="numpy")
#: Kernels of the substep loop that allocate nothing: without numba's reference counting, the
#: array views and arguments of the inlined leaves cost no atomic increments.
hot_jit = numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy", _nrt=False)
