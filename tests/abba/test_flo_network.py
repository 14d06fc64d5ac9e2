"""Flo's sweep-and-dump network (ABBA paper section 3.2, Figures 8 and 9)."""

from __future__ import annotations

from pathlib import Path

from abba import Network

FLO = Path(__file__).parents[2] / "robots" / "flo.yaml"


def kinds(net: Network, source: str, target: str) -> set[tuple[str, str]]:
    return {(k, lit) for k, s, t, lit, _ in net.links() if s == source and t == target}


def test_follow_and_dumplitter_feed_each_other_forward_through_the_timer():
    net = Network.from_yaml(FLO)
    assert ("successor", "Timer") in kinds(net, "Follow", "DumpLitter")
    assert ("successor", "not Timer") in kinds(net, "DumpLitter", "Follow")


def test_reverseturn_is_a_predecessor_of_follow():
    net = Network.from_yaml(FLO)
    assert ("successor", "ObstacleOnLeft") in kinds(net, "ReverseTurn", "Follow")
    assert ("predecessor", "ObstacleOnLeft") in kinds(net, "Follow", "ReverseTurn")


def test_follow_inhibits_dumplitter_through_obstacle_on_left():
    net = Network.from_yaml(FLO)
    assert ("conflictor", "ObstacleOnLeft") in kinds(net, "Follow", "DumpLitter")
    # among the paper's four CMs it is the only conflictor (FindWall, added for the lab,
    # inhibits those that bring a wall to the left, which undoes its `not ObstacleOnLeft`)
    paper = {"Follow", "DumpLitter", "ReverseTurn", "Stop"}
    assert [lk for lk in net.links() if lk[0] == "conflictor" and {lk[1], lk[2]} <= paper] == [
        ("conflictor", "Follow", "DumpLitter", "ObstacleOnLeft", 0.8)]


def test_stop_fires_as_a_reflex_on_fronthit():
    net = Network.from_yaml(FLO)
    r = net.step({"ObstacleOnLeft": 1.0, "FrontHit": 0.0})
    assert r.active != "Stop"
    r = net.step({"FrontHit": 0.9, "FrontBlocked": 1.0})
    assert r.active == "Stop"          # declared before ReverseTurn, the other reflex
    assert r.activations["Stop"] < r.threshold or r.activations["Stop"] < net.params.theta


def test_the_network_alternates_follow_and_dumplitter_with_the_timer():
    net = Network.from_yaml(FLO)
    seen = []
    for t in range(600):
        timer = 1.0 if (t // 100) % 2 else 0.0      # the timer expires every other second
        r = net.step({"ObstacleOnLeft": 1.0 if not timer else 0.0, "Timer": timer})
        if r.active and (not seen or seen[-1] != r.active):
            seen.append(r.active)
    assert seen[:4] == ["Follow", "DumpLitter", "Follow", "DumpLitter"]
