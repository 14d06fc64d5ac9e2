"""Geometric checks of a parsed scenario: does everything fit in the room?

Each check calls `fail(key_path, problem)` (which raises) at the first problem, so a user
gets one precise message: furniture reaching through a wall, a robot parked inside a desk,
a door wider than its wall, a person walking through a cabinet, overlapping intervals in
a door's schedule.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NoReturn

import numpy as np
from scipy.spatial import cKDTree

from world.geometry import box_corners, box_sdf, room_clearance, segment_samples, wall_length
from world.litter import GAP
from world.physics import first_tick_at
from world.scenario import Furniture, Scenario

Fail = Callable[[tuple, str], NoReturn]
EPS = 1e-9


def check_geometry(scenario: Scenario, fail: Fail) -> None:
    """Raise through `fail` at the first geometric problem of `scenario`."""
    _check_furniture(scenario, fail)
    _check_doors(scenario, fail)
    _check_robots(scenario, fail)
    _check_people(scenario, fail)
    _check_litter(scenario, fail)


def _label(i: int, f: Furniture) -> str:
    return f"furniture[{i}]" + (f" ({f.name})" if f.name else "")


def _wall_hit(x: float, y: float, r: float, size: tuple[float, float]) -> str | None:
    """Name of a wall a disc of radius r at (x, y) overlaps, or None."""
    w, h = size
    for name, gap in (("west", x), ("east", w - x), ("south", y), ("north", h - y)):
        if gap < r - EPS:
            return name
    return None


def _furniture_hit(point: tuple[float, float], r: float, scenario: Scenario) -> str | None:
    for i, f in enumerate(scenario.furniture):
        if box_sdf(np.array([point]), f.center, f.size, f.angle)[0] < r - EPS:
            return _label(i, f)
    return None


def _check_furniture(s: Scenario, fail: Fail) -> None:
    w, h = s.size
    for i, f in enumerate(s.furniture):
        c = box_corners(f.center, f.size, f.angle)
        lo, hi = c.min(axis=0), c.max(axis=0)
        if lo[0] < -EPS or lo[1] < -EPS or hi[0] > w + EPS or hi[1] > h + EPS:
            fail(("furniture", i), f"box reaches outside the room (it spans x {lo[0]:.3g}.."
                 f"{hi[0]:.3g} m, y {lo[1]:.3g}..{hi[1]:.3g} m; the room is {w:g} x {h:g} m)")


def _check_doors(s: Scenario, fail: Fail) -> None:
    dt = s.physics.tick_s
    for i, d in enumerate(s.doors):
        length = wall_length(d.wall, s.size)
        if d.width > length + EPS:
            fail(("doors", i, "width"), f"{d.width:g} m is wider than the {d.wall} wall "
                 f"({length:g} m)")
        a, b = d.at - d.width / 2, d.at + d.width / 2
        if a < -EPS or b > length + EPS:
            fail(("doors", i, "at"), f"doorway {a:g}..{b:g} m runs past the ends of the "
                 f"{d.wall} wall (0..{length:g} m)")
        for j, other in enumerate(s.doors[:i]):
            if other.wall == d.wall and a < other.at + other.width / 2 - EPS \
                    and other.at - other.width / 2 < b - EPS:
                fail(("doors", i, "at"), f"doorway overlaps doors[{j}] on the {d.wall} wall")
        previous_close = -np.inf
        for k, (opens, closes) in enumerate(d.schedule):
            path = ("doors", i, "schedule", k)
            if closes <= opens:
                fail(path, f"closes at {closes:g} s, not after it opens at {opens:g} s")
            if opens <= previous_close:
                fail(path, f"opens at {opens:g} s, not after the previous interval closes "
                     f"at {previous_close:g} s (intervals must be sorted and apart)")
            if first_tick_at(closes, dt) <= first_tick_at(opens, dt):
                fail(path, f"is shorter than one tick ({dt:g} s)")
            previous_close = closes


def _check_robots(s: Scenario, fail: Fail) -> None:
    placed: list[tuple[str, tuple[float, float], float]] = []
    for name, spec in s.robots.items():
        x, y, _ = spec.pose
        path = ("robots", name, "pose")
        wall = _wall_hit(x, y, spec.radius, s.size)
        if wall:
            fail(path, f"{name} (radius {spec.radius:g} m) at ({x:g}, {y:g}) overlaps the "
                 f"{wall} wall")
        hit = _furniture_hit((x, y), spec.radius, s)
        if hit:
            fail(path, f"{name} (radius {spec.radius:g} m) at ({x:g}, {y:g}) overlaps {hit}")
        for other, (ox, oy), r in placed:
            if np.hypot(x - ox, y - oy) < spec.radius + r - EPS:
                fail(path, f"{name} at ({x:g}, {y:g}) overlaps {other}")
        placed.append((name, (x, y), spec.radius))


def _check_people(s: Scenario, fail: Fail) -> None:
    for i, p in enumerate(s.people):
        for j, (x, y) in enumerate(p.waypoints):
            wall = _wall_hit(x, y, p.radius, s.size)
            if wall:
                fail(("people", i, "waypoints", j), f"waypoint ({x:g}, {y:g}) puts the "
                     f"person (radius {p.radius:g} m) outside the room, through the {wall} wall")
        n = len(p.waypoints)
        legs = range(n if p.loop and n > 1 else n - 1)
        for j in legs:
            a, b = p.waypoints[j], p.waypoints[(j + 1) % n]
            samples = segment_samples(a, b, step=min(0.02, p.radius / 2))
            for k, f in enumerate(s.furniture):
                if box_sdf(samples, f.center, f.size, f.angle).min() < p.radius - EPS:
                    fail(("people", i, "waypoints", j), f"the walk from waypoint {j} to "
                         f"{(j + 1) % n} passes through {_label(k, f)}")
        x0, y0 = p.waypoints[0]
        for name, spec in s.robots.items():
            rx, ry, _ = spec.pose
            if np.hypot(x0 - rx, y0 - ry) < p.radius + spec.radius - EPS:
                fail(("people", i, "waypoints", 0), f"the person starts on top of {name}")


PACKING = 0.35
"""Fraction of an area that random placement is sure to fill with non-overlapping discs
(random sequential adsorption jams near 0.55)."""


def _check_litter_fits(s: Scenario, fail: Fail) -> None:
    """Fail early, with the key's line, when the litter cannot fit where it should go."""
    spec = s.litter
    if spec.distribution == "clusters" or spec.count == 0:
        return
    w, h = s.size
    furniture = sum(f.size[0] * f.size[1] for f in s.furniture)
    per_particle = np.pi * (spec.radius + GAP / 2) ** 2
    if spec.distribution == "uniform":
        regions = [("the floor", spec.count, w * h - furniture)]
    else:
        near = int(round(spec.near_wall_fraction * spec.count))
        inner = max(0.0, w - 2 * spec.band) * max(0.0, h - 2 * spec.band)
        regions = [(f"the {spec.band:g} m band along the walls", near,
                    2 * (w + h) * (spec.band - spec.radius - GAP)),
                   ("the floor beyond that band", spec.count - near, inner - furniture)]
    for where, n, area in regions:
        capacity = int(PACKING * max(area, 0.0) / per_particle)
        if n > capacity:
            fail(("litter", "count"), f"{n} particles do not fit on {where} (room for "
                 f"about {capacity})")


def _check_litter(s: Scenario, fail: Fail) -> None:
    spec = s.litter
    if not spec.positions:
        _check_litter_fits(s, fail)
        return
    pts = np.array(spec.positions, dtype=float)
    inside = room_clearance(pts, *s.size)
    for i, (x, y) in enumerate(spec.positions):
        path = ("litter", "positions", i)
        if inside[i] < spec.radius - EPS:
            fail(path, f"particle at ({x:g}, {y:g}) is not inside the room")
        hit = _furniture_hit((x, y), spec.radius, s)
        if hit:
            fail(path, f"particle at ({x:g}, {y:g}) overlaps {hit}")
    pairs = cKDTree(pts).query_pairs(2 * spec.radius - 1e-6, output_type="ndarray")
    if len(pairs):
        i, j = sorted(int(v) for v in pairs[np.argmin(pairs.max(axis=1))])
        fail(("litter", "positions", j), f"particle overlaps litter.positions[{i}]")
