"""The vision's plain-float and batched paths against straightforward numpy references:
the pose fit, the acquisition's pattern scores and the tracker's ego motion."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vision import kernels, marker
from vision.camera import CameraModel
from vision.flo_acquire import _COLS, _ROWS, _TEXTURE, PatternFinder
from vision.flo_tracker import FloTracker
from vision.kalman_bank import KalmanBank
from vision.pattern_fit import ImageFit, fit_in_image, leave_one_out
from vision.scene import FLO_HEIGHT

CAM = CameraModel()


def _reference_fit(tracker: FloTracker, pose, pixels, info, iterations):
    """Gauss-Newton with numpy arrays: the pose Jacobian from the projector's point
    Jacobian and d(R m)/d(heading); a fresh linearisation each iteration."""
    x = np.array(pose, dtype=float)
    model = tracker.model
    for k in range(iterations + 1):
        c, s = math.cos(x[2]), math.sin(x[2])
        rot = model @ np.array([[c, s], [-s, c]])
        pred, jp = tracker.projector.with_jacobian(rot + x[:2])
        dth = np.column_stack([-rot[:, 1], rot[:, 0]])
        jac = np.concatenate([jp, np.einsum("nij,nj->ni", jp, dth)[:, :, None]], axis=2)
        jw = jac.transpose(0, 2, 1) @ info
        normal = (jw @ jac).sum(axis=0)
        if k == iterations:
            return x, pred, jac, normal
        step = np.linalg.solve(normal, np.einsum("nij,nj->i", jw, pixels - pred))
        x = x + step
        if np.abs(step).sum() < 1e-4:
            return x, pred + np.einsum("nij,j->ni", jac, step), jac, normal
    raise AssertionError("unreachable")


def test_plain_float_fit_equals_a_numpy_gauss_newton():
    tracker = FloTracker(CAM)
    rng = np.random.default_rng(11)
    for _ in range(5):
        pose = (rng.uniform(1.0, 2.5), rng.uniform(-0.4, 0.4), rng.uniform(-math.pi, math.pi))
        pixels = tracker._project(pose, tracker.model) + rng.normal(0.0, 0.4, (10, 2))
        a = rng.normal(0.0, 0.3, (10, 2, 2))
        info = a @ a.transpose(0, 2, 1) + np.eye(2)              # symmetric, positive
        start = (pose[0] + 0.02, pose[1] - 0.01, pose[2] + 0.03)
        fit = fit_in_image(tracker.projector, tracker.model, start, pixels, info, 2)
        ref = _reference_fit(tracker, start, pixels, info, 2)
        np.testing.assert_allclose(fit.pose, ref[0], atol=1e-10)
        np.testing.assert_allclose(fit.pixels, ref[1], atol=1e-8)
        np.testing.assert_allclose(fit.jacobian, ref[2], rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(fit.normal, ref[3], rtol=1e-9)
        # the chord method with that Jacobian lands on the same pose
        chord = fit_in_image(tracker.projector, tracker.model, start, pixels, info, 4,
                             jacobian=fit.jacobian)
        assert chord.pose == pytest.approx(fit.pose, abs=1e-4)


def test_pattern_scores_equal_a_direct_correlation():
    """The scores from one product with the candidates' texel maps and a code lookup
    equal the Pearson correlation over the board computed pixel by pixel."""
    finder = PatternFinder(CAM, FloTracker(CAM).plane)
    rng = np.random.default_rng(12)
    pts = rng.uniform(-0.25, 0.25, (1500, 2)) + (1.6, 0.1)
    grey = rng.uniform(0.0, 1.0, 1500)
    xy1 = np.column_stack([pts, np.ones(1500)]).astype(np.float32)
    values = np.column_stack([grey, grey * grey, np.ones(1500)]).astype(np.float32)
    mids = np.array([1.6, 0.1]) + rng.normal(0.0, 0.03, (20, 2))
    heads = rng.uniform(-math.pi, math.pi, 20)
    got = finder._scores(xy1, values, mids, heads)
    g32 = values[:, 0].astype(float)
    for j in range(20):
        c, s = math.cos(heads[j]), math.sin(heads[j])
        d = pts - mids[j]
        col = (c * d[:, 0] + s * d[:, 1]) / marker.RES + _COLS / 2
        row = _ROWS / 2 - (c * d[:, 1] - s * d[:, 0]) / marker.RES
        on = (col >= 0) & (col < _COLS) & (row >= 0) & (row < _ROWS)
        black = np.zeros(len(pts), bool)
        black[on] = _TEXTURE[row[on].astype(int), col[on].astype(int)] < 0.5
        model = black[on].astype(float)
        want = -np.corrcoef(model, g32[on])[0, 1] if on.sum() >= 30 else -1.0
        assert got[j] == pytest.approx(want, abs=2e-3)


def test_ego_motion_moves_the_filters_where_the_camera_model_puts_the_points():
    tracker = FloTracker(CAM)
    pose = (1.6, 0.15, 0.7)
    flat = marker.to_world(pose, tracker.model)                 # the old camera's frame
    tracker.bank = KalmanBank(tracker._project(pose, tracker.model), 0.1, 150.0)
    motion = (0.04, -0.01, 0.08)
    tracker.ego_motion(*motion)
    want, inside = CAM.world_to_pixels(motion, np.column_stack([flat, np.full(10, FLO_HEIGHT)]))
    assert inside.all()
    np.testing.assert_allclose(tracker.points(), want, atol=1e-6)


def _reference_leave_one_out(fit, pixels, floor_px2):
    """For each point: the normal matrix and gradient without its own term, one
    Gauss-Newton step from the fit, with numpy's solve and inverse."""
    j, w = fit.jacobian, fit.info
    r = pixels - fit.pixels
    n = len(j)
    z, cov, ok = np.zeros((n, 2)), np.zeros((n, 2, 2)), np.zeros(n, bool)
    for i in range(n):
        others = [k for k in range(n) if k != i]
        a = sum(j[k].T @ w[k] @ j[k] for k in others)
        b = sum(j[k].T @ w[k] @ r[k] for k in others)
        ok[i] = abs(np.linalg.det(a)) > 1e-9
        if not ok[i]:
            continue
        z[i] = fit.pixels[i] + j[i] @ np.linalg.solve(a, b)
        cov[i] = j[i] @ np.linalg.inv(a) @ j[i].T + floor_px2 * np.eye(2)
    return z, cov, ok


