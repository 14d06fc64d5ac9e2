"""The room's light level at a time, from the scenario's `lighting` schedule.

Joh's camera renders each frame under the level at that instant (`vision.render`), so
a schedule that dims the room mid-episode tests the vision's brightness normalisation
(ABBA paper, seed 001, section 2.2) as the experiment runs.
"""

from __future__ import annotations

import bisect

from world.scenario import Lighting


def light_level(lighting: Lighting, t: float) -> float:
    """The level at simulated time `t` (s): 1.0 without a schedule, the first level
    before the first point, the last after the last, and between two points linear or
    held (`lighting.interpolate`)."""
    points = lighting.schedule
    if not points:
        return 1.0
    times = [p[0] for p in points]
    i = bisect.bisect_right(times, t)
    if i == 0:
        return points[0][1]
    if i == len(points):
        return points[-1][1]
    (t0, a), (t1, b) = points[i - 1], points[i]
    if lighting.interpolate == "step":
        return a
    return a + (b - a) * (t - t0) / (t1 - t0)
