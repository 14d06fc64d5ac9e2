"""Joh's vision against ground truth: camera geometry, free space, litter, Flo tracking."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vision import marker
from vision.camera import CameraModel
from vision.flo_acquire import PatternFinder
from vision.flo_tracker import FloTracker
from vision.freespace import FreeSpace
from vision.interest import InterestOperator
from vision.kalman_bank import KalmanBank, constant_velocity
from vision.pattern_fit import fit_in_image, leave_one_out, rigid_fit
from vision.render import LABELS, Renderer
from vision.scene import CARPET, FLO_HEIGHT, Prism, Scene, flo_prism

from .filterpy_reference import reference_filters

CAM = CameraModel()


@pytest.fixture(scope="module")
def freespace() -> FreeSpace:
    return FreeSpace.calibrate(CAM, np.random.default_rng(5))


def test_floor_points_go_to_pixels_and_back_through_the_lens():
    pose = (2.0, 1.0, 0.7)
    pts = np.array([[3.0, 2.0], [2.8, 1.2], [3.5, 1.9]])
    px, inside = CAM.world_to_pixels(pose, np.column_stack([pts, np.zeros(3)]))
    assert inside.all()
    back = CAM.pixels_to_plane(pose, px, 0.0)
    np.testing.assert_allclose(back, pts, atol=1e-6)
    # the image centre looks down the optical axis: 0.6 m / tan(30 deg) ahead
    centre = CAM.pixels_to_plane((0.0, 0.0, 0.0), np.array([CAM.centre]), 0.0)[0]
    assert centre[0] == pytest.approx(0.6 / math.tan(math.radians(30)), rel=1e-6)
    assert centre[1] == pytest.approx(0.0, abs=1e-9)


def test_barrel_distortion_pulls_the_corners_in():
    corner = np.array([[0.0, 0.0]])
    ideal = CAM.undistort(corner)
    assert ideal[0, 0] < 0 and ideal[0, 1] < 0          # shows a point further out
    np.testing.assert_allclose(CAM.distort(ideal), corner, atol=1e-3)


def test_bare_carpet_is_free_and_a_desk_ahead_is_not(freespace):
    renderer = Renderer(CAM, (6.0, 6.0), np.random.default_rng(1))
    desk = Prism(np.array([[3.8, 2.5], [4.6, 2.5], [4.6, 3.5], [3.8, 3.5]]), 0.75, 0.22)
    scene = Scene(solids=[desk], size=(6.0, 6.0))
    for light in (1.0, 0.5):
        frame = renderer.render(scene, (2.0, 3.0, 0.0), light=light, truth=True)
        seg = freespace.segment(frame.image)
        centre = seg.value.shape[1] // 2
        assert seg.free[-1, centre]                      # the floor just ahead
        assert not seg.free[4, centre]                   # the desk 1.8 m ahead
        # the labels agree: floor below, the desk up the middle
        assert frame.labels[-1, 160] == LABELS["floor"]
        assert frame.labels[40, 160] == LABELS["obstacle"]
        assert seg.free[~seg.masked].mean() > 0.6


def test_interest_operator_finds_a_pile_and_puts_it_on_the_floor(freespace):
    renderer = Renderer(CAM, (6.0, 6.0), np.random.default_rng(2))
    rng = np.random.default_rng(3)
    pile = np.array([3.5, 3.3])
    scene = Scene(litter=rng.normal(pile, 0.025, (15, 2)), size=(6.0, 6.0))
    pose = (2.0, 3.0, 0.0)
    seg = freespace.segment(renderer.render(scene, pose).image)
    dets = InterestOperator(CAM, freespace.grid).detect(seg, freespace.threshold, pose)
    assert dets and all(math.dist(d.world, pile) < 0.15 for d in dets)  # a stray particle too
    main = max(dets, key=lambda d: d.pixels)
    assert math.dist(main.world, pile) < 0.05
    assert main.local[0] == pytest.approx(1.5, abs=0.06)



def test_the_horizon_mask_makes_no_step_in_the_litter_response(freespace):
    """On bare carpet the response (negative LoG of the normalised grid) beside the
    horizon mask is as in the rest of the grid: the masked cells read as carpet (1).
    Read as 0 they made a step there: a mean response of 1.1-1.4 beside the mask, and
    17-29 of its 39 cells at a litter candidate's peak (`min_response`), here 0-2. Left
    as they come (not set at all) they make the opposite step, about -9.5."""
    renderer = Renderer(CAM, (6.0, 6.0), np.random.default_rng(6))
    operator = InterestOperator(CAM, freespace.grid)
    for pose in ((2.0, 3.0, 0.3), (1.0, 1.0, 0.8), (4.0, 2.0, 2.5)):
        for light in (1.0, 0.5):
            seg = freespace.segment(renderer.render(Scene(size=(6.0, 6.0)), pose,
                                                    light=light).image)
            resp = operator.response(seg, freespace.threshold)
            beside = np.zeros_like(seg.masked)
            beside[1:] |= seg.masked[:-1]
            beside &= ~seg.masked
            assert beside.sum() >= 20
            assert abs(resp[beside].mean()) < 0.3
            assert (resp[beside] >= operator.params.min_response).sum() <= 2

def test_brightness_follows_the_lighting_with_a_bright_wall_across_the_view(freespace):
    """The brightness estimate is the median over the windows that look like carpet, so
    a bright wall filling part of the view neither drags it up (the plain median would
    read 0.88 here) nor, at half the light, stops it following the lighting."""
    renderer = Renderer(CAM, (6.0, 6.0), np.random.default_rng(1))
    wall = Prism(np.array([[2.6, 1.0], [2.7, 1.0], [2.7, 5.0], [2.6, 5.0]]), 2.0, 0.9)
    scene = Scene(solids=[wall], size=(6.0, 6.0))
    bright, dim = (freespace.segment(renderer.render(scene, (2.0, 3.0, 0.0),
                                                     light=light).image).brightness
                   for light in (1.0, 0.5))
    assert dim == pytest.approx(0.5 * bright, rel=0.03)
    assert bright == pytest.approx(freespace.reference, rel=0.08)


def test_flo_pattern_is_not_taken_for_litter(freespace):
    renderer = Renderer(CAM, (6.0, 6.0), np.random.default_rng(4))
    flo = (3.6, 3.1, 0.4)
    scene = Scene(solids=[flo_prism(flo)], flo_pose=flo, size=(6.0, 6.0))
    pose = (2.0, 3.0, 0.0)
    seg = freespace.segment(renderer.render(scene, pose).image)
    assert InterestOperator(CAM, freespace.grid).detect(seg, freespace.threshold, pose) == []


def test_rigid_fits_recover_a_known_pose():
    model = marker.TEMPLATE_POINTS
    pose = (1.2, -0.3, 0.8)
    pts = marker.to_world(pose, model)
    x, y, a = rigid_fit(model, pts, np.ones(len(model)))
    assert (x, y, a) == pytest.approx(pose, abs=1e-9)


def test_image_fit_and_leave_one_out_recover_the_pattern():
    tracker = FloTracker(CAM)
    model = marker.TEMPLATE_POINTS
    pose = (1.5, 0.2, 0.6)
    px = tracker._pixels(marker.to_world(pose, model))
    info = np.tile(np.eye(2), (len(model), 1, 1))
    fit = fit_in_image(tracker.projector, model, (1.45, 0.25, 0.5), px, info)
    assert fit is not None
    assert fit.pose == pytest.approx(pose, abs=1e-6)
    # one template 5 px off: the other nine still put it where it belongs
    moved = px.copy()
    moved[3] += (5.0, -3.0)
    fit = fit_in_image(tracker.projector, model, pose, moved, info)
    z, cov, ok = leave_one_out(fit, moved)
    assert ok.all()
    np.testing.assert_allclose(z[3], px[3], atol=0.05)
    assert np.all(np.linalg.eigvalsh(cov) > 0)


def test_plane_projector_jacobian_matches_finite_differences():
    proj = FloTracker(CAM).projector
    pts = np.array([[1.2, 0.3], [2.0, -0.6], [0.9, 0.0]])
    px, jac = proj.with_jacobian(pts)
    np.testing.assert_allclose(px, CAM.world_to_pixels((0.0, 0.0, 0.0), np.column_stack(
        [pts, np.full(3, FLO_HEIGHT)]))[0], atol=1e-9)
    eps = 1e-6
    for k in range(2):
        step = np.zeros(2)
        step[k] = eps
        numeric = (proj(pts + step) - proj(pts - step)) / (2 * eps)
        np.testing.assert_allclose(jac[:, :, k], numeric, rtol=1e-5, atol=1e-3)


def test_kalman_bank_equals_filterpy():
    rng = np.random.default_rng(7)
    dt, accel = 0.1, 150.0
    start = rng.uniform(50, 200, (3, 2))
    bank = KalmanBank(start, dt, accel)
    f, q = constant_velocity(dt, accel)
    refs = reference_filters(start, f, q)
    for _ in range(20):
        bank.predict()
        z = bank.positions + rng.normal(0, 1.0, (3, 2))
        use = rng.random(3) < 0.7
        r = np.array([[[2.0, 0.3], [0.3, 0.5]]] * 3)
        bank.update(z, r, use)
        for i, kf in enumerate(refs):
            kf.predict()
            if use[i]:
                kf.update(z[i].reshape(2, 1), R=r[i])
            np.testing.assert_allclose(bank.x[i], kf.x.ravel(), atol=1e-9)
            np.testing.assert_allclose(bank.P[i], kf.P, atol=1e-9)


def test_a_wall_filling_the_view_is_not_free(freespace):
    # a flat wall 0.4 m ahead fills the view (the nearest floor seen is ~0.47 m ahead)
    # and, under lighting 0.7, has the grey level of carpet at lighting 1: the frame's
    # brightness falls back to that, and the squared difference alone calls it free
    renderer = Renderer(CAM, (6.0, 6.0), np.random.default_rng(8))
    wall = Prism(np.array([[2.6, 0.0], [2.8, 0.0], [2.8, 6.0], [2.6, 6.0]]), 1.2, 0.42 / 0.7)
    frame = renderer.render(Scene(solids=[wall], size=(6.0, 6.0)), (2.2, 3.0, 0.0),
                            light=0.7, truth=True)
    assert np.all(frame.labels[~renderer.mask] == LABELS["obstacle"])
    seg = freespace.segment(frame.image)
    assert not seg.free.any()


def test_pattern_finder_acquires_flo_from_one_frame():
    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(9))
    tracker = FloTracker(CAM)
    finder = PatternFinder(CAM, tracker.plane)
    cam = (6.0, 6.0, 0.0)
    for heading in (0.0, 1.2, 2.9, -1.8):
        flo = (7.7, 6.2, heading)
        image = renderer.render(Scene(solids=[flo_prism(flo)], flo_pose=flo,
                                      size=(12.0, 12.0)), cam, light=0.7).image
        pose = finder.find(image, CARPET * 0.7)
        assert pose is not None
        assert math.hypot(pose[0] - 1.7, pose[1] - 0.2) < 0.03
        assert abs(math.remainder(pose[2] - heading, 2 * math.pi)) < math.radians(6)
    # bare carpet: nothing to acquire
    image = renderer.render(Scene(size=(12.0, 12.0)), cam, light=0.7).image
    assert finder.find(image, CARPET * 0.7) is None


def test_tracker_acquires_and_follows_flo_with_two_templates_occluded():
    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(6))
    tracker = FloTracker(CAM)
    cam = (6.0, 6.0, 0.0)
    errors = []
    for k in range(30):
        flo = (7.5, 6.0 + 0.02 * k, 0.5 + 0.02 * k)
        image = renderer.render(Scene(solids=[flo_prism(flo)], flo_pose=flo,
                                      size=(12.0, 12.0)), cam, light=0.7).image
        if k >= 10:
            pts = marker.to_world(flo, marker.TEMPLATE_POINTS[[1, 6]])
            px, _ = CAM.world_to_pixels(cam, np.column_stack([pts, np.full(2, FLO_HEIGHT)]))
            for u, v in px:
                image[int(v) - 6:int(v) + 7, int(u) - 7:int(u) + 8] = CARPET * 0.7
        est = tracker.update(image, CARPET * 0.7)
        assert est is not None, f"lost Flo at frame {k}"
        # the residual: RMS distance of the matched filters from the fitted pattern (the
        # fit's pixels are those before its last, sub-micrometre step: hence not 1e-9)
        fitted = tracker.projector.at_pose(tracker.model, np.array(
            [est.x, est.y, est.heading]), jacobian=False)[0]
        d = (tracker.points() - fitted)[tracker.matched]
        assert est.matched == len(d)
        assert est.residual_px == pytest.approx(np.sqrt(np.mean(np.sum(d * d, axis=1))),
                                                rel=1e-6)
        errors.append((math.hypot(est.x - 1.5, est.y - (flo[1] - 6.0)),
                       abs(math.remainder(est.heading - flo[2], 2 * math.pi))))
    err = np.array(errors[10:])
    assert err[:, 0].mean() < 0.05
    assert math.degrees(err[:, 1].mean()) < 5.0


def test_tracker_follows_flo_far_up_the_view():
    """Flo 3 m ahead: its pattern lies ten rows from the top of the frame, closer than
    a template's search reaches; the searches are cut to the frame, not skipped."""
    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(7))
    tracker = FloTracker(CAM)
    cam = (6.0, 6.0, 0.0)
    for k in range(10):
        flo = (9.0, 6.0 + 0.01 * k, 0.3)
        image = renderer.render(Scene(solids=[flo_prism(flo)], flo_pose=flo,
                                      size=(12.0, 12.0)), cam).image
        est = tracker.update(image, CARPET)
        assert est is not None, f"lost Flo at frame {k}"
        assert math.hypot(est.x - 3.0, est.y - 0.01 * k) < 0.03
        assert tracker.points()[:, 1].min() < 11.0
    assert tracker.acquisitions <= 5          # tracked on from the frame before in 5+ of 10


