"""Shared material of the planner tests: small domains in the seed's format, and checkers
that replay a plan independently of the planner's own search.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path

from abba.planner import Problem, Step, load_problem

BLOCKS_RULES = """\
Pickup(*x) PRECONDITIONS: Clear(*x) Ontable(*x) Handempty END
DELETE-LIST: Clear(*x) Ontable(*x) Handempty END
ADD-LIST: Holding(*x) END

Putdown(*x) PRECONDITIONS: Holding(*x) END
DELETE-LIST: Holding(*x) END
ADD-LIST: Ontable(*x) Clear(*x) Handempty END

Stack(*x,*y) PRECONDITIONS: Clear(*y) Holding(*x) END
DELETE-LIST: Holding(*x) Clear(*y) END
ADD-LIST: On(*x,*y) Clear(*x) Handempty END

Unstack(*x,*y) PRECONDITIONS: On(*x,*y) Clear(*x) Handempty END
DELETE-LIST: On(*x,*y) Clear(*x) Handempty END
ADD-LIST: Holding(*x) Clear(*y) END
"""


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def blocks_problem(folder: Path, towers: Sequence[Sequence[str]], goal_on: Sequence[tuple[str, str]]
                   ) -> Problem:
    """A blocks world in the seed's format: `towers` bottom first; the goal is a Finish
    operator whose preconditions are the On goals in the order given."""
    finish = ("Finish PRECONDITIONS: " + " ".join(f"On({a},{b})" for a, b in goal_on)
              + " END DELETE-LIST: END ADD-LIST: Done END\n\n")
    facts = ["Handempty"]
    for tower in towers:
        facts.append(f"Ontable({tower[0]})")
        facts += [f"On({upper},{lower})" for lower, upper in zip(tower, tower[1:], strict=False)]
        facts.append(f"Clear({tower[-1]})")
    ops = write(folder, "blocks.txt", finish + BLOCKS_RULES)
    init = write(folder, "blocks-initial.txt", "\n".join(facts) + "\n")
    return load_problem(ops, init, "Done")


def blocks_plan_is_valid(towers: Sequence[Sequence[str]], actions: Iterable[str],
                         goal_on: Sequence[tuple[str, str]]) -> bool:
    """Replay blocks-world actions with the textbook semantics, written here independently."""
    on = {upper: lower for t in towers for lower, upper in zip(t, t[1:], strict=False)}
    table = {t[0] for t in towers}
    held: str | None = None

    def clear(b: str) -> bool:
        return b not in on.values() and b != held

    for action in actions:
        name, _, rest = action.partition("(")
        args = rest.rstrip(")").split(",") if rest else []
        if name == "Pickup" and held is None and args[0] in table and clear(args[0]):
            table.discard(args[0])
            held = args[0]
        elif name == "Putdown" and held == args[0]:
            table.add(held)
            held = None
        elif name == "Stack" and held == args[0] and clear(args[1]):
            on[args[0]] = args[1]
            held = None
        elif name == "Unstack" and held is None and on.get(args[0]) == args[1] and clear(args[0]):
            del on[args[0]]
            held = args[0]
        elif name == "Finish":
            return held is None and all(on.get(a) == b for a, b in goal_on)
        else:
            return False
    return False


def replay(steps: Sequence[Step], initial: Iterable[str], goal: str) -> None:
    """Replay instantiated steps in STRIPS semantics; assert each is applicable and the goal holds.

    A DELETE-LIST condition with ``-`` removes every condition that matches it.
    """
    state = set(initial)
    for step in steps:
        missing = [p for p in step.preconditions if p not in state]
        assert not missing, f"step {step.number} {step.action}: preconditions not met: {missing}"
        for d in step.delete:
            state -= {c for c in state if _matches(d, c)}
        state |= set(step.add)
    assert goal in state, f"the goal {goal} does not hold after the plan"


def _matches(pattern: str, cond: str) -> bool:
    if "-" not in pattern.replace("(", ",").replace(")", ",").split(","):
        return pattern == cond
    p_name, _, p_rest = pattern.partition("(")
    c_name, _, c_rest = cond.partition("(")
    p_args, c_args = p_rest[:-1].split(","), c_rest[:-1].split(",")
    return p_name == c_name and len(p_args) == len(c_args) and all(
        a == "-" or a == b for a, b in zip(p_args, c_args, strict=True))
