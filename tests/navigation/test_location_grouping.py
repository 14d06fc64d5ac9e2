"""Which nodes count as strays, and the running centre a stray leaves behind."""

from __future__ import annotations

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
