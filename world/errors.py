"""The one user-facing error of the world package: a scenario that is wrong.

Its text is one line, `FILE:LINE: key.path: what is wrong`, so the command line can print
it as it is and exit with status 2.
"""

from __future__ import annotations

KeyPath = tuple[str | int, ...]


class ScenarioError(ValueError):
    """A scenario file or mapping is wrong; `str()` is one line naming file, line, key."""

    def __init__(self, source: str, line: int | None, path: str, problem: str) -> None:
        self.source, self.line, self.path, self.problem = source, line, path, problem
        where = f"{source}:{line}" if line is not None else source
        text = f"{where}: {path}: {problem}" if path else f"{where}: {problem}"
        super().__init__(" ".join(text.splitlines()))


def format_path(path: KeyPath) -> str:
    """`("furniture", 2, "size")` -> `"furniture[2].size"`; the root is `"(top)"`."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out or "(top)"
