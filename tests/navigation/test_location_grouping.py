"""Which nodes count as strays, and the running centre a stray leaves behind."""

from __future__ import annotations

import pytest

from navigation.locations import LocationMap
from navigation.som import GrowingSOM
from navigation.state import StateLayout

LAYOUT = StateLayout(position_weight=1.0, heading_weight=0.0)


def _map(xs):
    som = GrowingSOM(LAYOUT.weights())
    for x in xs:
        som.add_node(LAYOUT.vector(x, 0.0, 0.0))
    locations = LocationMap(som, spacing_m=1.0)
    locations.assign_new_nodes()
    return som, locations


def test_a_node_1_35_spacings_from_its_centre_is_no_stray():
    som, locations = _map((0.0, 0.2, 3.0))
    som.move_node(1, LAYOUT.vector(2.7, 0.0, 0.0))     # L0's centre 1.35: both nodes 1.35 off
    assert locations.reassign_strays() == []
    assert locations.node_location.tolist() == [0, 0, 1]  # within 1.5 spacings: kept


def test_a_stray_takes_its_share_out_of_the_centre_new_nodes_are_grouped_by():
    som, locations = _map((0.0, 0.8, 5.0))             # L0 = {0, 0.8}, L1 = {5}
    som.move_node(1, LAYOUT.vector(5.5, 0.0, 0.0))     # L0's centre 2.75: both stray
    assert locations.reassign_strays() == []
    assert locations.node_location.tolist() == [0, 1, 1]
    # L0 now holds the node at 0.0 alone: a new node 1.5 m away is beyond its spacing
    som.add_node(LAYOUT.vector(1.5, 0.0, 0.0))
    assert locations.assign_new_nodes() == ["At:L2"]


def test_the_winning_node_belongs_to_the_winning_location_on_a_border():
    """Nodes at 0 and 2 m, one location each; at 1.1 m with L0 the incumbent (hysteresis
    0.2: L0's 1.1 m counts as 0.88, against L1's 0.9) L0 wins, and the node returned is
    L0's, though L1's is nearer (0.9 m against 1.1): odometry corrections fuse with the
    winner's node. The nearest node of all was returned before."""
    _, locations = _map([0.0, 2.0])
    conf, node = locations.confidences(LAYOUT.vector(1.1, 0.0, 0.0), incumbent=0,
                                       hysteresis=0.2)
    assert conf.tolist() == pytest.approx([0.9 / 1.78, 0.88 / 1.78])
    assert node == 0 and locations.node_location[node] == 0
    conf, node = locations.confidences(LAYOUT.vector(1.1, 0.0, 0.0))
    assert conf.tolist() == pytest.approx([0.9 / 2.0, 1.1 / 2.0]) and node == 1
