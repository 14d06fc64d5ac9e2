"""Finding the operators that can achieve a goal (seed 2.3.5) and ranking them (seed 2.3.6).

Operators are indexed by the predicate and arity of each of their ADD-LIST conditions,
so a goal is compared only with the ADD-LIST conditions that could match it.

Ranking, when more than one rule use is found (seed 2.3.6): highest percent-difficult
(PD) first, then highest percent-achieved (PA), then the first found (rule order in
the file, then ADD-LIST order). PA is the share of the rule's preconditions that are
met in the world model now (all of none: 100%). PD is, as the seed words it, "the
percentage of the currently-met preconditions which are difficult": difficult met
preconditions over met preconditions (0 when none is met). A precondition with a
parameter still open counts as met when some world condition matches it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from fractions import Fraction
from typing import NamedTuple

from .instantiation import CompiledOperator, Open, Pattern, Template, Token, Var, match_add, world_matches
from .world_model import WorldModel


class Use(NamedTuple):
    """One use of a rule to achieve a goal: every parameter valued (fresh `Var`s where open).

    `forced` are the bindings the match imposes on the goal's own open parameters.
    """

    op: CompiledOperator
    values: tuple[Token, ...]
    forced: dict[Var, str]


class OperatorIndex:
    """Rules by the (predicate, arity) of their ADD-LIST conditions, in rule order."""

    def __init__(self, operators: Sequence[CompiledOperator]) -> None:
        self.by_add: dict[tuple[str, int], list[tuple[CompiledOperator, Template]]] = {}
        for op in operators:
            for add in op.add:
                self.by_add.setdefault((add.predicate, len(add.args)), []).append((op, add))

    def uses(self, goal: Pattern, owner: int, objects_of_type: Mapping[str, tuple[str, ...]]) -> list[Use]:
        """Seed 2.3.5: every rule use whose ADD-LIST has a condition matching `goal`.

        Parameters the goal does not decide become fresh variables owned by the
        goal-stack depth `owner`. Identical uses (two ADD-LIST conditions giving the same
        values) appear once.
        """
        found: list[Use] = []
        seen: set[tuple[int, tuple[Token, ...]]] = set()
        for op, add in self.by_add.get((goal.predicate, len(goal.args)), ()):
            match = match_add(goal, add, op, objects_of_type)
            if match is None:
                continue
            partial, forced = match
            values = tuple(Open(Var(p.name, p.type, owner), "") if v is None else _force(v, forced)
                           for p, v in zip(op.params, partial, strict=True))
            if (op.index, values) not in seen:
                seen.add((op.index, values))
                found.append(Use(op, values, forced))
        return found


def _force(value: Token, forced: dict[Var, str]) -> Token:
    if forced and value.__class__ is Open and value.var in forced:  # type: ignore[union-attr]
        return forced[value.var] + value.suffix  # type: ignore[union-attr]
    return value


def is_met(pattern: Pattern, world: WorldModel, objects_of_type: Mapping[str, tuple[str, ...]]) -> bool:
    """Whether a precondition holds in the world model now (open parameters: some match)."""
    if pattern.text is not None:
        return pattern.text in world
    return next(world_matches(pattern, world, objects_of_type), None) is not None


def percentages(use: Use, world: WorldModel, difficult: frozenset[str],
                objects_of_type: Mapping[str, tuple[str, ...]]) -> tuple[Fraction, Fraction]:
    """(PD, PA) of one rule use, as exact fractions (seed 2.3.6)."""
    pres = [t.instantiate(use.values) for t in use.op.pre]
    if not pres:
        return Fraction(0), Fraction(1)
    met = [p for p in pres if is_met(p, world, objects_of_type)]
    hard = sum(1 for p in met if p.predicate in difficult)
    pd = Fraction(hard, len(met)) if met else Fraction(0)
    return pd, Fraction(len(met), len(pres))


def rank(uses: list[Use], world: WorldModel, difficult: frozenset[str],
         objects_of_type: Mapping[str, tuple[str, ...]]) -> list[Use]:
    """Seed 2.3.6: highest PD, then highest PA, then first found (a stable sort)."""
    if len(uses) < 2:
        return uses
    scored = [(percentages(u, world, difficult, objects_of_type), u) for u in uses]
    scored.sort(key=lambda s: (-s[0][0], -s[0][1]))
    return [u for _, u in scored]
