"""Plain numpy geometry of the lab: rotated boxes, signed distances, point-in-region tests.

Scenario validation and the running world both need the same answers (is this robot
inside a desk? how far is this particle from the nearest wall?), so they live here as
vectorised functions over `(n, 2)` point arrays, with no pymunk in sight. Distances are
signed distance fields (SDF): negative inside a shape, positive outside.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

Vec = tuple[float, float]


def as_points(points: np.ndarray | Sequence[Sequence[float]]) -> np.ndarray:
    """Return `points` as a float `(n, 2)` array (a single point becomes `(1, 2)`)."""
    arr = np.asarray(points, dtype=float)
    if arr.ndim == 1:
        arr = arr.reshape(1, 2)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"expected points of shape (n, 2), got {arr.shape}")
    return arr


def box_corners(center: Vec, size: Vec, angle: float = 0.0) -> np.ndarray:
    """Corners `(4, 2)` of a box of `size` (width, height) centred at `center`, turned by
    `angle` radians, counter-clockwise from the bottom-left one (pymunk wants convex CCW)."""
    hw, hh = size[0] / 2.0, size[1] / 2.0
    local = np.array([[-hw, -hh], [hw, -hh], [hw, hh], [-hw, hh]])
    c, s = np.cos(angle), np.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    return local @ rot.T + np.asarray(center, dtype=float)


def box_sdf(points: np.ndarray, center: Vec, size: Vec, angle: float = 0.0) -> np.ndarray:
    """Signed distance from each point to a rotated box (negative inside)."""
    p = as_points(points) - np.asarray(center, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    # Rotate the points into the box frame (inverse rotation).
    local = np.column_stack((c * p[:, 0] + s * p[:, 1], -s * p[:, 0] + c * p[:, 1]))
    q = np.abs(local) - np.array([size[0] / 2.0, size[1] / 2.0])
    outside = np.hypot(np.maximum(q[:, 0], 0.0), np.maximum(q[:, 1], 0.0))
    inside = np.minimum(np.maximum(q[:, 0], q[:, 1]), 0.0)
    return outside + inside


def rect_sdf(points: np.ndarray, lo: Vec, hi: Vec) -> np.ndarray:
    """Signed distance to an axis-aligned rectangle `[lo, hi]` (negative inside)."""
    lo_a, hi_a = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    return box_sdf(points, tuple((lo_a + hi_a) / 2.0), tuple(hi_a - lo_a), 0.0)


def room_clearance(points: np.ndarray, width: float, height: float) -> np.ndarray:
    """Signed distance from each point to the boundary of the room `[0, w] x [0, h]`:
    positive inside (distance to the nearest inner wall face), negative outside."""
    return -rect_sdf(points, (0.0, 0.0), (width, height))


def in_rect(points: np.ndarray, lo: Vec, hi: Vec) -> np.ndarray:
    """Boolean mask of the points inside the closed axis-aligned rectangle `[lo, hi]`."""
    p = as_points(points)
    return (p[:, 0] >= lo[0]) & (p[:, 0] <= hi[0]) & (p[:, 1] >= lo[1]) & (p[:, 1] <= hi[1])


def segment_samples(a: Vec, b: Vec, step: float = 0.02) -> np.ndarray:
    """Points along the segment a-b no further than `step` apart (both ends included)."""
    length = float(np.hypot(b[0] - a[0], b[1] - a[1]))
    n = max(2, int(np.ceil(length / step)) + 1)
    t = np.linspace(0.0, 1.0, n)[:, None]
    return (1.0 - t) * np.asarray(a, dtype=float) + t * np.asarray(b, dtype=float)


def wall_length(wall: str, size: Vec) -> float:
    """Inside length of a wall: the room's width for south/north, its height otherwise."""
    return size[0] if wall in ("south", "north") else size[1]


def doorway(wall: str, at: float, width: float, size: Vec, depth: float) -> tuple[Vec, Vec]:
    """The axis-aligned rectangle (lo, hi) behind a doorway: from the wall's inner face
    outwards by `depth`, `width` wide and centred `at` metres along the wall."""
    w, h = size
    a, b = at - width / 2.0, at + width / 2.0
    if wall == "south":
        return (a, -depth), (b, 0.0)
    if wall == "north":
        return (a, h), (b, h + depth)
    if wall == "west":
        return (-depth, a), (0.0, b)
    if wall == "east":
        return (w, a), (w + depth, b)
    raise ValueError(f"unknown wall {wall!r}")
