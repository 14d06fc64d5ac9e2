"""Cheap seeded Gaussian noise for per-tick sensor and actuator models.

Drawing one scalar from a `numpy.random.Generator` costs about a microsecond, which is
too much when a robot needs several draws every 10 ms tick. `GaussianStream` draws a
block of standard normals at once and hands them out one by one. The sequence is a pure
function of the generator's state, so runs stay deterministic given the seed.
"""

from __future__ import annotations

import numpy as np


class GaussianStream:
    """Zero-mean normal draws with standard deviation `std`, served from blocks.

    With `std == 0` no random numbers are drawn at all (and `draw` returns 0.0), so
    enabling a noise-free component never shifts the random sequence of the others.
    """

    __slots__ = ("_rng", "std", "_block", "_buf", "_i")

    def __init__(self, rng: np.random.Generator | None, std: float, block: int = 256) -> None:
        if std < 0.0:
            raise ValueError(f"noise std must be >= 0, got {std}")
        if std > 0.0 and rng is None:
            raise ValueError("a numpy Generator is required when noise std > 0")
        self._rng = rng
        self.std = float(std)
        self._block = int(block)
        self._buf: list[float] = []
        self._i = 0

    def draw(self) -> float:
        """One draw from N(0, std^2)."""
        if self.std == 0.0:
            return 0.0
        if self._i >= len(self._buf):
            assert self._rng is not None
            self._buf = (self._rng.standard_normal(self._block) * self.std).tolist()
            self._i = 0
        v = self._buf[self._i]
        self._i += 1
        return v

    def draw_pair(self) -> tuple[float, float]:
        """Two draws (the same values two `draw` calls would give), in one call."""
        if self.std == 0.0:
            return 0.0, 0.0
        i = self._i
        if i + 2 > len(self._buf):
            return self.draw(), self.draw()
        self._i = i + 2
        return self._buf[i], self._buf[i + 1]
