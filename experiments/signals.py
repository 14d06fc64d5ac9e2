"""SIGTERM handled as Ctrl-C: a run stopped by `kill` or a batch system's time limit
keeps what it did (its summary with `"complete": false`, a finished recording), as one
stopped at the keyboard does.

The handler only notes the signal; the loops that can stop cleanly (an episode's
progress callback, a sweep after each finished episode) call `check_terminated`, which
raises `Terminated` there. (Raised from the handler itself, it surfaced inside a
compiled kernel's call as a SystemError.)"""

from __future__ import annotations

import signal
from types import FrameType


class Terminated(KeyboardInterrupt):
    """The process was sent SIGTERM; exit status 143 (128 + 15)."""

    exit_status = 143


_requested = False


def _note_sigterm(signum: int, frame: FrameType | None) -> None:
    global _requested
    _requested = True


def handle_sigterm() -> None:
    """From now on SIGTERM asks the running loop to stop (`check_terminated`)."""
    signal.signal(signal.SIGTERM, _note_sigterm)


def check_terminated() -> None:
    """Raise `Terminated` if SIGTERM has arrived."""
    if _requested:
        raise Terminated()


def sigterm_received() -> bool:
    """Whether SIGTERM has arrived (a sweep's workers, signalled with it, may die first)."""
    return _requested


def exit_status(interrupt: KeyboardInterrupt | None = None) -> int:
    """The status of an interrupted process: 130 for Ctrl-C, 143 for SIGTERM (Typer turns
    every KeyboardInterrupt into exit 130, so the signal itself is what tells them apart)."""
    return Terminated.exit_status if _requested or isinstance(interrupt, Terminated) else 130
