"""Ground-truth metrics: piles on hand-placed litter, accounting, near-wall bookkeeping."""

from __future__ import annotations

import numpy as np
import pytest

from tests.world.helpers import hex_cluster, room, world_of
from world.metrics import find_piles
from world.scenario import PileParams


def piles_of(*clusters):
    w = world_of(room(litter={"positions": [p for c in clusters for p in c]}))
    return w, w.piles()


def test_six_particles_a_metre_from_the_walls_are_a_pile():
    w, piles = piles_of(hex_cluster((1.0 + 0.05, 2.5), 6))
    assert len(piles) == 1
    assert piles[0].count == 6 and piles[0].member_ids == (0, 1, 2, 3, 4, 5)
    assert piles[0].center == pytest.approx(np.mean(hex_cluster((1.05, 2.5), 6), axis=0))
    assert w.accounting() == {"initial": 6, "collected": 0, "in_piles": 6, "on_floor": 0,
                              "lost": 0}


def test_four_particles_are_not_a_pile():
    _, piles = piles_of(hex_cluster((3.0, 2.5), 4))
    assert piles == []


def test_a_cluster_near_a_wall_is_not_a_pile():
    # Every member 0.2 m (give or take 3 cm) from the west wall, inside the 0.3 m clearance.
    _, piles = piles_of(hex_cluster((0.2, 2.5), 7))
    assert piles == []


def test_a_cluster_touching_the_clearance_line_is_disqualified_whole():
    # A chain from 0.2 m to 0.5 m off the wall: connected, but some members are too close.
    chain = [[0.2 + 0.03 * i, 2.5] for i in range(11)]
    _, piles = piles_of(chain)
    assert piles == []


def test_a_cluster_near_furniture_is_not_a_pile():
    w = world_of(room(furniture=[{"center": [3.0, 2.5], "size": [0.4, 0.4]}],
                      litter={"positions": hex_cluster((3.0, 2.95), 7)}))
    assert w.piles() == []


def test_two_clusters_two_tenths_apart_are_two_piles():
    a = hex_cluster((2.0, 2.5), 7)
    b = hex_cluster((0.0, 2.5), 6)
    shift = max(p[0] for p in a) + 0.2 - min(p[0] for p in b)  # nearest members 0.2 m apart
    b = [[x + shift, y] for x, y in b]
    _, piles = piles_of(a, b)
    assert [p.count for p in piles] == [7, 6]
    assert piles[1].member_ids == tuple(range(7, 13))


def test_single_linkage_chains_a_pile():
    # A 12-particle line 0.04 m apart: each only linked to its neighbours, still one pile.
    line = [[2.5 + 0.04 * i, 2.5] for i in range(12)]
    _, piles = piles_of(line)
    assert len(piles) == 1 and piles[0].count == 12


def test_find_piles_directly_and_empty_inputs():
    params = PileParams()
    ids = np.array([10, 11, 12, 13, 14])
    pos = np.array(hex_cluster((0, 0), 5))
    assert len(find_piles(ids, pos, np.full(5, 1.0), params)) == 1
    assert find_piles(ids, pos, np.array([1, 1, 1, 1, 0.1]), params) == []
    assert find_piles(ids[:0], pos[:0], np.zeros(0), params) == []


def test_near_wall_ids_and_how_many_moved_off_the_walls():
    start = [[0.1, 2.0], [0.25, 3.0], [3.0, 2.5], [5.8, 4.0]]
    w = world_of(room(litter={"positions": start}))
    assert w.near_wall_ids(0.3).tolist() == [0, 1, 3]
    assert w.count_far_from_walls([0, 1, 3]) == 0
    w.litter.bodies[0].position = (1.0, 2.0)  # as if Flo swept it off the wall
    w.step()
    assert w.count_far_from_walls([0, 1, 3]) == 1
    assert w.count_far_from_walls([0, 1, 3], distance=1.1) == 0
    w.collect([0])
    assert w.count_far_from_walls([0, 1, 3]) == 0


def test_litter_a_robot_holds_is_no_pile_and_not_left_anywhere():
    """A scoop's load (here: a holder flagging everything within 0.1 m of (1.05, 2.5)) is
    neither a pile nor counted far from the walls; it stays on the floor in the books."""
    held_cluster = hex_cluster((1.05, 2.5), 6)
    other = hex_cluster((3.0, 2.5), 6)
    w, piles = piles_of(held_cluster, other)
    assert [p.count for p in piles] == [6, 6]
    assert w.count_far_from_walls(range(12), 0.5) == 12
    w.hold_litter(lambda pos: np.hypot(pos[:, 0] - 1.05, pos[:, 1] - 2.5) < 0.1)
    assert [p.member_ids for p in w.piles()] == [tuple(range(6, 12))]
    assert w.held_count() == 6
    assert w.count_far_from_walls(range(12), 0.5) == 6
    assert w.accounting() == {"initial": 12, "collected": 0, "in_piles": 6, "on_floor": 6,
                              "lost": 0}
