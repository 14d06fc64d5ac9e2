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
    net.finish("Follow")
    for _ in range(3):
        net.step({})           # nothing ready: the threshold decays, 45 to 45 * 0.9^3
    assert net.threshold == pytest.approx(net.params.theta * 0.9 ** 3)
    assert net.activation_array().sum() > 0
    learned = {m: net.correlations_of(m) for m in net.modules}
    net.reset_activations()
    assert not net.activation_array().any()
    assert net.threshold == net.params.theta
    assert net.active is None
    assert {m: net.correlations_of(m) for m in net.modules} == learned


@pytest.mark.parametrize("latched,expected", [([], [None, None, None]), (["a"], ["M", "M", "M"])])
def test_a_latched_cm_stays_active_when_its_precondition_turns_false(latched, expected):
    net = Network.from_dict({"params": {"theta": 5}, "conditions": ["a", "b"],
                             "modules": [{"name": "M", "preconditions": ["a", "b"],
                                          "latched": latched}]})
    assert net.step({"a": 1, "b": 1}).active == "M"
    assert [net.step({"a": 0}).active for _ in range(3)] == expected
    assert net.ready() == []                   # ready() is about preconditions alone
    # b is not latched: it must hold throughout
    assert net.step({"b": 0}).active is None
    net.step({"a": 1, "b": 1})
    if latched:
        net.finish("M")
        assert net.step({"a": 0, "b": 1}).active is None    # finished: the latch is gone


def test_a_latched_cm_gives_way_to_a_stronger_ready_one():
    net = Network.from_dict({"params": {"theta": 5}, "conditions": ["a"],
                             "modules": [{"name": "M", "preconditions": ["a"], "latched": ["a"]},
                                         {"name": "Idle", "preconditions": ["not a"]}]})
    assert net.step({"a": 1}).active == "M"
    # Step 1 left M at 40 (its situation input 20, normalised to mean pi = 20). `a` false:
    # Idle gets the situation input (phi / 1 / 1 = 20), M none. Step 2: 40 and 20,
    # normalised 26.67 and 13.33: M, latched, stays. Step 3: 26.67 and 33.33, normalised
    # 17.78 and 22.22: Idle is stronger and takes over.
    r = net.step({"a": 0})
    assert r.active == "M" and r.activations["M"] == pytest.approx(80 / 3)
    r = net.step({"a": 0})
    assert r.active == "Idle" and r.activations["Idle"] == pytest.approx(200 / 9)


def test_latched_round_trips_through_the_network_file_form():
    net = Network.from_dict({"conditions": ["a"],
                             "modules": [{"name": "M", "preconditions": ["a"], "latched": ["a"]},
                                         {"name": "N", "preconditions": ["a"]}]})
    back = Network.from_dict(net.to_dict())
    assert [[str(x) for x in back.module(m).latched] for m in ("M", "N")] == [["a"], []]
    assert "latched" not in net.to_dict()["modules"][1]


THREE = {"params": {"theta": 5}, "conditions": ["a", "b", "c", "done"],
         "modules": [{"name": "X", "preconditions": ["a"]},
                     {"name": "M", "preconditions": ["b"]},
                     {"name": "N", "preconditions": ["c"]}]}


def test_removing_a_module_declared_before_the_active_one_keeps_it_active():
    """Modules are renumbered when one goes (navigation removes instance modules at run
    time): the active index must follow, or N would become active in M's place."""
    from abba import Network
    net = Network.from_dict(THREE)
    assert net.step({"b": 1}).active == "M"
    net.remove_module("X")
    assert net.active == "M" and net.modules == ["M", "N"]


def test_a_pending_learning_sample_follows_its_module_when_one_before_it_goes():
    """M finishes, X goes, and the next step's confidences are M's sample: with done at
    1 after M ran the correlation is Bt = 1 (spec section 2), (2 * 1) / (2 * 1)."""
    from abba import Network
    net = Network.from_dict(THREE)
    assert net.step({"b": 1, "done": 0}).active == "M"
    net.finish("M")
    net.remove_module("X")
    net.step({"done": 1})
    assert net.correlation("M", "done") == 1.0
