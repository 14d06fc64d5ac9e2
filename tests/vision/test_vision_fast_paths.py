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
    for trial, scale in enumerate((40.0, 40.0, 0.2, 40.0)):
        # (at scale 0.2 the others' determinants are about 1e-3: small, not singular)
        j = rng.normal(0.0, scale, (10, 2, 3))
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


def _reference_consistent(tracker, meas, candidate, scores, t, pose):
    """`FloTracker._consistent` in numpy, as it was before it was compiled: the chord
    fit weighted by the squared score weights over the across-band projectors (plus
    1e-3 I), the matches more than `consistent_px` across the band from it dropped and
    the fit done again, at most twice."""
    p = tracker.params
    if candidate.sum() <= p.min_points:
        return candidate, pose
    nn = np.eye(2)[None] - t[:, :, None] * t[:, None, :]
    w = np.clip((scores - p.weak_score) / (1.0 - p.weak_score), 0.0, 1.0) ** 2
    info = (nn + 1e-3 * np.eye(2)[None]) * w[:, None, None]
    keep = candidate.copy()
    for _ in range(2):
        fit = fit_in_image(tracker.projector, tracker.model, pose, meas,
                           info * keep[:, None, None], tracker.iters[1],
                           jacobian=tracker._jac)
        if fit is None:
            return keep, pose
        pose = fit.pose
        d = np.einsum("nij,nj->ni", nn, meas - fit.pixels)
        now = candidate & (np.hypot(d[:, 0], d[:, 1]) <= p.consistent_px)
        if (now == keep).all() or now.sum() < p.min_points:
            return now, pose
        keep = now
    return keep, pose


def test_consistency_test_equals_its_numpy_form():
    """Random mismatches (along and across the band, of random scores) and candidate
    sets from four to ten: the compiled test keeps the same matches and fits the same
    pose as the numpy reference, including with exactly `min_points` and one more."""
    tracker = FloTracker(CAM)
    rng = np.random.default_rng(14)
    sizes = {4: 0, 5: 0, 6: 0}
    for trial in range(60):
        pose = (rng.uniform(1.0, 2.5), rng.uniform(-0.4, 0.4), rng.uniform(-math.pi, math.pi))
        pixels, jac = tracker.projector.at_pose(tracker.model, np.array(pose))
        tracker._jac = jac
        t = tracker._image_tangents(pose, jac)
        meas = pixels + rng.normal(0.0, 0.3, (10, 2))
        wrong = rng.random(10) < 0.3
        meas[wrong] += rng.normal(0.0, 4.0, (int(wrong.sum()), 2))
        scores = rng.uniform(0.45, 1.0, 10)
        candidate = np.zeros(10, bool)
        candidate[rng.permutation(10)[:4 + trial % 7]] = True
        sizes[int(candidate.sum())] = sizes.get(int(candidate.sum()), 0) + 1
        start = (pose[0] + 0.01, pose[1] - 0.01, pose[2] + 0.02)
        got_keep, got_pose = tracker._consistent(meas, candidate, scores, t, start)
        want_keep, want_pose = _reference_consistent(tracker, meas, candidate, scores, t,
                                                     start)
        np.testing.assert_array_equal(got_keep, want_keep)
        assert got_pose == pytest.approx(want_pose, abs=1e-12)
    assert sizes[4] >= 5 and sizes[5] >= 5


