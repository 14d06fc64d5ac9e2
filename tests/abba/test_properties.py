"""Properties of every step on random networks (hypothesis drives the seeds)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from abba import Network

from .random_networks import random_confidences, random_network_spec


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), steps=st.integers(1, 60))
def test_step_invariants(seed, steps):
    rng = np.random.default_rng(seed)
    spec = random_network_spec(rng)
    spec["params"]["reset_on_select"] = False
    net = Network.from_dict(spec)
    p = net.params
    state: dict = {}
    threshold = p.theta
    previous = None
    for _ in range(steps):
        conf = random_confidences(rng, spec["conditions"], state)
        r = net.step(conf)
        acts = np.array([r.activations[m] for m in net.modules])
        assert (acts >= 0).all()
        if acts.sum() > 0 and p.normalise == "always":
            assert acts.mean() == pytest.approx(p.pi)
        if p.normalise == "above":
            assert acts.mean() <= p.pi * (1 + 1e-12)
        ready = set(net.ready())
        if r.active is not None:
            assert r.active in ready
            reflex = net.module(r.active).reflex
            is_reflex = reflex is not None and net.is_true(reflex)
            persisting = r.active == previous and not r.selected
            if not is_reflex and not persisting:
                assert r.activations[r.active] >= threshold
                best = max(r.activations[m] for m in ready if r.activations[m] >= threshold)
                assert r.activations[r.active] == best
        if r.selected and not (r.active and net.module(r.active).reflex
                               and net.is_true(net.module(r.active).reflex)):
            assert r.threshold == p.theta
        elif not r.selected:
            assert r.threshold == pytest.approx(threshold * 0.9)
        threshold, previous = r.threshold, r.active
        for m in net.modules:
            for v in net.correlations_of(m).values():
                assert -1.0 <= v <= 1.0
