"""Show a planned job: the numbered plan, the EMT (Execution Monitoring Table) in the layout
of the seed's appendix C, the task tree of seed 2.3.8, and one JSON-ready mapping.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from .plan import EMTEntry, PlanResult, TaskTree

_EMT_FIELDS = (("Preconditions", "preconditions"), ("Continuing Conditions", "continuing"),
               ("ADD List", "add"), ("DELETE List", "delete"))


def plan_text(result: PlanResult, goal: str) -> str:
    """The numbered linear plan, or the one-line reason there is none."""
    if not result.found:
        return result.outcome.message
    width = len(str(len(result.steps)))
    lines = [f"plan for {goal}: {len(result.steps)} actions ({result.outcome.effort} goal-stack steps)"]
    lines += [f"{s.number:>{width}}  {s.action}" for s in result.steps]
    return "\n".join(lines)


def emt_text(emt: Sequence[EMTEntry]) -> str:
    """Every EMT entry as in appendix C: one label per list, one condition per line."""
    pad = max(len(label) for label, _ in _EMT_FIELDS) + 2
    blocks = []
    for entry in emt:
        lines = [f"Subtask {entry.step}: {entry.action}"]
        for label, attr in _EMT_FIELDS:
            conds = getattr(entry, attr)
            head = f"  {label + ':':<{pad}}"
            lines.append((head + (conds[0] if conds else "")).rstrip())
            lines += [" " * len(head) + c for c in conds[1:]]
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


def tree_text(tree: TaskTree) -> str:
    """The task tree drawn with branches: job, subtasks, numbered elemental sub-subtasks."""
    lines = [tree.job]
    for i, sub in enumerate(tree.subtasks):
        last = i == len(tree.subtasks) - 1
        lines.append(("└── " if last else "├── ") + sub.name)
        for j, (num, action) in enumerate(zip(sub.steps, sub.elemental, strict=True)):
            branch = "└── " if j == len(sub.steps) - 1 else "├── "
            lines.append(("    " if last else "│   ") + branch + f"{num} {action}")
    return "\n".join(lines)


def tree_dict(tree: TaskTree) -> dict[str, Any]:
    return {"job": tree.job, "subtasks": [
        {"name": sub.name, "elemental": [{"step": n, "action": a}
                                         for n, a in zip(sub.steps, sub.elemental, strict=True)]}
        for sub in tree.subtasks]}


def result_dict(result: PlanResult) -> dict[str, Any]:
    """``{"found", "plan": [EMT rows with step and action], "tree"}``, the shape of ``--json``."""
    return {
        "found": result.found,
        "plan": [{"step": e.step, "action": e.action, "preconditions": list(e.preconditions),
                  "continuing": list(e.continuing), "add": list(e.add), "delete": list(e.delete)}
                 for e in result.emt],
        "tree": tree_dict(result.tree) if result.tree is not None else None,
    }
