"""Numba options in one place: every compiled kernel uses ``jit``.

``fastmath`` stays off so that compiled and ``NUMBA_DISABLE_JIT=1`` runs give
the same floating-point numbers; ``cache`` avoids recompiling in each process.

Numba's on-disk cache is keyed on the source file of each kernel only, so a
cached kernel that calls a kernel of another module (``learn_episode`` calls
``nac_update``, which calls nothing cached of its own file) would keep running
the old callee after that module is edited.  Unless the user sets
``NUMBA_CACHE_DIR``, the cache therefore lives in a folder named after a hash
of every source file of the package: any edit anywhere starts a fresh cache,
and folders of other hashes untouched for a day are removed (not sooner:
another process may still be running, and writing to, an older one).
"""
import hashlib
import os
import shutil
import time
from pathlib import Path

import numba

_PACKAGE = Path(__file__).resolve().parents[1]


def source_hash(root: Path = _PACKAGE) -> str:
    """SHA-256 (16 hex digits) over the relative paths and bytes of every ``.py`` file of the package."""
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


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
    name = f"numba-{source_hash()}"
    for old in base.glob("numba-*"):
        try:
            stale = old.name != name and time.time() - old.stat().st_mtime > 86400
        except OSError:
            continue
        if stale:
            shutil.rmtree(old, ignore_errors=True)
    numba.config.CACHE_DIR = str(base / name)


_package_cache_dir()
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
