"""The world's space, static geometry and geometry queries."""

from __future__ import annotations

import numpy as np
import pymunk
import pytest

from tests.world.helpers import LAB, SMALL, room, world_of
from world import World, load_scenario
from world.physics import CT_FURNITURE, CT_WALL
from world.room import WALL_THICKNESS


@pytest.fixture(scope="module")
def lab() -> World:
    return world_of(load_scenario(LAB))


def test_space_is_set_up_for_metres_and_sleeping(lab):
    s = lab.space
    assert tuple(s.gravity) == (0.0, 0.0)
    assert s.collision_slop <= 0.001  # pymunk's 0.1 (pixels) would be 10 cm here
    assert 0 < s.idle_speed_threshold <= 0.05 and s.sleep_time_threshold < 1.0
    assert lab.tick_s == 0.01 and lab.tick == 0 and lab.time_s == 0.0


def test_time_counts_ticks(lab):
    w = world_of(load_scenario(SMALL))
    for _ in range(7):
        w.step()
    assert w.tick == 7 and w.time_s == 0.07


def test_walls_are_thick_closed_boxes_and_furniture_is_static(lab):
    boxes = lab.wall_boxes()
    for corners in boxes:
        extent = corners.max(axis=0) - corners.min(axis=0)
        assert extent.min() >= WALL_THICKNESS - 1e-9
    types = [sh.collision_type for sh in lab.space.static_body.shapes]
    assert types.count(CT_FURNITURE) == 5
    assert types.count(CT_WALL) == len(boxes)
    # Points just outside each wall face are inside a wall box.
    for p in [(5.0, -0.1), (5.0, 8.1), (-0.1, 4.0), (10.1, 4.0), (-0.1, -0.1), (10.1, 8.1)]:
        assert lab.space.point_query_nearest(p, 0.0, pymunk.ShapeFilter()) is not None, p


def test_furniture_boxes_are_rotated_corners(lab):
    table = lab.furniture_boxes()[3]
    assert table.shape == (4, 2)
    assert table.mean(axis=0) == pytest.approx([4.0, 3.0])
    assert np.hypot(*(table[1] - table[0])) == pytest.approx(1.2)
    assert np.arctan2(*(table[1] - table[0])[::-1]) == pytest.approx(0.3)


def test_distance_queries_by_hand(lab):
    pts = np.array([[5.0, 4.0], [0.2, 4.0], [9.9, 7.9], [5.0, 8.3]])
    assert lab.distance_to_walls(pts) == pytest.approx([4.0, 0.2, 0.1, -0.3])
    assert lab.distance_to_walls((0.2, 4.0)) == pytest.approx(0.2)
    # The column is 0.1 x 0.1 at (7, 2); the cabinet spans x 9.4..10.
    near = np.array([[7.0, 2.5], [7.0, 2.0], [9.0, 3.0]])
    assert lab.distance_to_obstacles(near) == pytest.approx([0.45, -0.05, 0.4])


def test_inside_room_includes_recesses_only(lab):
    # The lab's door is on the north wall at x = 8.0, 0.9 m wide, recess 0.5 + 0.5 m deep.
    pts = np.array([[5.0, 4.0], [8.0, 8.5], [8.0, 8.99], [7.0, 8.5], [8.0, 9.1], [-0.1, 1.0]])
    assert lab.inside_room(pts).tolist() == [True, True, True, False, False, False]
    assert lab.inside_room((5.0, 4.0)) is True


def test_drawing_geometry(lab):
    (seg,) = lab.door_segments()
    assert seg == pytest.approx(np.array([[7.55, 8.0], [8.45, 8.0]]))
    assert len(lab.door_panel_boxes()) == 1  # closed at t = 0
    assert lab.people_positions() == pytest.approx(np.array([[1.5, 1.5], [1.0, 5.4]]))
    assert lab.people_radii().tolist() == [0.25, 0.25]


def test_hooks_run_around_each_step():
    w = world_of(room())
    seen = []
    w.add_pre_step_hook(lambda world: seen.append(("pre", world.tick)))
    w.add_post_step_hook(lambda world: seen.append(("post", world.tick)))
    w.step()
    w.step()
    assert seen == [("pre", 0), ("post", 1), ("pre", 1), ("post", 2)]


def test_substeps_keep_the_tick():
    w = world_of(room(physics={"substeps": 4}, people=[{"waypoints": [[1, 1], [5, 1]],
                                                        "speed": 1.0}]))
    for _ in range(100):
        w.step()
    assert w.time_s == 1.0
    assert w.people_positions()[0] == pytest.approx([2.0, 1.0])


def test_world_imports_nothing_from_the_other_packages():
    import subprocess
    import sys

    code = ("import sys, world, world.lab, world.metrics, world.scenario_file;"
            "bad = [m for m in sys.modules if m.split('.')[0] in "
            "('abba', 'robots', 'vision', 'navigation', 'experiments')];"
            "print(bad); sys.exit(1 if bad else 0)")
    assert subprocess.run([sys.executable, "-c", code], capture_output=True).returncode == 0


@pytest.mark.parametrize("where", [(-0.2, 4.99), (-0.1, 5.1), (5.9, -0.2), (2.5, 5.49),
                                   (3.55, 5.2)], ids=["corner seam", "corner square",
                                                      "south-east seam", "jamb seam",
                                                      "recess jamb"])
def test_particles_pressed_into_walls_come_back_into_the_room(where):
    """Where two wall boxes meet, a particle must not find a seam to slide out along:
    from anywhere within half a wall thickness of an inner face it is pushed back."""
    w = world_of(room(doors=[{"wall": "north", "at": 3.0, "width": 0.9,
                              "schedule": [[0.0, None]]}],
                      litter={"positions": [[3.0, 2.5]]}))
    body = w.litter.bodies[0]
    body.position = where
    for _ in range(100):
        w.step()
    assert w.inside_room(w.litter_positions()).all(), w.litter_positions()
