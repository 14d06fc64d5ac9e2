"""Errors of the engine's edge: bad network descriptions and bad step inputs."""

from __future__ import annotations


class NetworkError(ValueError):
    """A network description is invalid at `key_path` (e.g. ``modules[2].reflex``).

    `source` is the file it came from and `line` the YAML line, when known; `str()` is one
    line naming all three, ready to print to a user.
    """

    def __init__(self, key_path: tuple[str | int, ...], problem: str,
                 source: str | None = None, line: int | None = None) -> None:
        self.key_path = key_path
        self.problem = problem
        self.source = source
        self.line = line
        super().__init__(self._format())

    @property
    def path_text(self) -> str:
        return format_key_path(self.key_path)

    def located(self, source: str, line: int | None) -> NetworkError:
        """The same error, placed in a file at a line."""
        return NetworkError(self.key_path, self.problem, source, line)

    def _format(self) -> str:
        where = ""
        if self.source is not None:
            where = self.source + (f":{self.line}" if self.line is not None else "") + ": "
        key = self.path_text
        return f"{where}{key + ': ' if key else ''}{self.problem}"


def format_key_path(key_path: tuple[str | int, ...]) -> str:
    """``("modules", 2, "reflex")`` -> ``modules[2].reflex``."""
    out = ""
    for part in key_path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out