def test_the_fit_converged_refused_singular_and_behind():
    """From a start near the pose, enough iterations stop on a tiny step: the pixels
    are the last linearisation moved by that step (as the numpy reference has them); no
    information at all, or the pattern behind the camera, gives no fit."""
    tracker = FloTracker(CAM)
    pose = (1.6, 0.1, 0.4)
    pixels = tracker._project(pose, tracker.model) + np.random.default_rng(15).normal(
        0.0, 0.3, (10, 2))
    info = np.tile(np.eye(2), (10, 1, 1))
    start = (1.61, 0.095, 0.41)
    fit = fit_in_image(tracker.projector, tracker.model, start, pixels, info, 8)
    ref = _reference_fit(tracker, start, pixels, info, 8)
    np.testing.assert_allclose(fit.pose, ref[0], rtol=0.0, atol=1e-10)
    # the last step moves the pixels by about 1e-5 px: compared absolutely, not relatively
    np.testing.assert_allclose(fit.pixels, ref[1], rtol=0.0, atol=1e-9)
    # information of 1e-9 px^-2 leaves a normal matrix of determinant ~1e-14, not zero
    assert fit_in_image(tracker.projector, tracker.model, start, pixels, 1e-9 * info, 2) is None
    # half a metre behind the camera: every point's depth is between -0.33 and -0.09 m
    assert fit_in_image(tracker.projector, tracker.model, (-0.5, 0.0, 0.0), pixels, info,
                        2) is None


def test_few_pixels_go_to_the_plane_as_many_do():
    """The compiled path for up to 16 pixels equals the numpy path for many, over the
    frame and above it: pixels above the horizon (rays that never come down to Flo's
    top) are NaN in both, and finite with the check off (the ray's line meets the plane
    behind the camera)."""
    plane = FloTracker(CAM).plane
    rng = np.random.default_rng(16)
    pix = np.column_stack([rng.uniform(0, CAM.width, 400), rng.uniform(0, CAM.height_px, 400)])
    pix[:40, 1] = rng.uniform(-300.0, -50.0, 40)           # above the horizon
    many = plane(pix)
    few = np.vstack([plane(pix[i:i + 10]) for i in range(0, 400, 10)])
    np.testing.assert_array_equal(np.isnan(few), np.isnan(many))
    assert np.isnan(many[:40]).all() and np.isfinite(many[40:]).all()
    ok = ~np.isnan(many[:, 0])
    np.testing.assert_allclose(few[ok], many[ok], rtol=1e-12, atol=1e-12)
    unchecked = plane(pix[:10], check=False)
    assert np.isfinite(unchecked).all()


def test_band_tangents_follow_the_band_in_the_image():
    """A side template's image tangent is the direction in which a point moved along
    the band (in Flo's frame) moves in the image; corners have none."""
    tracker = FloTracker(CAM)
    pose = (1.4, -0.2, 0.9)
    _, jac = tracker.projector.at_pose(tracker.model, np.array(pose))
    t = tracker._image_tangents(pose, jac)
    eps = 1e-6
    for i, (tx, ty) in enumerate(marker.TEMPLATE_TANGENTS):
        if tx == 0.0 and ty == 0.0:
            assert t[i].tolist() == [0.0, 0.0]
            continue
        a = tracker._project(pose, tracker.model[i:i + 1])[0]
        b = tracker._project(pose, tracker.model[i:i + 1] + eps * np.array([[tx, ty]]))[0]
        d = (b - a) / np.linalg.norm(b - a)
        np.testing.assert_allclose(t[i], d, atol=1e-5)


def test_wrong_shapes_are_refused_not_read_out_of_bounds():
    tracker = FloTracker(CAM)
    bank = KalmanBank(np.zeros((10, 2)), 0.1, 150.0)
    with pytest.raises(ValueError, match="10 filters"):
        bank.update(np.zeros((3, 2)), 1.0)
    with pytest.raises(ValueError, match="10 filters"):
        bank.update(np.zeros((10, 2)), 1.0, np.ones(2, bool))
    info = np.tile(np.eye(2), (10, 1, 1))
    with pytest.raises(ValueError, match="fit of 10 points"):
        fit_in_image(tracker.projector, tracker.model, (1.5, 0.0, 0.0), np.zeros((9, 2)), info)
    with pytest.raises(ValueError, match="not \\(n, 2\\)"):
        tracker.projector.posed(np.zeros((4, 1)), 1.0, 0.0, 0.0)


