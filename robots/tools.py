"""Cleaning tools: Flo's brush (a scoop that gathers litter) and Joh's vacuum.

Flo's **brush** is a U-shaped scoop of thin segments fixed to Flo's body on its front
left, open to the front. Its shapes are CT_TOOL / CAT_TOOL and collide with litter only,
so the scoop reaches across the gap between Flo and the wall (its outer end passes into
the wall) and sweeps litter lying along the wall ahead of it as Flo follows the wall.
Dumping needs no tool action: the behaviour stops Flo and reverses it, and the gathered
litter, held by nothing at the open front, stays behind as a pile. `Brush.load(space)`
tells the behaviour how much litter is in the scoop; `region` is its geometry.

    robot frame (x forward, y left), metres, for Flo (radius 0.18, wall at y = 0.25):

        y=0.31  +-------- lip (to x=0.20)          <- inside the wall while following it
                |
                |  scoop region x in [0.12, 0.32], y in [0.02, 0.31]
                |
        y=0.02  +---------------------- inner arm (to x=0.30)
              x=0.12 (back plate)

Joh's **vacuum** sits under Joh and removes litter within `radius` of Joh's centre, but
only while it is on and Joh's centre is at least `clearance` from walls and furniture
(its nozzle cannot work close to them, so Flo must first sweep litter away from walls).
The vacuum decides which particles go; the world removes them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pymunk

from world.physics import CAT_FURNITURE, CAT_LITTER, CAT_TOOL, CAT_WALL, CT_TOOL, shape_filter


@dataclass(frozen=True)
class ScoopGeometry:
    """Brush scoop in the robot frame (m): segments and the region counted as 'in the scoop'."""

    segments: tuple[tuple[tuple[float, float], tuple[float, float]], ...]
    thickness: float
    region: tuple[float, float, float, float]
    """(x_min, x_max, y_min, y_max) of the scoop interior in the robot frame."""


FLO_SCOOP = ScoopGeometry(
    segments=(
        ((0.12, 0.02), (0.12, 0.31)),  # back plate, across the gap to (into) the wall
        ((0.12, 0.02), (0.30, 0.02)),  # inner arm: litter does not slip out to the right
        ((0.12, 0.31), (0.20, 0.31)),  # outer lip: holds the load when Flo turns away
    ),
    thickness=0.008,
    region=(0.12, 0.32, 0.02, 0.31),
)


def _region_mask(
    body: pymunk.Body, region: tuple[float, float, float, float], points: np.ndarray
) -> np.ndarray:
    """Boolean mask of world `points` (N, 2) inside a robot-frame rectangle."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    x, y = body.position
    c = math.cos(body.angle)
    s = math.sin(body.angle)
    dx = pts[:, 0] - x
    dy = pts[:, 1] - y
    fx = c * dx + s * dy
    fy = -s * dx + c * dy
    x0, x1, y0, y1 = region
    return (fx >= x0) & (fx <= x1) & (fy >= y0) & (fy <= y1)


def _select(mask: np.ndarray, ids: Sequence[int] | None) -> list[int]:
    idx = np.flatnonzero(mask)
    if ids is None:
        return idx.tolist()
    return [ids[i] for i in idx]


