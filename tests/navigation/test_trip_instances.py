"""Which instances make up one trip's route (experiments.navigation_run.trip_instances)."""

from __future__ import annotations

from experiments.navigation_run import trip_instances


def _active(cm: str | None, source: str = "flo") -> dict:
    return {"source": source, "kind": "cm_active", "cm": cm}


def _finished(cm: str, status: str, source: str = "flo") -> dict:
    return {"source": source, "kind": "cm_finished", "cm": cm, "status": status}


def test_a_trip_counts_the_instances_it_activated_not_the_one_left_running():
    events = [
        _finished("Forward@L22>L23", "success"),       # running when the goal was set
        _active("Forward@L23>L22"), _finished("Forward@L23>L22", "success"),
        _active("Stop"), _finished("Stop", "success"),  # a reflex: not an instance
        _active("Forward@L22>L21"), _finished("Forward@L22>L21", "failure"),
        _active("Forward@L5>L6", source="joh"), _finished("Forward@L5>L6", "success", "joh"),
        _active(None),
        _active("Forward@L22>L21"), _finished("Forward@L22>L21", "success"),
    ]
    succeeded, failed = trip_instances(events, "flo")
    assert succeeded == ["Forward@L23>L22", "Forward@L22>L21"]
    assert failed == ["Forward@L22>L21"]
    assert trip_instances(events, "joh") == (["Forward@L5>L6"], [])
