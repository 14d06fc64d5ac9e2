"""The lab as a running simulation: `World(scenario, rng)` and `world.step()`.

The world owns a pymunk space (zero gravity, metre-scale contact tolerances, sleeping
on), the room's static geometry (`world.room`), the doors (`world.doors`), the people
(`world.people`) and the litter (`world.litter`); ground-truth metrics come from
`world.metrics`. Robots are not the world's business: `robots` adds its own bodies and
shapes to `world.space` (with the collision types and filters of `world.physics`),
registers its own collision callbacks, and either updates itself before calling
`world.step()` or registers a pre-step hook.

One tick (`tick_s`, 10 ms by default) of `step()`: pre-step hooks; people set their
velocities; physics substeps; the tick counter advances; door schedules apply for the
new time (so after a step, `door_states()` is the state at `time_s`); post-step hooks.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

import numpy as np
import pymunk
from numpy.typing import ArrayLike

from world.doors import Doors, Event
from world.litter import LitterBodies, place_litter
from world.metrics import Pile, find_piles, litter_accounting, near_wall_ids
from world.people import Walker
from world.room import ESCAPE_DEPTH, Room, rect_corners
from world.scenario import PhysicsParams, Scenario

Hook = Callable[["World"], None]


def _scalar_if_point(points: ArrayLike, fn: Callable[[np.ndarray], np.ndarray],
                     kind: type) -> Any:
    """Apply a vectorised query; a single point in gives a single value out."""
    arr = np.asarray(points, dtype=float)
    out = fn(arr.reshape(-1, 2))
    return kind(out[0]) if arr.ndim == 1 else out


def make_space(params: PhysicsParams) -> pymunk.Space:
    """A pymunk space tuned for a metre-scale, top-down world.

    pymunk's defaults assume pixels: a 0.1 collision slop would let a 1.2 cm particle
    sink 10 cm into a wall, and with zero gravity the idle speed (derived from gravity)
    is zero, so nothing would ever sleep. Litter floor friction is the space damping.
    """
    space = pymunk.Space()
    space.gravity = (0.0, 0.0)
    space.iterations = params.iterations
    space.damping = params.litter_damping
    space.collision_slop = params.collision_slop
    space.collision_bias = params.collision_bias
    space.idle_speed_threshold = params.idle_speed_threshold
    space.sleep_time_threshold = params.sleep_time_threshold
    return space


class World:
    """The lab: physics space, room, doors, people and litter of one scenario.

    `rng` is used only here, at construction, to place the litter (one draw seeds the
    placement, mixed with the scenario's `litter.seed_offset`).
    """

    def __init__(self, scenario: Scenario, rng: np.random.Generator) -> None:
        self.scenario = scenario
        self.tick_s = scenario.physics.tick_s
        self.substeps = scenario.physics.substeps
        self.tick = 0
        rate = round(1.0 / self.tick_s)
        self._ticks_per_s = rate if abs(rate * self.tick_s - 1.0) < 1e-12 else 0
        self.events: list[Event] = []
        self._pre_hooks: list[Hook] = []
        self._post_hooks: list[Hook] = []
        self.space = make_space(scenario.physics)
        self.room = Room(scenario)
        self.room.add_to(self.space)
        self.doors = Doors(scenario.doors, self.room, self.space, self.tick_s)
        self.people = [Walker(p, self.space) for p in scenario.people]
        seed = int(rng.integers(0, 2**63 - 1))
        placement_rng = np.random.default_rng([seed, scenario.litter.seed_offset])
        self.litter = LitterBodies(self.space, scenario.litter,
                                   place_litter(scenario, self.room, placement_rng),
                                   scenario.physics.litter_self_collisions)
        self.doors.update(0, 0.0, self.events)  # doors open at t = 0 open now
        self._holders: list[Callable[[np.ndarray], np.ndarray]] = []

    # -- time ----------------------------------------------------------------------------

    @property
    def time_s(self) -> float:
        """Simulated seconds since the start."""
        return self._time_at(self.tick)

    def _time_at(self, tick: int) -> float:
        """Time of a tick, computed from the tick so it never drifts (`tick / 100` at
        100 Hz, so tick 203 is 2.03 s exactly, as a schedule writes it)."""
        if self._ticks_per_s:
            return tick / self._ticks_per_s
        return tick * self.tick_s

    def add_pre_step_hook(self, fn: Hook) -> None:
        """Call `fn(world)` at the start of every `step()` (e.g. a robot's drive update)."""
        self._pre_hooks.append(fn)

    def add_post_step_hook(self, fn: Hook) -> None:
        """Call `fn(world)` at the end of every `step()` (e.g. reading sensors)."""
        self._post_hooks.append(fn)

    def step(self) -> None:
        """Advance the world by one tick."""
        for hook in self._pre_hooks:
            hook(self)
        dt = self.tick_s
        tick = self.tick + 1
        t_next = tick / self._ticks_per_s if self._ticks_per_s else tick * self.tick_s
        for person in self.people:
            person.drive(t_next, dt)
        if self.substeps == 1:
            self.space.step(dt)
        else:
            sub = dt / self.substeps
            for _ in range(self.substeps):
                self.space.step(sub)
        self.tick = tick
        self.litter.invalidate()
        self.doors.update(tick, t_next, self.events)
        for hook in self._post_hooks:
            hook(self)

    def record_event(self, kind: str, data: dict | None = None) -> None:
        """Append an event `(time_s, kind, data)` to the world's event list."""
        self.events.append((self.time_s, kind, dict(data or {})))

    def drain_events(self) -> list[Event]:
        """Return the events since the last drain and forget them."""
        out, self.events = self.events, []
        return out

    # -- litter --------------------------------------------------------------------------

    @property
    def initial_positions(self) -> np.ndarray:
        """Start positions (n, 2) of every particle, indexed by id (read-only)."""
        return self.litter.initial_positions

    def litter_ids(self) -> np.ndarray:
        """Ids of the particles still in the world, ascending (read-only)."""
        return self.litter.state()[0]

    def litter_positions(self) -> np.ndarray:
        """Positions (n, 2) of the particles still in the world, in `litter_ids()` order
        (read-only; one batched read, cached until the next step)."""
        return self.litter.state()[1]

    def litter_id(self, shape: pymunk.Shape) -> int | None:
        """Litter id of a shape (from a collision arbiter), or None if it is not litter."""
        return self.litter.id_of(shape)

    def collect(self, ids: Iterable[int]) -> np.ndarray:
        """Remove particles (Joh's vacuum); returns the ids actually removed."""
        return self.litter.collect(ids)

    # -- geometry ------------------------------------------------------------------------

    # A single point (x, y) gives a plain float / bool; an (n, 2) array gives an array.

    def distance_to_walls(self, points: ArrayLike) -> np.ndarray | float:
        """Signed distance (m) to the room's boundary walls: positive inside the room,
        negative beyond a wall face (a door recess); doorways count as wall."""
        return _scalar_if_point(points, self.room.distance_to_walls, float)

    def distance_to_obstacles(self, points: ArrayLike) -> np.ndarray | float:
        """Distance (m) to the nearest wall face or piece of furniture (negative inside)."""
        return _scalar_if_point(points, self.room.distance_to_obstacles, float)

    def inside_room(self, points: ArrayLike, margin: float = 0.0) -> np.ndarray | bool:
        """True where a point is on the floor of the room or in a door recess (or at most
        `margin` metres beyond their edges, into a wall)."""
        return _scalar_if_point(points, lambda p: self.room.inside_room(p, margin), bool)

    def wall_boxes(self) -> list[np.ndarray]:
        """Corner arrays (4, 2) of all wall and recess boxes."""
        return self.room.wall_boxes()

    def furniture_boxes(self) -> list[np.ndarray]:
        """Corner arrays (4, 2) of all furniture."""
        return self.room.furniture_boxes()

    def door_segments(self) -> list[np.ndarray]:
        """Each door's doorway on the inner wall face, as a (2, 2) array of end points."""
        return [np.array(d.segment, dtype=float) for d in self.room.doors]

    def door_panel_boxes(self) -> list[np.ndarray]:
        """Corner arrays (4, 2) of the panels of the doors that are closed now."""
        return [rect_corners(d.panel) for d, s in zip(self.room.doors, self.door_states(),
                                                      strict=True) if not s]

    def door_states(self) -> list[bool]:
        """True for each door that is open now, in scenario order."""
        return self.doors.states()

    def people_positions(self) -> np.ndarray:
        """Positions (k, 2) of the people now."""
        return np.array([p.position for p in self.people], dtype=float).reshape(-1, 2)

    def people_radii(self) -> np.ndarray:
        """Radii (k,) of the people, in `people_positions()` order."""
        return np.array([p.spec.radius for p in self.people], dtype=float)

    # -- metrics -------------------------------------------------------------------------

    def hold_litter(self, holder: Callable[[np.ndarray], np.ndarray]) -> None:
        """Register a robot's tool that holds litter: `holder(positions)` flags the
        particles (n, 2) it holds now. A load being carried is neither a pile nor left
        anywhere yet (`piles`, `count_far_from_walls`); it is still on the floor."""
        self._holders.append(holder)

    def _held(self, pos: np.ndarray) -> np.ndarray:
        held = np.zeros(len(pos), dtype=bool)
        for holder in self._holders:
            held |= holder(pos)
        return held

    def piles(self) -> list[Pile]:
        """Piles among the particles in the room now, not counting those a robot holds
        (see `world.metrics`)."""
        ids, pos = self.litter.state()
        keep = self.room.inside_room(pos) & ~self._held(pos)
        ids, pos = ids[keep], pos[keep]
        return find_piles(ids, pos, self.distance_to_obstacles(pos), self.scenario.piles)

    def held_count(self) -> int:
        """How many particles robots hold now (a load in Flo's scoop)."""
        return int(np.count_nonzero(self._held(self.litter.state()[1])))

    def accounting(self) -> dict[str, int]:
        """`{initial, collected, in_piles, on_floor, lost}`; the first is the sum of the rest.

        `lost` counts particles that escaped: centre more than `room.ESCAPE_DEPTH`
        (0.25 m) past a wall face. One pressed a centimetre into a wall by a robot is
        still on the floor (it pops back out when released; `distance_to_walls` shows it
        as negative meanwhile)."""
        _, pos = self.litter.state()
        n = len(self.litter)
        escaped = ~self.room.inside_room(pos, margin=ESCAPE_DEPTH)
        return litter_accounting(n, n - len(pos), ~escaped, self.piles())

    def near_wall_ids(self, distance: float = 0.3) -> np.ndarray:
        """Ids of the particles that *started* within `distance` of the walls."""
        start = self.litter.initial_positions
        return near_wall_ids(np.arange(len(start)), self.distance_to_walls(start), distance)

    def count_far_from_walls(self, ids: Iterable[int], distance: float = 0.5) -> int:
        """How many of `ids` are in the room now at least `distance` from every wall
        (collected particles and those a robot holds do not count)."""
        all_ids, pos = self.litter.state()
        wanted = np.isin(all_ids, np.asarray(list(ids), dtype=np.int64))
        p = pos[wanted]
        p = p[~self._held(p)]
        return int(np.count_nonzero(self.inside_room(p) & (self.distance_to_walls(p) >= distance)))
