"""Differential drive: kinematics, odometry (exact without noise, drifting with it), collisions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robots.drive import NO_NOISE, DifferentialDrive, DriveNoise
from tests.robots.helpers import add_litter, add_wall, make_space, run
from world.physics import TICK_S

B = 0.30


def make_drive(space, pose=(0.0, 0.0, 0.0), noise=NO_NOISE, seed=0, **kw):
    return DifferentialDrive(
        space,
        pose,
        radius=0.18,
        mass=8.0,
        wheel_base=B,
        max_speed=0.3,
        rng=np.random.default_rng(seed),
        noise=noise,
        **kw,
    )


def script(k: int) -> tuple[float, float]:
    """Straight, left arc, spin on the spot, right arc, reverse: 1 s each."""
    phase = k // 100
    return [(0.2, 0.2), (0.1, 0.25), (-0.15, 0.15), (0.3, 0.05), (-0.2, -0.2)][phase % 5]


def test_zero_noise_odometry_equals_true_pose():
    space = make_space(damping=0.3)  # damping is compensated, odometry is still exact
    drive = make_drive(space, (1.0, 2.0, 0.3))
    run(drive, space, 10.0, lambda d, k: d.command(*script(k + 1)))
    true = drive.true_pose
    odo = drive.odometry_pose
    assert odo.x == pytest.approx(true.x, abs=1e-6)
    assert odo.y == pytest.approx(true.y, abs=1e-6)
    assert odo.theta == pytest.approx(true.theta, abs=1e-6)
    assert drive.distance_m > 1.0


def test_wheel_speeds_give_unicycle_motion_despite_damping():
    space = make_space(damping=0.2)  # floor friction for litter; the wheels ignore it
    drive = make_drive(space)
    drive.command(0.2, 0.2)
    run(drive, space, 1.0)
    # 100 ticks at 0.2 m/s straight (in free space a command acts in the same tick).
    assert drive.true_pose.x == pytest.approx(0.2, abs=1e-9)
    assert drive.true_pose.y == pytest.approx(0.0, abs=1e-12)
    drive.command(-0.1, 0.1)
    run(drive, space, 1.0)
    # A spin at omega = (vr - vl) / B = 0.2 / 0.3 rad/s for 1 s, no translation.
    assert drive.true_pose.x == pytest.approx(0.2, abs=1e-9)
    assert drive.true_pose.theta == pytest.approx(0.2 / B, abs=1e-9)


def test_commands_are_clamped_to_max_speed():
    drive = make_drive(make_space())
    drive.command(1.0, -5.0)
    assert drive.commanded == (0.3, -0.3)


def test_encoder_drift_grows_and_matches_the_derived_bound():
    """Straight drive, relative encoder noise s per wheel increment delta per tick.

    Heading error after N ticks: a random walk, var = N * 2 s^2 delta^2 / B^2.
    Lateral error: e_y = delta * sum_k e_theta(k), var = delta^2 (2 s^2 delta^2 / B^2) N^3 / 3.
    """
    s, v, seconds, runs = 0.02, 0.2, 10.0, 40
    delta = v * TICK_S
    sigma_eta2 = 2.0 * s**2 * delta**2 / B**2
    errs = {5.0: [], 10.0: []}
    for seed in range(runs):
        space = make_space()
        drive = make_drive(space, noise=DriveNoise(slip_std=0.0, encoder_std=s), seed=seed)
        drive.command(v, v)
        for t in (5.0, 10.0):
            run(drive, space, 5.0)
            true, odo = drive.true_pose, drive.odometry_pose
            errs[t].append((odo.theta - true.theta, odo.y - true.y, odo.x - true.x))
    e5, e10 = np.array(errs[5.0]), np.array(errs[10.0])
    rms = lambda a: float(np.sqrt(np.mean(a**2)))  # noqa: E731
    n = int(seconds / TICK_S)
    pred_theta = math.sqrt(n * sigma_eta2)
    pred_y = math.sqrt(delta**2 * sigma_eta2 * n**3 / 3.0)
    print(
        f"\nodometry drift after {seconds:.0f} s straight at {v} m/s, encoder noise {s:.0%}: "
        f"heading RMS {1000 * rms(e10[:, 0]):.2f} mrad (derived {1000 * pred_theta:.2f}), "
        f"lateral RMS {1000 * rms(e10[:, 1]):.2f} mm (derived {1000 * pred_y:.2f})"
    )
    # Drift grows: heading like sqrt(t), lateral like t^1.5.
    assert rms(e10[:, 0]) > 1.2 * rms(e5[:, 0])
    assert rms(e10[:, 1]) > 2.0 * rms(e5[:, 1])
    # And matches the derivation (40 runs: the RMS is within ~12% 1-sigma).
    assert 0.7 * pred_theta < rms(e10[:, 0]) < 1.3 * pred_theta
    assert 0.65 * pred_y < rms(e10[:, 1]) < 1.35 * pred_y
    # No run beyond 4 sigma of the bound.
    assert np.all(np.abs(e10[:, 0]) < 4.0 * pred_theta)
    assert np.all(np.abs(e10[:, 1]) < 4.0 * pred_y)


def test_slip_makes_the_robot_miss_its_command_but_odometry_follows_it():
    space = make_space()
    drive = make_drive(space, noise=DriveNoise(slip_std=0.1, encoder_std=0.0), seed=3)
    drive.command(0.2, 0.2)
    run(drive, space, 5.0)
    true, odo = drive.true_pose, drive.odometry_pose
    assert abs(true.theta) > 1e-3  # slip turned it off the commanded straight line
    assert odo.theta == pytest.approx(true.theta, abs=1e-9)
    assert odo.x == pytest.approx(true.x, abs=1e-9)


def test_same_seed_same_trajectory():
    poses = []
    for _ in range(2):
        space = make_space()
        drive = make_drive(space, noise=DriveNoise(0.05, 0.02), seed=7)
        run(drive, space, 3.0, lambda d, k: d.command(*script(k)))
        poses.append((drive.true_pose, drive.odometry_pose))
    assert poses[0] == poses[1]


def test_one_collision_per_contact_episode():
    space = make_space()
    add_wall(space, (-5.0, 1.0), (5.0, 1.0))
    drive = make_drive(space, (0.0, 0.5, math.pi / 2))
    drive.command(0.2, 0.2)
    run(drive, space, 3.0)  # reaches the wall after ~1.6 s, then pushes for ~1.4 s
    assert drive.collisions == 1
    assert drive.in_contact
    assert drive.stalled
    # Pushing for 1.4 s, it stays at the wall (within the 0.5 mm slop) instead of sinking in.
    assert drive.true_pose.y == pytest.approx(1.0 - 0.01 - 0.18, abs=0.001)
    drive.command(-0.2, -0.2)
    run(drive, space, 1.0)
    assert not drive.in_contact
    assert not drive.stalled
    drive.command(0.2, 0.2)
    run(drive, space, 2.0)
    assert drive.collisions == 2


def test_sliding_along_a_wall_across_segments_is_one_collision():
    space = make_space()
    add_wall(space, (-5.0, 1.0), (0.5, 1.0))
    add_wall(space, (0.5, 1.0), (5.0, 1.0))
    drive = make_drive(space, (-0.5, 0.79, 0.15))  # heading slightly into the wall
    drive.command(0.2, 0.2)
    run(drive, space, 8.0)
    # Frictionless sliding at 0.2 cos(0.15) m/s, past the joint at x = 0.5.
    assert drive.true_pose.x == pytest.approx(-0.5 + 0.2 * math.cos(0.15) * 8.0, abs=0.02)
    assert drive.collisions == 1


def test_litter_and_other_robots():
    space = make_space(damping=0.1)
    drive = make_drive(space, (0.0, 0.0, 0.0))
    other = make_drive(space, (0.8, 0.0, math.pi))
    for i in range(5):
        add_litter(space, (0.3 + 0.05 * i, 0.05))
    drive.command(0.2, 0.2)
    run(drive, space, 3.0)
    assert drive.collisions == 1  # pushed litter aside (no count), then met the other robot
    assert other.collisions == 1


def test_a_robot_that_fell_asleep_wakes_on_command():
    space = make_space(sleeping=True)
    drive = make_drive(space)
    run(drive, space, 1.0)  # idle for 1 s: the drive keeps setting its velocity, so awake
    assert not drive.body.is_sleeping
    drive.body.sleep()  # but if something puts it to sleep, a command must still wake it
    drive.command(0.2, 0.2)
    run(drive, space, 1.0)
    assert drive.true_pose.x == pytest.approx(0.2, abs=1e-9)
    assert drive.odometry_pose.x == pytest.approx(drive.true_pose.x, abs=1e-12)


def test_substeps_use_the_velocity_callback_and_keep_odometry_close():
    space = make_space()
    drive = make_drive(space, (0.0, 0.0, 0.0), substeps=4)
    drive.command(0.2, 0.25)
    for _ in range(200):
        drive.before_physics(0.01)
        for _ in range(4):
            space.step(0.0025)
        drive.after_physics(0.01)
    # Arc at v = 0.225 m/s, omega = 0.05 / 0.3 rad/s for 2 s (minus one substep of latency).
    true, odo = drive.true_pose, drive.odometry_pose
    assert true.theta == pytest.approx(2.0 * 0.05 / B, abs=1e-3)
    assert drive.distance_m == pytest.approx(2.0 * 0.225, abs=1e-3)
    # Without noise odometry follows within 1e-6 m: the chords of the substeps are accounted
    # for (one substep per tick would be exact).
    assert math.hypot(odo.x - true.x, odo.y - true.y) < 1e-6
    assert odo.theta == pytest.approx(true.theta, abs=1e-12)
