"""The task tree for the Dynamic Task Allocator (DTA; seed 2.3.8), built from a finished plan.

The planner plans at the subtask level: each operator of the plan is a subtask, and
(for want of a finer breakdown) its own single elemental sub-subtask. The exception
(seed 2.3.8, Fig. 2): a FIND and the MOVE-ARM right after it must be done by the same
resource, so they become the two elemental sub-subtasks of one common subtask,
allocated as one unit. Which operator pairs are grouped so is a parameter, the seed's
``Find`` then ``Move-Arm`` by default.
"""

from __future__ import annotations

from collections.abc import Sequence

from .plan import Step, Subtask, TaskTree

GROUPED = (("Find", "Move-Arm"),)


def task_tree(job: str, steps: Sequence[Step], grouped: Sequence[tuple[str, str]] = GROUPED) -> TaskTree:
    """The job (its goal) over its subtasks, each over its elemental sub-subtasks."""
    pairs = set(grouped)
    subtasks = []
    i = 0
    while i < len(steps):
        step = steps[i]
        nxt = steps[i + 1] if i + 1 < len(steps) else None
        if nxt is not None and (step.operator, nxt.operator) in pairs:
            subtasks.append(Subtask(f"{step.action} + {nxt.action}", (step.number, nxt.number),
                                    (step.action, nxt.action)))
            i += 2
        else:
            subtasks.append(Subtask(step.action, (step.number,), (step.action,)))
            i += 1
    return TaskTree(job, tuple(subtasks))
