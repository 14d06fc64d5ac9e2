"""The GWR map's neighbour update, habituation curve, node insertion point and edge
ageing, against hand-computed values."""

from __future__ import annotations

import numpy as np
import pytest

from navigation.som import GrowingSOM, GWRParams


def test_a_neighbour_moves_by_its_own_habituation_and_the_curve_has_the_1_05_term():
    som = GrowingSOM(np.array([1.0, 1.0]), GWRParams(insert_distance=10.0))
    som.learn(np.array([0.0, 0.0]))
    som.learn(np.array([4.0, 0.0]))
    som.learn(np.array([1.0, 0.0]))      # node 0 wins: 0.1; node 1 -> 3.97; h = 0.7, 0.9
    som.learn(np.array([3.0, 0.0]))      # node 1 wins (0.97 away), node 0 is its neighbour
    # winner: 3.97 + 0.1 * h1 (0.9) * (3 - 3.97); neighbour: 0.1 + 0.01 * h0 (0.7) * 2.9
    assert som.nodes[1, 0] == pytest.approx(3.97 - 0.1 * 0.9 * 0.97)
    assert som.nodes[0, 0] == pytest.approx(0.1 + 0.01 * 0.7 * 2.9)
    # h -> h + tau (1.05 (1 - h) - 1): winner 0.9 + 0.3 (1.05 * 0.1 - 1), neighbour
    # 0.7 + 0.1 (1.05 * 0.3 - 1); both 0.6315 (0.63 without the 1.05)
    assert som._habituation[1] == pytest.approx(0.9 + 0.3 * (1.05 * 0.1 - 1.0))
    assert som._habituation[0] == pytest.approx(0.7 + 0.1 * (1.05 * 0.3 - 1.0))


def test_a_far_sample_at_a_trained_node_inserts_a_node_half_way():
    som = GrowingSOM(np.array([1.0, 1.0]))            # insert_distance 1, threshold 0.3
    som.learn(np.array([0.0, 0.0]))
    som.learn(np.array([10.0, 0.0]))
    h = 1.0
    for _ in range(4):                                 # node 0 trained: h 0.7, 0.49, 0.35, 0.26
        assert som.learn(np.array([0.0, 0.0])) is None
        h += 0.3 * (1.05 * (1.0 - h) - 1.0)
    assert som._habituation[0] == pytest.approx(h) and h < 0.3
    assert som.learn(np.array([3.0, 0.0])) == 2        # 3 > 1 from a trained winner
    assert som.nodes[2].tolist() == pytest.approx([1.5, 0.0])   # half way: (0 + 3) / 2
    assert som.edges() == [(0, 2), (1, 2)]


def test_an_edge_older_than_max_edge_age_is_pruned():
    som = GrowingSOM(np.array([1.0, 1.0]), GWRParams(insert_distance=10.0, max_edge_age=2))
    som.learn(np.array([0.0, 0.0]))
    som.learn(np.array([4.0, 0.0]))                    # edge 0-1, age 0
    som.add_node(np.array([5.0, 0.0]))                 # node 2, no edge yet
    for k in range(3):
        som.learn(np.array([4.1, 0.0]))                # best 1, second 2: edge 1-2 renewed
        # node 1's other edge (to 0) ages by one each time: 1, 2, then 3 > 2: pruned
        assert som.edges() == ([(0, 1), (1, 2)] if k < 2 else [(1, 2)])