def test_position_information_inverts_the_position_covariances():
    rng = np.random.default_rng(4)
    a = rng.normal(size=(10, 4, 4))
    p = a @ a.transpose(0, 2, 1) + 0.5 * np.eye(4)      # covariances (n, 4, 4)
    info = kernels.position_information(p)
    np.testing.assert_allclose(info, np.linalg.inv(p[:, :2, :2]), rtol=1e-12)
    # the closed form, as numpy elementwise expressions, to the bit
    q = p[:, :2, :2]
    det = q[:, 0, 0] * q[:, 1, 1] - q[:, 0, 1] * q[:, 1, 0]
    np.testing.assert_array_equal(info[:, 0, 0], q[:, 1, 1] / det)
    np.testing.assert_array_equal(info[:, 0, 1], -q[:, 0, 1] / det)
    np.testing.assert_array_equal(info[:, 1, 0], -q[:, 1, 0] / det)
    np.testing.assert_array_equal(info[:, 1, 1], q[:, 0, 0] / det)


def _reference_updates(tracker: FloTracker, meas, scores, pose):
    """`FloTracker._updates` as the tracker ran it before it was one compiled call: the
    own updates, then the network's, method by method (the kernels one at a time)."""
    p, bank = tracker.params, tracker.bank
    t = tracker._image_tangents(pose, tracker._jac)
    z, r, candidate = kernels.gate_matches(meas, bank.x[:, :2].copy(), t, scores,
                                           p.min_score, p.gate_px, p.own_std_px ** 2,
                                           p.along_std_px ** 2)
    tracker.matched, pose = tracker._consistent(np.where(meas == meas, meas, 0.0),
                                                candidate, scores, t, pose)
    bank.update(z, r, tracker.matched)
    info = kernels.position_information(bank.P)
    fit = fit_in_image(tracker.projector, tracker.model, pose, bank.positions, info,
                       tracker.iters[2])
    if fit is None:
        return False, pose, None
    z, cov, ok = leave_one_out(fit, bank.positions, p.net_floor_px ** 2)
    bank.update(z, cov, ok)
    return True, fit.pose, fit.pixels


def test_one_call_updates_equal_the_method_by_method_updates():
    """Two trackers over the same frames of Flo moving about, two templates hidden in
    some, one with the compiled updates and one with the reference: the same banks,
    matches and poses to the bit, frame after frame."""
    from vision.render import Renderer
    from vision.scene import CARPET, Scene, flo_prism

    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(21))
    fast, slow = FloTracker(CAM), FloTracker(CAM)
    fast.iters = slow.iters = (2, 3, 4)   # distinct, so swapped counts would show
    slow._updates = lambda meas, scores, pose: _reference_updates(slow, meas, scores, pose)
    cam = (6.0, 6.0, 0.0)
    compared = 0
    for k in range(25):
        flo = (7.4 + 0.01 * k, 6.0 + 0.03 * k, 0.4 - 0.05 * k)
        image = renderer.render(Scene(solids=[flo_prism(flo)], flo_pose=flo,
                                      size=(12.0, 12.0)), cam).image
        if k % 3 == 2:
            pts = marker.to_world(flo, marker.TEMPLATE_POINTS[[2, 7]])
            px, _ = CAM.world_to_pixels(cam, np.column_stack([pts, np.full(2, FLO_HEIGHT)]))
            for u, v in px:
                image[int(v) - 6:int(v) + 7, int(u) - 7:int(u) + 8] = CARPET
        a, b = fast.update(image, CARPET), slow.update(image, CARPET)
        assert (a is None) == (b is None)
        if a is None:
            continue
        assert a == b
        np.testing.assert_array_equal(fast.bank.x, slow.bank.x)
        np.testing.assert_array_equal(fast.bank.P, slow.bank.P)
        np.testing.assert_array_equal(fast.matched, slow.matched)
        compared += 1
    assert compared >= 20
    assert fast.matched.sum() >= 8
