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
