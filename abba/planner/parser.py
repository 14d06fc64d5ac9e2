"""Parsing the seed's input formats (section 2.2) into `task.py` data.

The grammar of the action operator rules (seed 2.2.1, Backus-Naur form)::

    operator-rules ::= {operator-decl}1+
    operator-decl  ::= operator-name [":"] PRECONDITIONS: {condition}0+ END
                       DELETE-LIST: {condition}0+ END ADD-LIST: {condition}0+ END
    operator-name  ::= identifier ["(" parameter {"," parameter}0+ ")"]
    condition      ::= identifier ["(" parameter {"," parameter}0+ ")"]
    parameter      ::= identifier | "*" identifier | "#" identifier | "-"

An identifier is any run of printable characters except white space, ``,``, ``#``,
``(``, ``)`` and ``*`` (so ``Casing1:Hover-pos`` and ``Jig-axis>Hover-pos`` are single
identifiers). Conditions are separated by white space, usually one per line. The
optional ``:`` after the header is the seed's own example in 2.3.7. Our one extension:
``;`` starts a comment that runs to the end of the line (so ``;`` is not an identifier
character here).

Initial environmental conditions (2.2.3): ``{condition}1+``. Goal (2.2.2): one
condition. Object types (2.2.4): one ``OBJECT TYPE`` pair per line. Condition
difficulties (2.2.5): one condition name per line, naming the difficult level of two.

Every syntax error is a `PlanSyntaxError` naming ``file:line:column`` and what was
expected there.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from .errors import PlanSemanticError, PlanSyntaxError
from .task import WILDCARD, Condition, Operator

KEYWORDS = ("PRECONDITIONS:", "DELETE-LIST:", "ADD-LIST:", "END")
_SPECIAL = {"(": "(", ")": ")", ",": ","}
_NOT_IN_IDENTIFIER = set(" \t\r\n\f\v,#()*;")


@dataclass(frozen=True, slots=True)
class Token:
    """One lexical token: `kind` is ``word``, ``(``, ``)``, ``,``, ``newline`` or ``end``."""

    kind: str
    text: str
    line: int
    column: int

    def describe(self) -> str:
        if self.kind == "end":
            return "the end of the input"
        if self.kind == "newline":
            return "the end of the line"
        return f"'{self.text}'"


def tokens(text: str, source: str) -> Iterator[Token]:
    """Split `text` into tokens, tracking line and column (both from 1)."""
    line, col, i, n = 1, 1, 0, len(text)
    while i < n:
        ch = text[i]
        if ch == "\n":
            yield Token("newline", "\n", line, col)
            line, col, i = line + 1, 1, i + 1
        elif ch.isspace():
            i, col = i + 1, col + 1
        elif ch == ";":
            while i < n and text[i] != "\n":
                i += 1
        elif ch in _SPECIAL:
            yield Token(ch, ch, line, col)
            i, col = i + 1, col + 1
        else:
            start = i
            i += 1 if ch in "*#" else 0
            while i < n and text[i] not in _NOT_IN_IDENTIFIER:
                i += 1
            word = text[start:i]
            if i < n and text[i] in "*#":
                raise PlanSyntaxError(source, line, col + i - start,
                                      f"'{text[i]}' may only begin a parameter, not stand inside '{word}'")
            if not word.isprintable() or word in ("*", "#"):
                raise PlanSyntaxError(source, line, col, f"expected an identifier, found '{word}'")
            yield Token("word", word, line, col)
            col += i - start
    yield Token("end", "", line, col)


class _Reader:
    """A cursor over the tokens of one file, with the expect/raise helpers of the grammar."""

    def __init__(self, text: str, source: str, newlines: bool = False) -> None:
        self.source = source
        self.toks = [t for t in tokens(text, source) if newlines or t.kind != "newline"]
        self.pos = 0

    @property
    def peek(self) -> Token:
        return self.toks[self.pos]

    def next(self) -> Token:
        tok = self.toks[self.pos]
        self.pos += 1
        return tok

    def error(self, expected: str, tok: Token | None = None) -> PlanSyntaxError:
        tok = tok or self.peek
        return PlanSyntaxError(self.source, tok.line, tok.column,
                               f"expected {expected}, found {tok.describe()}")

    def expect_word(self, text: str) -> Token:
        tok = self.next()
        if tok.kind != "word" or tok.text != text:
            raise self.error(f"'{text}'", tok)
        return tok

    def skip_newlines(self) -> None:
        while self.peek.kind == "newline":
            self.pos += 1


def _name(reader: _Reader, what: str) -> Token:
    tok = reader.next()
    if tok.kind != "word" or tok.text in KEYWORDS or tok.text == WILDCARD or tok.text[0] in "*#":
        raise reader.error(what, tok)
    return tok


def _arguments(reader: _Reader, header: bool) -> tuple[str, ...]:
    """An optional ``(p1,p2,...)`` after a name; `header` forbids ``-`` (operator headers)."""
    if reader.peek.kind != "(":
        return ()
    reader.next()
    args = []
    while True:
        tok = reader.next()
        if tok.kind != "word" or tok.text in KEYWORDS or (header and tok.text == WILDCARD):
            raise reader.error("a parameter (an identifier, *name, #Type" + ("" if header else " or -") + ")",
                               tok)
        args.append(tok.text)
        sep = reader.next()
        if sep.kind == ")":
            return tuple(args)
        if sep.kind != ",":
            raise reader.error("',' or ')'", sep)


def _condition(reader: _Reader) -> Condition:
    name = _name(reader, "a condition")
    return Condition(name.text, _arguments(reader, header=False))


def _condition_list(reader: _Reader, keyword: str) -> tuple[Condition, ...]:
    reader.expect_word(keyword)
    conds = []
    while not (reader.peek.kind == "word" and reader.peek.text == "END"):
        if reader.peek.kind != "word" or reader.peek.text in KEYWORDS:
            raise reader.error(f"a condition or END to close {keyword}")
        conds.append(_condition(reader))
    reader.next()
    return tuple(conds)


def parse_operators(text: str, source: str = "<operators>") -> tuple[Operator, ...]:
    """Parse action operator rules (seed 2.2.1); raises `PlanSyntaxError`."""
    reader = _Reader(text, source)
    ops = []
    while reader.peek.kind != "end" or not ops:
        head = _name(reader, "an operator name")
        params = _arguments(reader, header=True)
        if reader.peek.kind == "word" and reader.peek.text == ":":
            reader.next()
        pre = _condition_list(reader, "PRECONDITIONS:")
        dele = _condition_list(reader, "DELETE-LIST:")
        add = _condition_list(reader, "ADD-LIST:")
        ops.append(Operator(head.text, params, pre, dele, add, f"{source}:{head.line}"))
    return tuple(ops)


def parse_conditions(text: str, source: str = "<conditions>") -> tuple[tuple[Condition, int], ...]:
    """Parse a file of environmental conditions (seed 2.2.3): each with its line number."""
    reader = _Reader(text, source)
    out = []
    while reader.peek.kind != "end" or not out:
        line = reader.peek.line
        out.append((_condition(reader), line))
    return tuple(out)


def parse_goal(text: str, source: str = "--goal") -> Condition:
    """Parse the goal condition (seed 2.2.2): exactly one condition."""
    reader = _Reader(text, source)
    goal = _condition(reader)
    if reader.peek.kind != "end":
        raise reader.error("the end of the goal (one condition)")
    return goal


def _lines(text: str, source: str) -> Iterator[list[Token]]:
    """The non-empty lines of a line-oriented file, as lists of tokens."""
    reader = _Reader(text, source, newlines=True)
    line: list[Token] = []
    for tok in reader.toks:
        if tok.kind in ("newline", "end"):
            if line:
                yield line
            line = []
        elif tok.kind != "word":
            raise PlanSyntaxError(source, tok.line, tok.column, f"expected a name, found {tok.describe()}")
        else:
            line.append(tok)


def parse_types(text: str, source: str = "<types>") -> tuple[tuple[str, str], ...]:
    """Parse object types (seed 2.2.4): one ``OBJECT TYPE`` pair per line."""
    pairs = []
    for line in _lines(text, source):
        if len(line) != 2:
            tok = line[2] if len(line) > 2 else line[0]
            col = tok.column if len(line) > 2 else tok.column + len(tok.text)
            found = f"'{tok.text}'" if len(line) > 2 else "the end of the line"
            what = "the end of the line" if len(line) > 2 else "a type after the object"
            raise PlanSyntaxError(source, tok.line, col, f"expected {what} (OBJECT TYPE), found {found}")
        for tok in line:
            if tok.text[0] in "*#" or tok.text == WILDCARD:
                raise PlanSyntaxError(source, tok.line, tok.column, f"expected a name, found '{tok.text}'")
        pairs.append((line[0].text, line[1].text))
    return tuple(pairs)


def parse_difficulties(text: str, source: str = "<difficulties>") -> frozenset[str]:
    """Parse condition difficulties (seed 2.2.5): one condition name per line."""
    names = []
    for line in _lines(text, source):
        if len(line) != 1:
            tok = line[1]
            raise PlanSyntaxError(source, tok.line, tok.column,
                                  f"expected the end of the line (one condition name), found '{tok.text}'")
        if line[0].text[0] in "*#" or line[0].text == WILDCARD:
            raise PlanSyntaxError(source, line[0].line, line[0].column,
                                  f"expected a condition name, found '{line[0].text}'")
        names.append(line[0].text)
    return frozenset(names)


def read_text(path: Path, what: str) -> str:
    """A file's text, or a one-line `PlanSemanticError` naming the file."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise PlanSemanticError(str(path), f"cannot read the {what} file: {reason}") from None
