"""The behaviour a competence module (CM) runs, with an explicit lifecycle.

A CM's behaviour is `initialise`d when its CM becomes active, `update`d once per tick
while it stays active (setting wheel speeds and tools), and `terminate`d when its CM is
deactivated, whether it finished or was pre-empted by another CM. `update` returns
RUNNING, or SUCCESS / FAILURE when the behaviour finished (target reached, timeout,
stall): the controller then reports `finish()` to the network (spec section 5).
"""

from __future__ import annotations

from enum import Enum
from typing import Generic, TypeVar

Robot = TypeVar("Robot")


class Status(Enum):
    RUNNING = "running"
    SUCCESS = "success"
    FAILURE = "failure"


class Behaviour(Generic[Robot]):
    """Base class of the code a CM runs; subclasses override the lifecycle methods."""

    name: str = "behaviour"

    def initialise(self, robot: Robot) -> None:
        """Called when the CM becomes active."""

    def update(self, robot: Robot, dt: float) -> Status:
        """Called every tick while the CM is active."""
        return Status.RUNNING

    def done(self, robot: Robot) -> Status | None:
        """Called every tick, right after the FDs and before the network step, while the
        CM is active: SUCCESS or FAILURE if the FDs show the behaviour has finished (a
        Forward that reached its location reports it before leaving its precondition)."""
        return None

    def terminate(self, robot: Robot, status: Status) -> None:
        """Called when the CM stops being active (RUNNING here means pre-empted)."""
