"""Collision counting for robots: one count per contact episode, via pymunk 7 callbacks.

A *collision* is the start of a contact episode between a robot and an obstacle: a wall,
furniture, a door, a person or another robot (litter and tools never count). Pymunk
reports `begin` and `separate` once per pair of touching shapes (an arbiter); a robot
sliding along a wall keeps the same arbiter, so it is one episode, not one per tick.
Two refinements make the count match what an observer would call "a collision":

- the episode key is (other body, other collision type), so gliding from one wall segment
  onto the next (all walls share the static body) continues the same episode, while
  touching furniture or a person starts a new one;
- a contact that breaks and re-forms within `debounce_s` (jitter of a robot pushing along
  an obstacle) continues the episode instead of starting another.

Pymunk 7 keeps one handler per (type_a, type_b) pair and a later `on_collision` call for
the same pair overwrites the earlier one, so all robots in a space share one registration
of `space.on_collision(CT_ROBOT, None, begin=..., separate=...)` (a wildcard: it is
called in addition to any specific (CT_ROBOT, X) handler the world installs). The world
must not install its own (CT_ROBOT, None) handler.
"""

from __future__ import annotations

import weakref

import pymunk

from world.physics import CT_DOOR, CT_FURNITURE, CT_PERSON, CT_ROBOT, CT_WALL

OBSTACLE_TYPES = frozenset({CT_WALL, CT_FURNITURE, CT_DOOR, CT_PERSON, CT_ROBOT})
"""Collision types whose contact with a robot counts as a collision."""


class ContactCounter:
    """Counts one robot's contact episodes with obstacles.

    `count` is the number of episodes started; `in_contact` tells whether the robot is
    touching an obstacle now. Time advances with `advance(dt)` (the drive calls it every
    tick), which is what the debounce is measured against.
    """

    __slots__ = ("count", "debounce_s", "_now", "active", "_released", "__weakref__")

    def __init__(self, debounce_s: float = 0.1) -> None:
        self.count = 0
        self.debounce_s = float(debounce_s)
        self._now = 0.0
        self.active: dict[tuple[int, int], int] = {}
        """Live arbiter count per touching obstacle key (read it, never replace it): a
        drive tests this dict's truth every tick instead of calling `in_contact`."""
        self._released: dict[tuple[int, int], float] = {}

    @property
    def in_contact(self) -> bool:
        """True while at least one obstacle touches the robot."""
        return bool(self.active)

    def advance(self, dt: float) -> None:
        """Advance the counter's clock by one tick."""
        self._now += dt

    def begin(self, key: tuple[int, int]) -> None:
        """A new arbiter with the obstacle `key` formed."""
        n = self.active.get(key, 0)
        self.active[key] = n + 1
        if n > 0:
            return
        released = self._released.pop(key, None)
        if released is None or self._now - released > self.debounce_s:
            self.count += 1

    def separate(self, key: tuple[int, int]) -> None:
        """An arbiter with the obstacle `key` ended."""
        n = self.active.get(key, 0) - 1
        if n > 0:
            self.active[key] = n
            return
        self.active.pop(key, None)
        self._released[key] = self._now


class _SpaceContacts:
    """The single collision handler of one space, dispatching to robots by shape."""

    def __init__(self, space: pymunk.Space) -> None:
        self._counters: dict[pymunk.Shape, ContactCounter] = {}
        space.on_collision(CT_ROBOT, None, begin=self._begin, separate=self._separate)

    def register(self, shape: pymunk.Shape, counter: ContactCounter) -> None:
        self._counters[shape] = counter

    def unregister(self, shape: pymunk.Shape) -> None:
        self._counters.pop(shape, None)

    def _pairs(self, arbiter: pymunk.Arbiter):
        a, b = arbiter.shapes
        for own, other in ((a, b), (b, a)):
            counter = self._counters.get(own)
            if counter is not None and other.collision_type in OBSTACLE_TYPES:
                yield counter, (id(other.body), other.collision_type)

    def _begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        for counter, key in self._pairs(arbiter):
            counter.begin(key)

    def _separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        for counter, key in self._pairs(arbiter):
            counter.separate(key)


_HANDLERS: weakref.WeakKeyDictionary[pymunk.Space, _SpaceContacts] = weakref.WeakKeyDictionary()


def watch_contacts(
    space: pymunk.Space, shape: pymunk.Shape, debounce_s: float = 0.1
) -> ContactCounter:
    """Start counting the contact episodes of a robot `shape` (collision type CT_ROBOT)."""
    handler = _HANDLERS.get(space)
    if handler is None:
        handler = _HANDLERS[space] = _SpaceContacts(space)
    counter = ContactCounter(debounce_s)
    handler.register(shape, counter)
    return counter


def unwatch_contacts(space: pymunk.Space, shape: pymunk.Shape) -> None:
    """Stop counting for `shape` (call before removing the robot from the space)."""
    handler = _HANDLERS.get(space)
    if handler is not None:
        handler.unregister(shape)