def test_tracker_starts_its_first_fit_from_the_last_pose_moved_by_the_camera():
    """The first fit of a frame starts from the last frame's pose carried through the
    camera's motion: it lands where the filters, carried the same way, put the pattern."""
    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(10))
    tracker = FloTracker(CAM)
    flo = (7.5, 6.1, 0.4)
    for cam in ((6.0, 6.0, 0.0), (6.02, 6.0, 0.0)):
        image = renderer.render(Scene(solids=[flo_prism(flo)], flo_pose=flo,
                                      size=(12.0, 12.0)), cam).image
        assert tracker.update(image, CARPET) is not None
    assert tracker._guess == (tracker.estimate.x, tracker.estimate.y,
                              tracker.estimate.heading)
    # the camera moves 5 cm forward and turns 0.1 rad: the pattern where the filters go
    tracker.ego_motion(0.05, 0.0, 0.1)
    x, y, th = tracker._guess
    c, s = math.cos(0.1), math.sin(0.1)
    ex, ey = tracker.estimate.x - 0.05, tracker.estimate.y
    assert (x, y) == pytest.approx((c * ex + s * ey, -s * ex + c * ey), abs=1e-12)
    assert th == pytest.approx(tracker.estimate.heading - 0.1, abs=1e-12)
    px = tracker._project(tracker._guess, tracker.model)
    np.testing.assert_allclose(px, tracker.points(), atol=1.0)
    tracker.reset()
    assert tracker._guess is None