def test_leave_one_out_equals_refitting_without_each_point():
    """The compiled leave-one-out against the normal equations rebuilt without each
    point, on random Jacobians and informations; and where only one point informs, and
    says nothing of the heading, the others never fix the pose."""
    rng = np.random.default_rng(13)
    for trial in range(4):
        j = rng.normal(0.0, 40.0, (10, 2, 3))
        a = rng.normal(0.0, 0.5, (10, 2, 2))
        info = a @ a.transpose(0, 2, 1) + 0.1 * np.eye(2)
        if trial == 3:
            info[1:] = 0.0
            j[0, :, 2] = 0.0
        normal = np.einsum("nai,nab,nbj->ij", j, info, j)
        fit_pixels = rng.uniform(0.0, 300.0, (10, 2))
        fit = ImageFit((0.0, 0.0, 0.0), fit_pixels, j, info, normal)
        pixels = fit_pixels + rng.normal(0.0, 1.0, (10, 2))
        z, cov, ok = leave_one_out(fit, pixels, 1.5)
        rz, rcov, rok = _reference_leave_one_out(fit, pixels, 1.5)
        np.testing.assert_array_equal(ok, rok)
        assert ok.all() if trial != 3 else not ok.any()
        np.testing.assert_allclose(z[ok], rz[ok], rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(cov[ok], rcov[ok], rtol=1e-9, atol=1e-9)


def test_gating_keeps_a_side_match_across_its_band_only():
    """By hand: a side template along u (tangent (1, 0)) matched 3 px along and 2 px
    across its band is measured at the prediction moved 2 px across, with the wide
    variance along; a corner keeps its whole match; a weak, a far and a lost match are
    no candidates."""
    pred = np.array([[100.0, 50.0]] * 5)
    meas = pred + np.array([[3.0, 2.0], [3.0, 2.0], [3.0, 2.0], [0.0, 9.0], [np.nan, np.nan]])
    t = np.array([[1.0, 0.0], [0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    scores = np.array([0.9, 0.9, 0.5, 0.9, 0.9])
    z, r, candidate = kernels.gate_matches(meas, pred, t, scores, 0.6, 8.0, 0.49, 400.0)
    np.testing.assert_array_equal(candidate, [True, True, False, False, False])
    np.testing.assert_allclose(z[0], [100.0, 52.0])
    np.testing.assert_allclose(z[1], [103.0, 52.0])
    np.testing.assert_allclose(r[0], [[400.0, 0.0], [0.0, 0.49]])
    np.testing.assert_allclose(r[1], [[0.49, 0.0], [0.0, 0.49]])
    # a band at 45 degrees: the covariance is the rotated diagonal
    c = np.sqrt(0.5)
    _, r45, _ = kernels.gate_matches(meas[:1], pred[:1], np.array([[c, c]]), scores[:1], 0.6,
                                     8.0, 0.49, 400.0)
    np.testing.assert_allclose(r45[0], [[200.245, 199.755], [199.755, 200.245]])
