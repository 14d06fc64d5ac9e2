"""Whiskers: deflection against a wall at known distance and angle; what they ignore."""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pytest

from robots.drive import DifferentialDrive
from robots.pose import Pose
from robots.whiskers import (
    FLO_FRONT_LEFT,
    FLO_FRONT_RIGHT,
    FLO_LEFT_FRONT,
    FLO_LEFT_REAR,
    Whisker,
    WhiskerArray,
    flo_whiskers,
)
from tests.robots.helpers import add_litter, add_wall, make_space

WALL_Y = 1.0


def wall_space():
    space = make_space()
    add_wall(space, (-5.0, WALL_Y), (5.0, WALL_Y), radius=0.0)
    return space


def test_left_whiskers_parallel_to_a_wall():
    space = wall_space()
    pose = Pose(0.0, 0.70, 0.0)
    arr = WhiskerArray(flo_whiskers(), group=7)
    arr.read(space, pose)
    # Mounts at y = 0.70 + 0.18 = 0.88, pointing +y: the wall is 0.12 m away along each,
    # deflection 1 - 0.12 / 0.25 = 0.52.
    for name in (FLO_LEFT_FRONT, FLO_LEFT_REAR):
        r = arr.reading(name)
        assert r.distance == pytest.approx(0.12, abs=1e-9)
        assert r.deflection == pytest.approx(0.52, abs=1e-9)
    assert arr.reading(FLO_FRONT_LEFT).distance is None
    assert arr.reading(FLO_FRONT_RIGHT).deflection == 0.0


def test_left_whiskers_at_an_angle_to_the_wall():
    space = wall_space()
    th = math.radians(12.0)  # heading 12 deg towards the wall
    pose = Pose(0.3, 0.68, th)
    arr = WhiskerArray(flo_whiskers(), group=7)
    arr.read(space, pose)
    c, s = math.cos(th), math.sin(th)
    for name, mx in ((FLO_LEFT_FRONT, 0.10), (FLO_LEFT_REAR, -0.06)):
        mount_y = 0.68 + s * mx + c * 0.18
        # The whisker points along (-sin th, cos th): it meets y = 1 after (1 - mount_y) / cos th.
        expected = (WALL_Y - mount_y) / c
        r = arr.reading(name)
        assert r.distance == pytest.approx(expected, abs=1e-9)
        assert r.deflection == pytest.approx(1.0 - expected / 0.25, abs=1e-9)
    # Front whiskers: the front-left one at 20 deg + 12 deg reaches y = 0.68 + ... < 1: no contact.
    assert arr.reading(FLO_FRONT_LEFT).distance is None


def test_front_whisker_against_a_wall_ahead():
    space = make_space()
    add_wall(space, (1.0, -2.0), (1.0, 2.0), radius=0.0)
    arr = WhiskerArray(flo_whiskers(), group=7)
    arr.read(space, Pose(0.75, 0.0, 0.0))
    # Mount (0.17, +-0.06) -> x = 0.92, pointing +-20 deg: meets x = 1 after 0.08 / cos 20.
    expected = 0.08 / math.cos(math.radians(20.0))
    for name in (FLO_FRONT_LEFT, FLO_FRONT_RIGHT):
        assert arr.reading(name).distance == pytest.approx(expected, abs=1e-9)
        assert arr.reading(name).deflection == pytest.approx(1 - expected / 0.15, abs=1e-9)


def test_contact_at_the_mount_is_full_deflection():
    w = Whisker((0.0, 0.18), math.pi / 2, 0.25)
    space = make_space()
    add_wall(space, (-1.0, 0.18), (1.0, 0.18), radius=0.005)
    r = w.read(space, Pose(0.0, 0.0, 0.0), group=3)
    assert r.deflection == 1.0 and r.distance == 0.0


def test_litter_and_own_body_are_ignored_other_robots_are_felt():
    space = make_space()
    drive = DifferentialDrive(
        space, (0.0, 0.0, 0.0), radius=0.18, mass=8.0, wheel_base=0.3, max_speed=0.3
    )
    arr = WhiskerArray(flo_whiskers(), group=drive.group)
    for x in (0.1, -0.06):  # litter right across both left whiskers
        add_litter(space, (x, 0.25), radius=0.02)
    add_litter(space, (0.25, 0.09), radius=0.02)  # and across the front-left one
    arr.read(space, drive.true_pose)
    assert arr.distances == [None, None, None, None]
    # The front whiskers start inside Flo's own circle (mounts at r = 0.18): still nothing.
    # Another robot alongside is an obstacle.
    DifferentialDrive(
        space,
        (0.0, 0.18 + 0.10 + 0.20, 0.0),
        radius=0.20,
        mass=10.0,
        wheel_base=0.34,
        max_speed=0.3,
    )
    arr.read(space, drive.true_pose)
    # Other robot's near edge at y = 0.28: left front whisker (x = 0.10) meets the circle
    # x^2 + (y - 0.48)^2 = 0.2^2 at y = 0.48 - sqrt(0.04 - 0.01).
    expected = 0.48 - math.sqrt(0.04 - 0.01) - 0.18
    assert arr.reading(FLO_LEFT_FRONT).distance == pytest.approx(expected, abs=1e-9)


