"""Which goals act on which competence modules (CMs) in a step (spec section 4, rules 2-3).

A goal activates a CM (rule 2) while its literal is false and corr(CM, literal) > R; a
permanent goal inhibits a CM (rule 3) while its literal is true and corr < -R. The
pairs a goal can act through (the correlation pairs on its condition) change only with
the network's structure, so they are indexed once (`GoalIndex`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .links import Links
from .rules import GoalActions, goal_actions

_EMPTY = np.zeros(0, dtype=np.int64)
NO_GOAL_ACTIONS = GoalActions(_EMPTY, _EMPTY, _EMPTY, np.zeros(0), _EMPTY)


@dataclass(frozen=True, slots=True)
class GoalIndex:
    """For each goal, the correlation pairs on its condition."""

    goal: np.ndarray           # goal index per entry
    pair: np.ndarray           # correlation pair on the goal's condition
    cm: np.ndarray             # the pair's CM
    sign: np.ndarray           # -1 for a negated goal literal
    in_d: np.ndarray | None    # goal literal already among the CM's predecessor-link literals
    in_e: np.ndarray | None    # ... among its conflictor-link literals (None: goals share one)

    @classmethod
    def build(cls, goal_literal: np.ndarray, pair_cm: np.ndarray, pair_cond: np.ndarray,
              n_literals: int, links: Links) -> GoalIndex:
        goal_ix, pair_ix = [_EMPTY], [_EMPTY]
        for g, lit in enumerate(goal_literal):
            pairs = np.flatnonzero(pair_cond == lit // 2)
            goal_ix.append(np.full(len(pairs), g, dtype=np.int64))
            pair_ix.append(pairs)
        goal, pair = np.concatenate(goal_ix), np.concatenate(pair_ix)
        cm = pair_cm[pair]
        keys = cm * n_literals + goal_literal[goal]
        distinct = len(np.unique(keys)) == len(keys)
        return cls(goal, pair, cm, np.where(goal_literal[goal] % 2 == 1, -1.0, 1.0),
                   np.isin(keys, links.d_keys) if distinct else None,
                   np.isin(keys, links.e_keys) if distinct else None)


@dataclass(frozen=True, slots=True)
class GoalStep:
    activating: GoalActions          # rule 2
    inhibiting: GoalActions          # rule 3
    in_d: np.ndarray | None          # per activating action: literal already counted in D
    in_e: np.ndarray | None          # per inhibiting action: literal already counted in E


def goal_step(index: GoalIndex, corr: np.ndarray, goal_literal: np.ndarray,
              permanent: np.ndarray, retired: np.ndarray, literal_true: np.ndarray,
              threshold: float) -> GoalStep:
    """This step's goal actions from the current correlations and truths."""
    signed = corr[index.pair] * index.sign
    goal_true = literal_true[goal_literal]
    activating, inhibiting = NO_GOAL_ACTIONS, NO_GOAL_ACTIONS
    in_d = in_e = None
    pulling = ~retired & ~goal_true
    if pulling.any():
        wants = pulling[index.goal] & (signed > threshold)
        activating = goal_actions(wants, index.goal, index.cm, signed, goal_literal)
        in_d = None if index.in_d is None else index.in_d[wants]
    guarding = permanent & goal_true
    if guarding.any():
        guards = guarding[index.goal] & (signed < -threshold)
        inhibiting = goal_actions(guards, index.goal, index.cm, signed, goal_literal)
        in_e = None if index.in_e is None else index.in_e[guards]
    return GoalStep(activating, inhibiting, in_d, in_e)
