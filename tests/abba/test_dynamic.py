"""Modules, conditions and goals added or removed while the network runs behave exactly
like a network built with them from the start."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from abba import Network

from .random_networks import random_confidences, random_network_spec


def trace(net: Network, rng: np.random.Generator, conditions: list[str], steps: int = 80):
    state: dict = {}
    out = []
    for _ in range(steps):
        r = net.step(random_confidences(rng, conditions, state))
        out.append((r.active, r.threshold, tuple(round(r.activations[m], 9) for m in net.modules)))
    return out


@pytest.mark.parametrize("seed", range(10))
def test_module_added_at_run_time_equals_one_declared(seed):
    rng = np.random.default_rng(seed)
    spec = random_network_spec(rng, options=False)
    last = spec["modules"][-1]
    partial = copy.deepcopy(spec)
    partial["modules"] = partial["modules"][:-1]
    grown = Network.from_dict(partial)
    grown.add_module(last)
    full = Network.from_dict(spec)
    assert grown.modules == full.modules
    assert trace(grown, np.random.default_rng(1), spec["conditions"]) == \
        trace(full, np.random.default_rng(1), spec["conditions"])


@pytest.mark.parametrize("seed", range(10))
def test_module_removed_at_run_time_equals_one_never_declared(seed):
    rng = np.random.default_rng(100 + seed)
    spec = random_network_spec(rng, options=False)
    extra = {"name": "extra", "preconditions": [spec["conditions"][0]],
             "correlations": {spec["conditions"][1]: 0.9}}
    with_extra = copy.deepcopy(spec)
    with_extra["modules"].insert(1, extra)
    shrunk = Network.from_dict(with_extra)
    shrunk.remove_module("extra")
    plain = Network.from_dict(spec)
    assert trace(shrunk, np.random.default_rng(2), spec["conditions"]) == \
        trace(plain, np.random.default_rng(2), spec["conditions"])


def test_condition_added_and_removed_at_run_time():
    net = Network.from_dict({"conditions": ["go"],
                             "modules": [{"name": "M", "preconditions": ["go"], "reflex": "go"}]})
    net.add_condition("here")
    net.add_module({"name": "F", "preconditions": ["here"], "correlations": {"go": 0.7}})
    assert net.conditions == ["go", "here"]
    net.step({"go": 1, "here": 0})
    net.step({"go": 0, "here": 1})             # M made `here` true
    assert net.correlation("M", "here") == 1.0
    assert ("successor", "M", "F", "here", 1.0) in net.links()
    with pytest.raises(ValueError, match="still used by module 'F'"):
        net.remove_condition("here")
    net.remove_module("F")
    net.remove_condition("here")
    assert net.conditions == ["go"] and net.links() == []


def test_goal_added_at_run_time_pulls_activation():
    net = Network.from_dict({"conditions": ["a", "g"],
                             "modules": [{"name": "M", "preconditions": ["a"],
                                          "correlations": {"g": 0.9}}]})
    net.step({})
    assert net.explain()["M"]["goals"] == 0.0
    net.add_goal("g", "once")
    net.step({})
    assert net.explain()["M"]["goals"] == pytest.approx(0.9 * 70)
    net.step({"g": 1.0})                       # achieved: the once-only goal retires
    net.step({"g": 0.0})
    assert net.explain()["M"]["goals"] == 0.0
    assert net.goals[0][1] is True


def test_finish_blocks_selection_for_the_refractory_period():
    net = Network.from_dict({"params": {"theta": 5, "dt": 0.01, "refractory_s": 0.05},
                             "conditions": ["a"],
                             "modules": [{"name": "M", "preconditions": ["a"]}]})
    assert net.step({"a": 1}).active == "M"
    net.finish("M", success=False)
    actives = [net.step({}).active for _ in range(6)]
    # refractory 0.05 s / 0.01 s = 5 steps not selectable, then selectable again
    assert actives == [None] * 5 + ["M"]


def test_finish_samples_with_the_next_confidences():
    net = Network.from_dict({"conditions": ["a", "done"],
                             "modules": [{"name": "M", "preconditions": ["a"]}],
                             "params": {"theta": 5}})
    assert net.step({"a": 1, "done": 0}).active == "M"
    net.finish("M", success=True)            # the behaviour made `done` true just now ...
    assert net.active is None
    assert net.correlation("M", "done") == 0.0
    net.step({"done": 1})                    # ... which the FDs report at the next step
    assert net.correlation("M", "done") == 1.0     # became true: Bt = 1


def test_reset_activations_forgets_spreading_but_not_learning():
    from abba import Network
    net = Network.from_yaml("robots/flo.yaml")
    for _ in range(5):
        net.step({"ObstacleOnLeft": 0.9, "Timer": 0.0})
    learned = {m: net.correlations_of(m) for m in net.modules}
    active = net.active
    assert net.activation_array().sum() > 0
    net.reset_activations()
    assert not net.activation_array().any()
    assert net.threshold == net.params.theta
    assert net.active == active
    assert {m: net.correlations_of(m) for m in net.modules} == learned
