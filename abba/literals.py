"""Literals: a condition or its negation, the unit of preconditions, goals and links.

A feature detector (FD) delivers one condition with a confidence C in [0, 1]. A literal
`c` is true when C(c) > T; `not c` is true when C(c) <= T and has confidence 1 - C(c)
(spec section 1). Inside the engine a literal is an integer `2 * condition + negated`,
so truth and confidence of every literal come from one vectorised expression.
"""

from __future__ import annotations

from dataclasses import dataclass

NEGATION = "not "


@dataclass(frozen=True, slots=True, order=True)
class Literal:
    """A condition name, possibly negated (a negative precondition or goal)."""

    condition: str
    negated: bool = False

    @classmethod
    def parse(cls, text: str) -> Literal:
        """Read `"c"` or `"not c"`; raises ValueError on an empty name."""
        if not isinstance(text, str):
            raise ValueError(f"a literal must be a string like 'c' or 'not c', not {text!r}")
        text = text.strip()
        negated = text.startswith(NEGATION)
        name = text[len(NEGATION):].strip() if negated else text
        if not name or " " in name:
            raise ValueError(f"{text!r} is not a literal (expected 'c' or 'not c')")
        return cls(name, negated)

    def __str__(self) -> str:
        return f"{NEGATION}{self.condition}" if self.negated else self.condition

    def negation(self) -> Literal:
        return Literal(self.condition, not self.negated)


def literal_index(condition_index: int, negated: bool) -> int:
    """The engine's integer code of a literal."""
    return 2 * condition_index + int(negated)
