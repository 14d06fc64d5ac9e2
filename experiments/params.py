"""`--param ROBOT.KEY=VALUE` flags: parsed and checked at the edge, one clear line each."""

from __future__ import annotations

from typing import Any

import yaml

from abba.yamlfile import safe_load

ROBOTS_WITH_NETWORKS = ("flo", "joh")
"""Robots that can run a network (Joh only where the scenario makes it active; the episode
refuses a parked Joh's parameters)."""


class ParamError(ValueError):
    pass


def parse_params(flags: list[str]) -> dict[str, dict[str, Any]]:
    """["flo.gamma=60", ...] -> {"flo": {"gamma": 60}}; raises ParamError naming the flag."""
    out: dict[str, dict[str, Any]] = {}
    for flag in flags:
        key, sep, raw = flag.partition("=")
        robot, dot, name = key.partition(".")
        if not sep or not dot or not robot or not name or not raw.strip():
            raise ParamError(f"--param {flag!r}: expected ROBOT.KEY=VALUE, e.g. flo.gamma=60")
        if robot not in ROBOTS_WITH_NETWORKS:
            raise ParamError(f"--param {flag!r}: no network for robot {robot!r} "
                             f"(robots with networks: {', '.join(ROBOTS_WITH_NETWORKS)})")
        try:
            value = safe_load(raw)
        except yaml.YAMLError:
            raise ParamError(f"--param {flag!r}: cannot read the value {raw!r}") from None
        if name in out.get(robot, {}):
            raise ParamError(f"--param {flag!r}: {robot}.{name} is given twice")
        out.setdefault(robot, {})[name] = value
    return out
