"""A robot's behaviour settings from a scenario's `robots.NAME.config` mapping: each
key must name a setting, and each value must be of the setting's kind (a scenario file
gives numbers and booleans only; a number for a switch, a switch for a number, or a
fraction for a count is an error, not a silent conversion)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from typing import Any, TypeVar

Settings = TypeVar("Settings")


def settings_from_mapping(cls: type[Settings], values: Mapping[str, Any],
                          robot: str) -> Settings:
    """`cls` (a dataclass of settings with defaults) with `values` put in; ValueError
    naming the key for an unknown setting or a value of the wrong kind."""
    kinds = {f.name: type(f.default) for f in fields(cls)}  # type: ignore[arg-type]
    given: dict[str, Any] = {}
    for key, value in values.items():
        if key not in kinds:
            raise ValueError(f"unknown {robot} setting {key!r}")
        kind = kinds[key]
        if kind is bool:
            if not isinstance(value, bool):
                raise ValueError(f"{key}: expected true or false, got {value!r}")
        elif isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"{key}: expected a number, got {value!r}")
        elif kind is int:
            if value != int(value):
                raise ValueError(f"{key}: expected a whole number, got {value!r}")
            value = int(value)
        else:
            value = float(value)
        given[key] = value
    return cls(**given)
