"""The decorator the vision's compiled kernels use: numba's `njit`, cached on disk where
numba can write a cache, uncached where it cannot.

numba chooses a cache folder when the function is defined (at import): the module's
`__pycache__`, else the user's cache folder (or `NUMBA_CACHE_DIR`); with neither
writable (a read-only install and a read-only home, as in some containers and cluster
workers) `njit(cache=True)` raises, and the module would not import. Uncached, each
process compiles the kernels it uses on first use (about 13 s in all).

On x86-64 the kernels are compiled for the baseline instruction set (SSE2;
`NUMBA_CPU_NAME=generic`, unless the environment sets it), not for the host's AVX2 or
AVX-512: on the Xeon the benchmarks run on, the vectorised template correlation built
for the host slowed the rest of the process (pymunk, OpenCV, numpy) by 10-15 %, as
wide vector instructions lower the core's clock, while the kernels themselves ran no
faster (docs/vision.md, "Speed"). The setting must come before numba's import; it
applies to every numba function the process compiles after it.
"""

from __future__ import annotations

import os
import platform
from collections.abc import Callable
from typing import Any

if platform.machine().lower() in {"x86_64", "amd64"}:
    os.environ.setdefault("NUMBA_CPU_NAME", "generic")

from numba import njit  # noqa: E402  (after the target is chosen)


def kernel(fn: Callable[..., Any]) -> Callable[..., Any]:
    """`fn` compiled in nopython mode, with its machine code cached if it can be."""
    try:
        return njit(cache=True)(fn)
    except RuntimeError as exc:
        if "cannot cache" not in str(exc):
            raise
        return njit(fn)
