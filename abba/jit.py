"""The decorator the engine's compiled kernels use: numba's `njit`, cached on disk where
numba can write a cache, uncached where it cannot (a read-only install and home; the
module would otherwise fail to import), and on x86-64 for the baseline instruction set
unless `NUMBA_CPU_NAME` says otherwise: host AVX code slowed the rest of a simulation
process by 10-15 % on the benchmark machine (docs/vision.md, "Speed"). The target must
be set before numba's import and applies to all numba code the process compiles
after it.
`abba/` imports nothing from the other packages, so this is its own copy of the rule
`vision.jit` follows.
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
