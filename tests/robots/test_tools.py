"""Flo's brush (gathering along a wall, dumping a pile), Joh's vacuum and bump sensor."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robots.bodies import FLO_MASS, make_flo_body, make_joh_body
from robots.drive import NO_NOISE, DriveNoise
from robots.tools import obstacle_distance
from robots.wall_follow import WallFollower
from tests.robots.helpers import add_box_wall, add_litter, make_space, positions, run
from world.physics import CAT_LITTER, CT_TOOL

WALL_FACE = 1.0  # inner face of a thick wall along y = 1


def lab_with_litter_along_the_wall(n: int = 30, seed: int = 0):
    """A thick wall (face y = 1) with n particles within 0.2 m of it, x in [0.6, 2.6]."""
    space = make_space()
    add_box_wall(space, -2.0, WALL_FACE, 10.0, WALL_FACE + 0.3)
    rng = np.random.default_rng(seed)
    litter = [
        add_litter(space, (x, WALL_FACE - rng.uniform(0.015, 0.2)))
        for x in np.linspace(0.6, 2.6, n)
    ]
    return space, litter, rng


def test_brush_gathers_litter_along_a_wall_and_leaves_a_pile_on_open_floor():
    n = 30
    space, litter, rng = lab_with_litter_along_the_wall(n)
    flo = make_flo_body(space, (0.0, WALL_FACE - 0.25, 0.0), rng, DriveNoise(0.05, 0.02))
    follower = WallFollower()

    def follow(robot, k):
        robot.drive.command(*follower.step(robot.wall.estimate, 0.01))

    run(flo, space, 15.0, follow)  # ~3 m along the wall, past all the litter
    assert flo.drive.true_pose.x > 2.9
    gathered = flo.brush.load(space)
    assert gathered >= 0.8 * n
    assert len(flo.brush.carried_ids(positions(litter))) == gathered  # same region, two ways

    # Dump: turn away from the wall, drive out onto open floor, stop, reverse.
    run(flo, space, 2.0, lambda r, k: r.drive.command_unicycle(0.12, -0.8))
    run(flo, space, 2.0, lambda r, k: r.drive.command(0.15, 0.15))
    carried = flo.brush.carried_ids(positions(litter))
    assert len(carried) >= 0.7 * n  # the lip held the load through the turn
    flo.drive.stop()
    run(flo, space, 0.5)
    run(flo, space, 2.0, lambda r, k: r.drive.command(-0.15, -0.15))
    assert flo.brush.load(space) == 0  # nothing follows the open scoop backwards

    pile = positions(litter)[carried]
    centre = pile.mean(axis=0)
    spread = np.hypot(*(pile - centre).T)
    print(
        f"\nbrush: gathered {gathered}/{n} along the wall, dumped {len(carried)} in a pile "
        f"of radius {spread.max():.3f} m, {WALL_FACE - centre[1]:.2f} m from the wall"
    )
    assert spread.max() < 0.15
    assert WALL_FACE - centre[1] > 0.5  # on open floor, where Joh can vacuum it
    assert np.hypot(*(flo.drive.true_pose[:2] - centre)) > 0.4  # Flo has backed off
    assert flo.drive.collisions == 0  # the scoop passed into the wall without contact


def test_brush_is_massless_and_collides_with_litter_only():
    space = make_space()
    flo = make_flo_body(space, (0.0, 0.0, 0.0), None, NO_NOISE, whisker_std=0.0)
    assert flo.drive.body.mass == pytest.approx(FLO_MASS)
    for shape in flo.brush.shapes:
        assert shape.collision_type == CT_TOOL
        assert shape.filter.mask == CAT_LITTER
        assert shape.filter.group == flo.drive.group


def test_carried_ids_in_the_robot_frame():
    space = make_space()
    flo = make_flo_body(space, (1.0, 2.0, math.pi / 2), None, NO_NOISE, whisker_std=0.0)
    # Heading +y: robot-frame (fx, fy) is world (1 - fy, 2 + fx).
    pts = np.array(
        [
            (1.0 - 0.10, 2.0 + 0.20),  # (0.20, 0.10): in the scoop
            (1.0 + 0.10, 2.0 + 0.20),  # (0.20, -0.10): right of the inner arm
            (1.0 - 0.20, 2.0 + 0.05),  # (0.05, 0.20): behind the back plate
            (1.0 - 0.30, 2.0 + 0.31),  # (0.31, 0.30): front outer corner, in
        ]
    )
    assert flo.brush.carried_ids(pts) == [0, 3]
    assert flo.brush.carried_ids(pts, ids=[10, 11, 12, 13]) == [10, 13]
    add_litter(space, tuple(pts[0]))
    add_litter(space, tuple(pts[1]))
    assert flo.brush.load(space) == 1


def test_vacuum_removes_litter_under_joh_only_on_open_floor():
    space = make_space()
    add_box_wall(space, -2.0, WALL_FACE, 5.0, WALL_FACE + 0.3)
    dist = obstacle_distance(space)
    open_floor = make_joh_body(space, (0.0, 0.0, 0.0), None, NO_NOISE)  # 1 m from the wall
    near_wall = make_joh_body(space, (2.0, WALL_FACE - 0.25, 0.0), None, NO_NOISE)
    candidates = np.array([(0.05, 0.05), (0.0, -0.11), (0.13, 0.0), (2.05, 0.74), (2.0, 0.8)])
    ids = [100, 101, 102, 103, 104]
    assert open_floor.vacuum.collect(candidates, dist, ids) == []  # off
    open_floor.vacuum.on()
    near_wall.vacuum.on()
    # Within 0.12 m of (0, 0): the first two; (0.13, 0) is outside the nozzle.
    assert open_floor.vacuum.collect(candidates, dist, ids) == [100, 101]
    assert open_floor.vacuum.collected == 2
    # Joh's centre 0.25 m from the wall face < 0.3 m clearance: refuses.
    assert dist((2.0, WALL_FACE - 0.25)) == pytest.approx(0.25)
    assert not near_wall.vacuum.can_vacuum(dist)
    assert near_wall.vacuum.collect(candidates, dist, ids) == []
    open_floor.vacuum.off()
    assert open_floor.vacuum.collect(candidates, dist, ids) == []


def test_bump_sensor_fires_at_a_wall_ahead_not_at_litter():
    space = make_space()
    add_box_wall(space, 1.0, -2.0, 1.3, 2.0)  # wall face at x = 1, ahead of Joh
    for y in (-0.1, 0.0, 0.1):
        add_litter(space, (0.3, y))
    joh = make_joh_body(space, (0.0, 0.0, 0.0), None, NO_NOISE)
    joh.drive.command(0.1, 0.1)
    first_bump = None

    def watch(robot, k):
        nonlocal first_bump
        if robot.bump.last.pressed and first_bump is None:
            first_bump = (robot.drive.true_pose.x, robot.bump.last.bearing, robot.drive.collisions)

    run(joh, space, 10.0, watch)
    assert first_bump is not None
    x, bearing, collisions = first_bump
    # Fires once the rim is within the 1.5 cm reach of the face: centre x >= 1 - 0.2 - 0.015,
    # straight ahead, before pymunk registers the collision.
    assert 1.0 - 0.20 - 0.015 <= x < 1.0 - 0.20
    assert bearing == 0.0
    assert collisions == 0
    assert joh.drive.collisions == 1
    # Open floor: nothing.
    joh.drive.command(-0.2, -0.2)
    run(joh, space, 2.0)
    assert joh.bump.last.pressed is False


def test_bump_sensor_box_check_reads_as_every_ray_would():
    """The bounding-box query that spares the rays in open floor never hides a hit: at
    poses all round a wall corner the reading equals that of casting every ray."""
    space = make_space()
    add_box_wall(space, 1.0, -2.0, 1.3, 0.5)              # a wall ending at y = 0.5
    joh = make_joh_body(space, (0.0, 0.0, 0.0), None, NO_NOISE)
    bump = joh.bump
    space.step(0.01)                                      # shapes' boxes up to date
    rng = np.random.default_rng(3)
    pressed = 0
    for _ in range(400):
        pose = (rng.uniform(0.5, 1.1), rng.uniform(0.0, 1.0), rng.uniform(-math.pi, math.pi))
        reading = bump.read(space, pose)
        c, s = math.cos(pose[2]), math.sin(pose[2])
        every = next((b for b, ax, ay, bx, by in bump._rays if bump._caster.alpha(
            space, (pose[0] + c * ax - s * ay, pose[1] + s * ax + c * ay),
            (pose[0] + c * bx - s * by, pose[1] + s * bx + c * by)) <= 1.0), None)
        assert reading == (every is not None, every)
        pressed += reading.pressed
    assert 20 < pressed < 380                             # both cases were met
