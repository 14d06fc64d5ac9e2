"""The navigator's learnt graph, arrival, labels, instance learning only between
confident locations, the reconnection of a removed neighbour Forward, and an instance's
latched start and protected active run."""

from __future__ import annotations

import numpy as np
import pytest

from abba import Network
from abba.spec import NetworkSpec, Params
from navigation.instances import NAVIGATING, InstanceRegistry
from navigation.navigator import Navigator, NavigatorConfig
from navigation.state import StateLayout


def _track(spacing: float = 0.0, **kw) -> Navigator:
    """A 3 m track along x (40 samples): locations L0 (x ~0.7) and L1 (x ~2.3), a
    neighbour Forward each way; the robot ends at x = 3 in L1."""
    net = Network(NetworkSpec(params=Params(), conditions=()))
    nav = Navigator(net, StateLayout(), np.random.default_rng(0),
                    NavigatorConfig(sample_spacing_m=spacing, **kw))
    for x in np.linspace(0, 3, 40):
        nav.observe(x, 0.0, 0.0, (), None)
    assert nav.locations.names == ["At:L0", "At:L1"]
    assert sorted(nav.registry.instances) == ["Forward@L0>L1", "Forward@L1>L0"]
    return nav


def test_the_graph_keeps_the_better_correlated_of_two_parallel_instances():
    nav = _track()
    follow = nav.registry.learn_move("Follow", "At:L0", "At:L1", prior=0.5)
    assert nav.network.correlation(follow.name, "At:L1") == pytest.approx(0.5)
    edge = nav.graph().edges["At:L0", "At:L1"]
    assert edge["cm"] == "Forward@L0>L1" and edge["correlation"] == 1.0


def test_at_goal_needs_the_goal_location_clearly_true():
    nav = _track()
    nav.set_goal("At:L1")
    assert nav.current == "At:L1" and nav.current_confidence > 0.5 and nav.at_goal()
    nav.current_confidence = 0.45
    assert not nav.at_goal()


def test_a_label_remembers_where_odometry_was():
    nav = _track()
    assert nav.label_current("L") == "At:L1"
    assert nav.label_points["L"] == pytest.approx((3.0, 0.0))


def test_a_run_ending_in_an_unsure_location_leaves_no_instance():
    nav = _track()
    nav.current, nav.current_confidence = "At:L0", 0.9
    nav.cm_started("Follow")
    nav.current, nav.current_confidence = "At:L1", 0.45        # on the border
    assert nav.cm_ended("Follow") is None and "Follow@L0>L1" not in nav.registry
    nav.current, nav.current_confidence = "At:L0", 0.45
    nav.cm_started("Follow")                                   # an unsure start
    nav.current, nav.current_confidence = "At:L1", 0.9
    assert nav.cm_ended("Follow") is None and "Follow@L0>L1" not in nav.registry
    nav.current, nav.current_confidence = "At:L0", 0.9
    nav.cm_started("Follow")
    nav.current, nav.current_confidence = "At:L1", 0.9
    assert nav.cm_ended("Follow").name == "Follow@L0>L1"


def _fail_until_removed(nav: Navigator, name: str) -> None:
    net = nav.network
    conf = {n: 0.0 for n in nav.locations.names} | {"At:L0": 1.0, NAVIGATING: 1.0}
    for _ in range(2):                          # prior N0 = 4: two failures remove it
        for _ in range(400):
            if net.step(conf).active == name:
                break
        net.finish(name, success=False)
        net.step(conf)
        nav.cm_ended(name)
        nav.after_step()
    assert name not in net.modules


def test_a_removed_neighbour_forward_is_made_again_after_reconnect_after_m():
    nav = _track(spacing=0.05, reconnect_after_m=1.0)
    name = "Forward@L0>L1"
    _fail_until_removed(nav, name)              # removed at 40 samples x 0.05 m = 2.0 m
    x = 3.0
    while name not in nav.network.modules and x < 8.0:
        x += 0.077                              # new ground: the map grows
        nav.observe(x, 0.0, 0.0, (), None)
        if name in nav.network.modules:
            assert nav.sample_count * 0.05 >= 3.0 - 1e-9   # not before 1 m more travel
    assert name in nav.network.modules and name in nav.registry


def _one_instance():
    net = Network(NetworkSpec(params=Params(), conditions=("At:A", "At:B", NAVIGATING)))
    registry = InstanceRegistry(net)
    inst = registry.learn_move("Forward", "At:A", "At:B")
    return net, registry, inst


def test_an_instance_needs_its_start_only_when_it_starts():
    net, _, inst = _one_instance()
    conf = {"At:A": 1.0, "At:B": 0.0, NAVIGATING: 1.0}
    for _ in range(200):
        if net.step(conf).active == inst.name:
            break
    assert net.active == inst.name
    left = {"At:A": 0.0, "At:B": 0.0, NAVIGATING: 1.0}     # the robot has left A
    for _ in range(5):
        assert net.step(left).active == inst.name
    assert net.step({**left, NAVIGATING: 0.0}).active is None   # Navigating must hold


def test_a_running_instance_is_not_pruned_until_it_stops():
    net, registry, inst = _one_instance()
    conf = {"At:A": 1.0, "At:B": 0.0, NAVIGATING: 1.0}
    for _ in range(2):
        for _ in range(200):
            if net.step(conf).active == inst.name:
                break
        net.finish(inst.name, success=False)
        net.step(conf)
    assert net.correlation(inst.name, "At:B") < net.params.correlation_threshold
    for _ in range(400):                             # selected again on its situation
        if net.step(conf).active == inst.name:
            break
    assert net.active == inst.name
    assert not registry.prune(inst.name) and inst.name in net.modules
    net.finish(inst.name, success=False)
    net.step(conf)
    assert registry.prune(inst.name)
