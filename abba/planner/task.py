"""The planning task as plain immutable data: conditions, operator rules and the problem.

This is the seed's input (section 2.2) after parsing and before any search: what a rule
file, an initial-conditions file, a goal, a types file and a difficulties file say,
nothing more. The search works on a compiled form of these (see `instantiation.py`).

Parameters inside condition arguments are kept as written (seed 2.2.1):

- ``*name``: a free parameter, bound to the same value in every occurrence within one
  use of the rule;
- ``#Type``: a parameter that may only be bound to an object of that type;
- ``-``: matches anything (in a DELETE-LIST it deletes every matching condition);
- anything else: an exact identifier, e.g. ``Curr-Loc``.

A parameter declared in an operator's header also stands for itself inside a longer
argument: with ``*loc`` declared, ``*loc>Hover-pos`` instantiates to ``Site-1>Hover-pos``
(seed 2.3.7).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

WILDCARD = "-"
PARAMETER_PREFIXES = ("*", "#")


def is_parameter(token: str) -> bool:
    """Whether an argument as written is a parameter (``*x``, ``#Type``, ``-``), not an exact name."""
    return token == WILDCARD or token.startswith(PARAMETER_PREFIXES)


def condition_text(predicate: str, args: tuple[str, ...]) -> str:
    """The canonical text of a condition: ``Pred`` or ``Pred(a,b)`` (no spaces)."""
    return f"{predicate}({','.join(args)})" if args else predicate


@dataclass(frozen=True, slots=True)
class Condition:
    """One condition as written: a predicate and its arguments, e.g. ``At(Hand,*loc)``."""

    predicate: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return condition_text(self.predicate, self.args)

    @property
    def is_ground(self) -> bool:
        """True when no argument is a parameter (a condition of the world model)."""
        return not any(is_parameter(a) for a in self.args)


@dataclass(frozen=True, slots=True)
class Operator:
    """An action operator rule (seed 2.2.1): a header and three lists of conditions.

    `params` are the header's arguments as written (parameters or exact names);
    `source` is ``file:line`` of the header, for messages.
    """

    name: str
    params: tuple[str, ...]
    preconditions: tuple[Condition, ...]
    delete_list: tuple[Condition, ...]
    add_list: tuple[Condition, ...]
    source: str = ""

    @property
    def header(self) -> str:
        return condition_text(self.name, self.params)

    def __str__(self) -> str:
        def block(keyword: str, conds: tuple[Condition, ...]) -> str:
            return " ".join([keyword, *(str(c) for c in conds), "END"])

        return " ".join([self.header, block("PRECONDITIONS:", self.preconditions),
                         block("DELETE-LIST:", self.delete_list), block("ADD-LIST:", self.add_list)])


@dataclass(frozen=True)
class Problem:
    """A job to plan (seed 2.2): rules, initial world model, goal, object types, difficulties.

    `types` holds ``(object, type)`` pairs in file order (an object may have several
    types); `difficult` the names of the difficult conditions (seed 2.2.5, the upper of
    the two levels). `sources` names the files each part came from, for messages.
    """

    operators: tuple[Operator, ...]
    initial: tuple[Condition, ...]
    goal: Condition
    types: tuple[tuple[str, str], ...] = ()
    difficult: frozenset[str] = frozenset()
    name: str = "job"
    sources: dict[str, str] = field(default_factory=dict, compare=False, hash=False)

    @cached_property
    def objects_of_type(self) -> dict[str, tuple[str, ...]]:
        """Type name -> its objects, in file order."""
        out: dict[str, list[str]] = {}
        for obj, typ in self.types:
            if obj not in out.setdefault(typ, []):
                out[typ].append(obj)
        return {typ: tuple(objs) for typ, objs in out.items()}

    @cached_property
    def objects(self) -> tuple[str, ...]:
        """Every object the problem names, in first-appearance order.

        The arguments of the initial conditions, then the typed objects, the goal's exact
        arguments and those of the operators' conditions: the values a ``*`` parameter
        that nothing else binds may take.
        """
        seen: dict[str, None] = {}
        for cond in self.initial:
            seen.update(dict.fromkeys(cond.args))
        seen.update(dict.fromkeys(obj for obj, _ in self.types))
        conds = [self.goal, *(c for op in self.operators
                              for c in (*op.preconditions, *op.delete_list, *op.add_list))]
        seen.update(dict.fromkeys(a for c in conds for a in c.args if not is_parameter(a)))
        return tuple(seen)


def split_condition(text: str) -> tuple[str, tuple[str, ...]]:
    """The predicate and arguments of a condition's canonical text (`condition_text` undone)."""
    name, paren, rest = text.partition("(")
    return (name, tuple(rest[:-1].split(","))) if paren else (name, ())
