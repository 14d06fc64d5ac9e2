"""What one `Network.step()` returns."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping

import numpy as np


class Activations(Mapping[str, float]):
    """Read-only name -> activation view of one step's activations (no copying per step)."""

    __slots__ = ("_index", "_values")

    def __init__(self, index: Mapping[str, int], values: np.ndarray) -> None:
        self._index, self._values = index, values

    def __getitem__(self, name: str) -> float:
        return float(self._values[self._index[name]])

    def __iter__(self) -> Iterator[str]:
        return iter(self._index)

    def __len__(self) -> int:
        return len(self._index)

    def __repr__(self) -> str:
        return repr(dict(self))


@dataclasses.dataclass(frozen=True, slots=True)
class StepResult:
    active: str | None
    activations: Activations
    threshold: float
    step: int
    selected: bool      # a CM was chosen this step (by threshold or reflex)
