"""The six spreading rules of one step (spec section 4), one function each.

Every function returns the input each competence module (CM) receives from its rule,
computed from the activations at the start of the step; the caller adds them, clamps
and normalises. Denominators D, E, S are computed once per step (`denominators`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .links import Links, PreconditionIndex


@dataclass(frozen=True, slots=True)
class StepState:
    """What the rules read: activations at the start of the step and the current truth."""

    activation: np.ndarray          # A(m) before this step's inputs
    literal_true: np.ndarray        # per literal code 2c + negated
    literal_confidence: np.ndarray  # C(c) or 1 - C(c)
    ready: np.ndarray               # every precondition literal true
    active: int                     # the active CM at the start of the step, -1 for none


@dataclass(frozen=True, slots=True)
class GoalActions:
    """Which goal acts on which CM this step, with W (spec 4, rules 2 and 3)."""

    goal: np.ndarray      # goal index per action
    cm: np.ndarray
    literal: np.ndarray   # the goal's literal code
    weight: np.ndarray    # W = |corr(cm, goal literal)|
    per_goal: np.ndarray  # n_g: number of CMs each goal acts on


def goal_actions(hit: np.ndarray, goal_of_pair: np.ndarray, pair_cm: np.ndarray,
                 signed_corr: np.ndarray, goal_literal: np.ndarray) -> GoalActions:
    """The goal actions selected by `hit` among the goal pairs: rule 2 (corr > R while
    the goal literal is false) or rule 3 (corr < -R while a permanent goal's literal is
    true)."""
    goal = goal_of_pair[hit]
    return GoalActions(goal, pair_cm[hit], goal_literal[goal], np.abs(signed_corr[hit]),
                       np.bincount(goal, minlength=len(goal_literal)))


def union_count(struct_keys: np.ndarray, struct_count: np.ndarray, actions: GoalActions,
                n_literals: int, already_counted: np.ndarray | None = None) -> np.ndarray:
    """Distinct literals per CM among links (already counted) and acting goals, each once.

    `already_counted` (per action: its literal is among the CM's link literals), when the
    caller knows it and no two goals share a literal, saves the set union."""
    if len(actions.cm) == 0:
        return struct_count
    if already_counted is not None:
        new_cms = actions.cm[~already_counted]
        return struct_count + np.bincount(new_cms, minlength=len(struct_count))
    keys = np.unique(actions.cm * n_literals + actions.literal)
    pos = np.searchsorted(struct_keys, keys)
    pos[pos >= len(struct_keys)] = 0
    new = keys[struct_keys[pos] != keys] if len(struct_keys) else keys
    return struct_count + np.bincount(new // n_literals, minlength=len(struct_count))


def situation(pre: PreconditionIndex, entry_scale: np.ndarray, state: StepState,
              phi: float) -> np.ndarray:
    """Rule 1, activation by the situation: for each true literal l and each CM s with l in
    pre(s): s += C(l) * phi / n_l / |pre(s)|, n_l = number of CMs with l in their
    preconditions (`entry_scale` holds 1 / n_l / |pre(s)| per precondition entry)."""
    true = state.literal_true[pre.pre_lit]
    lits = pre.pre_lit[true]
    amount = state.literal_confidence[lits] * entry_scale[true] * phi
    return np.bincount(pre.pre_cm[true], weights=amount, minlength=pre.n_cms)


def goals(actions: GoalActions, d: np.ndarray, gamma: float, n_cms: int) -> np.ndarray:
    """Rule 2, activation by goals: while a goal's literal l is false, each CM m with
    corr(m, l) > R gets W * gamma / n_g / D(m)."""
    amount = actions.weight * gamma / actions.per_goal[actions.goal] / d[actions.cm]
    return np.bincount(actions.cm, weights=amount, minlength=n_cms)


def protection(actions: GoalActions, e: np.ndarray, delta: float, n_cms: int) -> np.ndarray:
    """Rule 3, permanent goals inhibit: while a permanent goal's literal l is true, each
    CM m with corr(m, l) < -R loses W * delta / n_g / E(m)."""
    amount = actions.weight * delta / actions.per_goal[actions.goal] / e[actions.cm]
    return -np.bincount(actions.cm, weights=amount, minlength=n_cms)


def successors(links: Links, state: StepState, forward_coef: np.ndarray, phi_over_gamma: float,
               n_cms: int) -> np.ndarray:
    """Rule 4, activation of successors: a ready or active CM p sends along each successor
    link p -> s whose literal l is false: s += A(p) * (phi/gamma) * W / n_pl / S(s)
    (`forward_coef` holds W / n_pl / S(s) per link)."""
    src = links.succ_src
    sends = (state.ready[src] | (src == state.active)) & ~state.literal_true[links.succ_lit]
    amount = state.activation[src] * forward_coef * sends
    return np.bincount(links.succ_dst, weights=amount, minlength=n_cms) * phi_over_gamma


def predecessors(links: Links, state: StepState, backward_coef: np.ndarray, d: np.ndarray,
                 n_cms: int) -> np.ndarray:
    """Rule 5, activation of predecessors: a CM s that is not active sends along each
    predecessor link s -> p whose literal l is false: p += A(s) * W / n_sl / D(p)
    (`backward_coef` holds W / n_sl per link)."""
    s, p = links.succ_dst, links.succ_src
    sends = (s != state.active) & ~state.literal_true[links.succ_lit]
    amount = state.activation[s] * backward_coef * sends / d[p]
    return np.bincount(p, weights=amount, minlength=n_cms)


def conflictors(links: Links, state: StepState, conflict_coef: np.ndarray, e: np.ndarray,
                delta_over_gamma: float, n_cms: int) -> np.ndarray:
    """Rule 6, inhibition of conflictors: a CM x sends along each conflictor link x -> y
    whose literal l is true: y -= A(x) * (delta/gamma) * W / n_xl / E(y), unless y also
    has a conflictor link to x through a true literal and A(y) > A(x)
    (`conflict_coef` holds W / n_xl per link)."""
    true = state.literal_true[links.conf_lit]
    a = state.activation
    x, y = links.conf_src, links.conf_dst
    sends = true
    if len(links.conf_rev_owner):
        reverse_true = np.bincount(links.conf_rev_owner, weights=true[links.conf_rev_index],
                                   minlength=len(x)) > 0
        sends = true & ~(reverse_true & (a[y] > a[x]))
    amount = a[x] * conflict_coef * sends / e[y]
    return np.bincount(y, weights=amount, minlength=n_cms) * -delta_over_gamma
