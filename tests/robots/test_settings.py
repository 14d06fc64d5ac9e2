"""Robots' settings from a scenario's config mapping: kinds are checked, not converted."""

from __future__ import annotations

import pytest

from robots.flo import FloConfig
from robots.joh import JohConfig


def test_values_of_the_right_kind_are_taken() -> None:
    flo = FloConfig.from_mapping({"dump_clear": True, "sweep_period_s": 30,
                                  "announce_copies": 2.0})
    assert flo.dump_clear is True and flo.sweep_period_s == 30.0
    assert flo.announce_copies == 2 and isinstance(flo.announce_copies, int)
    joh = JohConfig.from_mapping({"camera_hz": 5, "looks_back": 1})
    assert joh.camera_hz == 5.0 and isinstance(joh.camera_hz, float) and joh.looks_back == 1


@pytest.mark.parametrize(("values", "message"), [
    ({"dump_clear": 1}, "dump_clear: expected true or false, got 1"),
    ({"sweep_period_s": True}, "sweep_period_s: expected a number, got True"),
    ({"announce_copies": 2.5}, "announce_copies: expected a whole number, got 2.5"),
    ({"sweep_period_s": "30"}, "sweep_period_s: expected a number, got '30'"),
    ({"dump_far": 1.0}, "unknown Flo setting 'dump_far'"),
])
def test_a_value_of_the_wrong_kind_names_its_key(values: dict, message: str) -> None:
    with pytest.raises(ValueError) as info:
        FloConfig.from_mapping(values)
    assert str(info.value) == message
