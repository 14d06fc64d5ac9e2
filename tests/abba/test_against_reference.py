"""The vectorised engine against the per-link reference (tests/abba/reference.py) on
random networks: activations, active CM and threshold at every step, correlations and
the per-rule explanation, across every engine option."""

from __future__ import annotations

import numpy as np
import pytest

from abba import Network

from .random_networks import random_confidences, random_maes_spec, random_network_spec
from .reference import ReferenceNetwork

STEPS = 120


def run_both(spec: dict, rng: np.random.Generator) -> tuple[Network, ReferenceNetwork]:
    net, ref = Network.from_dict(spec), ReferenceNetwork(spec)
    state: dict = {}
    for t in range(STEPS):
        conf = random_confidences(rng, spec["conditions"], state)
        ra, racts, rth = ref.step(conf)
        r = net.step(conf)
        where = f"step {t}"
        assert r.active == ra, where
        assert r.threshold == pytest.approx(rth, rel=1e-9), where
        for m, v in racts.items():
            assert r.activations[m] == pytest.approx(v, rel=1e-9, abs=1e-9), f"{where} {m}"
        explained = net.explain()
        for m, parts in ref.last_inputs.items():
            for rule, v in parts.items():
                assert explained[m][rule] == pytest.approx(v, rel=1e-9, abs=1e-9), \
                    f"{where} {m} {rule}"
        if r.active is not None and rng.random() < 0.05:   # behaviours finish now and then
            net.finish(r.active, success=bool(rng.random() < 0.5))
            ref.finish(r.active)
    return net, ref


@pytest.mark.parametrize("seed", range(60))
def test_random_networks_agree(seed):
    rng = np.random.default_rng(seed)
    spec = random_network_spec(rng)
    net, ref = run_both(spec, rng)
    for m in spec["modules"]:
        for c in spec["conditions"]:
            assert net.correlation(m["name"], c) == pytest.approx(
                ref.corr_cond(m["name"], c), rel=1e-9, abs=1e-12), (m["name"], c)


@pytest.mark.parametrize("seed", range(20))
def test_random_maes1989_networks_agree(seed):
    rng = np.random.default_rng(10_000 + seed)
    run_both(random_maes_spec(rng), rng)
