"""The radio channel between the robots: messages with latency and loss (issue 5).

Flo announces on it when it starts to dump and, when done, where the pile lies relative
to itself (ABBA paper, seed 001, the experiment opening section 2); Joh reads its inbox
once per tick (DESIGN.md's tick, step 2). The channel is deliberately plain: every
message arrives `latency_s` after it was sent unless it is lost, which happens to each
message independently with probability `loss`, drawn from the channel's own seeded
generator (so the robots' own random streams do not depend on the radio traffic).
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True)
class RadioParams:
    """`latency_s` (s, >= 0) from send to delivery; `loss` in [0, 1], per message."""

    latency_s: float = 0.05
    loss: float = 0.0

    def __post_init__(self) -> None:
        if self.latency_s < 0:
            raise ValueError("radio latency_s must be >= 0")
        if not 0.0 <= self.loss <= 1.0:
            raise ValueError("radio loss must be in [0, 1]")


@dataclass(frozen=True, order=True)
class Message:
    """One message: when it is delivered, a sequence number (keeps sends in order), who
    sent it, its kind (e.g. "dump_start", "dump_done") and a plain-data payload."""

    deliver_s: float
    seq: int
    sent_s: float = field(compare=False)
    sender: str = field(compare=False)
    kind: str = field(compare=False)
    payload: dict[str, Any] = field(compare=False, default_factory=dict)
    truth: dict[str, Any] = field(compare=False, default_factory=dict)
    """Ground truth riding along for the summaries (e.g. the particles a dump left);
    never read by a robot's senses or behaviours."""


class Radio:
    """A broadcast channel with one inbox: `send` now, `receive` what has arrived."""

    def __init__(self, params: RadioParams, rng: np.random.Generator) -> None:
        self.params = params
        self.rng = rng
        self._queue: list[Message] = []
        self._seq = 0
        self.sent = 0
        self.lost = 0
        self.delivered = 0
        self.sent_kinds: dict[str, int] = {}
        """Messages sent per kind (lost ones included)."""
        self.keep_lost = False
        """Keep lost messages for `lost_by` (set by whoever reads them: Joh's ground
        truth); unread, they are dropped."""
        self._lost: list[Message] = []

    def send(self, t: float, sender: str, kind: str, truth: dict[str, Any] | None = None,
             **payload: Any) -> bool:
        """Send a message at time `t` (s); False if the channel loses it. `truth` is
        ground truth for the summaries, carried but not part of what is said."""
        self.sent += 1
        self.sent_kinds[kind] = self.sent_kinds.get(kind, 0) + 1
        self._seq += 1
        message = Message(t + self.params.latency_s, self._seq, t, sender, kind,
                          dict(payload), dict(truth or {}))
        if self.params.loss > 0.0 and self.rng.random() < self.params.loss:
            self.lost += 1
            if self.keep_lost:
                heapq.heappush(self._lost, message)
            return False
        heapq.heappush(self._queue, message)
        return True

    def receive(self, t: float) -> list[Message]:
        """Every message delivered by time `t`, oldest first."""
        out = []
        while self._queue and self._queue[0].deliver_s <= t + 1e-9:
            out.append(heapq.heappop(self._queue))
        self.delivered += len(out)
        return out

    def lost_by(self, t: float) -> list[Message]:
        """Every lost message that would have been delivered by time `t`, oldest first
        (with `keep_lost`): for ground truth (what was said and never heard), not for a
        robot's inbox."""
        out = []
        while self._lost and self._lost[0].deliver_s <= t + 1e-9:
            out.append(heapq.heappop(self._lost))
        return out

    @property
    def in_flight(self) -> int:
        return len(self._queue)
