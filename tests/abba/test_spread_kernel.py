"""The compiled per-step arithmetic (`abba.kernels.spread`) against the rules' numpy
forms (`np.bincount` per rule, as the engine computed them before), to the bit, on the
plans of random networks stepped with random confidences."""

from __future__ import annotations

import numpy as np
import pytest

from abba import Network, kernels
from abba.rules import apply_plan

from .random_networks import random_confidences, random_network_spec


def _numpy_forms(plan, pre, links, activation, literal_conf):
    """Rules 1-6 as numpy expressions, and max(A + their sum, 0)."""
    n = len(activation)
    out = np.empty((6, n))
    out[0] = np.bincount(pre.pre_cm, weights=literal_conf[pre.pre_lit] * plan.situation,
                         minlength=n)
    out[1], out[2] = plan.goals, plan.protection
    out[3] = np.bincount(links.succ_dst, weights=activation[links.succ_src] * plan.successors,
                         minlength=n)
    out[4] = np.bincount(links.succ_src,
                         weights=activation[links.succ_dst] * plan.predecessors, minlength=n)
    x, y = links.conf_src, links.conf_dst
    weights = plan.conflictors
    if plan.mutual is not None:
        weights = weights * ~(plan.mutual & (activation[y] > activation[x]))
    out[5] = -np.bincount(y, weights=activation[x] * weights, minlength=n)
    return out, np.maximum(activation + out.sum(axis=0), 0.0)


@pytest.mark.parametrize("seed", range(30))
def test_spread_equals_the_numpy_forms_to_the_bit(seed):
    rng = np.random.default_rng(seed)
    spec = random_network_spec(rng)
    net = Network.from_dict(spec)
    state: dict = {}
    for _ in range(60):
        net.step(random_confidences(rng, spec["conditions"], state))
        _, lit_true, lit_conf = net._literal_state()
        plan = net._plan(lit_true)          # for the links as they are now
        # activations of every size, ties included (the mutual-conflict comparison)
        activation = rng.choice([0.0, 0.5, 1.0, 3.0, 17.25], size=len(net.modules)) \
            * rng.random(len(net.modules)) ** rng.integers(0, 2)
        links = net._current_links()
        want_inputs, want = _numpy_forms(plan, net._pre, links, activation, lit_conf)
        inputs, got = apply_plan(plan, net._pre, links, activation, lit_conf)
        np.testing.assert_array_equal(inputs, want_inputs)
        np.testing.assert_array_equal(got, want)


def test_some_random_plans_have_mutual_conflicts():
    """The comparison above covers the mutual-conflict branch."""
    seen = 0
    for seed in range(30):
        rng = np.random.default_rng(seed)
        spec = random_network_spec(rng)
        net = Network.from_dict(spec)
        state: dict = {}
        for _ in range(60):
            net.step(random_confidences(rng, spec["conditions"], state))
            seen += net._plan_cache.mutual is not None
    assert seen > 0


def test_spread_refuses_mismatched_shapes():
    z = np.zeros(0, dtype=np.int64)
    zf = np.zeros(0)
    with pytest.raises(ValueError, match="shapes disagree"):
        kernels.spread(z, z, zf, zf, np.zeros(3), np.zeros(3), z, z, zf, zf, z, z, zf,
                       np.zeros(0, dtype=bool), False, np.zeros(3), np.empty((6, 2)))


@pytest.mark.parametrize("seed", range(10))
def test_literal_state_and_goal_retirement(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 12))
    conf = rng.choice([0.0, 0.3, 0.5, 0.5000001, 0.9, 1.0], size=n)
    threshold = 0.5
    goal_lit = rng.integers(0, 2 * n, size=5)
    permanent = rng.random(5) < 0.4
    retired = rng.random(5) < 0.2
    before = retired.copy()
    truth, lit_true, lit_conf = kernels.literal_state(conf, threshold, goal_lit, permanent,
                                                      retired)
    np.testing.assert_array_equal(truth, conf > threshold)
    np.testing.assert_array_equal(lit_true[0::2], conf > threshold)
    np.testing.assert_array_equal(lit_true[1::2], ~(conf > threshold))
    np.testing.assert_array_equal(lit_conf[0::2], conf)
    np.testing.assert_array_equal(lit_conf[1::2], 1.0 - conf)
    np.testing.assert_array_equal(retired, before | (~permanent & lit_true[goal_lit]))


def _numpy_normalise(activation: np.ndarray, target: float, above_only: bool) -> np.ndarray:
    """The numpy form the engine used before `kernels.normalise`."""
    total = activation.sum()
    if total <= 0 or (above_only and total <= target):
        return activation
    return activation * (target / total)


@pytest.mark.parametrize("n", [0, 1, 7, 8, 9, 15, 16, 17, 127, 128, 129, 136, 255, 256, 1000,
                               1037, 10_000])
def test_pairwise_sum_is_numpy_sum_to_the_bit(n):
    """Values of widely different sizes, so that another order of the additions rounds
    otherwise (a sequential sum differs from numpy's for most of these sizes)."""
    rng = np.random.default_rng(n)
    a = rng.uniform(-1.0, 1.0, n) * 10.0 ** rng.integers(-3, 4, n)
    assert kernels.pairwise_sum(a, 0, n) == a.sum()
    if n > 20:
        sequential = 0.0
        for v in a.tolist():
            sequential += v
        assert sequential != a.sum()      # the data tell the orders apart
        assert kernels.pairwise_sum(a, 5, n - 9) == a[5:n - 4].sum()


@pytest.mark.parametrize("above_only", [False, True])
def test_normalise_equals_the_numpy_form(above_only):
    rng = np.random.default_rng(3)
    for n in (3, 12, 40, 200):
        for scale in (0.1, 1.0, 30.0):
            a = rng.uniform(0.0, 2.0, n) * scale
            target = 1.0 * n
            got = kernels.normalise(a, target, above_only)
            want = _numpy_normalise(a, target, above_only)
            assert np.array_equal(got, want)
            if not above_only or a.sum() > target:
                assert got.sum() == pytest.approx(target, rel=1e-12)
            else:
                assert got is a                 # below the target: left as it is
    zero = np.zeros(4)
    assert kernels.normalise(zero, 4.0, above_only) is zero