class Brush:
    """Flo's scoop: tool shapes on the robot's body that push litter only."""

    def __init__(self, body: pymunk.Body, group: int, geometry: ScoopGeometry = FLO_SCOOP) -> None:
        self.body = body
        self.geometry = geometry
        self.shapes: list[pymunk.Segment] = []
        for a, b in geometry.segments:
            seg = pymunk.Segment(body, a, b, geometry.thickness)
            seg.collision_type = CT_TOOL
            seg.filter = shape_filter(CAT_TOOL, CAT_LITTER, group)
            seg.friction = 0.2
            seg.elasticity = 0.0
            self.shapes.append(seg)
        if body.space is not None:
            body.space.add(*self.shapes)

    @property
    def region(self) -> tuple[float, float, float, float]:
        """Scoop interior (x_min, x_max, y_min, y_max) in the robot frame (m)."""
        return self.geometry.region

    def region_polygon(self) -> list[tuple[float, float]]:
        """The scoop interior's corners in world coordinates (for drawing and logging)."""
        x0, x1, y0, y1 = self.geometry.region
        return [self.body.local_to_world(p) for p in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]

    def holds(self, world_positions: np.ndarray) -> np.ndarray:
        """Which of the litter positions (N, 2, world frame) are inside the scoop (mask)."""
        return _region_mask(self.body, self.geometry.region, world_positions)

    def carried_ids(
        self, world_positions: np.ndarray, ids: Sequence[int] | None = None
    ) -> list[int]:
        """Which of the litter positions (N, 2, world frame) are inside the scoop.

        Returns indices into `world_positions`, or the matching entries of `ids`.
        """
        return _select(self.holds(world_positions), ids)

    def load(self, space: pymunk.Space) -> int:
        """Number of litter particles (CAT_LITTER shapes) whose centre is in the scoop."""
        x0, x1, y0, y1 = self.geometry.region
        corners = [self.body.local_to_world(p) for p in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]
        bb = pymunk.BB(
            min(p.x for p in corners),
            min(p.y for p in corners),
            max(p.x for p in corners),
            max(p.y for p in corners),
        )
        shapes = space.bb_query(bb, pymunk.ShapeFilter(mask=CAT_LITTER))
        if not shapes:
            return 0
        pts = np.array([tuple(s.body.position) for s in shapes])
        return int(_region_mask(self.body, self.geometry.region, pts).sum())

    def remove(self) -> None:
        """Detach the scoop from the space."""
        if self.body.space is not None:
            self.body.space.remove(*self.shapes)


def obstacle_distance(
    space: pymunk.Space, mask: int = CAT_WALL | CAT_FURNITURE, max_distance: float = 2.0
) -> Callable[[tuple[float, float]], float]:
    """A function point -> distance (m) to the nearest wall/furniture surface in `space`.

    Distances beyond `max_distance` are reported as `max_distance`; inside a shape the
    distance is negative.
    """
    flt = pymunk.ShapeFilter(mask=mask)

    def distance(point: tuple[float, float]) -> float:
        hit = space.point_query_nearest(point, max_distance, flt)
        return max_distance if hit is None else hit.distance

    return distance


class Vacuum:
    """Joh's vacuum: removes litter under Joh, away from walls and furniture."""

    def __init__(self, body: pymunk.Body, radius: float = 0.12, clearance: float = 0.30) -> None:
        self.body = body
        self.radius = float(radius)
        self.clearance = float(clearance)
        self.active = False
        self.collected = 0
        """Particles this vacuum has taken in."""

    def on(self) -> None:
        """Start vacuuming."""
        self.active = True

    def off(self) -> None:
        """Stop vacuuming."""
        self.active = False

    def can_vacuum(self, distance_to_obstacles: Callable[[tuple[float, float]], float]) -> bool:
        """True if Joh's centre is at least `clearance` from walls and furniture."""
        x, y = self.body.position
        return distance_to_obstacles((x, y)) >= self.clearance

    def collect(
        self,
        candidate_positions: np.ndarray,
        distance_to_obstacles: Callable[[tuple[float, float]], float],
        ids: Sequence[int] | None = None,
    ) -> list[int]:
        """Litter to remove now: candidates (N, 2, world) within `radius` of Joh's centre.

        Nothing while off or too close to walls/furniture. Returns indices into
        `candidate_positions`, or the matching entries of `ids`; the caller removes them.
        """
        if not self.active or len(candidate_positions) == 0:
            return []
        if not self.can_vacuum(distance_to_obstacles):
            return []
        pts = np.asarray(candidate_positions, dtype=float).reshape(-1, 2)
        x, y = self.body.position
        r2 = (pts[:, 0] - x) ** 2 + (pts[:, 1] - y) ** 2
        out = _select(r2 <= self.radius**2, ids)
        self.collected += len(out)
        return out
