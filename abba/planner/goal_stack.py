"""The goal-stack search (seed 2.3, steps A-C), with the backtracking the seed left out (2.3.4).

The seed's algorithm::

    A. Push the goal onto an empty goal stack.
    B. While the goal stack is not empty:
       1. If the top goal is true (2.3.1):
          a. if it is the last goal needed for an operator: verify that the operator's
             other preconditions are still true; if so apply its ADD and DELETE lists
             (2.3.2), build its EMT entry (2.3.3), add it to the plan and pop the goal;
             if not, backtrack (2.3.4);
          b. otherwise pop the top goal.
       2. Otherwise find the operators with an ADD-LIST condition matching the goal
          (2.3.5); if none, backtrack; else select the best (2.3.6), instantiate it to
          the goal (2.3.7) and push its preconditions.
    C. If a plan was found build the task tree (2.3.8), else signal that there is none.

Here an operator chosen in B.2 is pushed as an *apply frame* beneath its preconditions
(the first precondition on top, so they are met in the order written); "the last goal
needed for an operator" is then the moment that frame reaches the top, where B.1.a
verifies all its preconditions at once. The EMT (Execution Monitoring Table) and the
task tree are built from the finished plan (`emt.py`, `task_tree.py`).

What the seed left out (2.3.4), our reading:

- Every choice is a choice point: which world condition a goal with open parameters
  matches (2.3.1; a goal true under some binding is not also achieved anew), which
  rule use achieves a goal (2.3.6 gives their order), which object an open parameter
  takes when its operator is applied with nothing having bound it (objects of its type
  for ``#Type``, every object the problem names for ``*``).
- When B.1.a finds that a precondition met earlier has been undone, those
  preconditions are pushed again to be re-achieved (STRIPS' own remedy, "an
  alternative use of the operators to achieve the preconditions"); if that fails in
  turn, the search backtracks to the latest choice point with an untried alternative,
  undoing the world model through its trail.
- Repeated goal-stack states are detected: a (world model, goal stack) pair reached
  before is a cycle or an already failed subtree, so it is abandoned; and a goal that
  equals (open parameters aside) a goal an operator below it on the stack was chosen to
  achieve is never expanded again (a subgoal loop). On a finite state space this makes
  the search end; `max_steps` bounds it in any case ("a limit on search effort").
- The search ends with the first plan found, as in the seed.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from typing import NamedTuple

from .instantiation import (
    CompiledOperator,
    Open,
    Pattern,
    Token,
    Var,
    canonical,
    delete_matches,
    join,
    make_pattern,
    world_matches,
)
from .operator_choice import OperatorIndex, Use, rank
from .plan import SearchOutcome, Step
from .world_model import WorldModel

DEFAULT_MAX_STEPS = 500_000          # goal-stack steps; Cranfield needs 255, 1,000 parts 15,000


class Goal(NamedTuple):
    """A goal-stack frame holding a condition to make true."""

    pattern: Pattern


class Apply(NamedTuple):
    """A goal-stack frame holding a rule use to apply once its preconditions are met."""

    op: int
    values: tuple[Token, ...]
    purpose: Pattern


class Frame:
    """One cell of the goal stack, an immutable linked list (so a choice point keeps its stack).

    `key` hashes the whole stack from this cell down; `apply` is the nearest apply frame
    below (the chain of goals being worked for, for the subgoal-loop check).
    """

    __slots__ = ("entry", "below", "depth", "key", "apply")

    def __init__(self, entry: Goal | Apply, below: Frame | None) -> None:
        self.entry = entry
        self.below = below
        if below is None:
            self.depth, self.key, self.apply = 1, hash((entry, 0)), None
        else:
            self.depth = below.depth + 1
            self.key = hash((entry, below.key))
            self.apply = below if below.entry.__class__ is Apply else below.apply


def _token(t: Token, bindings: Mapping[Var, Token]) -> Token:
    if t.__class__ is str:
        return t
    value = bindings.get(t.var)  # type: ignore[union-attr]
    return t if value is None else join(value, t.suffix)  # type: ignore[union-attr]


def _pattern(p: Pattern, bindings: Mapping[Var, Token]) -> Pattern:
    if p.text is not None:
        return p
    return make_pattern(p.predicate, tuple(_token(a, bindings) for a in p.args))


def substitute(top: Frame | None, bindings: Mapping[Var, Token]) -> Frame | None:
    """Seed 2.3.7 across the stack: instantiate bound parameters wherever they occur.

    Only frames at or above the lowest owner depth of the bound variables can mention
    them, so only those are rebuilt.
    """
    if not bindings or top is None:
        return top
    floor = min(v.owner for v in bindings)
    rebuilt = []
    while top is not None and top.depth >= floor:
        rebuilt.append(top.entry)
        top = top.below
    for entry in reversed(rebuilt):
        if entry.__class__ is Goal:
            entry = Goal(_pattern(entry.pattern, bindings))
        else:
            entry = Apply(entry.op, tuple(_token(v, bindings) for v in entry.values),
                          _pattern(entry.purpose, bindings))
        top = Frame(entry, top)
    return top


class Choice(NamedTuple):
    """A choice point: where to undo to, and the alternatives not yet tried."""

    mark: int
    plan_length: int
    alternatives: Iterator[Callable[[], Frame | None]]


class GoalStackSearch:
    """One run of the search; `run()` returns a `SearchOutcome`."""

    def __init__(self, operators: tuple[CompiledOperator, ...], world: WorldModel, goal: Pattern,
                 objects: tuple[str, ...], objects_of_type: Mapping[str, tuple[str, ...]],
                 difficult: frozenset[str] = frozenset(), max_steps: int = DEFAULT_MAX_STEPS) -> None:
        self.ops = operators
        self.index = OperatorIndex(operators)
        self.world = world
        self.objects = objects
        self.types = objects_of_type
        self.difficult = difficult
        self.max_steps = max_steps
        self.stack: Frame | None = Frame(Goal(goal), None)    # step A
        self.plan: list[Step] = []
        self.choices: list[Choice] = []
        self.visited: set[tuple[int, int]] = set()
        self.effort = 0

    def run(self) -> SearchOutcome:
        """Step B until the stack empties (a plan), the alternatives run out, or the limit."""
        while True:
            if self.stack is None:
                return SearchOutcome("found", tuple(self.plan), self.effort, f"plan of {len(self.plan)} "
                                     f"actions found in {self.effort} goal-stack steps")
            if self.effort >= self.max_steps:
                break
            self.effort += 1
            key = (self.world.key, self.stack.key)
            if key in self.visited:
                progressed = False
            else:
                self.visited.add(key)
                top = self.stack
                progressed = self._goal(top) if top.entry.__class__ is Goal else self._apply(top)
            if not progressed and not self._backtrack():
                return SearchOutcome("no-plan", (), self.effort, "no plan: every alternative failed "
                                     f"after {self.effort} goal-stack steps")
        return SearchOutcome("limit", (), self.effort, "no plan found within the search effort limit of "
                             f"{self.max_steps} goal-stack steps")

    def _branch(self, alternatives: list[Callable[[], Frame | None]]) -> bool:
        """Take the first alternative now; keep the others as a choice point."""
        if not alternatives:
            return False
        if len(alternatives) > 1:
            self.choices.append(Choice(self.world.mark(), len(self.plan), iter(alternatives[1:])))
        self.stack = alternatives[0]()
        return True

    def _backtrack(self) -> bool:
        """Seed 2.3.4: resume the latest choice point that has an untried alternative."""
        while self.choices:
            choice = self.choices[-1]
            alternative = next(choice.alternatives, None)
            if alternative is None:
                self.choices.pop()
                continue
            self.world.undo(choice.mark)
            del self.plan[choice.plan_length:]
            self.stack = alternative()
            return True
        return False

    def _goal(self, top: Frame) -> bool:
        """B.1.b / B.2: pop a true goal (binding its open parameters), else achieve it."""
        goal = top.entry.pattern  # type: ignore[union-attr]
        if goal.text is not None:
            if goal.text in self.world:
                self.stack = top.below
                return True
            return self._achieve(top, goal)
        matches = list(world_matches(goal, self.world, self.types))
        if not matches:
            return self._achieve(top, goal)
        below = top.below
        return self._branch([lambda m=m: substitute(below, m) for m in matches])

    def _achieve(self, top: Frame, goal: Pattern) -> bool:
        """B.2: push the preconditions of each rule use able to achieve `goal`, best first."""
        chain = top.apply
        key = canonical(goal)
        while chain is not None:
            if canonical(chain.entry.purpose) == key:  # type: ignore[union-attr]
                return False
            chain = chain.apply
        uses = rank(self.index.uses(goal, top.depth, self.types), self.world, self.difficult, self.types)
        return self._branch([lambda u=u: self._expand(top, goal, u) for u in uses])

    def _expand(self, top: Frame, goal: Pattern, use: Use) -> Frame:
        below = substitute(top.below, use.forced)
        stack = Frame(Apply(use.op.index, use.values, _pattern(goal, use.forced)), below)
        for pre in reversed(use.op.pre):
            stack = Frame(Goal(pre.instantiate(use.values)), stack)
        return stack

    def _apply(self, top: Frame) -> bool:
        """B.1.a: bind what is still open, verify the preconditions, apply the operator."""
        entry: Apply = top.entry  # type: ignore[assignment]
        op = self.ops[entry.op]
        for value in entry.values:
            if value.__class__ is Open:
                var = value.var  # type: ignore[union-attr]
                pool = self.objects if var.type is None else self.types.get(var.type, ())
                return self._branch([lambda o=o, v=var: substitute(top, {v: o}) for o in pool])
        pres = [t.ground(entry.values) for t in op.pre]  # type: ignore[arg-type]
        undone = [p for p in pres if p.text not in self.world]
        if undone:
            return self._branch([lambda: self._repush(top, undone)])
        self._execute(op, entry.values, pres)
        self.stack = top.below
        return True

    def _repush(self, top: Frame, undone: list[Pattern]) -> Frame:
        stack = top
        for pre in reversed(undone):
            stack = Frame(Goal(pre), stack)
        return stack

    def _execute(self, op: CompiledOperator, values: tuple[Token, ...], pres: list[Pattern]) -> None:
        """Seed 2.3.2 (DELETE-LIST, then ADD-LIST) and B.1.a.iii (add to the plan)."""
        world = self.world
        deletes = [t.ground(values) for t in op.delete]  # type: ignore[arg-type]
        deleted = []
        for d in deletes:
            for text in delete_matches(d, world):
                world.delete(text)
                deleted.append(text)
        adds = [t.ground(values) for t in op.add]  # type: ignore[arg-type]
        for a in adds:
            world.add(a.text, a.predicate, a.args)  # type: ignore[arg-type]
        bindings = tuple((p.name, v) for p, v in zip(op.params, values, strict=True))
        self.plan.append(Step(len(self.plan) + 1, op.action_text(values), op.operator.name,  # type: ignore
                              bindings, tuple(p.text for p in pres), tuple(a.text for a in adds),  # type: ignore
                              tuple(d.text for d in deletes), tuple(deleted)))  # type: ignore[misc]
