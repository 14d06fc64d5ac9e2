"""The planner's output as plain immutable data: plan steps, Execution Monitoring Table
(EMT) entries, the task tree for the Dynamic Task Allocator (DTA).

Every condition here is fully instantiated text (no ``*`` or ``#`` left); ``-`` appears
only in DELETE lists, where it means "every matching condition" (seed 2.3.2).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Step:
    """One action of the linear plan (seed 2.3, step B.1.a.iii).

    `bindings` are the rule's parameters and their values, in the rule's order (a ``-``
    in a precondition is an anonymous parameter, named ``-1``, ``-2``...);
    `delete` is the instantiated DELETE-LIST and `deleted` what it removed from the
    planning world model at this point of the plan.
    """

    number: int
    action: str
    operator: str
    bindings: tuple[tuple[str, str], ...]
    preconditions: tuple[str, ...]
    add: tuple[str, ...]
    delete: tuple[str, ...]
    deleted: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class EMTEntry:
    """One row of the Execution Monitoring Table (seed 2.3.3 and 3.2.1).

    `continuing` are the conditions expected to stay true while the step runs: the
    ADD-LIST conditions of earlier steps that no step since (this one included) has
    had as a precondition or deleted, newest first as in the seed's appendix C.
    """

    step: int
    action: str
    preconditions: tuple[str, ...]
    continuing: tuple[str, ...]
    add: tuple[str, ...]
    delete: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class Subtask:
    """A subtask of the task tree (seed 2.3.8) and its elemental sub-subtasks (plan steps)."""

    name: str
    steps: tuple[int, ...]
    elemental: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class TaskTree:
    """The job broken into subtasks for the Dynamic Task Allocator (seed 2.3.8)."""

    job: str
    subtasks: tuple[Subtask, ...]


@dataclass(frozen=True, slots=True)
class SearchOutcome:
    """What the goal-stack search found.

    `status` is ``found``, ``no-plan`` (every alternative tried) or ``limit`` (the search
    effort limit reached first); `effort` counts goal-stack steps; `message` says it
    in one line.
    """

    status: str
    steps: tuple[Step, ...]
    effort: int
    message: str

    @property
    def found(self) -> bool:
        return self.status == "found"


@dataclass(frozen=True, slots=True)
class PlanResult:
    """A planned job: the search outcome with its Execution Monitoring Table and task tree."""

    outcome: SearchOutcome
    emt: tuple[EMTEntry, ...]
    tree: TaskTree | None

    @property
    def found(self) -> bool:
        return self.outcome.found

    @property
    def steps(self) -> tuple[Step, ...]:
        return self.outcome.steps

    @property
    def actions(self) -> list[str]:
        return [s.action for s in self.outcome.steps]
