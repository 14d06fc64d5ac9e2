"""Each robot's network file, loaded with parameter overrides (e.g. `flo.gamma=60`)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from abba import Network, NetworkError
from abba.network_file import spec_from_mapping
from abba.spec import Params
from abba.yamlfile import YamlSyntaxError, line_of, load_with_lines, read_text

NETWORK_DIR = Path(__file__).parent
NETWORK_FILES = {"flo": NETWORK_DIR / "flo.yaml", "joh": NETWORK_DIR / "joh.yaml"}


def load_network(path: Path, overrides: Mapping[str, Any] | None = None) -> Network:
    """Load a network file, replacing `params` entries by `overrides` first.

    Raises NetworkError naming the file and line, or `params.KEY` for a bad override."""
    source = str(path)
    try:
        data, lines = load_with_lines(read_text(path))
    except YamlSyntaxError as exc:
        raise NetworkError((), exc.problem, source, exc.line) from None
    overrides = dict(overrides or {})
    for key in overrides:
        if key not in Params.names():
            raise NetworkError(("params", key), f"unknown network parameter {key!r} (known: "
                               f"{', '.join(Params.names())})", "--param")
    if overrides and isinstance(data, dict):
        data = {**data, "params": {**(data.get("params") or {}), **overrides}}
    try:
        return Network(spec_from_mapping(data))
    except NetworkError as exc:
        if exc.key_path[:1] == ("params",) and exc.key_path[1:2] and exc.key_path[1] in overrides:
            raise NetworkError(exc.key_path, exc.problem, "--param") from None
        raise exc.located(source, line_of(lines, exc.key_path)) from None
