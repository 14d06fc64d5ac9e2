"""Doors that open and close on a schedule.

A door is open on each interval `[open_s, close_s)` of its schedule and closed otherwise.
The change happens on the first tick at or after the scheduled time
(`physics.first_tick_at`), so with times on the 10 ms grid the state flips exactly on
time; each change appends an event `(time_s, "door_open" | "door_close", data)`. A closed
door is a static panel shape in the doorway; opening removes it (which wakes whatever was
resting against it), closing adds it back and wakes anything it now overlaps so the
solver pushes it out of the panel.
"""

from __future__ import annotations

import pymunk

from world.physics import CAT_DOOR, CT_DOOR, first_tick_at, shape_filter
from world.room import DoorGeometry, Room, rect_corners
from world.scenario import Door

Event = tuple[float, str, dict]


class ScheduledDoor:
    """One door: its schedule in ticks and its panel shape."""

    def __init__(self, index: int, spec: Door, geometry: DoorGeometry,
                 space: pymunk.Space, tick_s: float) -> None:
        self.index, self.spec, self.geometry, self.space = index, spec, geometry, space
        # Tick numbers at which the door opens and closes, flattened and sorted:
        # even positions open, odd positions close.
        self._changes = [first_tick_at(t, tick_s) for interval in spec.schedule
                         for t in interval]
        self._next = 0
        self.is_open = False
        self.panel = pymunk.Poly(space.static_body, rect_corners(geometry.panel).tolist())
        self.panel.collision_type, self.panel.filter = CT_DOOR, shape_filter(CAT_DOOR)
        self.panel.friction, self.panel.elasticity = 0.4, 0.0
        space.add(self.panel)

    def next_change_tick(self) -> int | None:
        """The tick of this door's next change, or None when it never changes again."""
        return self._changes[self._next] if self._next < len(self._changes) else None

    def update(self, tick: int, time_s: float, events: list[Event]) -> None:
        """Apply every scheduled change due at or before `tick`."""
        while self._next < len(self._changes) and self._changes[self._next] <= tick:
            self._set_open(self._next % 2 == 0, time_s, events)
            self._next += 1

    def _set_open(self, is_open: bool, time_s: float, events: list[Event]) -> None:
        if is_open == self.is_open:
            return
        self.is_open = is_open
        if is_open:
            self.space.remove(self.panel)
        else:
            self.space.add(self.panel)
            for hit in self.space.shape_query(self.panel):
                if hit.shape is not None and hit.shape.body.body_type == pymunk.Body.DYNAMIC:
                    hit.shape.body.activate()
        kind = "door_open" if is_open else "door_close"
        events.append((time_s, kind, {"door": self.index, "wall": self.spec.wall,
                                      "at": self.spec.at}))


class Doors:
    """All doors of a room, updated once per tick at almost no cost: only the earliest
    pending change tick is compared."""

    def __init__(self, specs: tuple[Door, ...], room: Room, space: pymunk.Space,
                 tick_s: float) -> None:
        self.doors = [ScheduledDoor(i, spec, geo, space, tick_s)
                      for i, (spec, geo) in enumerate(zip(specs, room.doors, strict=True))]
        self._refresh()

    def _refresh(self) -> None:
        pending = [t for d in self.doors if (t := d.next_change_tick()) is not None]
        self._next_tick = min(pending) if pending else None

    def update(self, tick: int, time_s: float, events: list[Event]) -> None:
        """Apply the schedule for `tick` (the world calls this after every step)."""
        if self._next_tick is None or tick < self._next_tick:
            return
        for door in self.doors:
            door.update(tick, time_s, events)
        self._refresh()

    def states(self) -> list[bool]:
        """True for each open door, in scenario order."""
        return [d.is_open for d in self.doors]