def test_noise_has_the_configured_spread_and_is_seeded():
    space = wall_space()
    pose = Pose(0.0, 0.70, 0.0)
    draws = []
    for seed in (5, 5):
        arr = WhiskerArray(flo_whiskers(), 7, noise_std=0.005, rng=np.random.default_rng(seed))
        d = []
        for _ in range(2000):
            arr.read(space, pose)
            d.append(arr.distances[0])
        draws.append(d)
    assert draws[0] == draws[1]
    d = np.array(draws[0])
    assert d.mean() == pytest.approx(0.12, abs=0.0005)  # 4 sigma of the mean: 0.00045
    assert d.std() == pytest.approx(0.005, rel=0.07)


def test_fast_path_equals_public_api():
    space = make_space()
    add_wall(space, (-1.0, 0.5), (3.0, 0.9), radius=0.01)
    add_wall(space, (2.0, -1.0), (2.0, 1.0), radius=0.01)
    rng = np.random.default_rng(0)
    fast = WhiskerArray(flo_whiskers(), 9, fast=True)
    slow = WhiskerArray(flo_whiskers(), 9, fast=False)
    hits = 0
    for _ in range(300):
        pose = Pose(rng.uniform(0.0, 2.0), rng.uniform(-0.2, 0.5), rng.uniform(-math.pi, math.pi))
        fast.read(space, pose)
        slow.read(space, pose)
        assert fast.distances == slow.distances
        for w, dist in zip(fast.whiskers, fast.distances, strict=True):
            ref = w.read(space, pose, 9).distance  # one whisker, pymunk's public query
            if dist is None:
                assert ref is None
            else:
                assert ref == pytest.approx(dist, abs=1e-12)
        hits += sum(dd is not None for dd in fast.distances)
    assert hits > 100


@pytest.mark.parametrize("fast", [True, False])
def test_seldom_whiskers_behind_a_box_query_read_the_same(fast):
    space = make_space()
    add_wall(space, (-1.0, 0.5), (3.0, 0.9), radius=0.01)
    add_wall(space, (2.0, -1.0), (2.0, 1.0), radius=0.01)
    add_wall(space, (0.3, -0.6), (1.2, -0.2), radius=0.0)
    rng = np.random.default_rng(1)
    front = (FLO_FRONT_LEFT, FLO_FRONT_RIGHT)
    boxed = WhiskerArray(flo_whiskers(), 9, fast=fast, seldom=front)
    every = WhiskerArray(flo_whiskers(), 9, fast=fast)
    front_hits = clear = 0
    for _ in range(1000):
        pose = Pose(rng.uniform(-0.5, 2.2), rng.uniform(-0.8, 0.8), rng.uniform(-math.pi, math.pi))
        boxed.read(space, pose)
        every.read(space, pose)
        assert boxed.distances == every.distances
        front_hits += sum(d is not None for d in boxed.distances[2:])
        clear += all(d is None for d in boxed.distances[2:])
    assert front_hits > 50 and clear > 200
    with pytest.raises(ValueError, match="last"):
        WhiskerArray(flo_whiskers(), 9, seldom=(FLO_LEFT_FRONT,))


@pytest.mark.parametrize("fast", [True, False])
def test_the_square_query_finds_every_particle_within_reach(fast):
    """`RayCaster.shapes_in_square` finds every litter particle whose centre lies within
    `half` of the point (numpy's test), those on the square's edge included, and the
    fast and public paths find the same."""
    from robots.raycast import RayCaster
    from world.physics import CAT_LITTER

    space = make_space(sleeping=False)
    rng = np.random.default_rng(3)
    shapes = [add_litter(space, tuple(p)) for p in rng.uniform(-0.5, 0.5, (300, 2))]
    shapes += [add_litter(space, p) for p in ((0.12, 0.0), (0.0, -0.12), (0.3, 0.3))]
    caster = RayCaster(pymunk.ShapeFilter(mask=CAT_LITTER), fast=fast)
    pos = np.array([tuple(s.body.position) for s in shapes])
    for x, y in [(0.0, 0.0), *rng.uniform(-0.4, 0.4, (50, 2)).tolist()]:
        found = caster.shapes_in_square(space, x, y, 0.12)
        within = ((pos[:, 0] - x) ** 2 + (pos[:, 1] - y) ** 2) <= 0.12 ** 2
        assert {shapes[i] for i in np.flatnonzero(within)} <= set(found)
        assert set(found) == set(RayCaster(caster.shape_filter, fast=not fast)
                                 .shapes_in_square(space, x, y, 0.12))
