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


def situation_weights(pre: PreconditionIndex, entry_scale: np.ndarray,
                      literal_true: np.ndarray, phi: float) -> np.ndarray:
    """Rule 1's weight per precondition entry: phi / n_l / |pre(s)| where l is true, else 0."""
    return entry_scale * (phi * literal_true[pre.pre_lit])


def situation(pre: PreconditionIndex, weights: np.ndarray, literal_confidence: np.ndarray,
              n_cms: int) -> np.ndarray:
    """Rule 1, activation by the situation: for each true literal l and each CM s with l in
    pre(s): s += C(l) * phi / n_l / |pre(s)|, n_l = number of CMs with l in their
    preconditions (`weights` from `situation_weights`)."""
    return np.bincount(pre.pre_cm, weights=literal_confidence[pre.pre_lit] * weights,
                       minlength=n_cms)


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


def successor_weights(links: Links, literal_true: np.ndarray, ready: np.ndarray, active: int,
                      forward_coef: np.ndarray, phi_over_gamma: float) -> np.ndarray:
    """Rule 4's weight per successor link p -> s: (phi/gamma) * W / n_pl / S(s) where p is
    ready or active and l is false, else 0 (`forward_coef` holds W / n_pl / S(s))."""
    src = links.succ_src
    sends = (ready[src] | (src == active)) & ~literal_true[links.succ_lit]
    return forward_coef * (phi_over_gamma * sends)


def successors(links: Links, weights: np.ndarray, activation: np.ndarray, n_cms: int) -> np.ndarray:
    """Rule 4, activation of successors: a ready or active CM p sends along each successor
    link p -> s whose literal l is false: s += A(p) * (phi/gamma) * W / n_pl / S(s)."""
    return np.bincount(links.succ_dst, weights=activation[links.succ_src] * weights,
                       minlength=n_cms)


def predecessor_weights(links: Links, literal_true: np.ndarray, active: int,
                        backward_coef: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Rule 5's weight per predecessor link s -> p: W / n_sl / D(p) where s is not active
    and l is false, else 0 (`backward_coef` holds W / n_sl)."""
    sends = (links.succ_dst != active) & ~literal_true[links.succ_lit]
    return backward_coef * sends / d[links.succ_src]


def predecessors(links: Links, weights: np.ndarray, activation: np.ndarray,
                 n_cms: int) -> np.ndarray:
    """Rule 5, activation of predecessors: a CM s that is not active sends along each
    predecessor link s -> p whose literal l is false: p += A(s) * W / n_sl / D(p)."""
    return np.bincount(links.succ_src, weights=activation[links.succ_dst] * weights,
                       minlength=n_cms)


def conflictor_weights(links: Links, literal_true: np.ndarray, conflict_coef: np.ndarray,
                       e: np.ndarray, delta_over_gamma: float) -> tuple[np.ndarray, np.ndarray | None]:
    """Rule 6's weight per conflictor link x -> y: (delta/gamma) * W / n_xl / E(y) where l
    is true, else 0; and which of those links have a reverse link y -> x through a true
    literal (None when none has), for the mutual-conflict test that needs activations."""
    true = literal_true[links.conf_lit]
    weights = conflict_coef * (delta_over_gamma * true) / e[links.conf_dst]
    mutual = None
    if len(links.conf_rev_owner):
        reverse_true = np.bincount(links.conf_rev_owner, weights=true[links.conf_rev_index],
                                   minlength=len(true)) > 0
        mutual = reverse_true & true
        if not mutual.any():
            mutual = None
    return weights, mutual


def conflictors(links: Links, weights: np.ndarray, mutual: np.ndarray | None,
                activation: np.ndarray, n_cms: int) -> np.ndarray:
    """Rule 6, inhibition of conflictors: a CM x sends along each conflictor link x -> y
    whose literal l is true: y -= A(x) * (delta/gamma) * W / n_xl / E(y), unless y also
    has a conflictor link to x through a true literal and A(y) > A(x)."""
    x, y = links.conf_src, links.conf_dst
    a_x = activation[x]
    if mutual is not None:
        weights = weights * ~(mutual & (activation[y] > a_x))   # the stronger side wins
    return -np.bincount(y, weights=a_x * weights, minlength=n_cms)


@dataclass(frozen=True, slots=True)
class SpreadPlan:
    """The part of a step's six rules that depends on truth, readiness, the active CM, the
    goals and the links, but not on activations or confidence values. ABBA's truths change
    far less often than its activations, so a plan is reused over many steps."""

    ready: np.ndarray
    situation: np.ndarray          # rule 1 weight per precondition entry
    goals: np.ndarray              # rule 2 input per CM
    protection: np.ndarray         # rule 3 input per CM
    successors: np.ndarray         # rule 4 weight per successor link
    predecessors: np.ndarray       # rule 5 weight per predecessor link
    conflictors: np.ndarray        # rule 6 weight per conflictor link
    mutual: np.ndarray | None      # conflictor links in a true mutual conflict


def apply_plan(plan: SpreadPlan, pre: PreconditionIndex, links: Links, activation: np.ndarray,
               literal_confidence: np.ndarray) -> np.ndarray:
    """The six rules' inputs (one row each) for these activations and confidences."""
    n = len(activation)
    out = np.empty((6, n))
    out[0] = situation(pre, plan.situation, literal_confidence, n)
    out[1] = plan.goals
    out[2] = plan.protection
    out[3] = successors(links, plan.successors, activation, n)
    out[4] = predecessors(links, plan.predecessors, activation, n)
    out[5] = conflictors(links, plan.conflictors, plan.mutual, activation, n)
    return out
