"""Litter: many small light discs on the floor, placed from a seeded generator.

Placement (`place_litter`) is a pure function of the scenario and a numpy Generator:
candidates are drawn in vectorised batches from the scenario's distribution, filtered
against walls, furniture, robot start discs and people, and then accepted one by one
against the particles already placed (a grid hash keeps that linear), so no two particles
overlap. `LitterBodies` turns the positions into pymunk bodies with stable integer ids
(their index in the placement) and reads all their positions back in one batch call.

Floor friction is the space's damping (set by the world), so a particle needs no Python
callback per tick, and a particle at rest falls asleep and costs nothing.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pymunk
import pymunk.batch as batch

from world.errors import ScenarioError
from world.physics import ALL_CATEGORIES, CAT_LITTER, CT_LITTER, shape_filter
from world.room import Room
from world.scenario import LitterSpec, Scenario

GAP = 0.002
"""Metres kept free between a new particle and anything else, so nothing starts in
contact."""
ROBOT_MARGIN = 0.05
"""Extra metres kept free around each robot's start disc (for its whiskers and tools)."""
_FIELDS = batch.BodyFields.BODY_ID | batch.BodyFields.POSITION


# -- placement -------------------------------------------------------------------------


def _near_wall_candidates(spec: LitterSpec, size: tuple[float, float], n: int,
                          rng: np.random.Generator) -> np.ndarray:
    """Points whose distance to the nearest wall face is uniform in (radius, band]."""
    w, h = size
    s = rng.uniform(0.0, 2 * (w + h), n)  # position along the perimeter
    d = rng.uniform(spec.radius + GAP, spec.band, n)  # distance from the wall face
    out = np.empty((n, 2))
    south, east, north = s < w, (s >= w) & (s < w + h), (s >= w + h) & (s < 2 * w + h)
    west = s >= 2 * w + h
    out[south] = np.column_stack((s[south], d[south]))
    out[east] = np.column_stack((w - d[east], s[east] - w))
    out[north] = np.column_stack((s[north] - w - h, h - d[north]))
    out[west] = np.column_stack((d[west], s[west] - 2 * w - h))
    return out


def _floor_candidates(spec: LitterSpec, size: tuple[float, float], n: int,
                      rng: np.random.Generator, min_wall: float) -> np.ndarray:
    lo = max(spec.radius + GAP, min_wall)
    return np.column_stack((rng.uniform(lo, size[0] - lo, n), rng.uniform(lo, size[1] - lo, n)))


def _keep_out_ok(points: np.ndarray, scenario: Scenario, room: Room) -> np.ndarray:
    """True where a particle at the point would touch no wall, furniture, robot or person."""
    r = scenario.litter.radius
    ok = room.distance_to_obstacles(points) >= r + GAP
    for _, robot in scenario.robots.items():
        x, y, _ = robot.pose
        ok &= np.hypot(points[:, 0] - x, points[:, 1] - y) >= robot.radius + r + ROBOT_MARGIN
    for person in scenario.people:
        x, y = person.waypoints[0]
        ok &= np.hypot(points[:, 0] - x, points[:, 1] - y) >= person.radius + r + GAP
    return ok


