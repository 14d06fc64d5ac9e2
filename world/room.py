"""The room's static geometry: thick walls, door recesses, door panels and furniture.

The room is `[0, w] x [0, h]` (origin at the bottom-left inside corner). Each wall is a
static box `WALL_THICKNESS` thick outside that rectangle, so nothing fast or squeezed
ever leaves it. A doorway is a gap in its wall that leads into a closed recess
(vestibule) `recess_depth` deep beyond the wall, itself walled in: an open door looks
like a gap to a whisker sliding along the wall, yet there is still no way out, and
anything in a recess is still in the room. While closed, a door panel
`DOOR_PANEL_THICKNESS` thick fills the doorway flush with the wall's inner face.

Distances here are pure numpy (`world.geometry`); the pymunk shapes are built once by
`Room.add_to(space)`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pymunk

from world.geometry import Vec, box_corners, box_sdf, doorway, in_rect, room_clearance
from world.physics import (
    CAT_FURNITURE,
    CAT_WALL,
    CT_FURNITURE,
    CT_WALL,
    shape_filter,
)
from world.scenario import Door, Scenario

WALL_THICKNESS = 0.5
"""Metres; thick enough that no squeezed particle is ever pushed through a wall."""
ESCAPE_DEPTH = WALL_THICKNESS / 2
"""A particle whose centre is more than this far past a wall face has escaped: from there
the solver pushes it out of the wall's far side. Less deep (a robot pressing litter into
a wall) it pops back into the room once released, so it still counts as in the room."""
DOOR_PANEL_THICKNESS = 0.05
WALL_FRICTION = 0.4
FURNITURE_FRICTION = 0.5

Rect = tuple[Vec, Vec]


@dataclass(frozen=True)
class DoorGeometry:
    """Where one door is: its panel rectangle, the recess behind it (doorway gap plus
    vestibule, an axis-aligned (lo, hi) rectangle) and its segment on the inner wall face."""

    panel: Rect
    recess: Rect
    segment: tuple[Vec, Vec]


def _to_world(wall: str, size: Vec, u: tuple[float, float], v: tuple[float, float]) -> Rect:
    """Map a rectangle in wall coordinates (u along the wall, v outwards from the inner
    face) to an axis-aligned world rectangle."""
    w, h = size
    if wall == "south":
        xs, ys = u, (-v[1], -v[0])
    elif wall == "north":
        xs, ys = u, (h + v[0], h + v[1])
    elif wall == "west":
        xs, ys = (-v[1], -v[0]), u
    else:  # east
        xs, ys = (w + v[0], w + v[1]), u
    return (xs[0], ys[0]), (xs[1], ys[1])


def _wall_rects(size: Vec, doors: tuple[Door, ...]) -> list[Rect]:
    """Static boxes of the four walls (split at doorways) and of every recess.

    Boxes that meet overlap instead of touching: where two boxes merely touch, a particle
    squeezed into the seam is pushed into each by the other (each box ejects it through
    its nearest face) and can slide along the seam out of the room. With overlaps every
    point within half a wall thickness of an inner face is ejected through that face.
    """
    t = WALL_THICKNESS
    rects: list[Rect] = []
    for wall in ("south", "north", "west", "east"):
        length = size[0] if wall in ("south", "north") else size[1]
        gaps = sorted((d.at - d.width / 2, d.at + d.width / 2) for d in doors if d.wall == wall)
        cursor = -t  # every wall runs on over both corners
        for a, b in gaps + [(length + t, length + t)]:
            if a - cursor > 1e-9:
                rects.append(_to_world(wall, size, (cursor, a), (0.0, t)))
            cursor = max(cursor, b)
    for d in doors:
        a, b = d.at - d.width / 2, d.at + d.width / 2
        deep = t + d.recess_depth
        # Sides start at the inner face (overlapping the wall's jambs), the back overlaps
        # both sides.
        rects.append(_to_world(d.wall, size, (a - t, a), (0.0, deep + t)))
        rects.append(_to_world(d.wall, size, (b, b + t), (0.0, deep + t)))
        rects.append(_to_world(d.wall, size, (a - t, b + t), (deep, deep + t)))
    return rects


def _door_geometry(size: Vec, d: Door) -> DoorGeometry:
    a, b = d.at - d.width / 2, d.at + d.width / 2
    panel = _to_world(d.wall, size, (a, b), (0.0, DOOR_PANEL_THICKNESS))
    recess = doorway(d.wall, d.at, d.width, size, WALL_THICKNESS + d.recess_depth)
    line = _to_world(d.wall, size, (a, b), (0.0, 0.0))
    return DoorGeometry(panel=panel, recess=recess, segment=line)


def rect_corners(rect: Rect) -> np.ndarray:
    """Corners (4, 2) of an axis-aligned rectangle, counter-clockwise."""
    (x0, y0), (x1, y1) = rect
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


class Room:
    """Static geometry of one scenario's room and the distance queries over it."""

    def __init__(self, scenario: Scenario) -> None:
        self.size: Vec = scenario.size
        self.furniture = scenario.furniture
        self.wall_rects = _wall_rects(scenario.size, scenario.doors)
        self.doors = tuple(_door_geometry(scenario.size, d) for d in scenario.doors)

    def add_to(self, space: pymunk.Space) -> None:
        """Add walls and furniture as static shapes (door panels belong to `Doors`)."""
        wall_filter = shape_filter(CAT_WALL)
        for rect in self.wall_rects:
            shape = pymunk.Poly(space.static_body, rect_corners(rect).tolist())
            shape.collision_type, shape.filter = CT_WALL, wall_filter
            shape.friction, shape.elasticity = WALL_FRICTION, 0.0
            space.add(shape)
        furniture_filter = shape_filter(CAT_FURNITURE)
        for f in self.furniture:
            corners = box_corners(f.center, f.size, f.angle)
            shape = pymunk.Poly(space.static_body, corners.tolist())
            shape.collision_type, shape.filter = CT_FURNITURE, furniture_filter
            shape.friction, shape.elasticity = FURNITURE_FRICTION, 0.0
            space.add(shape)

    # -- queries -------------------------------------------------------------------------

    def distance_to_walls(self, points: np.ndarray) -> np.ndarray:
        """Signed distance to the room's boundary (the walls' inner faces, a doorway
        counting as wall): positive inside the room, negative beyond a wall face (in a
        door recess, or inside a wall)."""
        return room_clearance(points, *self.size)

    def distance_to_furniture(self, points: np.ndarray) -> np.ndarray:
        """Signed distance to the nearest piece of furniture (inf without furniture)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        out = np.full(len(pts), np.inf)
        for f in self.furniture:
            np.minimum(out, box_sdf(pts, f.center, f.size, f.angle), out=out)
        return out

    def distance_to_obstacles(self, points: np.ndarray) -> np.ndarray:
        """Distance to the nearest wall face or piece of furniture (negative inside one)."""
        return np.minimum(self.distance_to_walls(points), self.distance_to_furniture(points))

    def inside_room(self, points: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """True where a point is on the room's floor or in a door recess, or at most
        `margin` beyond their edges (into a wall)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        w, h = self.size
        inside = in_rect(pts, (-margin, -margin), (w + margin, h + margin))
        for door in self.doors:
            (x0, y0), (x1, y1) = door.recess
            inside |= in_rect(pts, (x0 - margin, y0 - margin), (x1 + margin, y1 + margin))
        return inside

    def wall_boxes(self) -> list[np.ndarray]:
        """Corner arrays (4, 2) of every wall and recess box, for drawing."""
        return [rect_corners(r) for r in self.wall_rects]

    def furniture_boxes(self) -> list[np.ndarray]:
        """Corner arrays (4, 2) of every piece of furniture, for drawing."""
        return [box_corners(f.center, f.size, f.angle) for f in self.furniture]
