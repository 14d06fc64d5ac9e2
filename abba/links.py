"""Derived activation links: successor, predecessor and conflictor (spec section 1).

With R the correlation threshold and corr(m, not c) = -corr(m, c):
  successor    p -> s  for every literal l in pre(s) with corr(p, l) > R;
  predecessor  s -> p  the reverse of every successor link;
  conflictor   x -> y  for every literal l in pre(x) with corr(y, l) < -R
                       (y tends to undo x's precondition, so x inhibits y).
Each link carries its defining literal l and its weight W = |corr|. No link joins a CM
to itself. The links are recomputed from whole arrays whenever correlations change, and
carry the structural counts the spreading rules divide by (spec section 4).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

EMPTY = np.zeros(0, dtype=np.int64)


def expand_ranges(starts: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Concatenate ranges [starts[i], starts[i] + counts[i]) without a Python loop."""
    total = int(counts.sum())
    if total == 0:
        return EMPTY
    ends = np.cumsum(counts)
    return np.repeat(starts - ends + counts, counts) + np.arange(total)


def group_sizes(keys: np.ndarray) -> np.ndarray:
    """For each element, how many elements share its key."""
    if len(keys) == 0:
        return EMPTY
    _, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
    return counts[inverse]


def distinct_per_owner(owner: np.ndarray, literal: np.ndarray, n_literals: int,
                       n_owners: int) -> tuple[np.ndarray, np.ndarray]:
    """Sorted unique keys owner*L+literal, and the number of distinct literals per owner."""
    keys = np.unique(owner * n_literals + literal)
    return keys, np.bincount(keys // n_literals, minlength=n_owners)


@dataclass(frozen=True, slots=True)
class PreconditionIndex:
    """Precondition links as arrays: entry e says literal pre_lit[e] is in pre(pre_cm[e])."""

    n_cms: int
    n_literals: int
    pre_cm: np.ndarray
    pre_lit: np.ndarray
    lit_cms: np.ndarray       # CMs sorted by literal ...
    lit_ptr: np.ndarray       # ... with CSR pointers per literal (length n_literals + 1)

    @classmethod
    def build(cls, n_cms: int, n_literals: int, pre_cm: np.ndarray,
              pre_lit: np.ndarray) -> PreconditionIndex:
        order = np.argsort(pre_lit, kind="stable")
        ptr = np.zeros(n_literals + 1, dtype=np.int64)
        np.cumsum(np.bincount(pre_lit, minlength=n_literals), out=ptr[1:])
        return cls(n_cms, n_literals, pre_cm, pre_lit, pre_cm[order], ptr)

    def cms_with(self, literals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For each literal, the CMs having it as precondition: (owner position, cm)."""
        starts = self.lit_ptr[literals]
        counts = self.lit_ptr[literals + 1] - starts
        owner = np.repeat(np.arange(len(literals)), counts)
        return owner, self.lit_cms[expand_ranges(starts, counts)]


@dataclass(frozen=True, slots=True)
class Links:
    """All derived links of a network at one moment, with their structural counts."""

    succ_src: np.ndarray
    succ_dst: np.ndarray
    succ_lit: np.ndarray
    succ_w: np.ndarray
    succ_n_src_lit: np.ndarray    # n_pl: successor links from src for lit (rule 4)
    succ_n_dst_lit: np.ndarray    # n_sl: predecessor links from dst for lit (rule 5)
    conf_src: np.ndarray
    conf_dst: np.ndarray
    conf_lit: np.ndarray
    conf_w: np.ndarray
    conf_n_src_lit: np.ndarray    # n_xl: conflictor links from src for lit (rule 6)
    conf_rev_owner: np.ndarray    # pairs (link i, link j) where j runs dst(i) -> src(i)
    conf_rev_index: np.ndarray
    d_keys: np.ndarray            # distinct (cm, literal) of predecessor links into cm
    d_struct: np.ndarray          # their count per CM (link part of D)
    e_keys: np.ndarray            # distinct (cm, literal) of conflictor links into cm
    e_struct: np.ndarray          # link part of E
    s_struct: np.ndarray          # S: distinct literals of successor links into cm


def derive_links(pre: PreconditionIndex, pair_cm: np.ndarray, pair_cond: np.ndarray,
                 corr: np.ndarray, threshold: float) -> Links:
    """Successor, predecessor and conflictor links from the correlations (spec section 1)."""
    m, n_lit = pre.n_cms, pre.n_literals
    strong = np.abs(corr) > threshold
    cm, cond, value = pair_cm[strong], pair_cond[strong], corr[strong]
    weight = np.abs(value)
    made_true = 2 * cond + (value < 0)      # the literal l with corr(cm, l) > R
    made_false = 2 * cond + (value > 0)     # the literal l with corr(cm, l) < -R

    # successor p -> s: l = made_true(p) in pre(s)
    owner, s = pre.cms_with(made_true)
    p = cm[owner]
    keep = p != s
    succ_src, succ_dst, succ_lit, succ_w = p[keep], s[keep], made_true[owner][keep], weight[owner][keep]

    # conflictor x -> y: l = made_false(y) in pre(x)
    owner, x = pre.cms_with(made_false)
    y = cm[owner]
    keep = x != y
    conf_src, conf_dst, conf_lit, conf_w = x[keep], y[keep], made_false[owner][keep], weight[owner][keep]

    rev_owner, rev_index = _reverse_pairs(conf_src, conf_dst, m)
    d_keys, d_struct = distinct_per_owner(succ_src, succ_lit, n_lit, m)
    e_keys, e_struct = distinct_per_owner(conf_dst, conf_lit, n_lit, m)
    _, s_struct = distinct_per_owner(succ_dst, succ_lit, n_lit, m)
    return Links(
        succ_src, succ_dst, succ_lit, succ_w,
        group_sizes(succ_src * n_lit + succ_lit), group_sizes(succ_dst * n_lit + succ_lit),
        conf_src, conf_dst, conf_lit, conf_w, group_sizes(conf_src * n_lit + conf_lit),
        rev_owner, rev_index, d_keys, d_struct, e_keys, e_struct, s_struct,
    )


def _reverse_pairs(src: np.ndarray, dst: np.ndarray, n_cms: int) -> tuple[np.ndarray, np.ndarray]:
    """All (i, j) with link j running dst[i] -> src[i]: the mutual conflicts of rule 6."""
    if len(src) == 0:
        return EMPTY, EMPTY
    key = src * n_cms + dst
    order = np.argsort(key, kind="stable")
    sorted_key = key[order]
    reverse = dst * n_cms + src
    lo = np.searchsorted(sorted_key, reverse, side="left")
    hi = np.searchsorted(sorted_key, reverse, side="right")
    counts = hi - lo
    owner = np.repeat(np.arange(len(src)), counts)
    return owner, order[expand_ranges(lo, counts)]
