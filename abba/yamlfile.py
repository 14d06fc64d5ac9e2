"""Reading YAML user files while keeping the line of every key, for one-line error messages."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

KeyPath = tuple[str | int, ...]


class Loader(yaml.SafeLoader):
    """PyYAML's safe loader, reading exponent numbers as YAML 1.2 does: `1e3` and
    `2.5E-4` are floats. (PyYAML follows YAML 1.1, which wants a dot and a signed
    exponent, `1.0e+3`, and reads `1e3` as the string '1e3'.)"""


Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


def safe_load(text: str) -> Any:
    """`yaml.safe_load` with YAML 1.2's exponent numbers (`Loader`)."""
    return yaml.load(text, Loader=Loader)


class YamlSyntaxError(ValueError):
    """The file is not valid YAML; `line` is 1-based when known."""

    def __init__(self, problem: str, line: int | None) -> None:
        self.problem = problem
        self.line = line
        super().__init__(problem)


def load_with_lines(text: str) -> tuple[Any, dict[KeyPath, int]]:
    """Parse YAML text; return the data and a map from key path to 1-based line."""
    try:
        node = yaml.compose(text, Loader=Loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise YamlSyntaxError(f"YAML syntax error: {problem}",
                              mark.line + 1 if mark else None) from None
    lines: dict[KeyPath, int] = {}
    if node is None:
        return None, lines
    try:
        data = _construct(node, (), lines)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise YamlSyntaxError(f"YAML error: {getattr(exc, 'problem', exc)}",
                              mark.line + 1 if mark else None) from None
    return data, lines


def _construct(node: yaml.Node, path: KeyPath, lines: dict[KeyPath, int]) -> Any:
    lines[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        out: dict[Any, Any] = {}
        for key_node, value_node in node.value:
            key = yaml.SafeLoader(" ").construct_object(key_node, deep=True)
            if not isinstance(key_node, yaml.ScalarNode):
                raise YamlSyntaxError(f"a key must be a name, not {key!r}",
                                      key_node.start_mark.line + 1)
            if key in out:
                raise YamlSyntaxError(f"duplicate key {key!r}", key_node.start_mark.line + 1)
            lines[path + (key,)] = key_node.start_mark.line + 1
            out[key] = _construct(value_node, path + (key,), lines)
            lines[path + (key,)] = key_node.start_mark.line + 1
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_construct(item, path + (i,), lines) for i, item in enumerate(node.value)]
    loader = yaml.SafeLoader(" ")
    return loader.construct_object(node, deep=True)


def line_of(lines: dict[KeyPath, int], key_path: KeyPath) -> int | None:
    """Line of the deepest existing prefix of `key_path`."""
    for n in range(len(key_path), -1, -1):
        if key_path[:n] in lines:
            return lines[key_path[:n]]
    return None


def read_text(path: str | Path) -> str:
    """The file's text; OSError propagates for the caller to report."""
    return Path(path).read_text(encoding="utf-8")
