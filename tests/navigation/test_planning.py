"""Path planning is spreading activation (spec section 7), on a location graph without a
world: the shortest chain wins, a blocked Forward fails and the next chain takes over,
a one-link Follow beats a two-link Forward chain."""

from __future__ import annotations

import networkx as nx
import numpy as np

from tests.navigation.grid import grid_map, travel


def test_routes_are_shortest_paths_on_a_grid():
    grid = grid_map(8, 6)
    rng = np.random.default_rng(1)
    shortest = reached = 0
    for _ in range(20):
        s, t = rng.choice(len(grid.names), 2, replace=False)
        route, _ = travel(grid, grid.names[s], grid.names[t])
        reached += route[-1] == grid.names[t]
        hops = nx.shortest_path_length(grid.graph, grid.names[s], grid.names[t])
        shortest += len(route) - 1 <= 1.1 * hops
    assert reached == 20
    assert shortest >= 18


def test_blocked_forward_fails_and_the_primed_detour_takes_over():
    grid = grid_map(3, 2)          # L0 L1 L2 / L3 L4 L5
    direct = grid.graph.edges["At:L0", "At:L1"]["cm"]
    grid.blocked.add(direct)
    route, failures = travel(grid, "At:L0", "At:L2")
    # the failed Forward is refractory for 1 s (20 steps), then tried once more; after
    # its second failure it is under the correlation threshold and the next chain,
    # already primed, takes over
    assert failures == [direct, direct]
    assert route[-1] == "At:L2"
    assert route[1] == "At:L3"       # round the block: L0 -> L3 -> L4 -> ...
    # two samples with L1 still false (Rf), one per failed run; prior N0 = 4 at corr 1
    # is Bt = 4, and N/(N+1) decays
    bt, rf = 3.2 * 4.2 / 5.2, 4.2 / 5.2 + 1.0
    expected = (2 * bt - rf) / (2 * (bt + rf))
    assert abs(grid.network.correlation(direct, "At:L1") - expected) < 1e-12
    assert expected < grid.network.params.correlation_threshold


def test_one_follow_link_beats_a_two_link_forward_chain():
    grid = grid_map(3, 1)          # L0 -> L1 -> L2 by Forward
    follow = grid.registry.learn_move("Follow", "At:L0", "At:L2")
    grid.graph.add_edge("At:L0", "At:L2", cm=follow.name)
    route, _ = travel(grid, "At:L0", "At:L2")
    assert route == ["At:L0", "At:L2"]
