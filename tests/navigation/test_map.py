"""The growing SOM, location FDs, instances and labels, against hand-computed values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from abba import Network
from abba.spec import NetworkSpec, Params
from navigation.instances import NAVIGATING, InstanceRegistry
from navigation.locations import LocationMap
from navigation.navigator import Navigator, NavigatorConfig
from navigation.som import GrowingSOM, GWRParams
from navigation.state import StateLayout


def test_habituation_and_winner_update_by_hand():
    som = GrowingSOM(np.array([1.0, 1.0]), GWRParams(insert_distance=10.0))
    som.learn(np.array([0.0, 0.0]))
    som.learn(np.array([4.0, 0.0]))
    som.learn(np.array([1.0, 0.0]))         # winner node 0 (distance 1 < 10: no insert)
    # w_b += 0.1 * h_b * (x - w_b) with h_b = 1 -> 0.1; neighbour node 1 (edge) moves
    # 0.01 * 1 * (1 - 4) = -0.03
    assert som.nodes[0].tolist() == pytest.approx([0.1, 0.0])
    assert som.nodes[1].tolist() == pytest.approx([3.97, 0.0])
    # h -> h + tau (1.05 (1 - h) - 1): winner 1 - 0.3 = 0.7, neighbour 1 - 0.1 = 0.9
    assert som._habituation[:2].tolist() == pytest.approx([0.7, 0.9])


def test_grows_to_cover_the_floor_and_errors_fall_with_replay():
    rng = np.random.default_rng(3)
    layout = StateLayout()
    som = GrowingSOM(layout.weights())
    samples = np.array([layout.vector(x, y, 0.0) for x, y in rng.uniform(0, 4, (3000, 2))])
    som.train(samples[:500], rng)
    before = som.quantisation_error(samples)
    som.train(samples, rng, epochs=3)
    after = som.quantisation_error(samples)
    assert after < before
    assert after < 1.0                       # insert distance: one unit (0.35 m)
    assert som.topographic_error(samples) < 0.3
    assert 40 < som.size < 400               # 16 m^2 at about 0.35 m apart


def test_location_confidence_by_hand_and_hysteresis():
    layout = StateLayout(position_weight=1.0, heading_weight=0.0)
    som = GrowingSOM(layout.weights())
    som.add_node(layout.vector(0.0, 0.0, 0.0))
    som.add_node(layout.vector(2.0, 0.0, 0.0))
    locations = LocationMap(som, spacing_m=1.0)
    assert locations.assign_new_nodes() == ["At:L0", "At:L1"]
    conf, node = locations.confidences(layout.vector(0.5, 0.0, 0.0))
    # d1 = 0.5, d2 = 1.5: C(L0) = 1.5 / 2 = 0.75, C(L1) = 0.5 / 2 = 0.25
    assert conf.tolist() == pytest.approx([0.75, 0.25]) and node == 0
    # at x = 1.1 L1 is nearer (0.9 vs 1.1) but L0, the incumbent, counts 0.88
    conf, _ = locations.confidences(layout.vector(1.1, 0.0, 0.0), incumbent=0, hysteresis=0.2)
    assert conf[0] == pytest.approx(0.9 / 1.78)


def _nav_network() -> Network:
    return Network(NetworkSpec(params=Params(), conditions=("At:A", "At:B", NAVIGATING)))


def test_instance_is_learnt_and_pruned_after_two_failures():
    net = _nav_network()
    registry = InstanceRegistry(net)
    inst = registry.learn_move("Forward", "At:A", "At:B")
    assert inst.name == "Forward@A>B"
    assert registry.learn_move("Forward", "At:A", "At:B") is None
    assert [str(p) for p in net.module(inst.name).preconditions] == ["At:A", NAVIGATING]
    assert net.correlation(inst.name, "At:B") == 1.0
    conf = {"At:A": 1.0, "At:B": 0.0, NAVIGATING: 1.0}
    expected = [5.4 / 8.4]
    # second failure: Bt = 3.2 * 4.2/5.2, Rf = 4.2/5.2 + 1, N = 5.2 * 4.2/5.2 + 1 = 5.2
    bt, rf = 3.2 * 4.2 / 5.2, 4.2 / 5.2 + 1.0
    n = bt + rf
    expected.append(2 * bt / (2 * n) - rf / (2 * n))
    for value in expected:
        for _ in range(200):
            if net.step(conf).active == inst.name:
                break
        net.finish(inst.name, success=False)
        net.step(conf)
        assert net.correlation(inst.name, "At:B") == pytest.approx(value, abs=1e-12)
    assert registry.leaving("At:A") == 1 and registry.leaving("At:B") == 0
    assert registry.prune(inst.name)
    assert inst.name not in net.modules and registry.removed == 1
    assert registry.leaving("At:A") == 0 and registry.leaving(None) == 0


def test_labels_carry_a_rendezvous_to_each_robots_own_location():
    rng = np.random.default_rng(0)
    robots = []
    for offset in (0.0, 5.0):       # two maps in different odometry frames
        net = Network(NetworkSpec(params=Params(), conditions=()))
        nav = Navigator(net, StateLayout(), rng, NavigatorConfig(sample_spacing_m=0.0))
        for x in np.linspace(0, 3, 40):
            nav.observe(offset + x, 0.0, 0.0, (), None)
        robots.append(nav)
    flo, joh = robots
    flo_here, joh_here = flo.label_current("L"), joh.label_current("L")
    assert flo_here is not None and joh_here is not None
    for nav, here in ((flo, flo_here), (joh, joh_here)):
        assert nav.goal_for_label("L") == here
        assert [g.literal.condition for g, _ in nav.network.goals] == [here]
    with pytest.raises(KeyError):
        flo.goal_for_label("M")
    # each robot is in the last location (1 m spacing) of its own 3 m track, own frame
    assert math.isclose(flo.locations.centre(flo.locations.index(flo_here))[0], 3.0, abs_tol=1.0)
    assert math.isclose(joh.locations.centre(joh.locations.index(joh_here))[0], 8.0, abs_tol=1.0)


def test_a_node_the_som_moved_far_joins_the_nearest_location():
    layout = StateLayout(position_weight=1.0, heading_weight=0.0)
    som = GrowingSOM(layout.weights())
    for x in (0.0, 0.2, 3.0):
        som.add_node(layout.vector(x, 0.0, 0.0))
    locations = LocationMap(som, spacing_m=1.0)
    locations.assign_new_nodes()
    assert locations.node_location.tolist() == [0, 0, 1]
    som.move_node(1, layout.vector(3.5, 0.0, 0.0))      # L0's centre is now 1.75: 1.75 away
    assert locations.reassign_strays() == []
    assert locations.node_location.tolist() == [0, 1, 1]
    assert locations.centres()[1, 0] == pytest.approx(3.25)
    som.move_node(0, layout.vector(9.0, 0.0, 0.0))      # L0's last node: it stays
    assert locations.reassign_strays() == [] and locations.node_location[0] == 0
