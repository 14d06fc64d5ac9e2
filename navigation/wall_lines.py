"""A map of the straight walls Flo has followed, as lines in the odometry frame.

In a room whose walls meet at right angles (the `manhattan` frame of
`navigation.landmarks`), a straight wall followed on the left is a line with one of four
directions, `frame + k * 90 deg`, and an offset `c = N . p` along its left normal `N`
(the normal from the robot toward the wall). Following the same wall again fixes the
robot's position across the wall, one coordinate, whatever its heading or how far along
it is; two walls at right angles fix both. This is the position half of the paper's
"straight walls" landmark; the heading half is the manhattan heading correction.

A line is matched by its direction `k`, its offset (within `gate_m`) and its extent along
the wall (within `margin_m` of where it was seen before): a different wall of the same
direction is almost always further away or elsewhere along. A line seen for the first
time is added with the variance the robot's position had across it; a match fuses the two
offsets as two estimates of one number (see `LandmarkCorrector`).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class WallLine:
    """One straight wall: direction index, offset across it and extent along it (m)."""

    k: int
    """The wall runs along frame + k * 90 degrees (k in 0..3), with the wall on the left."""
    offset: float
    var: float
    """Variance (m^2) of `offset`."""
    start: float
    end: float
    fusions: int = 0


class WallLineMap:
    """The lines, and which of them a straight-wall observation is."""

    def __init__(self, gate_m: float = 0.4, margin_m: float = 0.5) -> None:
        self.gate_m = gate_m
        self.margin_m = margin_m
        self.lines: list[WallLine] = []

    def match(self, k: int, offset: float, along: float) -> WallLine | None:
        """The known line of direction `k` nearest `offset` whose extent reaches `along`."""
        best, best_gap = None, self.gate_m
        for line in self.lines:
            if line.k != k or not line.start - self.margin_m <= along <= line.end + self.margin_m:
                continue
            gap = abs(line.offset - offset)
            if gap <= best_gap:
                best, best_gap = line, gap
        return best

    def add(self, k: int, offset: float, along: float, var: float) -> WallLine:
        line = WallLine(k, offset, var, along, along)
        self.lines.append(line)
        return line

    @staticmethod
    def extend(line: WallLine, along: float) -> None:
        line.start, line.end = min(line.start, along), max(line.end, along)
