"""The planning domains shipped with the package, as data files under ``domains/``.

- ``cranfield``: the Cranfield Benchmark of the seed (appendix A rules, OCR repaired):
  ``operators.txt``, ``disassembled.txt`` (all 17 parts at home, the hand empty: the
  initial state), ``assembled.txt`` (the start of a disassembly), ``goal.txt``
  (``Assembled(Benchmark)``);
- ``cleaning``: the two-robot cleaning job of the ABBA paper, typed by robot (``#Flo``,
  ``#Joh``): ``operators.txt``, ``initial.txt``, ``types.txt``, ``difficulties.txt``,
  ``goal.txt`` (``Clean(Lab)``).
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from .errors import PlanSemanticError
from .parser import parse_goal, read_text
from .planner import load_problem
from .task import Problem


@dataclass(frozen=True)
class Example:
    """A shipped domain: its folder and the file names of each input of seed 2.2."""

    name: str
    description: str
    initial: str
    types: str | None = None
    difficulties: str | None = None

    @property
    def folder(self) -> Path:
        return Path(str(resources.files(__package__) / "domains" / self.name))

    def path(self, file: str) -> Path:
        return self.folder / file

    @property
    def goal(self) -> str:
        """The example's goal condition, as text."""
        path = self.path("goal.txt")
        return str(parse_goal(read_text(path, "goal"), str(path)))


EXAMPLES = {
    "cranfield": Example("cranfield", "Cranfield Benchmark assembly (seed appendices A-C)",
                         "disassembled.txt"),
    "cleaning": Example("cleaning", "two-robot cleaning job (Flo sweeps, Joh vacuums)", "initial.txt",
                        "types.txt", "difficulties.txt"),
}


def example(name: str) -> Example:
    """The shipped example `name`; a one-line `PlanSemanticError` if there is none."""
    try:
        return EXAMPLES[name]
    except KeyError:
        raise PlanSemanticError("--example", f"no example '{name}' (there are: "
                                             f"{', '.join(EXAMPLES)})") from None


def load_example(name: str, goal: str | None = None, initial: Path | None = None) -> Problem:
    """The problem of a shipped example, optionally with another goal or initial state."""
    ex = example(name)
    return load_problem(ex.path("operators.txt"), initial or ex.path(ex.initial), goal or ex.goal,
                        ex.path(ex.types) if ex.types else None,
                        ex.path(ex.difficulties) if ex.difficulties else None, name=name)
