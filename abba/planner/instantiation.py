"""Instantiating parameters (seed 2.3.7) and matching conditions (seed 2.3.1, 2.3.2, 2.3.5).

An operator rule is compiled once into `CompiledOperator`: its parameters are numbered
and every argument becomes an exact name (a `str`) or a `Slot` (parameter number plus
the literal text after it, so ``*loc>Hover-pos`` is ``Slot(loc, ">Hover-pos")``; seed
2.3.7: "replace only the exact character string"). One *use* of a rule binds each
parameter to a value: a `str` when known, or an `Open` token (a `Var` plus suffix) while
still uninstantiated. Instantiating a condition then gives a `Pattern`; a pattern with
no `Open` argument is ground and carries its text, the key of the world model.

The matchers:

- `world_matches` (2.3.1): bindings that make a goal pattern equal to a world condition,
  honouring ``#Type`` (only objects of that type);
- `match_add` (2.3.5): the values of a rule's parameters that make one of its ADD-LIST
  conditions equal to a goal;
- `delete_matches` (2.3.2): the world conditions a DELETE-LIST condition removes, where
  ``-`` matches anything.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import NamedTuple

from .task import PARAMETER_PREFIXES, WILDCARD, Condition, Operator, condition_text


class Var(NamedTuple):
    """An uninstantiated parameter of one use of a rule (or of the goal).

    `owner` is the goal-stack depth of the rule use that created it (0: the job's goal);
    every frame that can mention it lies at that depth or above, which bounds the
    rewriting when it is bound.
    """

    name: str
    type: str | None
    owner: int


class Open(NamedTuple):
    """A value still to be instantiated: `var` followed by literal `suffix` text."""

    var: Var
    suffix: str


Token = str | Open


class Slot(NamedTuple):
    """A parameter's place in a rule's argument: parameter number and the text after it."""

    index: int
    suffix: str


class Param(NamedTuple):
    """A rule parameter: its name as written and, for ``#Type``, the required type."""

    name: str
    type: str | None


class Pattern(NamedTuple):
    """An instantiated condition; `text` is its canonical text when ground, else None."""

    predicate: str
    args: tuple[Token, ...]
    text: str | None


def make_pattern(predicate: str, args: tuple[Token, ...]) -> Pattern:
    ground = all(a.__class__ is str for a in args)
    return Pattern(predicate, args, condition_text(predicate, args) if ground else None)  # type: ignore[arg-type]


def pattern_text(p: Pattern) -> str:
    """Text of a pattern, ground or not (an open value shows as its parameter)."""
    if p.text is not None:
        return p.text
    return condition_text(p.predicate, tuple(a if a.__class__ is str else a.var.name + a.suffix
                                             for a in p.args))  # type: ignore[union-attr]


def canonical(p: Pattern) -> tuple:
    """A pattern with every open parameter replaced by a placeholder (loop checks)."""
    if p.text is not None:
        return (p.text,)
    return (p.predicate, *(a if a.__class__ is str else ("?", a.suffix) for a in p.args))  # type: ignore


def join(value: Token, suffix: str) -> Token:
    """`value` followed by `suffix` (seed 2.3.7: the parameter string replaced in place)."""
    if not suffix:
        return value
    if value.__class__ is str:
        return value + suffix  # type: ignore[operator]
    return Open(value.var, value.suffix + suffix)  # type: ignore[union-attr]


@dataclass(frozen=True, slots=True)
class Template:
    """A rule's condition with its parameters located; `pattern` is set when it has none."""

    predicate: str
    args: tuple[str | Slot, ...]
    pattern: Pattern | None

    def instantiate(self, values: tuple[Token, ...]) -> Pattern:
        if self.pattern is not None:
            return self.pattern
        return make_pattern(self.predicate, tuple(
            a if a.__class__ is str else join(values[a.index], a.suffix) for a in self.args))  # type: ignore

    def ground(self, values: tuple[str, ...]) -> Pattern:
        """`instantiate` when every value is known text: the hot path of applying a rule."""
        if self.pattern is not None:
            return self.pattern
        args = tuple(a if a.__class__ is str else values[a.index] + a.suffix for a in self.args)  # type: ignore
        return Pattern(self.predicate, args, f"{self.predicate}({','.join(args)})")

    def slots(self) -> set[int]:
        return {a.index for a in self.args if a.__class__ is Slot}  # type: ignore[union-attr]


@dataclass(frozen=True, slots=True)
class CompiledOperator:
    """An operator rule ready for the search: parameters numbered, conditions as templates."""

    index: int
    operator: Operator
    params: tuple[Param, ...]
    header: tuple[str | Slot, ...]
    pre: tuple[Template, ...]
    delete: tuple[Template, ...]
    add: tuple[Template, ...]
    head: Template

    def action_text(self, values: tuple[str, ...]) -> str:
        """The plan's name of one (fully instantiated) use, e.g. ``Move-Arm(Curr-Loc,Casing1:Hover-pos)``."""
        return self.head.ground(values).text if self.header else self.operator.name  # type: ignore[return-value]


class _Compiler:
    """Numbers a rule's parameters while its arguments are turned into slots."""

    def __init__(self, declared: Iterable[str]) -> None:
        self.params: list[Param] = []
        self.index: dict[str, int] = {}
        for name in declared:
            self._param(name)
        # longest first, so that a token takes the longest declared parameter it begins with
        self.declared = sorted(self.index, key=len, reverse=True)
        self.anonymous = 0

    def _param(self, name: str) -> int:
        if name not in self.index:
            self.index[name] = len(self.params)
            self.params.append(Param(name, name[1:] if name.startswith("#") else None))
        return self.index[name]

    def arg(self, token: str, in_delete: bool) -> str | Slot:
        if token == WILDCARD:
            if in_delete:
                return WILDCARD
            self.anonymous += 1
            return Slot(self._param(f"-{self.anonymous}"), "")
        if not token.startswith(PARAMETER_PREFIXES):
            return token
        for name in self.declared:
            if token.startswith(name):
                return Slot(self.index[name], token[len(name):])
        return Slot(self._param(token), "")

    def template(self, cond: Condition, in_delete: bool = False) -> Template:
        args = tuple(self.arg(a, in_delete) for a in cond.args)
        ground = all(a.__class__ is str for a in args)
        return Template(cond.predicate, args, make_pattern(cond.predicate, args) if ground else None)  # type: ignore


def compile_operator(index: int, op: Operator) -> CompiledOperator:
    """Number the parameters of `op` and locate them in its conditions (seed 2.3.7)."""
    comp = _Compiler(p for p in op.params if p.startswith(PARAMETER_PREFIXES))
    header = tuple(comp.arg(p, False) for p in op.params)
    pre = tuple(comp.template(c) for c in op.preconditions)
    delete = tuple(comp.template(c, in_delete=True) for c in op.delete_list)
    add = tuple(comp.template(c) for c in op.add_list)
    head = Template(op.name, header, make_pattern(op.name, header) if op.params == header else None)  # type: ignore
    return CompiledOperator(index, op, tuple(comp.params), header, pre, delete, add, head)


def compile_goal(goal: Condition) -> tuple[tuple[Param, ...], Template]:
    """The goal as a template of its own parameters (each ``*x``/``#T``/``-`` token is one)."""
    comp = _Compiler(())
    template = comp.template(goal)
    return tuple(comp.params), template


def _bind_text(var: Var, text: str, found: dict[Var, str], objects_of_type: Mapping[str, tuple[str, ...]]
               ) -> bool:
    """Bind `var` to ground `text` in `found` if its type and earlier bindings allow."""
    if not text:
        return False
    old = found.get(var)
    if old is not None:
        return old == text
    if var.type is not None and text not in objects_of_type.get(var.type, ()):
        return False
    found[var] = text
    return True


def match_ground(pattern: Pattern, args: tuple[str, ...],
                 objects_of_type: Mapping[str, tuple[str, ...]]) -> dict[Var, str] | None:
    """Bindings that make `pattern` equal to a ground condition with `args` (or None)."""
    if len(args) != len(pattern.args):
        return None
    found: dict[Var, str] = {}
    for want, have in zip(pattern.args, args, strict=True):
        if want.__class__ is str:
            if want != have:
                return None
            continue
        suffix = want.suffix  # type: ignore[union-attr]
        if suffix and not have.endswith(suffix):
            return None
        if not _bind_text(want.var, have[:len(have) - len(suffix)], found, objects_of_type):  # type: ignore
            return None
    return found


def world_matches(pattern: Pattern, world, objects_of_type: Mapping[str, tuple[str, ...]]
                  ) -> Iterator[dict[Var, str]]:
    """Seed 2.3.1: each binding of `pattern`'s open parameters that makes it a world condition."""
    exact = tuple((i, a) for i, a in enumerate(pattern.args) if a.__class__ is str)
    for args in world.candidates(pattern.predicate, len(pattern.args), exact):
        found = match_ground(pattern, args, objects_of_type)
        if found is not None:
            yield found


def delete_matches(pattern: Pattern, world) -> list[str]:
    """Seed 2.3.2: the world conditions a ground DELETE-LIST condition (``-`` = anything) removes."""
    if WILDCARD not in pattern.args:
        return [pattern.text] if pattern.text in world else []  # type: ignore[list-item]
    exact = tuple((i, a) for i, a in enumerate(pattern.args) if a != WILDCARD)
    return [condition_text(pattern.predicate, args)
            for args in world.candidates(pattern.predicate, len(pattern.args), exact)]


def match_add(goal: Pattern, add: Template, op: CompiledOperator,
              objects_of_type: Mapping[str, tuple[str, ...]]
              ) -> tuple[list[Token | None], dict[Var, str]] | None:
    """Seed 2.3.5: parameter values of `op` making its ADD-LIST condition `add` equal `goal`.

    Returns the values (None where the goal does not decide) and the bindings the match
    forces on the goal's own open parameters, or None when they cannot be made equal.
    An open goal value unifies with a rule parameter whose suffix it ends with (a typed
    parameter only with an open value of the same type); the reverse, the rule's suffix
    longer than the goal's, is not attempted.
    """
    if len(goal.args) != len(add.args):
        return None
    values: list[Token | None] = [None] * len(op.params)
    forced: dict[Var, str] = {}
    for want, have in zip(add.args, goal.args, strict=True):
        if want.__class__ is str:
            if have.__class__ is str:
                if want != have:
                    return None
            elif not _force_goal(have, want, forced, objects_of_type):  # type: ignore[arg-type]
                return None
            continue
        value = _slot_value(want, have, op.params[want.index], objects_of_type)  # type: ignore[arg-type]
        if value is None:
            return None
        old = values[want.index]  # type: ignore[union-attr]
        if old is not None and old != value:
            return None
        values[want.index] = value  # type: ignore[union-attr]
    return values, forced


def _force_goal(have: Open, literal: str, forced: dict[Var, str],
                objects_of_type: Mapping[str, tuple[str, ...]]) -> bool:
    """An open goal value against an exact ADD-LIST name: bind the goal's parameter."""
    if have.suffix and not literal.endswith(have.suffix):
        return False
    return _bind_text(have.var, literal[:len(literal) - len(have.suffix)], forced, objects_of_type)


def _slot_value(slot: Slot, have: Token, param: Param,
                objects_of_type: Mapping[str, tuple[str, ...]]) -> Token | None:
    """The value a rule parameter takes so that its slot reads `have` (or None)."""
    if have.__class__ is str:
        if slot.suffix and not have.endswith(slot.suffix):  # type: ignore[union-attr]
            return None
        text = have[:len(have) - len(slot.suffix)]  # type: ignore[index]
        if not text or (param.type is not None and text not in objects_of_type.get(param.type, ())):
            return None
        return text
    if not have.suffix.endswith(slot.suffix):  # type: ignore[union-attr]
        return None
    rest = have.suffix[:len(have.suffix) - len(slot.suffix)]  # type: ignore[union-attr]
    if param.type is not None and (rest or have.var.type != param.type):  # type: ignore[union-attr]
        return None
    return Open(have.var, rest)  # type: ignore[union-attr]
