"""The kernels' decorator: cached where numba can write a cache, compiled uncached
where it cannot (rather than the module failing to import)."""

from __future__ import annotations

import numba
import pytest

from vision import jit


def _twice(x: float) -> float:
    return 2.0 * x


def test_a_kernel_is_compiled_uncached_when_numba_cannot_cache(monkeypatch):
    calls = []

    def njit(*args, **kwargs):
        calls.append(kwargs.get("cache", False))
        if kwargs.get("cache"):
            def refuse(fn):
                raise RuntimeError(f"cannot cache function {fn.__name__!r}: no locator "
                                   "available for file 'x.py'")
            return refuse
        return numba.njit(*args, **kwargs)

    monkeypatch.setattr(jit, "njit", njit)
    compiled = jit.kernel(_twice)
    assert calls == [True, False]
    assert compiled(1.5) == 3.0
    assert isinstance(compiled, numba.core.registry.CPUDispatcher)


def test_other_compile_errors_are_not_swallowed(monkeypatch):
    def njit(*args, **kwargs):
        def fail(fn):
            raise RuntimeError("something else")
        return fail

    monkeypatch.setattr(jit, "njit", njit)
    with pytest.raises(RuntimeError, match="something else"):
        jit.kernel(_twice)
