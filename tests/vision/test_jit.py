"""The kernels' decorators (`vision.jit`, `abba.jit`): cached where numba can write a
cache, compiled uncached where it cannot (rather than the module failing to import),
for the baseline x86-64 target unless the environment names one."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from pathlib import Path

import numba
import pytest

import abba.jit
import vision.jit

MODULES = [vision.jit, abba.jit]


def _twice(x: float) -> float:
    return 2.0 * x


@pytest.mark.parametrize("jit", MODULES)
def test_a_kernel_is_compiled_uncached_when_numba_cannot_cache(monkeypatch, jit):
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
    if not numba.config.DISABLE_JIT:       # NUMBA_DISABLE_JIT=1 gives the function back
        assert isinstance(compiled, numba.core.registry.CPUDispatcher)


@pytest.mark.parametrize("jit", MODULES)
def test_other_compile_errors_are_not_swallowed(monkeypatch, jit):
    def njit(*args, **kwargs):
        def fail(fn):
            raise RuntimeError("something else")
        return fail

    monkeypatch.setattr(jit, "njit", njit)
    with pytest.raises(RuntimeError, match="something else"):
        jit.kernel(_twice)


@pytest.mark.skipif(platform.machine().lower() not in {"x86_64", "amd64"},
                    reason="the baseline target is chosen on x86-64 only")
@pytest.mark.parametrize("module", ["vision.jit", "abba.jit"])
@pytest.mark.parametrize(("given", "want"), [(None, "generic"), ("haswell", "haswell")])
def test_kernels_target_the_baseline_x86_unless_told(given, want, module):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CPU_NAME"}
    if given is not None:
        env["NUMBA_CPU_NAME"] = given
    out = subprocess.run([sys.executable, "-c", f"import {module}, numba; "
                          "print(numba.config.CPU_NAME)"], env=env, capture_output=True,
                         text=True, check=True, cwd=Path(__file__).resolve().parents[2])
    assert out.stdout.strip() == want
