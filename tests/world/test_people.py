"""People: kinematic discs that follow their waypoints at their speed and push litter."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.world.helpers import room, world_of
from world.people import WaypointPath


def test_path_points_by_hand():
    path = WaypointPath(((1.0, 1.0), (4.0, 1.0), (4.0, 3.0)), speed=0.5, loop=True)
    # Legs: 3 m east, 2 m north, then sqrt(13) m back; the loop is 5 + sqrt(13) m long.
    assert path.length == pytest.approx(5 + math.sqrt(13))
    assert path.point_at(0.0)[0] == (1.0, 1.0)
    assert path.point_at(4.0)[0] == pytest.approx((3.0, 1.0))  # 2 m along the first leg
    (x, y), heading = path.point_at(8.0)  # 4 m: 1 m up the second leg
    assert (x, y) == pytest.approx((4.0, 2.0)) and heading == pytest.approx(math.pi / 2)
    lap = path.length / 0.5
    assert path.point_at(lap + 4.0)[0] == pytest.approx((3.0, 1.0))
    end = WaypointPath(((1.0, 1.0), (2.0, 1.0)), speed=1.0, loop=False)
    assert end.point_at(100.0)[0] == pytest.approx((2.0, 1.0))


def test_person_in_the_world_is_where_the_hand_computation_says():
    w = world_of(room(people=[{"waypoints": [[1.0, 1.0], [5.0, 1.0], [5.0, 4.0]],
                               "speed": 0.8, "radius": 0.25}]))
    # Loop length 4 + 3 + 5 = 12 m at 0.8 m/s. After 7.5 s: 6 m, i.e. 2 m up the 2nd leg.
    for _ in range(750):
        w.step()
    assert w.people_positions()[0] == pytest.approx([5.0, 3.0], abs=1e-9)
    # After 12.5 s: 10 m, 3 m along the diagonal back from (5, 4) to (1, 1).
    for _ in range(500):
        w.step()
    assert w.people_positions()[0] == pytest.approx([5.0 - 2.4, 4.0 - 1.8], abs=1e-9)
    assert w.people[0].body.velocity.length == pytest.approx(0.8)  # moved, not teleported


def test_person_pushes_litter_out_of_the_way():
    w = world_of(room(people=[{"waypoints": [[1.0, 2.5], [5.0, 2.5]], "loop": False}],
                      litter={"positions": [[3.0, 2.5], [3.0, 2.6]]}))
    for _ in range(500):
        w.step()
    pos = w.litter_positions()
    person = w.people_positions()[0]
    assert person == pytest.approx([5.0, 2.5])
    assert np.all(np.hypot(*(pos - [3.0, 2.5]).T) > 0.05)  # both were shoved
    assert np.all(np.hypot(*(pos - person).T) >= 0.25 + 0.012 - 1e-3)  # none inside
    assert w.accounting()["lost"] == 0


def _robot_disc(w, x: float, y: float):
    """A free robot-category disc (0.15 m) standing on the floor."""
    import pymunk

    from world.physics import CAT_ROBOT, shape_filter
    body = pymunk.Body(5.0, pymunk.moment_for_circle(5.0, 0.0, 0.15))
    body.position = (x, y)
    shape = pymunk.Circle(body, 0.15)
    shape.filter = shape_filter(CAT_ROBOT)
    w.space.add(body, shape)
    return body


def test_a_patient_person_waits_for_a_robot_then_walks_on_where_it_stopped():
    # East at 1 m/s from x = 1; a robot disc at x = 3, radius 0.15 (edge at 2.85). The
    # person (radius 0.25) stops when the robot touches the disc it would fill 0.1 m
    # ahead: x + 0.1 + 0.25 >= 2.85, x = 2.50, after 1.5 s.
    w = world_of(room(people=[{"waypoints": [[1.0, 2.5], [5.0, 2.5]], "loop": False,
                               "speed": 1.0, "patience": 3.0}]))
    robot = _robot_disc(w, 3.0, 2.5)
    for _ in range(300):                       # 3 s: 1.4 m walked, then waiting
        w.step()
    stopped = w.people_positions()[0].copy()
    assert stopped[0] == pytest.approx(2.50, abs=0.011) and robot.position.x == pytest.approx(3.0, abs=1e-6)
    for _ in range(100):                       # still waiting (patience 3 s)
        w.step()
    assert w.people_positions()[0] == pytest.approx(stopped, abs=1e-9)
    waited = w.people[0].waited_s
    assert waited == pytest.approx(4.0 - 1.5, abs=0.011)
    w.space.remove(*robot.shapes, robot)       # the robot drives away: the way is clear
    for _ in range(100):
        w.step()
    # resumed on the path where it stood: 1 s more walking
    assert w.people_positions()[0][0] == pytest.approx(stopped[0] + 1.0, abs=0.02)


def test_an_impatient_wait_ends_and_the_robot_is_pushed_aside():
    w = world_of(room(people=[{"waypoints": [[1.0, 2.5], [5.0, 2.5]], "loop": False,
                               "speed": 1.0, "patience": 0.5}]))
    robot = _robot_disc(w, 3.0, 2.55)
    for _ in range(600):
        w.step()
    assert w.people_positions()[0] == pytest.approx([5.0, 2.5], abs=0.05)
    assert 0.4 < w.people[0].waited_s < 0.6 + 1e-9       # waited once, for its patience
    assert math.hypot(robot.position.x - 3.0, robot.position.y - 2.55) > 0.1   # shoved
