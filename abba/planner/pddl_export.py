"""Export a planning problem (and a plan) as PDDL (the Planning Domain Definition Language),
to cross-check with other planners and validators.

The seed's language maps onto PDDL as follows:

- each rule becomes an action whose parameters are the rule's parameters (exact names
  in the header, like ``Curr-Loc``, are part of the seed's action name only);
- ``#Type`` becomes a static precondition ``(type-T ?x)``, with ``(type-T obj)`` in
  the initial state for every object of that type;
- a parameter inside a longer argument (``*loc>Hover-pos``, seed 2.3.7) becomes one
  more action parameter ``?loc-gt-hover-pos`` tied to ``?loc`` by a static predicate
  ``(suffix-gt-hover-pos ?loc ?loc-gt-hover-pos)``; the problem declares the object
  ``o`` + suffix for every object ``o`` and states the tie (one level: a suffix on an
  already suffixed object is not generated);
- ``-`` in a DELETE-LIST becomes a universal effect ``(forall (?w) (not (at hand ?w)))``
  (requirement ``:conditional-effects``); ``-`` elsewhere is one more parameter;
- a goal with parameters becomes an existential goal.

Names are made valid PDDL names (lower case; ``:`` becomes ``-at-``, ``>`` ``-gt-``,
other characters their code) and kept distinct; `PDDLNames` remembers the mapping so
that a plan can be written with the same names.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from pathlib import Path

from .checks import check_problem
from .instantiation import CompiledOperator, Param, Slot, Template, compile_goal
from .plan import Step
from .task import WILDCARD, Problem

_KEYWORDS = {"and", "or", "not", "imply", "exists", "forall", "when", "either", "object", "define",
             "domain", "problem", "number"}
_READABLE = {":": "-at-", ">": "-gt-", "<": "-lt-", ".": "-dot-", "/": "-", "+": "-plus-", "=": "-eq-"}


def _clean(text: str) -> str:
    out = "".join(ch if re.match(r"[a-z0-9_-]", ch) else _READABLE.get(ch, f"-x{ord(ch):x}-")
                  for ch in text.lower())
    out = re.sub(r"-{2,}", "-", out).strip("-") or "x"
    if not out[0].isalpha():
        out = "o-" + out
    return "x-" + out if out in _KEYWORDS else out


class PDDLNames:
    """Distinct valid PDDL names for the seed's identifiers, one table per kind of name."""

    def __init__(self) -> None:
        self._tables: dict[str, dict[object, str]] = {}
        self._used: dict[str, set[str]] = {}

    def name(self, kind: str, key: object, text: str) -> str:
        table = self._tables.setdefault(kind, {})
        if key not in table:
            used = self._used.setdefault(kind, set())
            base = _clean(text)
            name, n = base, 1
            while name in used:
                n += 1
                name = f"{base}-{n}"
            used.add(name)
            table[key] = name
        return table[key]

    def obj(self, text: str) -> str:
        return self.name("object", text, text)

    def predicate(self, pred: str, arity: int) -> str:
        return self.name("predicate", (pred, arity), pred)

    def action(self, op: str) -> str:
        return self.name("action", op, op)


