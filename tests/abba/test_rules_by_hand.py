"""Each of the six spreading rules (spec section 4) on a network small enough to compute
its inputs by hand; the arithmetic is in the comments."""

from __future__ import annotations

import pytest

from abba import Network

BASE = {"pi": 20, "theta": 45, "phi": 20, "gamma": 70, "delta": 50,
        "correlation_threshold": 0.5, "confidence_threshold": 0.5}


def net(conditions, modules, goals=(), **params):
    return Network.from_dict({"params": {**BASE, **params}, "conditions": list(conditions),
                              "modules": list(modules), "goals": list(goals)})


def test_rule1_situation():
    n = net("ab", [{"name": "X", "preconditions": ["a", "b"]},
                   {"name": "Y", "preconditions": ["a"]},
                   {"name": "Z", "preconditions": ["not b"]}])
    r = n.step({"a": 0.9, "b": 0.2})
    ex = n.explain()
    # a true, n_a = 2 (X, Y):   X: 0.9 * 20 / 2 / |pre(X)|=2 = 4.5 ;  Y: 0.9 * 20 / 2 / 1 = 9
    # not b true, confidence 1 - 0.2 = 0.8, n = 1:  Z: 0.8 * 20 / 1 / 1 = 16
    assert ex["X"]["situation"] == pytest.approx(4.5)
    assert ex["Y"]["situation"] == pytest.approx(9.0)
    assert ex["Z"]["situation"] == pytest.approx(16.0)
    # normalised to mean 20 over 3 CMs: factor 60 / 29.5
    assert r.activations["Z"] == pytest.approx(16 * 60 / 29.5)
    # Z = 32.54 < theta = 45: nothing selected, threshold 45 * 0.9
    assert r.active is None and r.threshold == pytest.approx(40.5)


def test_rule2_goals_divide_by_goal_count_and_d():
    n = net(["g", "h", "a"], [
        {"name": "P", "preconditions": ["a"], "correlations": {"g": 0.8}},
        {"name": "Q", "preconditions": ["a"], "correlations": {"g": 0.6, "h": 0.9}},
    ], goals=[{"condition": "g", "kind": "once"}, {"condition": "h", "kind": "once"}])
    n.step({})
    ex = n.explain()
    # goal g (false) activates P and Q: n_g = 2; goal h activates Q only: n_g = 1
    # no predecessor links (a is the only precondition and nobody correlates with it):
    # D(P) = |{g}| = 1, D(Q) = |{g, h}| = 2
    # P: 0.8 * 70 / 2 / 1 = 28;  Q: 0.6 * 70 / 2 / 2 + 0.9 * 70 / 1 / 2 = 10.5 + 31.5 = 42
    assert ex["P"]["goals"] == pytest.approx(28.0)
    assert ex["Q"]["goals"] == pytest.approx(42.0)


def test_rule2_goal_and_predecessor_link_on_one_literal_count_once_in_d():
    n = net(["g"], [{"name": "S", "preconditions": ["g"]},
                    {"name": "P", "preconditions": [], "correlations": {"g": 0.8}}],
            goals=[{"condition": "g", "kind": "once"}])
    n.step({})
    # successor P -> S through g, and goal g activates P: D(P) = |{g} u {g}| = 1
    # P: 0.8 * 70 / 1 / 1 = 56 (it would be 28 if the literal were counted twice)
    assert n.explain()["P"]["goals"] == pytest.approx(56.0)
    assert ("successor", "P", "S", "g", pytest.approx(0.8)) in n.links()


def test_rule3_permanent_goal_inhibits_its_underminers():
    n = net(["g", "a"], [
        {"name": "U", "preconditions": ["a"], "correlations": {"g": -0.8}},
        {"name": "V", "preconditions": ["a"], "correlations": {"g": -0.6}},
        {"name": "W", "preconditions": ["a"], "correlations": {"g": 0.9}},
    ], goals=[{"condition": "g", "kind": "permanent"}])
    n.step({"g": 1.0})
    ex = n.explain()
    # g true: inhibits U, V (n_g = 2); E(U) = E(V) = |{g}| = 1 (no conflictor links)
    # U: -0.8 * 50 / 2 / 1 = -20;  V: -0.6 * 50 / 2 / 1 = -15;  W is not activated (g true)
    assert ex["U"]["protection"] == pytest.approx(-20.0)
    assert ex["V"]["protection"] == pytest.approx(-15.0)
    assert ex["W"]["protection"] == 0.0 and ex["W"]["goals"] == 0.0


