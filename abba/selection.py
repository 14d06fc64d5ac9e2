"""Selection of the active competence module (CM) (spec section 5).

Among ready CMs with A >= threshold the one with the highest activation becomes (or
stays) active, ties to the CM declared first, and the threshold returns to theta. If
none reaches the threshold, the threshold drops by 10% and nothing new is selected: the
CM active before stays active while it is still ready. A reflex CM is active regardless
of activation while its reflex literal is true and it is ready.

Compiled (numba, `abba.jit`): a step's selection is a few comparisons per CM, which
numpy's per-call cost made several times dearer than the loop.
"""

from __future__ import annotations

import numpy as np

from .jit import kernel

THRESHOLD_DECAY = 0.9


@kernel
def select(activation: np.ndarray, ready: np.ndarray, refractory_until: np.ndarray,
           step: int, reflex_lit: np.ndarray, literal_true: np.ndarray, threshold: float,
           theta: float, active: int) -> tuple[int, float, bool, bool]:
    """This step's (active CM or -1, threshold in force after it, whether a CM was chosen
    this step (by threshold or as a reflex), whether as a reflex). A CM is selectable
    once its refractory period is over (`refractory_until` < `step`); `reflex_lit` holds
    each CM's reflex literal (-1: none)."""
    n = activation.shape[0]
    if (ready.shape[0] != n or refractory_until.shape[0] != n or reflex_lit.shape[0] != n
            or not -1 <= active < n):
        raise ValueError("select: the arrays' shapes disagree")
    # a ready, selectable reflex CM whose literal is true: the first declared
    for i in range(n):
        lit = reflex_lit[i]
        if lit >= 0 and ready[i] and literal_true[lit] and refractory_until[i] < step:
            return i, threshold, True, True
    # activations are >= 0: the first highest of the candidates
    best, best_a = -1, -1.0
    for i in range(n):
        a = activation[i]
        if ready[i] and refractory_until[i] < step and a >= threshold and a > best_a:
            best, best_a = i, a
    if best >= 0:
        return best, theta, True, False
    keeps = active >= 0 and ready[active]
    return (active if keeps else -1), threshold * THRESHOLD_DECAY, False, False
