"""Doors: schedule timing to the tick, events, and the doorway as a gap backed by a recess."""

from __future__ import annotations

import pytest

from tests.world.helpers import room, world_of
from world.physics import obstacle_filter


def door_world(schedule, wall="north", at=3.0):
    return world_of(room(doors=[{"wall": wall, "at": at, "width": 0.9, "schedule": schedule}]))


def run_until(world, time_s):
    while world.time_s < time_s - 1e-9:
        world.step()


def test_door_opens_and_closes_exactly_on_schedule():
    w = door_world([[0.5, 1.25], [2.0, 2.03]])
    changes = []
    state = w.door_states()[0]
    for _ in range(300):
        w.step()
        if w.door_states()[0] != state:
            state = w.door_states()[0]
            changes.append((w.tick, state))
    assert changes == [(50, True), (125, False), (200, True), (203, False)]
    events = w.drain_events()
    assert [(t, kind) for t, kind, _ in events] == [
        (0.5, "door_open"), (1.25, "door_close"), (2.0, "door_open"), (2.03, "door_close")]
    assert events[0][2] == {"door": 0, "wall": "north", "at": 3.0}
    assert w.drain_events() == []


def test_interval_from_zero_opens_at_construction_and_never_closes():
    w = door_world([[0.0, None]])
    assert w.door_states() == [True]
    assert w.drain_events() == [(0.0, "door_open", {"door": 0, "wall": "north", "at": 3.0})]
    run_until(w, 1.0)
    assert w.door_states() == [True] and w.events == []


def test_door_without_schedule_stays_closed():
    w = door_world([])
    run_until(w, 0.5)
    assert w.door_states() == [False] and w.events == []


@pytest.mark.parametrize(("wall", "at", "start", "end"), [
    ("north", 3.0, (3.0, 4.9), (3.0, 5.4)),
    ("south", 2.0, (2.0, 0.1), (2.0, -0.4)),
    ("east", 2.5, (5.9, 2.5), (6.4, 2.5)),
    ("west", 1.0, (0.1, 1.0), (-0.4, 1.0)),
])
def test_open_doorway_is_a_gap_to_a_whisker_and_a_closed_one_is_wall(wall, at, start, end):
    w = door_world([[1.0, 2.0]], wall=wall, at=at)
    flt = obstacle_filter()
    closed = w.space.segment_query_first(start, end, 0.0, flt)
    assert closed is not None and closed.alpha == pytest.approx(0.2, abs=0.01)  # inner face
    run_until(w, 1.0)
    assert w.door_states() == [True]
    assert w.space.segment_query_first(start, end, 0.0, flt) is None  # 0.5 m of nothing
    # ...but the recess behind it is closed: a ray 2 m out hits its back wall.
    far = (start[0] + 4 * (end[0] - start[0]), start[1] + 4 * (end[1] - start[1]))
    hit = w.space.segment_query_first(start, far, 0.0, flt)
    assert hit is not None and hit.alpha * 2.0 == pytest.approx(0.1 + 1.0, abs=0.01)
    assert w.inside_room(hit.point) is True  # the recess is part of the room
    run_until(w, 2.0)
    assert w.space.segment_query_first(start, end, 0.0, flt) is not None


def test_litter_shot_through_an_open_door_stays_in_the_room():
    w = world_of(room(doors=[{"wall": "north", "at": 3.0, "width": 0.9,
                              "schedule": [[0.0, None]]}],
                      litter={"positions": [[3.0, 4.5], [2.9, 4.7]]},
                      physics={"litter_damping": 0.9}))
    for body in w.litter.bodies:
        body.velocity = (0.0, 3.0)
    for _ in range(300):
        w.step()
        assert w.accounting()["lost"] == 0
    pos = w.litter_positions()
    assert (pos[:, 1] > 5.0).all()  # both went out through the doorway...
    assert w.inside_room(pos).all()  # ...into the recess, which is still the room
    assert (w.distance_to_walls(pos) < 0).all()


def test_closing_door_pushes_a_particle_out_of_its_panel():
    w = world_of(room(doors=[{"wall": "north", "at": 3.0, "width": 0.9,
                              "schedule": [[0.0, 1.0]]}],
                      litter={"positions": [[3.0, 4.5]]}))
    w.litter.bodies[0].position = (3.0, 5.02)  # in the open doorway, where the panel goes
    run_until(w, 2.0)
    assert w.door_states() == [False]
    y = w.litter_positions()[0, 1]
    r = w.scenario.litter.radius
    assert y <= 5.0 - r + 1e-3 or y >= 5.05 + r - 1e-3  # out of the 5 cm panel
