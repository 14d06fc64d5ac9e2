"""Joh's vision against ground truth: camera geometry, free space, litter, Flo tracking."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vision import marker
from vision.camera import CameraModel
from vision.flo_tracker import FloTracker, leave_one_out, rigid_fit
from vision.freespace import FreeSpace
from vision.interest import InterestOperator
from vision.render import LABELS, Renderer
from vision.scene import CARPET, FLO_HEIGHT, Prism, Scene, flo_prism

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
    assert centre[0] == pytest.approx(0.6 / math.tan(math.radians(30)), rel=1e-9)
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
    np.testing.assert_allclose(leave_one_out(model, pts, np.ones(len(model))), pts, atol=1e-9)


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
        errors.append((math.hypot(est.x - 1.5, est.y - (flo[1] - 6.0)),
                       abs(math.remainder(est.heading - flo[2], 2 * math.pi))))
    err = np.array(errors[10:])
    assert err[:, 0].mean() < 0.05
    assert math.degrees(err[:, 1].mean()) < 5.0
