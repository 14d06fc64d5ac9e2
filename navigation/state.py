"""The robot state a self-organising map (SOM) node holds, and how much each element counts.

ABBA paper section 4.1: node vectors hold odometry x, y and orientation, other sensing
(range, whiskers) and the active competence module (CM), "weighted in the distance
calculation according to the importance of the corresponding sensor". Heading is held as
(cos, sin) so nodes can be averaged across the +-pi seam; the active CM is one-hot over
CM *types* (every Forward instance counts as a Forward).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

X, Y, COS, SIN = 0, 1, 2, 3
"""Indices of odometry x, y and the heading's cos and sin in every state vector."""
SENSING = 4
"""Index of the first sensing element."""


@dataclass(frozen=True)
class StateLayout:
    """Which elements a state vector has and their weights in the SOM distance."""

    sensing: tuple[str, ...] = ()
    cm_types: tuple[str, ...] = ()
    position_weight: float = 1.0 / 0.35
    """Per metre: 0.35 m of odometry counts as one unit of distance."""
    heading_weight: float = 0.5
    """Opposite headings differ by 2 in (cos, sin): one unit at this weight."""
    sensing_weights: tuple[float, ...] | None = None
    """One per sensing element (default 1 each)."""
    cm_weight: float = 0.3

    def __post_init__(self) -> None:
        if self.sensing_weights is not None and len(self.sensing_weights) != len(self.sensing):
            raise ValueError("one sensing weight per sensing element")

    @property
    def dim(self) -> int:
        return SENSING + len(self.sensing) + len(self.cm_types)

    def weights(self) -> np.ndarray:
        sensing = self.sensing_weights or (1.0,) * len(self.sensing)
        return np.array([self.position_weight] * 2 + [self.heading_weight] * 2
                        + list(sensing) + [self.cm_weight] * len(self.cm_types))

    def vector(self, x: float, y: float, theta: float, sensing: Sequence[float] = (),
               cm_type: str | None = None) -> np.ndarray:
        """The state vector of a pose, sensing values (in `sensing` order) and active CM type."""
        if len(sensing) != len(self.sensing):
            raise ValueError(f"expected {len(self.sensing)} sensing values, got {len(sensing)}")
        v = np.zeros(self.dim)
        v[:SENSING] = (x, y, math.cos(theta), math.sin(theta))
        v[SENSING:SENSING + len(sensing)] = sensing
        if cm_type is not None and cm_type in self.cm_types:
            v[SENSING + len(self.sensing) + self.cm_types.index(cm_type)] = 1.0
        return v


def heading_of(vector: np.ndarray) -> float:
    return math.atan2(vector[SIN], vector[COS])
