"""Compiled arithmetic of one spreading step (numba): the literals' truths and
confidences (and the goals' retirement) the step starts from, and the part of spec
section 4 that runs every step once the step's plan (`rules.SpreadPlan`) is known.

A robot's network has a few dozen links, so numpy's per-call cost, not the arithmetic,
made up most of a step. These kernels do the same operations as the numpy expressions
they replaced, and `spread` the same sums, link by link in link order, as `np.bincount`
did, and `normalise` numpy's pairwise sum, so the results are the same to the bit
(tests/abba check them against the numpy forms). `NUMBA_DISABLE_JIT=1` runs them as
Python. The selection is compiled beside its rule, in `selection`.
"""

from __future__ import annotations

import numpy as np

from .jit import kernel
from .selection import select


@kernel
def spread(pre_cm: np.ndarray, pre_lit: np.ndarray, situation_w: np.ndarray,
           literal_conf: np.ndarray, goals: np.ndarray, protection: np.ndarray,
           succ_src: np.ndarray, succ_dst: np.ndarray, successor_w: np.ndarray,
           predecessor_w: np.ndarray, conf_src: np.ndarray, conf_dst: np.ndarray,
           conflictor_w: np.ndarray, mutual: np.ndarray, has_mutual: bool,
           activation: np.ndarray, inputs: np.ndarray) -> np.ndarray:
    """The six rules' inputs into `inputs` (6, n: one row per rule) from the activations
    A at the start of the step, and the new activations max(A + their sum, 0) (before
    normalisation). The plan's weights hold everything but A and the confidences C:

    1. situation: each precondition entry (literal l in pre(s)): s += C(l) * w;
    2, 3. goals and protection: the plan's inputs as they are;
    4. successors: each link p -> s: s += A(p) * w;
    5. predecessors: each link s -> p (the successor links reversed): p += A(s) * w;
    6. conflictors: each link x -> y: y -= A(x) * w, but not where the link is in a
       mutual conflict (`mutual`) and A(y) > A(x): the stronger side wins."""
    n = activation.shape[0]
    n_pre, n_succ, n_conf = pre_cm.shape[0], succ_src.shape[0], conf_src.shape[0]
    if (inputs.shape[0] != 6 or inputs.shape[1] != n or goals.shape[0] != n
            or protection.shape[0] != n or pre_lit.shape[0] != n_pre
            or situation_w.shape[0] != n_pre or succ_dst.shape[0] != n_succ
            or successor_w.shape[0] != n_succ or predecessor_w.shape[0] != n_succ
            or conf_dst.shape[0] != n_conf or conflictor_w.shape[0] != n_conf
            or (has_mutual and mutual.shape[0] != n_conf)):
        raise ValueError("spread: the arrays' shapes disagree")
    inputs[:, :] = 0.0
    for k in range(pre_cm.shape[0]):
        inputs[0, pre_cm[k]] += literal_conf[pre_lit[k]] * situation_w[k]
    inputs[1, :] = goals
    inputs[2, :] = protection
    for j in range(succ_src.shape[0]):
        inputs[3, succ_dst[j]] += activation[succ_src[j]] * successor_w[j]
    for j in range(succ_src.shape[0]):
        inputs[4, succ_src[j]] += activation[succ_dst[j]] * predecessor_w[j]
    for j in range(conf_src.shape[0]):
        a_x = activation[conf_src[j]]
        w = conflictor_w[j]
        if has_mutual and mutual[j] and activation[conf_dst[j]] > a_x:
            w = w * 0.0
        inputs[5, conf_dst[j]] += a_x * w
    out = np.empty(n)
    for i in range(n):
        inputs[5, i] = -inputs[5, i]
        total = inputs[0, i] + inputs[1, i] + inputs[2, i] + inputs[3, i] + inputs[4, i] \
            + inputs[5, i]
        out[i] = max(activation[i] + total, 0.0)
    return out


