"""Correlation learning (spec section 2) on a scripted sequence of activations."""

from __future__ import annotations

import pytest

from abba import Network

SPEC = {
    "params": {"prior_strength": 4},
    "conditions": ["go", "x", "y", "z"],
    # M is a reflex on `go`: it becomes active when go turns true and is deactivated when
    # go turns false, so the script controls exactly when samples are taken.
    "modules": [{"name": "M", "preconditions": ["go"], "reflex": "go",
                 "correlations": {"x": 0.5, "z": -0.3}, "fixed": ["z"]},
                {"name": "N", "preconditions": ["not go"], "correlations": {"x": -0.25}}],
}


def test_priors_become_pseudo_counts():
    n = Network.from_dict(SPEC)
    # w = 0.5, N0 = 4: Bt = 2, Rt = Rf = 1  -> corr = (4 + 1)/8 - 1/8 = 0.5
    assert n.correlation("M", "x") == pytest.approx(0.5, abs=1e-12)
    # w = -0.25: Bf = 1, Rt = Rf = 1.5 -> corr = 1.5/8 - (2 + 1.5)/8 = -0.25
    assert n.correlation("N", "x") == pytest.approx(-0.25, abs=1e-12)
    assert n.correlation("M", "y") == 0.0
    assert n.correlation("M", "z") == -0.3


def test_scripted_samples_give_the_spec_counts():
    n = Network.from_dict(SPEC)
    assert n.step({"go": 1, "x": 0, "y": 1}).active == "M"     # record go T, x F, y T
    n.step({"go": 0, "x": 1, "y": 1})                          # sample: go T->F, x F->T, y T->T
    # go: counts 0 -> Bf = 1: corr = 0 - 2/2 = -1
    assert n.correlation("M", "go") == pytest.approx(-1.0, abs=1e-12)
    # x: prior [Bt, Bf, Rt, Rf] = [2, 0, 1, 1], N = 4, decay 4/5 -> [1.6, 0, .8, .8], +Bt
    #    -> [2.6, 0, .8, .8], N = 4.2: corr = (5.2 + .8)/8.4 - .8/8.4 = 5.2/8.4
    assert n.correlation("M", "x") == pytest.approx(5.2 / 8.4, abs=1e-12)
    # y: Rt = 1: corr = 1/2 (a CM that only left y true scores exactly 0.5)
    assert n.correlation("M", "y") == pytest.approx(0.5, abs=1e-12)

    assert n.step({"go": 1, "x": 1, "y": 0}).active == "M"     # record go T, x T, y F
    n.step({"go": 0, "x": 0, "y": 0})                          # sample: go T->F, x T->F, y F->F
    # go: [0, 1, 0, 0], N = 1, decay 1/2 -> Bf .5, +Bf -> 1.5: corr = -3/3 = -1
    assert n.correlation("M", "go") == pytest.approx(-1.0, abs=1e-12)
    # x: N = 4.2, decay 4.2/5.2: [2.1, 0, .646154, .646154], +Bf -> Bf = 1
    bt, rt = 2.6 * 4.2 / 5.2, 0.8 * 4.2 / 5.2
    total = bt + 1 + 2 * rt
    assert n.correlation("M", "x") == pytest.approx((2 * bt + rt) / (2 * total)
                                                   - (2 * 1 + rt) / (2 * total), abs=1e-12)
    assert n.correlation("M", "x") == pytest.approx(2.2 / 4.392307692307692 / 2, abs=1e-12)
    # y: [0, 0, 1, 0] -> decay 1/2 -> Rt .5, +Rf: corr = .5/3 - 1/3 = -1/6
    assert n.correlation("M", "y") == pytest.approx(-1 / 6, abs=1e-12)
    # z is fixed: never learned
    assert n.correlation("M", "z") == -0.3
    # N never reached the threshold, was never active, so it took no sample
    assert n.correlation("N", "x") == pytest.approx(-0.25, abs=1e-12)
    assert n.correlation("N", "go") == 0.0


def test_track_restricts_learning_to_listed_and_initialised_conditions():
    spec = {"conditions": ["go", "x", "y"],
            "modules": [{"name": "M", "preconditions": ["go"], "reflex": "go",
                         "track": ["y"], "correlations": {"x": 0.2}}]}
    n = Network.from_dict(spec)
    n.step({"go": 1})
    n.step({"go": 0, "x": 1, "y": 1})
    assert n.correlation("M", "go") == 0.0            # not tracked
    assert n.correlation("M", "y") == pytest.approx(1.0)   # F -> T, first sample
    assert n.correlation("M", "x") != pytest.approx(0.2)   # initialised, so tracked


def test_learned_correlations_create_and_remove_links():
    spec = {"conditions": ["go", "b"],
            "modules": [{"name": "M", "preconditions": ["go"], "reflex": "go"},
                        {"name": "S", "preconditions": ["b"]}]}
    n = Network.from_dict(spec)
    assert n.links() == []
    n.step({"go": 1, "b": 0})
    n.step({"go": 0, "b": 1})      # M made b true: corr(M, b) = 1 -> successor M -> S
    assert ("successor", "M", "S", "b", 1.0) in n.links()
    assert ("predecessor", "S", "M", "b", 1.0) in n.links()
    for _ in range(3):             # now M repeatedly makes b false
        n.step({"go": 1, "b": 1})
        n.step({"go": 0, "b": 0})
    assert n.correlation("M", "b") < -0.5
    assert ("conflictor", "S", "M", "b", pytest.approx(-n.correlation("M", "b"))) in n.links()
    assert not [lk for lk in n.links() if lk[0] == "successor"]