class _Action:
    """The PDDL form of one compiled rule: parameter names, derived parameters, text."""

    def __init__(self, op: CompiledOperator, names: PDDLNames) -> None:
        self.op = op
        self.names = names
        local = PDDLNames()
        self.vars = ["?" + local.name("var", p.name, _var_text(p)) for p in op.params]
        self.derived: dict[tuple[int, str], str] = {}
        for t in (*op.pre, *op.add, *op.delete):
            for a in t.args:
                if a.__class__ is Slot and a.suffix and (a.index, a.suffix) not in self.derived:
                    text = f"{_var_text(op.params[a.index])}{a.suffix}"
                    self.derived[(a.index, a.suffix)] = "?" + local.name("var", (a.index, a.suffix), text)

    def arg(self, a: str | Slot) -> str:
        if a.__class__ is str:
            return self.names.obj(a)  # type: ignore[arg-type]
        return self.derived[(a.index, a.suffix)] if a.suffix else self.vars[a.index]  # type: ignore

    def atom(self, t: Template, wild: list[str] | None = None) -> str:
        args = []
        for a in t.args:
            if a == WILDCARD and wild is not None:
                wild.append(f"?w{len(wild) + 1}")
                args.append(wild[-1])
            else:
                args.append(self.arg(a))
        return f"({' '.join([self.names.predicate(t.predicate, len(t.args)), *args])})"

    def text(self) -> str:
        pre = [self.atom(t) for t in self.op.pre]
        pre += [f"({_type_pred(self.names, p.type)} {v})"
                for p, v in zip(self.op.params, self.vars, strict=True) if p.type is not None]
        pre += [f"({_suffix_pred(self.names, s)} {self.vars[i]} {v})" for (i, s), v in self.derived.items()]
        eff = []
        for t in self.op.delete:
            wild: list[str] = []
            atom = self.atom(t, wild)
            eff.append(f"(forall ({' '.join(wild)}) (not {atom}))" if wild else f"(not {atom})")
        eff += [self.atom(t) for t in self.op.add]
        params = " ".join([*self.vars, *self.derived.values()])
        return (f"  (:action {self.names.action(self.op.operator.name)}\n"
                f"    :parameters ({params})\n"
                f"    :precondition (and {' '.join(pre)})\n"
                f"    :effect (and {' '.join(eff)}))")

    def plan_line(self, step: Step) -> str:
        values = dict(step.bindings)
        args = [values[p.name] for p in self.op.params]
        args += [values[self.op.params[i].name] + s for i, s in self.derived]
        return f"({' '.join([self.names.action(self.op.operator.name), *(self.names.obj(a) for a in args)])})"


def _var_text(p: Param) -> str:
    return "any" + p.name if p.name.startswith("-") else p.name[1:]


def _type_pred(names: PDDLNames, typ: str) -> str:
    return names.name("predicate", ("#type", typ), f"type-{typ}")


def _suffix_pred(names: PDDLNames, suffix: str) -> str:
    return names.name("predicate", ("#suffix", suffix), f"suffix-{suffix}")


