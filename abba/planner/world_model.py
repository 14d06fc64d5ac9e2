"""The planning world model (seed 2.2.3) and applying ADD/DELETE lists to it (seed 2.3.2).

The model is the set of ground conditions now true, kept in insertion order (the
"first found" of seed 2.3.1 and 2.3.6 is this order), indexed by predicate and by each
argument so that matching a pattern with one exact argument reads one small bucket
instead of the whole model. Every change is written to a trail so that backtracking
(seed 2.3.4) can undo it, and a 128-bit Zobrist key (the XOR of one random number per
condition, updated per change) names the current set for repeated-state detection.
"""

from __future__ import annotations

import random
from collections.abc import Iterable

from .task import Condition, condition_text

Fact = tuple[str, tuple[str, ...]]


class WorldModel:
    """The conditions now true, with indexes, an undo trail and an incremental key."""

    def __init__(self, conditions: Iterable[Condition] = (), seed: int = 0x5EED) -> None:
        self.facts: dict[str, Fact] = {}
        self._by_pred: dict[tuple[str, int], dict[str, None]] = {}
        self._by_arg: dict[tuple[str, int, int, str], dict[str, None]] = {}
        self._codes: dict[str, int] = {}
        self._rng = random.Random(seed)
        self.key = 0
        self.trail: list[tuple[bool, str, str, tuple[str, ...]]] = []
        for cond in conditions:
            self.add(condition_text(cond.predicate, cond.args), cond.predicate, cond.args)
        self.trail.clear()

    def __contains__(self, text: object) -> bool:
        return text in self.facts

    def __len__(self) -> int:
        return len(self.facts)

    def __iter__(self):
        return iter(self.facts)

    def _code(self, text: str) -> int:
        code = self._codes.get(text)
        if code is None:
            code = self._codes[text] = self._rng.getrandbits(128)
        return code

    def add(self, text: str, predicate: str, args: tuple[str, ...]) -> bool:
        """Make a condition true; False if it already was."""
        if text in self.facts:
            return False
        self.facts[text] = (predicate, args)
        arity = len(args)
        self._by_pred.setdefault((predicate, arity), {})[text] = None
        for i, a in enumerate(args):
            self._by_arg.setdefault((predicate, arity, i, a), {})[text] = None
        self.key ^= self._code(text)
        self.trail.append((True, text, predicate, args))
        return True

    def delete(self, text: str) -> bool:
        """Make a condition false; False if it already was."""
        fact = self.facts.pop(text, None)
        if fact is None:
            return False
        predicate, args = fact
        arity = len(args)
        del self._by_pred[(predicate, arity)][text]
        for i, a in enumerate(args):
            del self._by_arg[(predicate, arity, i, a)][text]
        self.key ^= self._code(text)
        self.trail.append((False, text, predicate, args))
        return True

    def candidates(self, predicate: str, arity: int, exact: tuple[tuple[int, str], ...]
                   ) -> list[tuple[str, ...]]:
        """Arguments of the conditions of `predicate`/`arity` whose positions in `exact` agree.

        Reads the smallest index bucket among the exact positions; a snapshot, so the
        caller may change the model while using it.
        """
        bucket = self._by_pred.get((predicate, arity))
        if not bucket:
            return []
        for i, a in exact:
            other = self._by_arg.get((predicate, arity, i, a))
            if not other:
                return []
            if len(other) < len(bucket):
                bucket = other
        facts = self.facts
        return [args for args in (facts[t][1] for t in bucket)
                if all(args[i] == a for i, a in exact)]

    def mark(self) -> int:
        """A point of the trail to come back to with `undo`."""
        return len(self.trail)

    def undo(self, mark: int) -> None:
        """Undo every change made since `mark` (seed 2.3.4: backtracking)."""
        trail = self.trail
        while len(trail) > mark:
            added, text, predicate, args = trail.pop()
            if added:
                self.delete(text)
            else:
                self.add(text, predicate, args)
            trail.pop()
