"""Correlation learning between competence modules (CMs) and conditions (spec section 2).

For every tracked (CM, condition) pair the store keeps four decayed counts: Bt (became
true), Bf (became false), Rt (remained true), Rf (remained false). When a CM is
deactivated, each tracked condition's truth now is compared with its truth when the CM
became active, all four counts are decayed by N / (N + 1) and one sample is added, and

    corr = (2*Bt + Rt) / (2N) - (2*Bf + Rf) / (2N),   N = Bt + Bf + Rt + Rf   (0 if N = 0).

Pairs are held as flat arrays sorted by (CM, condition) so that sampling one CM touches a
contiguous slice and the derived links (abba.links) come from whole-array operations.
"""

from __future__ import annotations

import numpy as np

BT, BF, RT, RF = 0, 1, 2, 3


def prior_counts(initial: np.ndarray, strength: float) -> np.ndarray:
    """Pseudo-counts for designer's initial values `w` (spec 2, our reading).

    w >= 0: Bt = w*N0, Rt = Rf = (1-w)*N0/2;  w < 0: Bf = |w|*N0, Rt = Rf = (1-|w|)*N0/2.
    NaN (no initial value) gives zero counts.
    """
    w = np.nan_to_num(initial, nan=0.0)
    given = ~np.isnan(initial)
    mag = np.abs(w)
    counts = np.zeros((len(w), 4))
    counts[:, BT] = np.where(w >= 0, mag, 0.0) * strength
    counts[:, BF] = np.where(w < 0, mag, 0.0) * strength
    counts[:, RT] = counts[:, RF] = (1.0 - mag) * strength / 2.0
    counts[~given] = 0.0
    return counts


def correlation_from_counts(counts: np.ndarray) -> np.ndarray:
    """The spec-2 correlation of each row of counts (0 where no samples)."""
    n = total(counts)
    # evaluated in the spec's own order, so that a value meant to be exactly R (e.g. a CM
    # that only ever left a condition true scores 0.5) is not nudged across it by rounding
    with np.errstate(invalid="ignore", divide="ignore"):
        became_true = (2 * counts[:, BT] + counts[:, RT]) / (2 * n)
        became_false = (2 * counts[:, BF] + counts[:, RF]) / (2 * n)
        return np.where(n > 0, became_true - became_false, 0.0)


def total(counts: np.ndarray) -> np.ndarray:
    """N = Bt + Bf + Rt + Rf, summed left to right (numpy's pairwise sum rounds differently)."""
    return ((counts[:, BT] + counts[:, BF]) + counts[:, RT]) + counts[:, RF]


class CorrelationStore:
    """The correlation links of a network: tracked and fixed (CM, condition) pairs."""

    def __init__(self) -> None:
        self.cm = np.zeros(0, dtype=np.int64)
        self.cond = np.zeros(0, dtype=np.int64)
        self.counts = np.zeros((0, 4))
        self.fixed = np.zeros(0, dtype=bool)
        self.fixed_value = np.zeros(0)
        self.version = 0                    # bumps whenever a value may have changed
        self.structure_version = 0          # bumps whenever pairs are added or removed
        self._values: np.ndarray | None = None
        self._cm_ptr = np.zeros(1, dtype=np.int64)

    def __len__(self) -> int:
        return len(self.cm)

    # ---- structure
    def add(self, cm: np.ndarray, cond: np.ndarray, initial: np.ndarray, fixed: np.ndarray,
            prior_strength: float) -> None:
        """Add pairs; `initial` is NaN where the designer gave no value."""
        self.cm = np.concatenate([self.cm, np.asarray(cm, dtype=np.int64)])
        self.cond = np.concatenate([self.cond, np.asarray(cond, dtype=np.int64)])
        self.counts = np.concatenate([self.counts, prior_counts(np.asarray(initial, float),
                                                                prior_strength)])
        self.fixed = np.concatenate([self.fixed, np.asarray(fixed, dtype=bool)])
        self.fixed_value = np.concatenate([self.fixed_value,
                                           np.nan_to_num(np.asarray(initial, float), nan=0.0)])
        self._reindex()

    def keep(self, mask: np.ndarray) -> None:
        """Drop the pairs where `mask` is False."""
        self.cm, self.cond = self.cm[mask], self.cond[mask]
        self.counts, self.fixed, self.fixed_value = self.counts[mask], self.fixed[mask], \
            self.fixed_value[mask]
        self._reindex()

    def renumber(self, cm_map: np.ndarray | None = None, cond_map: np.ndarray | None = None) -> None:
        """Apply old-index -> new-index maps after CMs or conditions were removed."""
        if cm_map is not None:
            self.cm = cm_map[self.cm]
        if cond_map is not None:
            self.cond = cond_map[self.cond]
        self._reindex()

    def _reindex(self, n_cms: int | None = None) -> None:
        order = np.lexsort((self.cond, self.cm))
        if not np.array_equal(order, np.arange(len(order))):
            self.cm, self.cond = self.cm[order], self.cond[order]
            self.counts, self.fixed = self.counts[order], self.fixed[order]
            self.fixed_value = self.fixed_value[order]
        top = int(self.cm.max()) + 1 if len(self.cm) else 0
        self._cm_ptr = np.searchsorted(self.cm, np.arange(top + 1))
        self.version += 1
        self.structure_version += 1
        self._values = None

    def pairs_of(self, cm: int) -> slice:
        """The contiguous slice of pairs belonging to CM `cm`."""
        if cm + 1 >= len(self._cm_ptr):
            return slice(0, 0)
        return slice(int(self._cm_ptr[cm]), int(self._cm_ptr[cm + 1]))

    # ---- values
    def values(self) -> np.ndarray:
        """Current correlation of every pair (fixed pairs give their fixed value)."""
        if self._values is None:
            learned = correlation_from_counts(self.counts)
            self._values = np.where(self.fixed, self.fixed_value, learned)
        return self._values

    def lookup(self, cm: int, cond: int) -> float:
        """corr(cm, cond); 0 for an untracked pair."""
        sl = self.pairs_of(cm)
        conds = self.cond[sl]
        j = int(np.searchsorted(conds, cond))
        if j < len(conds) and conds[j] == cond:
            return float(self.values()[sl.start + j])
        return 0.0

    # ---- learning
    def sample(self, cm: int, truth_then: np.ndarray, truth_now: np.ndarray) -> None:
        """One deactivation sample for CM `cm` (spec 2): decay, then count the transition."""
        sl = self.pairs_of(cm)
        if sl.stop == sl.start:
            return
        learn = ~self.fixed[sl]
        if not learn.any():
            return
        rows = np.arange(sl.start, sl.stop)[learn]
        conds = self.cond[rows]
        then, now = truth_then[conds], truth_now[conds]
        # category: Bt = false->true, Bf = true->false, Rt = true->true, Rf = false->false
        category = np.where(then, np.where(now, RT, BF), np.where(now, BT, RF))
        block = self.counts[rows]
        n = total(block)[:, None]
        block *= np.where(n > 0, n / (n + 1.0), 1.0)
        block[np.arange(len(rows)), category] += 1.0
        self.counts[rows] = block
        self.version += 1
        self._values = None