@kernel
def literal_state(confidence: np.ndarray, threshold: float, goal_lit: np.ndarray,
                  goal_permanent: np.ndarray, retired: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The conditions' truth (C > threshold), and per literal (condition c is literal
    2c, its negation 2c + 1) the truth and the confidence (C, 1 - C); and, in place,
    once-only goals (not `goal_permanent`) whose literal is true are `retired`."""
    n = confidence.shape[0]
    if goal_permanent.shape[0] != goal_lit.shape[0] or retired.shape[0] != goal_lit.shape[0]:
        raise ValueError("literal_state: the arrays' shapes disagree")
    truth = np.empty(n, dtype=np.bool_)
    lit_true = np.empty(2 * n, dtype=np.bool_)
    lit_conf = np.empty(2 * n)
    for c in range(n):
        v = confidence[c]
        t = v > threshold
        truth[c] = t
        lit_true[2 * c], lit_true[2 * c + 1] = t, not t
        lit_conf[2 * c], lit_conf[2 * c + 1] = v, 1.0 - v
    for g in range(goal_lit.shape[0]):
        if not goal_permanent[g] and lit_true[goal_lit[g]]:
            retired[g] = True
    return truth, lit_true, lit_conf


_WARM = False


@kernel
def _block_sum(a: np.ndarray, lo: int, n: int) -> float:
    """numpy's sum of a block of at most 128 values: sequential below 8, else eight
    running sums combined in pairs and the rest added after."""
    if n < 8:
        total = 0.0
        for i in range(lo, lo + n):
            total += a[i]
        return total
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    whole = n - n % 8
    while i < whole:
        j = lo + i
        r0 += a[j]
        r1 += a[j + 1]
        r2 += a[j + 2]
        r3 += a[j + 3]
        r4 += a[j + 4]
        r5 += a[j + 5]
        r6 += a[j + 6]
        r7 += a[j + 7]
        i += 8
    total = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        total += a[lo + i]
        i += 1
    return total


@kernel
def pairwise_sum(a: np.ndarray, lo: int, n: int) -> float:
    """The sum of a[lo:lo + n] in numpy's order (its pairwise summation: blocks of up to
    128 values, `_block_sum`, and above that the sum of the two halves, the first a
    multiple of 8 long), so it equals `a.sum()` to the bit. The halving runs on an
    explicit stack (numba's cached recursion crashes)."""
    if n <= 128:
        return _block_sum(a, lo, n)
    los, ns = np.empty(64, np.int64), np.empty(64, np.int64)
    state = np.zeros(64, np.int64)          # 0: new, 1: first half summed, 2: both
    values = np.empty(64)
    los[0], ns[0] = lo, n
    top, held = 0, 0
    while top >= 0:
        start, m = los[top], ns[top]
        if m <= 128:
            values[held] = _block_sum(a, start, m)
            held += 1
            top -= 1
            continue
        half = m // 2
        half -= half % 8
        if state[top] == 2:                 # both halves summed: combine them
            held -= 1
            values[held - 1] = values[held - 1] + values[held]
            top -= 1
            continue
        state[top] += 1
        first = state[top] == 1
        top += 1
        los[top] = start if first else start + half
        ns[top] = half if first else m - half
        state[top] = 0
    return values[0]


@kernel
def normalise(activation: np.ndarray, target: float, above_only: bool) -> np.ndarray:
    """Activations scaled so they sum to `target` (spec section 4, normalisation), or
    with `above_only` only scaled down to it; unchanged (the same array) when they sum
    to 0 or less. The sum is numpy's (`pairwise_sum`), so this equals the numpy form to
    the bit."""
    total = pairwise_sum(activation, 0, len(activation))
    if total <= 0.0 or (above_only and total <= target):
        return activation
    return activation * (target / total)


def warm_up() -> None:
    """Load (or compile) the kernels and `selection.select` for the argument types the
    engine passes, once per process: called when a network is built, so its first step
    does not pay for it."""
    global _WARM
    if _WARM:
        return
    index, weights, n = np.zeros(1, dtype=np.int64), np.zeros(1), np.zeros(2)
    spread(index, index, weights, n, n, n, index, index, weights, weights, index, index,
           weights, np.zeros(1, dtype=np.bool_), True, n, np.empty((6, 2)))
    flags = np.zeros(2, dtype=np.bool_)
    literal_state(n, 0.5, np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.bool_),
                  np.zeros(1, dtype=np.bool_))
    normalise(n, 1.0, False)
    select(n, flags, np.zeros(2, dtype=np.int64), 1, np.full(2, -1, dtype=np.int64), flags,
           0.5, 0.5, -1)
    _WARM = True
