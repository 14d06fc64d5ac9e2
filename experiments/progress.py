"""Progress metrics an episode keeps while it runs: stalls (time without progress)."""

from __future__ import annotations

import math


class StallMeter:
    """The longest time a robot stayed within `radius` of one spot (no progress).

    Progress is moving `radius` away from where the robot was when it last made
    progress; the meter reports the longest interval without it."""

    def __init__(self, radius: float = 0.25) -> None:
        self.radius = radius
        self.anchor: tuple[float, float] | None = None
        self.anchor_t = 0.0
        self.longest_s = 0.0
        self.longest_at: tuple[float, float] = (0.0, 0.0)

    def update(self, t: float, x: float, y: float) -> None:
        if self.anchor is None or math.hypot(x - self.anchor[0], y - self.anchor[1]) >= self.radius:
            self.anchor, self.anchor_t = (x, y), t
            return
        stalled = t - self.anchor_t
        if stalled > self.longest_s:
            self.longest_s, self.longest_at = stalled, self.anchor
