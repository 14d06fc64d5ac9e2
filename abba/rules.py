"""The six spreading rules of one step (spec section 4).

Each rule's weights (per precondition entry or per link) and the goals' inputs depend
on truths, readiness, the active CM, the goals and the links, not on activations: they
are worked out once per `SpreadPlan` (one function each here), and reused while those
stay. What runs every step, each weight times the activation or confidence it carries,
summed per CM, is `apply_plan` (compiled: `kernels.spread`). Denominators D, E, S are
computed once per plan (`union_count`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import kernels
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


def predecessor_weights(links: Links, literal_true: np.ndarray, active: int,
                        backward_coef: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Rule 5's weight per predecessor link s -> p: W / n_sl / D(p) where s is not active
    and l is false, else 0 (`backward_coef` holds W / n_sl)."""
    sends = (links.succ_dst != active) & ~literal_true[links.succ_lit]
    return backward_coef * sends / d[links.succ_src]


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
               literal_confidence: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The six rules' inputs (6, n: one row each) for these activations and confidences,
    and the activations they lead to, max(A + their sum, 0), before normalisation
    (`kernels.spread`, the rules' per-step arithmetic compiled)."""
    n = len(activation)
    inputs = np.empty((6, n))
    mutual = _NO_MUTUAL if plan.mutual is None else plan.mutual
    raised = kernels.spread(pre.pre_cm, pre.pre_lit, plan.situation, literal_confidence,
                            plan.goals, plan.protection, links.succ_src, links.succ_dst,
                            plan.successors, plan.predecessors, links.conf_src,
                            links.conf_dst, plan.conflictors, mutual, plan.mutual is not None,
                            activation, inputs)
    return inputs, raised


_NO_MUTUAL = np.zeros(0, dtype=bool)
