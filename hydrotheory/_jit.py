"""Numba options in one place: every compiled kernel uses ``jit``.

``fastmath`` stays off so that compiled and ``NUMBA_DISABLE_JIT=1`` runs give
the same floating-point numbers; ``cache`` avoids recompiling in each process.
"""
import numba

jit = numba.njit(cache=True, fastmath=False, nogil=True)
