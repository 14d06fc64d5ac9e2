"""The compiled selection (`abba.selection.select`) against its numpy form (as the engine
computed it before), on random activations, readiness, refractory periods and reflexes,
and by hand."""

from __future__ import annotations

import numpy as np
import pytest

from abba.selection import THRESHOLD_DECAY, select


def _numpy_select(activation, ready, refractory_until, step, reflex_lit, literal_true,
                  threshold, theta, active):
    selectable = refractory_until < step
    if (reflex_lit >= 0).any():
        fires = ready & literal_true[reflex_lit] & (reflex_lit >= 0)
        first = int(np.argmax(fires & selectable))
        if fires[first] and selectable[first]:
            return first, threshold, True, True
    candidates = ready & selectable & (activation >= threshold)
    best = int(np.argmax(np.where(candidates, activation, -1.0)))
    if candidates[best]:
        return best, theta, True, False
    keeps = active >= 0 and bool(ready[active])
    return (active if keeps else -1), threshold * THRESHOLD_DECAY, False, False


@pytest.mark.parametrize("seed", range(20))
def test_select_equals_its_numpy_form(seed):
    rng = np.random.default_rng(seed)
    for _ in range(200):
        n = int(rng.integers(1, 9))
        # few distinct values, so ties and activations at the threshold come up
        activation = rng.choice([0.0, 0.5, 1.0, 2.0, 3.0], size=n)
        ready = rng.random(n) < 0.6
        step = 10
        refractory_until = rng.integers(5, 15, size=n)
        reflex_lit = np.where(rng.random(n) < 0.2, rng.integers(0, 6, size=n), -1)
        literal_true = rng.random(6) < 0.5
        threshold = float(rng.choice([0.5, 1.0, 2.0]))
        active = int(rng.integers(-1, n))
        args = (activation, ready, refractory_until, step, reflex_lit, literal_true,
                threshold, 1.5, active)
        assert select(*args) == _numpy_select(*args)


def test_select_by_hand():
    act = np.array([1.0, 3.0, 3.0, 0.5])
    ready = np.array([True, True, True, True])
    free = np.zeros(4, dtype=np.int64)
    none = np.full(4, -1, dtype=np.int64)
    lits = np.zeros(2, dtype=bool)
    # the first of the two highest
    assert select(act, ready, free, 1, none, lits, 2.0, 1.5, -1) == (1, 1.5, True, False)
    # CM 1 in its refractory period: CM 2
    assert select(act, ready, np.array([0, 5, 0, 0]), 1, none, lits, 2.0, 1.5, -1) \
        == (2, 1.5, True, False)
    # none reaches the threshold: it decays, the ready active CM stays
    assert select(act, ready, free, 1, none, lits, 4.0, 1.5, 3) == (3, 4.0 * 0.9, False, False)
    # a reflex CM whose literal is true wins whatever its activation
    reflex = np.array([-1, -1, -1, 1])
    assert select(act, ready, free, 1, reflex, np.array([False, True]), 2.0, 1.5, -1) \
        == (3, 2.0, True, True)
    with pytest.raises(ValueError, match="shapes disagree"):
        select(act, ready[:3], free, 1, none, lits, 2.0, 1.5, -1)
