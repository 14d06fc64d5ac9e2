"""Wall EKF: model conventions against the ray-cast whiskers, Jacobians, backends, reacquisition."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robots import wall_model as wm
from robots.bodies import make_flo_body
from robots.drive import NO_NOISE
from robots.pose import Pose
from robots.wall_estimate import WallEstimator, WallEstimatorConfig
from robots.whiskers import WhiskerArray, flo_whiskers
from tests.robots.helpers import add_wall, make_space, run

LEFT = flo_whiskers()[:2]


def truth(pose: Pose, a: tuple[float, float], b: tuple[float, float]) -> tuple[float, float]:
    """(d, alpha) of the wall line a->b (wall direction a->b, robot on its right)."""
    tx, ty = b[0] - a[0], b[1] - a[1]
    n = math.hypot(tx, ty)
    tx, ty = tx / n, ty / n
    d = (pose.x - a[0]) * ty - (pose.y - a[1]) * tx  # right-hand distance from the line
    alpha = math.atan2(ty, tx) - pose.theta
    return d, math.atan2(math.sin(alpha), math.cos(alpha))


def test_measurement_model_matches_ray_cast_whiskers():
    """r(d, alpha) from the model equals what the whiskers measure in pymunk."""
    rng = np.random.default_rng(1)
    a, b = (-3.0, -1.0), (4.0, 1.5)
    space = make_space()
    add_wall(space, a, b, radius=0.0)
    arr = WhiskerArray(LEFT, group=5)
    checked = 0
    for _ in range(400):
        pose = Pose(rng.uniform(-1, 1), rng.uniform(-1.5, 0.5), rng.uniform(-1.0, 1.5))
        d, alpha = truth(pose, a, b)
        if not 0.0 < d < 0.6:
            continue
        arr.read(space, pose)
        for w, measured in zip(LEFT, arr.distances, strict=True):
            model = wm.whisker_range(w, d, alpha)
            if model is None or measured is None:
                assert model is None and measured is None
            else:
                assert measured == pytest.approx(model, abs=1e-9)
                checked += 1
    assert checked > 50


def test_process_model_matches_a_moving_robot():
    """d' = d + ds sin(alpha), alpha' = alpha - dtheta for a robot that moves then turns."""
    a, b = (0.0, 1.0), (5.0, 1.4)
    pose = Pose(0.5, 0.6, 0.3)
    d, alpha = truth(pose, a, b)
    ds, dth = 0.05, -0.02
    moved = Pose(
        pose.x + ds * math.cos(pose.theta), pose.y + ds * math.sin(pose.theta), pose.theta + dth
    )
    assert wm.predict_state(d, alpha, ds, dth) == pytest.approx(truth(moved, a, b), abs=1e-12)


@pytest.mark.parametrize("d,alpha", [(0.25, 0.0), (0.3, 0.3), (0.2, -0.4), (0.35, 0.1)])
def test_jacobians_against_finite_differences(d, alpha):
    eps = 1e-7
    ds = 0.01
    f01 = wm.process_jacobian(alpha, ds)
    num = (
        wm.predict_state(d, alpha + eps, ds, 0.0)[0] - wm.predict_state(d, alpha - eps, ds, 0.0)[0]
    ) / (2 * eps)
    assert f01 == pytest.approx(num, abs=1e-7)
    for w in LEFT + flo_whiskers()[2:]:
        m = wm.whisker_measurement(w, d, alpha)
        if m is None:
            continue
        r, hd, ha = m
        rd = (
            wm.whisker_measurement(w, d + eps, alpha)[0]
            - wm.whisker_measurement(w, d - eps, alpha)[0]
        ) / (2 * eps)
        ra = (
            wm.whisker_measurement(w, d, alpha + eps)[0]
            - wm.whisker_measurement(w, d, alpha - eps)[0]
        ) / (2 * eps)
        assert hd == pytest.approx(rd, rel=1e-6)
        assert ha == pytest.approx(ra, abs=1e-6)


def test_two_contacts_initialise_exactly():
    d, alpha = 0.27, math.radians(8.0)
    z = [wm.whisker_range(w, d, alpha) for w in LEFT]
    est = WallEstimator(LEFT)
    est.update(z)
    assert est.seen and est.reinits == 1
    assert est.d == pytest.approx(d, abs=1e-12)
    assert est.alpha == pytest.approx(alpha, abs=1e-12)


def test_fast_backend_equals_filterpy():
    rng = np.random.default_rng(4)
    cfg = WallEstimatorConfig()
    fast = WallEstimator(LEFT, cfg, backend="fast")
    ref = WallEstimator(LEFT, cfg, backend="filterpy")
    d, alpha = 0.26, 0.05
    for k in range(400):
        ds, dth = rng.uniform(0.0, 0.003), rng.normal(0.0, 0.004)
        d, alpha = wm.predict_state(d, alpha, ds, dth)
        z = [wm.whisker_range(w, d, alpha) for w in LEFT]
        z = [None if r is None or rng.random() < 0.2 else r + rng.normal(0, 0.005) for r in z]
        if k % 50 == 49:
            z = [r + 0.2 if r is not None else None for r in z]  # outliers: gated out by both
        for est in (fast, ref):
            est.predict(ds, dth)
            est.update(z)
        assert fast.d == pytest.approx(ref.d, abs=1e-10)
        assert fast.alpha == pytest.approx(ref.alpha, abs=1e-10)
        np.testing.assert_allclose(fast.P, ref.P, rtol=0, atol=1e-12)
    assert fast.reinits == ref.reinits


def straight_run(walls, y0: float, seconds: float, whisker_std: float = 0.0):
    """Flo driving straight along +x at 0.2 m/s (no controller); estimates and truth per tick."""
    space = make_space()
    for a, b in walls:
        add_wall(space, a, b, radius=0.0)
    flo = make_flo_body(space, (0.0, y0, 0.0), np.random.default_rng(0), NO_NOISE, whisker_std)
    flo.drive.command(0.2, 0.2)
    log = []
    run(flo, space, seconds, lambda r, k: log.append((r.drive.true_pose.x, r.wall.estimate)))
    return flo, log


def test_reacquires_a_new_wall_after_losing_the_old_one():
    # Wall at y = 1 up to x = 1, a 0.6 m gap, then a wall at y = 1.08 (d = 0.33).
    flo, log = straight_run([((-1.0, 1.0), (1.0, 1.0)), ((1.6, 1.08), (5.0, 1.08))], 0.75, 12.0)
    by_x = {round(x, 1): e for x, e in log}
    assert by_x[0.5].seen and by_x[0.5].d == pytest.approx(0.25, abs=1e-6)
    assert not by_x[1.4].seen and by_x[1.4].confidence == 0.0  # lost in the gap
    assert by_x[2.0].seen and by_x[2.0].d == pytest.approx(0.33, abs=1e-6)
    assert flo.wall.reinits == 2


def test_a_step_in_the_wall_is_rejected_then_reinitialised():
    # The wall steps out by 8 cm at x = 1 without a gap: the jump is 16 sigma, so the first
    # readings are gated out, then after `reinit_after` ticks the filter restarts on it.
    walls = [((-1.0, 1.0), (1.0, 1.0)), ((1.0, 1.0), (1.0, 1.08)), ((1.0, 1.08), (5.0, 1.08))]
    flo, log = straight_run(walls, 0.75, 10.0, whisker_std=0.005)
    final = [e for x, e in log if x > 1.5]
    assert all(e.seen for e in final)
    assert np.mean([e.d for e in final]) == pytest.approx(0.33, abs=0.002)
    assert flo.wall.reinits >= 2
