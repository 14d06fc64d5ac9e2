"""The planning world model (seed 2.2.3) and applying ADD/DELETE lists to it (seed 2.3.2).

The model is the set of ground conditions now true, kept in the order they became true
(the "first found" of seed 2.3.1 and 2.3.6 is this order), indexed by predicate and by
each argument so that matching a pattern with one exact argument reads one small bucket
instead of the whole model. Every change is written to a trail so that backtracking
(seed 2.3.4) can undo it, order included: a deleted condition that backtracking brings
back takes its old place, not the last, so the same world state always gives the same
first match, whatever the search tried before. A 128-bit Zobrist key (the XOR of one
random number per condition, updated per change) names the current set for
repeated-state detection.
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
        self._order: dict[str, int] = {}
        """Each true condition's place in the order they became true."""
        self._next = 0
        self.trail: list[tuple[bool, str, str, tuple[str, ...], int]] = []
        for cond in conditions:
            self.add(condition_text(cond.predicate, cond.args), cond.predicate, cond.args)
        self.trail.clear()

    def __contains__(self, text: object) -> bool:
        return text in self.facts

    def __len__(self) -> int:
        return len(self.facts)

    def __iter__(self):
        """The true conditions in the order they became true."""
        return iter(sorted(self.facts, key=self._order.__getitem__))

    def _code(self, text: str) -> int:
        code = self._codes.get(text)
        if code is None:
            code = self._codes[text] = self._rng.getrandbits(128)
        return code

    def add(self, text: str, predicate: str, args: tuple[str, ...]) -> bool:
        """Make a condition true, last in the order; False if it already was."""
        if text in self.facts:
            return False
        self._insert(text, predicate, args, self._next, None)
        self._next += 1
        self.trail.append((True, text, predicate, args, 0))
        return True

    def _insert(self, text: str, predicate: str, args: tuple[str, ...], place: int,
                late: list[dict[str, None]] | None) -> None:
        """Put a condition in the model and its buckets at `place` in the order; with
        `late`, add to it the buckets where that is not last (they need sorting)."""
        self.facts[text] = (predicate, args)
        order = self._order
        order[text] = place
        arity = len(args)
        buckets = [self._by_pred.setdefault((predicate, arity), {})]
        buckets += [self._by_arg.setdefault((predicate, arity, i, a), {})
                    for i, a in enumerate(args)]
        for bucket in buckets:
            if late is not None and bucket and order[next(reversed(bucket))] > place:
                late.append(bucket)
            bucket[text] = None
        self.key ^= self._code(text)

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
        self.trail.append((False, text, predicate, args, self._order.pop(text)))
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
        trail, late = self.trail, []
        while len(trail) > mark:
            added, text, predicate, args, place = trail.pop()
            if added:
                self.delete(text)
            else:
                self._insert(text, predicate, args, place, late)
                continue
            trail.pop()
        order = self._order
        for bucket in {id(b): b for b in late}.values():
            ordered = sorted(bucket, key=order.__getitem__)
            bucket.clear()
            bucket.update(dict.fromkeys(ordered))