class _Spacing:
    """Greedy acceptance of points at least `min_dist` apart, via a grid hash."""

    def __init__(self, min_dist: float) -> None:
        self.min_dist, self.cell = min_dist, min_dist
        self.grid: dict[tuple[int, int], list[tuple[float, float]]] = {}
        self.points: list[tuple[float, float]] = []

    def offer(self, x: float, y: float) -> bool:
        cx, cy = int(x // self.cell), int(y // self.cell)
        d2 = self.min_dist * self.min_dist
        for i in (cx - 1, cx, cx + 1):
            for j in (cy - 1, cy, cy + 1):
                for px, py in self.grid.get((i, j), ()):
                    if (px - x) ** 2 + (py - y) ** 2 < d2:
                        return False
        self.grid.setdefault((cx, cy), []).append((x, y))
        self.points.append((x, y))
        return True


def _fill(spacing: _Spacing, target: int, draw, scenario: Scenario, room: Room) -> None:
    """Offer batches from `draw(n)` until `target` points in total are accepted."""
    for _ in range(200):
        missing = target - len(spacing.points)
        if missing <= 0:
            return
        cand = draw(max(64, 2 * missing))
        cand = cand[_keep_out_ok(cand, scenario, room)]
        for x, y in cand.tolist():
            if spacing.offer(x, y) and len(spacing.points) == target:
                return
    raise ScenarioError(scenario.name, None, "litter.count",
                        f"could not place {target} particles: the floor (or the band near "
                        f"the walls, or a cluster) is too full")


def place_litter(scenario: Scenario, room: Room, rng: np.random.Generator) -> np.ndarray:
    """Start positions `(count, 2)` of the scenario's litter, drawn from `rng`."""
    spec = scenario.litter
    if spec.positions:
        return np.array(spec.positions, dtype=float).reshape(-1, 2)
    if spec.count == 0:
        return np.zeros((0, 2))
    spacing = _Spacing(2 * spec.radius + GAP)
    size = scenario.size
    if spec.distribution == "uniform":
        _fill(spacing, spec.count, lambda n: _floor_candidates(spec, size, n, rng, 0.0),
              scenario, room)
    elif spec.distribution == "near_walls":
        n_near = int(round(spec.near_wall_fraction * spec.count))
        _fill(spacing, n_near, lambda n: _near_wall_candidates(spec, size, n, rng),
              scenario, room)
        # The rest lies on the open floor beyond the band, so `near_wall_ids(band)`
        # finds exactly the near-wall share.
        _fill(spacing, spec.count, lambda n: _floor_candidates(spec, size, n, rng, spec.band),
              scenario, room)
    else:  # clusters
        centres = _cluster_centres(scenario, room, rng)
        per = np.full(len(centres), spec.count // len(centres))
        per[: spec.count % len(centres)] += 1
        for centre, k in zip(centres, np.cumsum(per), strict=True):
            _fill(spacing, int(k),
                  lambda n, c=centre: rng.normal(c, spec.cluster_spread, (n, 2)),
                  scenario, room)
    return np.array(spacing.points, dtype=float)


def _cluster_centres(scenario: Scenario, room: Room, rng: np.random.Generator) -> np.ndarray:
    """Heap centres on the free floor, at least three spreads from walls and furniture."""
    spec = scenario.litter
    need = 3 * spec.cluster_spread + spec.radius
    for _ in range(200):
        cand = _floor_candidates(spec, scenario.size, 256, rng, 0.0)
        cand = cand[(room.distance_to_obstacles(cand) >= need)
                    & _keep_out_ok(cand, scenario, room)]
        if len(cand) >= spec.clusters:
            return cand[: spec.clusters]
    raise ScenarioError(scenario.name, None, "litter.clusters",
                        f"no room on the open floor for {spec.clusters} clusters")


# -- bodies ----------------------------------------------------------------------------


class LitterBodies:
    """The litter's pymunk bodies, their stable ids and a fast batched position read."""

    def __init__(self, space: pymunk.Space, spec: LitterSpec, positions: np.ndarray,
                 self_collisions: bool = True) -> None:
        self.space = space
        self.initial_positions = np.array(positions, dtype=float).reshape(-1, 2)
        self.initial_positions.flags.writeable = False
        n = len(self.initial_positions)
        moment = pymunk.moment_for_circle(spec.mass, 0.0, spec.radius)
        mask = ALL_CATEGORIES if self_collisions else ALL_CATEGORIES & ~CAT_LITTER
        flt = shape_filter(CAT_LITTER, mask)
        self.bodies: list[pymunk.Body] = []
        self.shapes: list[pymunk.Circle] = []
        self._id_of_shape: dict[pymunk.Shape, int] = {}
        for i, (x, y) in enumerate(self.initial_positions.tolist()):
            body = pymunk.Body(spec.mass, moment)
            body.position = (x, y)
            shape = pymunk.Circle(body, spec.radius)
            shape.collision_type, shape.filter = CT_LITTER, flt
            shape.friction, shape.elasticity = spec.friction, 0.0
            space.add(body, shape)
            self.bodies.append(body)
            self.shapes.append(shape)
            self._id_of_shape[shape] = i
        # Bodies are kept even after collection, so their pymunk ids are never reused.
        body_ids = np.array([b.id for b in self.bodies], dtype=np.uintp)
        order = np.argsort(body_ids)
        self._sorted_body_ids, self._sorted_litter_ids = body_ids[order], order
        self.alive = np.ones(n, dtype=bool)
        self._alive_ids = np.arange(n)
        self._rows_key: bytes | None = None
        """The id column the rows were worked out for, as bytes (one compare, no numpy)."""
        self._rows = np.zeros(0, dtype=np.intp)
        self._buffer = batch.Buffer()
        self._cache: tuple[np.ndarray, np.ndarray] | None = None

    def __len__(self) -> int:
        return len(self.bodies)

    def invalidate(self) -> None:
        """Forget the cached positions (the world calls this after every step)."""
        self._cache = None

    def id_of(self, shape: pymunk.Shape) -> int | None:
        """Litter id of a shape (e.g. from a collision arbiter), or None if not litter."""
        return self._id_of_shape.get(shape)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """(ids, positions (n, 2)) of the particles still in the world, by id; read-only
        arrays, cached until the next step or collection."""
        if self._cache is None:
            self._cache = self._read()
        return self._cache

    def _read(self) -> tuple[np.ndarray, np.ndarray]:
        buf = self._buffer
        buf.clear()
        batch.get_space_bodies(self.space, _FIELDS, buf)
        body_ids = np.frombuffer(buf.int_buf(), dtype=np.uintp)
        pos = np.frombuffer(buf.float_buf(), dtype=np.float64).reshape(-1, 2)
        # pymunk's body order only changes when bodies sleep, wake, come or go, so the
        # row of each particle is worked out again only when the id column changed.
        key = body_ids.tobytes()
        if key != self._rows_key:
            self._rows = self._rows_for(body_ids)
            self._rows_key = key
        ids = self._alive_ids
        out = np.take(pos, self._rows, axis=0)  # (take is several times faster here)
        ids.flags.writeable = out.flags.writeable = False
        return ids, out

    def _rows_for(self, body_ids: np.ndarray) -> np.ndarray:
        """Row in the batch read of each particle still in the world, in id order."""
        if not len(self._sorted_body_ids):      # a scenario without litter
            return np.zeros(0, dtype=np.intp)
        k = np.searchsorted(self._sorted_body_ids, body_ids)
        k[k >= len(self._sorted_body_ids)] = 0
        match = self._sorted_body_ids[k] == body_ids
        row_of = np.full(len(self.bodies), -1, dtype=np.intp)
        row_of[self._sorted_litter_ids[k[match]]] = np.flatnonzero(match)
        rows = row_of[self._alive_ids]
        if len(rows) and rows.min() < 0:
            raise RuntimeError("a litter particle that was not collected left the space")
        return rows

    def collect(self, ids: Iterable[int]) -> np.ndarray:
        """Remove the given particles from the world (Joh's vacuum); returns the ids that
        were actually removed (already collected ones are skipped). Safe inside a
        collision callback: pymunk defers the removal to the end of the step."""
        wanted = np.unique(np.asarray(list(ids), dtype=np.int64))
        if len(wanted) and (wanted.min() < 0 or wanted.max() >= len(self.bodies)):
            raise KeyError(f"no litter particle with id {int(wanted.max())}")
        removed = wanted[self.alive[wanted]] if len(wanted) else wanted
        for i in removed.tolist():
            self.space.remove(self.bodies[i], self.shapes[i])
        self.alive[removed] = False
        self._alive_ids = np.flatnonzero(self.alive)
        self._rows_key = None
        self._cache = None
        return removed
