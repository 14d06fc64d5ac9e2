"""The decorator the vision's compiled kernels use: numba's `njit`, cached on disk where
numba can write a cache, uncached where it cannot.

numba chooses a cache folder when the function is defined (at import): the module's
`__pycache__`, else the user's cache folder (or `NUMBA_CACHE_DIR`); with neither
writable (a read-only install and a read-only home, as in some containers and cluster
workers) `njit(cache=True)` raises, and the module would not import. Uncached, each
process compiles the kernels it uses on first use (about 13 s in all).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from numba import njit


def kernel(fn: Callable[..., Any]) -> Callable[..., Any]:
    """`fn` compiled in nopython mode, with its machine code cached if it can be."""
    try:
        return njit(cache=True)(fn)
    except RuntimeError as exc:
        if "cannot cache" not in str(exc):
            raise
        return njit(fn)
