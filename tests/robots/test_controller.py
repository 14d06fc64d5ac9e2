"""The network controller's books: finishes by outcome, active time, behaviour switches."""

from __future__ import annotations

import pytest

from abba import Network
from abba.trace import EventTrace
from robots.behaviour import Behaviour, Status
from robots.controller import NetworkController


class Scripted(Behaviour):
    """Returns the given statuses tick by tick, then RUNNING."""

    def __init__(self, statuses: list[Status]) -> None:
        self.statuses = list(statuses)

    def update(self, robot, dt):
        return self.statuses.pop(0) if self.statuses else Status.RUNNING


def controller(behaviour: Behaviour) -> tuple[NetworkController, dict[str, float]]:
    net = Network.from_dict({"params": {"theta": 5, "refractory_s": 1.0}, "conditions": ["a"],
                             "modules": [{"name": "M", "preconditions": ["a"]}]})
    confidences = {"a": 1.0}
    return NetworkController("r", net, lambda robot: dict(confidences), {"M": behaviour},
                             EventTrace(), 0.01), confidences


def test_a_failure_counts_as_one_failure_and_its_tick_as_active_time():
    ctl, _ = controller(Scripted([Status.RUNNING, Status.RUNNING, Status.FAILURE]))
    for k in range(3):
        ctl.tick(None, 0.01 * k)
    assert ctl.finished["M"] == {"success": 0, "failure": 1}
    assert ctl.active_time_s["M"] == pytest.approx(0.03)     # three ticks of 10 ms ran M


def test_a_switch_to_no_module_is_a_switch():
    ctl, confidences = controller(Scripted([]))
    ctl.tick(None, 0.0)                 # None -> M
    confidences["a"] = 0.0
    ctl.tick(None, 0.01)                # M -> None: no longer executable
    assert ctl.active is None and ctl.switches == 2
