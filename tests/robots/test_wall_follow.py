"""Wall following: the PID on the EKF estimate along a straight wall, with noisy whiskers.

The headline figure of the robot layer: Flo follows a straight wall for 60 s with 5 mm
whisker noise, 5 % wheel slip and 2 % encoder noise. Run with `pytest -s` to see the
measured RMS errors of the EKF against ground truth and the band the PID holds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from robots.bodies import make_flo_body
from robots.drive import DriveNoise
from robots.wall_follow import PID, WallFollowConfig, WallFollower
from tests.robots.helpers import add_wall, make_space, run

WALL_Y = 1.0
WALL_RADIUS = 0.01
SURFACE_Y = WALL_Y - WALL_RADIUS
NOISE = DriveNoise(slip_std=0.05, encoder_std=0.02)
WHISKER_STD = 0.005
SETTLE_S = 10.0


def follow_wall(d0: float, heading: float, seed: int, seconds: float = 60.0) -> dict:
    """Drive Flo along the wall y = 1 under the PID; return per-tick truth and estimates."""
    space = make_space(damping=0.2)
    add_wall(space, (-2.0, WALL_Y), (20.0, WALL_Y), radius=WALL_RADIUS)
    flo = make_flo_body(
        space, (0.0, SURFACE_Y - d0, heading), np.random.default_rng(seed), NOISE, WHISKER_STD
    )
    follower = WallFollower(WallFollowConfig())
    rows = []

    def control(robot, k):
        est = robot.wall.estimate
        vl, vr = follower.step(est, 0.01) if est.seen else (0.2, 0.2)
        robot.drive.command(vl, vr)
        x, y, th = robot.drive.true_pose
        rows.append(
            (
                k * 0.01,
                SURFACE_Y - y,
                math.atan2(math.sin(-th), math.cos(-th)),
                est.d,
                est.alpha,
                est.seen,
            )
        )

    run(flo, space, seconds, control)
    a = np.array(rows, dtype=float)
    return {
        "t": a[:, 0],
        "d": a[:, 1],
        "alpha": a[:, 2],
        "d_est": a[:, 3],
        "alpha_est": a[:, 4],
        "seen": a[:, 5].astype(bool),
        "flo": flo,
    }


def figures(log: dict, settle_s: float = SETTLE_S) -> dict:
    m = log["t"] >= settle_s
    d_err = log["d_est"][m] - log["d"][m]
    a_err = log["alpha_est"][m] - log["alpha"][m]
    band = log["d"][m] - WallFollowConfig().set_distance
    return {
        "ekf_d_rms_mm": 1000 * float(np.sqrt(np.mean(d_err**2))),
        "ekf_alpha_rms_deg": math.degrees(float(np.sqrt(np.mean(a_err**2)))),
        "pid_band_mm": (1000 * float(band.min()), 1000 * float(band.max())),
        "pid_rms_mm": 1000 * float(np.sqrt(np.mean(band**2))),
        "seen_fraction": float(log["seen"][m].mean()),
        "settle_s": settle_time(log),
        "distance_m": log["flo"].drive.distance_m,
        "collisions": log["flo"].drive.collisions,
    }


def settle_time(log: dict, tol: float = 0.03) -> float:
    """First time after which the true distance stays within tol of the set point."""
    outside = np.flatnonzero(np.abs(log["d"] - WallFollowConfig().set_distance) > tol)
    return 0.0 if outside.size == 0 else float(log["t"][min(outside[-1] + 1, len(log["t"]) - 1)])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_straight_wall_with_noisy_whiskers(seed):
    log = figures(follow_wall(0.25, 0.0, seed))
    print(
        f"\nstraight wall, 60 s, seed {seed}: EKF d RMS {log['ekf_d_rms_mm']:.2f} mm, "
        f"alpha RMS {log['ekf_alpha_rms_deg']:.2f} deg; PID band "
        f"[{log['pid_band_mm'][0]:+.1f}, {log['pid_band_mm'][1]:+.1f}] mm "
        f"(RMS {log['pid_rms_mm']:.1f} mm), {log['distance_m']:.1f} m travelled"
    )
    assert log["ekf_d_rms_mm"] <= 10.0
    assert log["ekf_alpha_rms_deg"] <= 2.0
    assert log["pid_band_mm"][0] >= -30.0 and log["pid_band_mm"][1] <= 30.0
    assert log["seen_fraction"] == 1.0
    assert log["collisions"] == 0
    assert log["distance_m"] > 10.0  # it kept going at ~0.2 m/s


@pytest.mark.parametrize(
    "d0,heading_deg",
    [(0.36, 15.0), (0.20, -10.0), (0.38, -15.0), (0.30, 25.0)],
)
def test_converges_from_an_initial_offset(d0, heading_deg):
    """Start off the set distance and at an angle to the wall (heading > 0: towards it)."""
    log = follow_wall(d0, math.radians(heading_deg), seed=3, seconds=30.0)
    fig = figures(log)
    print(
        f"\nfrom d0 = {d0:.2f} m, heading {heading_deg:+.0f} deg: within 3 cm after "
        f"{fig['settle_s']:.1f} s; after {SETTLE_S:.0f} s "
        f"EKF d RMS {fig['ekf_d_rms_mm']:.2f} mm, alpha RMS {fig['ekf_alpha_rms_deg']:.2f} deg,"
        f" PID band [{fig['pid_band_mm'][0]:+.1f}, {fig['pid_band_mm'][1]:+.1f}] mm"
    )
    assert abs(log["d"][0] - d0) < 1e-9
    assert fig["settle_s"] < SETTLE_S
    # The EKF starts from the first whisker contacts (a few mm / several deg off with noisy
    # whiskers) and converges within a second.
    d_err = np.abs(log["d_est"] - log["d"])
    a_err = np.degrees(np.abs(log["alpha_est"] - log["alpha"]))
    late = log["t"] >= 1.0
    print(
        f"  EKF error at first contact {1000 * d_err[0]:.1f} mm, {a_err[0]:.1f} deg; "
        f"max after 1 s {1000 * d_err[late].max():.1f} mm, {a_err[late].max():.2f} deg"
    )
    assert d_err[late].max() < 0.005 and a_err[late].max() < 1.5
    assert fig["ekf_d_rms_mm"] <= 10.0
    assert fig["ekf_alpha_rms_deg"] <= 2.0
    assert fig["pid_band_mm"][0] >= -30.0 and fig["pid_band_mm"][1] <= 30.0
    assert fig["collisions"] == 0


def test_pid_derivative_on_measurement_and_anti_windup():
    pid = PID(kp=2.0, ki=1.0, kd=0.5, out_min=-1.0, out_max=1.0)
    assert pid.update(0.0, 0.0, 0.1) == 0.0
    # A set-point step gives no derivative kick (the measurement did not move): P only, the
    # integral taking this step's error from the next output on.
    assert pid.update(0.3, 0.0, 0.1) == pytest.approx(2.0 * 0.3)
    assert pid.update(0.3, 0.0, 0.1) == pytest.approx(2.0 * 0.3 + 1.0 * 0.03)
    # Measurement moving up by 0.1 in 0.1 s: derivative -0.5 * 1.0.
    pid.reset()
    pid.update(0.0, 0.0, 0.1)
    assert pid.update(0.0, 0.1, 0.1) == pytest.approx(-0.2 - 0.5 * 1.0)
    # Saturated for a long time: the integral does not wind up.
    pid.reset()
    for _ in range(1000):
        assert pid.update(10.0, 0.0, 0.1) == 1.0
    assert pid.integral == 0.0
    # So it comes off saturation as soon as the error changes sign.
    assert pid.update(-0.1, 0.0, 0.1) < 0.0


def test_deterministic_given_the_seed():
    a = follow_wall(0.3, 0.1, seed=11, seconds=5.0)
    b = follow_wall(0.3, 0.1, seed=11, seconds=5.0)
    c = follow_wall(0.3, 0.1, seed=12, seconds=5.0)
    for key in ("d", "alpha", "d_est", "alpha_est"):
        assert np.array_equal(a[key], b[key])
    assert not np.array_equal(a["d_est"], c["d_est"])