def test_rule4_successors():
    n = net("ab", [{"name": "P", "preconditions": ["a"], "correlations": {"b": 0.8}},
                   {"name": "S", "preconditions": ["b"]}])
    r1 = n.step({"a": 1.0})
    # step 1: P gets 1 * 20 / 1 / 1 = 20; normalised to mean 20 over 2: P = 40, S = 0
    assert r1.activations["P"] == pytest.approx(40.0) and r1.active is None
    n.step({})
    # step 2: P ready, b false: S += A(P) * (phi/gamma) * W / n_pl / S(S)
    #         = 40 * (20/70) * 0.8 / 1 / 1 = 9.142857
    assert n.explain()["S"]["successors"] == pytest.approx(40 * 20 / 70 * 0.8)
    assert n.explain()["P"]["predecessors"] == 0.0   # A(S) was 0


def test_rule5_predecessors():
    n = net("abc", [{"name": "P", "preconditions": ["a"], "correlations": {"b": 0.8}},
                    {"name": "S", "preconditions": ["b"], "correlations": {"c": 0.9}}],
            goals=[{"condition": "c", "kind": "once"}])
    r1 = n.step({})
    # step 1: goal c activates S: 0.9 * 70 / 1 / D(S)=1 = 63; normalised: S = 40, P = 0
    assert r1.activations["S"] == pytest.approx(40.0)
    n.step({})
    ex = n.explain()
    # step 2: S not active, b false: P += A(S) * W / n_sl / D(P) = 40 * 0.8 / 1 / 1 = 32
    assert ex["P"]["predecessors"] == pytest.approx(32.0)
    assert ex["S"]["successors"] == 0.0              # P is neither ready nor active


def test_rule6_conflictors():
    n = net("ab", [{"name": "X", "preconditions": ["a"]},
                   {"name": "Y", "preconditions": ["b"], "correlations": {"a": -0.8}}])
    n.step({"a": 1.0, "b": 1.0})     # X = Y = 20 after step 1
    n.step({})
    # a true, conflictor X -> Y: Y -= A(X) * (delta/gamma) * W / n_xl / E(Y)
    #                              = 20 * (50/70) * 0.8 / 1 / 1 = 11.428571
    assert n.explain()["Y"]["conflictors"] == pytest.approx(-20 * 50 / 70 * 0.8)
    assert n.explain()["X"]["conflictors"] == 0.0


def test_rule6_stronger_side_of_a_mutual_conflict_wins():
    n = net("ab", [{"name": "X", "preconditions": ["a"], "correlations": {"b": -0.9}},
                   {"name": "Y", "preconditions": ["b"], "correlations": {"a": -0.8}}])
    n.step({"a": 1.0, "b": 0.6})
    # step 1: X 20, Y 0.6 * 20 = 12; normalised x 40/32: X = 25, Y = 15
    n.step({})
    ex = n.explain()
    # X -> Y (a true) and Y -> X (b true) both exist; A(Y) = 15 < A(X) = 25, so only X
    # inhibits: Y -= 25 * (50/70) * 0.8 / 1 / 1 = 14.285714; Y -> X is suppressed
    assert ex["Y"]["conflictors"] == pytest.approx(-25 * 50 / 70 * 0.8)
    assert ex["X"]["conflictors"] == 0.0


def test_explained_inputs_add_up_to_the_change_in_activation():
    n = net("ab", [{"name": "P", "preconditions": ["a"], "correlations": {"b": 0.8}},
                   {"name": "S", "preconditions": ["b"]}], normalise="above", pi=1000)
    a1 = n.step({"a": 1.0}).activations["S"]
    r = n.step({})
    # with normalise=above and a large pi nothing is rescaled, so A = A0 + sum(inputs)
    assert r.activations["S"] == pytest.approx(a1 + sum(n.explain()["S"].values()))
