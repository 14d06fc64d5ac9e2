"""The event trace: a time-ordered record of what happened, for results and recovery.

Entries are plain JSON-ready dicts `{"t": seconds, "source": ..., "kind": ..., **data}`;
the trace is what `events.jsonl` holds and what an execution monitor reads back.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any


@dataclass
class EventTrace:
    """Append-only list of events; `t` is simulated time, never wall-clock time."""

    events: list[dict[str, Any]] = field(default_factory=list)

    def record(self, t: float, source: str, kind: str, **data: Any) -> dict[str, Any]:
        event = {"t": round(float(t), 6), "source": source, "kind": kind, **data}
        self.events.append(event)
        return event

    def __len__(self) -> int:
        return len(self.events)

    def __iter__(self) -> Iterator[dict[str, Any]]:
        return iter(self.events)

    def since(self, index: int) -> list[dict[str, Any]]:
        """Events recorded after the first `index` (for incremental consumers)."""
        return self.events[index:]

    def of_kind(self, kind: str) -> list[dict[str, Any]]:
        return [e for e in self.events if e["kind"] == kind]

    def to_jsonl(self) -> str:
        """One JSON object per line, keys in a stable order."""
        return "".join(json.dumps(_plain(e), sort_keys=True) + "\n" for e in self.events)


def _plain(value: Any) -> Any:
    """Make numpy scalars and tuples JSON-ready; floats rounded so traces compare exactly."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if hasattr(value, "item"):
        value = value.item()
    if isinstance(value, float):
        return round(value, 6) if math.isfinite(value) else None
    return value