class PDDLExport:
    """A problem's PDDL domain, problem and (given its steps) plan, with shared names."""

    def __init__(self, problem: Problem, domain_name: str | None = None) -> None:
        self.problem = problem
        self.names = PDDLNames()
        self.ops = check_problem(problem)
        self.actions = {op.operator.name: _Action(op, self.names) for op in self.ops}
        self.domain_name = _clean(domain_name or problem.name)
        self.constants = list(dict.fromkeys(
            a for op in self.ops for t in (*op.pre, *op.add, *op.delete) for a in t.args
            if a.__class__ is str and a != WILDCARD))
        self.suffixes = list(dict.fromkeys(s for act in self.actions.values() for _, s in act.derived))
        base = list(dict.fromkeys([*self.constants, *problem.objects]))
        self.derived = [(o, s, o + s) for s in self.suffixes for o in base]
        self.objects = [o for o in dict.fromkeys([*base, *(d for _, _, d in self.derived)])
                        if o not in set(self.constants)]
        self.goal_params, self.goal = compile_goal(problem.goal)

    def _requirements(self) -> str:
        reqs = [":strips"]
        if any(WILDCARD in t.args for op in self.ops for t in op.delete):
            reqs.append(":conditional-effects")
        if self.goal_params:
            reqs.append(":existential-preconditions")
        return " ".join(reqs)

    def _predicates(self) -> list[str]:
        seen: dict[str, int] = {}
        conds = [(c.predicate, len(c.args)) for op in self.problem.operators
                 for c in (*op.preconditions, *op.delete_list, *op.add_list)]
        conds += [(c.predicate, len(c.args)) for c in (*self.problem.initial, self.problem.goal)]
        for pred, arity in conds:
            seen[self.names.predicate(pred, arity)] = arity
        for typ in dict.fromkeys(t for _, t in self.problem.types):
            seen[_type_pred(self.names, typ)] = 1
        for s in self.suffixes:
            seen[_suffix_pred(self.names, s)] = 2
        return [f"({' '.join([name, *(f'?a{i + 1}' for i in range(n))])})" for name, n in seen.items()]

    def domain_text(self) -> str:
        parts = [f"(define (domain {self.domain_name})", f"  (:requirements {self._requirements()})"]
        if self.constants:
            parts.append(f"  (:constants {' '.join(self.names.obj(c) for c in self.constants)})")
        parts.append(f"  (:predicates {' '.join(self._predicates())})")
        parts += [act.text() for act in self.actions.values()]
        return "\n".join(parts) + ")\n"

    def problem_text(self) -> str:
        init = [_atom(self.names, c.predicate, c.args) for c in dict.fromkeys(self.problem.initial)]
        init += [f"({_type_pred(self.names, t)} {self.names.obj(o)})"
                 for o, t in dict.fromkeys(self.problem.types)]
        init += [f"({_suffix_pred(self.names, s)} {self.names.obj(o)} {self.names.obj(d)})"
                 for o, s, d in self.derived]
        return "\n".join([
            f"(define (problem {self.domain_name}-problem) (:domain {self.domain_name})",
            f"  (:objects {' '.join(self.names.obj(o) for o in self.objects)})",
            "  (:init", *(f"    {a}" for a in init), "  )",
            f"  (:goal {self._goal_text()}))"]) + "\n"

    def _goal_text(self) -> str:
        local = PDDLNames()
        vars_ = ["?" + local.name("var", p.name, _var_text(p)) for p in self.goal_params]
        args = [self.names.obj(a) if a.__class__ is str else vars_[a.index]  # type: ignore[union-attr]
                for a in self.goal.args]
        atoms = [_atom(self.names, self.goal.predicate, args, raw=True)]
        atoms += [f"({_type_pred(self.names, p.type)} {v})"
                  for p, v in zip(self.goal_params, vars_, strict=True) if p.type is not None]
        if not vars_:
            return atoms[0]
        return f"(exists ({' '.join(vars_)}) (and {' '.join(atoms)}))"

    def plan_text(self, steps: Sequence[Step]) -> str:
        return "".join(self.actions[s.operator].plan_line(s) + "\n" for s in steps)


def _atom(names: PDDLNames, pred: str, args: Iterable[str], raw: bool = False) -> str:
    args = tuple(args)
    shown = args if raw else tuple(names.obj(a) for a in args)
    return f"({' '.join([names.predicate(pred, len(args)), *shown])})"


def pddl_files(problem: Problem, steps: Sequence[Step] | None = None) -> dict[str, str]:
    """The texts of ``domain.pddl`` and ``problem.pddl`` (and ``plan.pddl`` given steps)."""
    export = PDDLExport(problem)
    files = {"domain.pddl": export.domain_text(), "problem.pddl": export.problem_text()}
    if steps is not None:
        files["plan.pddl"] = export.plan_text(steps)
    return files


def export_pddl(problem: Problem, directory: Path, steps: Sequence[Step] | None = None) -> list[Path]:
    """Write ``domain.pddl`` and ``problem.pddl`` (and ``plan.pddl`` given steps) into
    `directory`; without steps, a ``plan.pddl`` left there by an earlier problem is
    removed, so the folder never pairs a problem with another problem's plan."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, text in pddl_files(problem, steps).items():
        path = directory / name
        path.write_text(text, encoding="utf-8")
        paths.append(path)
    if steps is None:
        (directory / "plan.pddl").unlink(missing_ok=True)
    return paths
