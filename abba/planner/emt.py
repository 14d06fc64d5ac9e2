"""The Execution Monitoring Table (EMT; seed 2.3.3 and 3.2.1), built from a finished plan.

For each task t_k of the plan t_1 ... t_n the EMT holds (seed 3.2.1):

- PRECONDITIONS: the instantiated preconditions P_k of t_k;
- CONTINUING CONDITIONS: "all ADD LIST conditions, A, of previous tasks t_1 ... t_k-1,
  which have not yet appeared on the PRECONDITIONS list, P, or DELETE LIST, D, of a
  subsequent task" -- subsequent to the task that added them, up to and including t_k
  (appendix C: Grasp(Casing1) has no continuing conditions, since it needs both
  Found(Casing1) and At(Hand,Casing1:Hover-pos) itself). A DELETE-LIST condition with
  ``-`` counts for every condition it matches. A condition added again is the newer one;
  they are listed newest first, the order of appendix C;
- ADD LIST and DELETE LIST conditions of t_k.

The seed's section 2.3.3 words the rule for the PRECONDITIONS list only; 3.2.1 adds the
DELETE LIST, which is what is implemented (a condition a later task undoes on purpose
is not expected to stay true).
"""

from __future__ import annotations

from collections.abc import Sequence

from .instantiation import delete_matches, make_pattern
from .plan import EMTEntry, Step
from .task import split_condition
from .world_model import WorldModel


def execution_monitoring_table(steps: Sequence[Step]) -> tuple[EMTEntry, ...]:
    """One EMT entry per plan step, in plan order."""
    pending = WorldModel()          # ADD-LIST conditions still expected to hold, oldest first
    rows = []
    for step in steps:
        for text in step.preconditions:
            pending.delete(text)
        for text in step.delete:
            for match in delete_matches(make_pattern(*split_condition(text)), pending):
                pending.delete(match)
        rows.append(EMTEntry(step.number, step.action, step.preconditions, tuple(reversed(pending.facts)),
                             step.add, step.delete))
        for text in step.add:
            pending.delete(text)
            pending.add(text, *split_condition(text))
        pending.trail.clear()       # no undo is needed here
    return tuple(rows)
