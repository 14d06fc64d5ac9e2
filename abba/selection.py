"""Selection of the active competence module (CM) (spec section 5).

Among ready CMs with A >= threshold the one with the highest activation becomes (or
stays) active, ties to the CM declared first, and the threshold returns to theta. If
none reaches the threshold, the threshold drops by 10% and nothing new is selected: the
CM active before stays active while it is still ready. A reflex CM is active regardless
of activation while its reflex literal is true and it is ready.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

THRESHOLD_DECAY = 0.9


@dataclass(frozen=True, slots=True)
class Selection:
    active: int          # -1 for none
    threshold: float     # in force after this step
    selected: bool       # a CM was chosen this step (by threshold or as a reflex)
    by_reflex: bool


def select(activation: np.ndarray, ready: np.ndarray, selectable: np.ndarray,
           reflex_fires: np.ndarray | None, threshold: float, theta: float,
           active: int) -> Selection:
    """Choose this step's active CM; `selectable` excludes CMs in their refractory period,
    `reflex_fires` (None: no reflex CMs) marks ready reflex CMs whose literal is true."""
    if reflex_fires is not None:
        first = int(np.argmax(reflex_fires & selectable))       # the first declared, if any
        if reflex_fires[first] and selectable[first]:
            return Selection(first, threshold, True, True)
    candidates = ready & selectable & (activation >= threshold)
    # activations are >= 0, so -1 marks the non-candidates; argmax takes the first on ties
    best = int(np.argmax(np.where(candidates, activation, -1.0)))
    if candidates[best]:
        return Selection(best, theta, True, False)
    keeps = active >= 0 and bool(ready[active])
    return Selection(active if keeps else -1, threshold * THRESHOLD_DECAY, False, False)
