"""The pile thresholds from both sides, the near-wall litter layout (all four walls, the
whole band), the robots' start margin, and the scenario checks no test reached."""

from __future__ import annotations

import numpy as np
import pytest

from tests.world.helpers import LAB, hex_cluster, room, world_of
from world import ScenarioError, load_scenario, load_scenario_text
from world.litter import ROBOT_MARGIN


def _piles(*clusters):
    return world_of(room(litter={"positions": [p for c in clusters for p in c]})).piles()


def _apart(gap):
    a = hex_cluster((2.0, 2.5), 7)
    b = hex_cluster((0.0, 2.5), 6)
    shift = max(p[0] for p in a) + gap - min(p[0] for p in b)
    return a, [[x + shift, y] for x, y in b]


def test_clusters_0_055_apart_are_two_piles_and_0_045_apart_one():
    assert [p.count for p in _piles(*_apart(0.055))] == [7, 6]     # link distance 0.05
    assert [p.count for p in _piles(*_apart(0.045))] == [13]


def test_a_cluster_just_inside_the_clearance_is_no_pile_just_outside_it_is():
    # hex of 7, 0.03 apart: x from centre - 0.03 to centre + 0.03; the west wall is x = 0
    assert _piles(hex_cluster((0.285, 2.5), 7)) == []              # members from 0.255 m
    assert [p.count for p in _piles(hex_cluster((0.335, 2.5), 7))] == [7]   # all >= 0.305


@pytest.fixture(scope="module")
def near_walls():
    return world_of(room(litter={"count": 400, "distribution": "near_walls"}), seed=5)


def test_near_wall_litter_lies_along_every_wall_in_proportion(near_walls):
    pos, band = near_walls.initial_positions, 0.3
    x, y = pos[:, 0], pos[:, 1]
    # perimeter 22 m: each wall gets its length's share of 400 (corners count twice)
    for name, mask, length in (("west", x < band, 5.0), ("east", x > 6.0 - band, 5.0),
                               ("south", y < band, 6.0), ("north", y > 5.0 - band, 6.0)):
        assert mask.sum() > 0.7 * 400 * length / 22.0, name


def test_near_wall_litter_fills_the_whole_band(near_walls):
    d = near_walls.distance_to_walls(near_walls.initial_positions)
    assert d.max() <= 0.3
    # uniform on (0.014, 0.3]: about 0.06 / 0.286 = 21 % beyond 0.24 m (84 of 400)
    assert ((d > 0.24) & (d <= 0.3)).sum() > 50


def test_lab_litter_keeps_the_margin_around_each_robot():
    lab = world_of(load_scenario(LAB), seed=3)
    pos, r = lab.initial_positions, lab.scenario.litter.radius
    for _, robot in lab.scenario.robots.items():
        x, y, _ = robot.pose
        assert np.hypot(pos[:, 0] - x, pos[:, 1] - y).min() >= robot.radius + r + ROBOT_MARGIN


BASE = """\
name: t
size: [6.0, 5.0]
furniture:
  - {center: [2.0, 2.0], size: [1.0, 0.5], angle: 0.0}
doors:
  - {wall: north, at: 3.0, width: 0.9, schedule: [[1, 2], [3, 4]]}
people:
  - {waypoints: [[1.0, 4.0], [5.0, 4.0]], speed: 1.0}
robots:
  flo: {pose: [0.3, 1.0, 1.57]}
  joh: {pose: [5.0, 1.0, 0.0]}
"""


def _error(old: str, new: str) -> str:
    assert old in BASE
    with pytest.raises(ScenarioError) as info:
        load_scenario_text(BASE.replace(old, new), "t.yaml")
    return str(info.value)


def test_base_is_valid():
    load_scenario_text(BASE, "t.yaml")


def test_overlapping_doorways_on_one_wall_are_refused():
    msg = _error("  - {wall: north, at: 3.0, width: 0.9, schedule: [[1, 2], [3, 4]]}\n",
                 "  - {wall: north, at: 3.0, width: 0.9}\n  - {wall: north, at: 3.5, width: 0.9}\n")
    assert "doors[1].at" in msg and "overlaps doors[0]" in msg


def test_door_intervals_that_touch_are_refused():
    msg = _error("schedule: [[1, 2], [3, 4]]", "schedule: [[1, 2], [2, 3]]")
    assert "doors[0].schedule[1]" in msg and "previous interval" in msg


def test_a_loops_closing_leg_through_furniture_is_refused():
    loop = "  - {waypoints: [[1.0, 2.0], [1.0, 4.0], [3.0, 4.0], [3.0, 2.0]], loop: true}"
    open_ = loop.replace("loop: true", "loop: false")
    load_scenario_text(BASE.replace("  - {waypoints: [[1.0, 4.0], [5.0, 4.0]], speed: 1.0}",
                                    open_), "t.yaml")            # the open path is fine
    msg = _error("  - {waypoints: [[1.0, 4.0], [5.0, 4.0]], speed: 1.0}", loop)
    assert "people[0].waypoints[3]" in msg and "passes through furniture[0]" in msg


def test_a_person_starting_on_a_robot_is_refused():
    msg = _error("[[1.0, 4.0], [5.0, 4.0]]", "[[5.0, 1.2], [5.0, 4.0]]")
    assert "people[0].waypoints[0]" in msg and "starts on top of joh" in msg
