"""Errors in the job planner's input: rule files, world files, goals, types, difficulties.

Each error's `str()` is one line ready to print to a user: a syntax error names
`file:line:column` and what was expected there; a semantic error names the file and
line of the rule (or condition) it is about and what is wrong with it.
"""

from __future__ import annotations


class PlannerInputError(ValueError):
    """The planner's input (seed section 2.2) is not usable; `str()` is one line."""


class PlanSyntaxError(PlannerInputError):
    """Text that does not follow the seed's grammar (section 2.2.1) at `source:line:column`."""

    def __init__(self, source: str, line: int, column: int, problem: str) -> None:
        self.source = source
        self.line = line
        self.column = column
        self.problem = problem
        super().__init__(f"{source}:{line}:{column}: {problem}")


class PlanSemanticError(PlannerInputError):
    """Well-formed input that means nothing usable (an unknown type, an unbound parameter...).

    `where` is ``file:line`` (or just the file, or the option name) of what it is about.
    """

    def __init__(self, where: str, problem: str) -> None:
        self.where = where
        self.problem = problem
        super().__init__(f"{where}: {problem}" if where else problem)
