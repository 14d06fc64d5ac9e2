"""Flo's tracker and its acquisition with part of the pattern hidden (issue 5: at 1.5 m,
with 2 of the 10 templates occluded, position within 5 cm and heading within 5 deg,
robust to occlusion and mismatches)."""

from __future__ import annotations

import math

import numpy as np

from experiments.vision_experiment import flo_tracking
from vision import marker
from vision.camera import CameraModel
from vision.flo_acquire import PatternFinder, _square_behind
from vision.flo_tracker import FloTracker
from vision.render import Renderer
from vision.scene import CARPET, FLO_HEIGHT, Scene, flo_prism

CAM = CameraModel()


def _occluded_frame(renderer: Renderer, cam, flo, hidden=(0, 5), light: float = 0.7
                    ) -> np.ndarray:
    """A frame of Flo with carpet painted over the templates `hidden` (as the vision
    experiment hides them)."""
    image = renderer.render(Scene(solids=[flo_prism(flo)], flo_pose=flo, size=(12.0, 12.0)),
                            cam, light=light).image
    pts = marker.to_world(flo, marker.TEMPLATE_POINTS[list(hidden)])
    px, _ = CAM.world_to_pixels(cam, np.column_stack([pts, np.full(len(pts), FLO_HEIGHT)]))
    for u, v in px:
        image[int(v) - 6:int(v) + 7, int(u) - 7:int(u) + 8] = CARPET * light
    return image


def test_finder_places_a_partly_hidden_board_from_the_end_it_shows():
    """At 1.5 m the two painted patches hide a third of the board. The finder used to
    centre its candidates on the visible part only, and in these seven poses refined
    wrong ones (off by 45 to 90 deg, or 4 cm); the board's known size, laid from
    either end of what is visible, gives it the right one."""
    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(9))
    finder = PatternFinder(CAM, FloTracker(CAM).plane)
    cam = (6.0, 6.0, 0.0)
    for y, deg in ((0.0, 150), (0.0, 195), (0.15, 0), (0.15, 165), (0.15, 180),
                   (0.15, 195), (0.15, 345)):
        flo = (7.5, 6.0 + y, math.radians(deg))
        pose = finder.find(_occluded_frame(renderer, cam, flo), CARPET * 0.7)
        assert pose is not None
        assert math.hypot(pose[0] - 1.5, pose[1] - y) < 0.03, (y, deg, pose)
        assert abs(math.remainder(pose[2] - flo[2], 2 * math.pi)) < math.radians(6), \
            (y, deg, pose)


def test_consistency_outweighs_weak_mismatches_pulling_together():
    """Six templates matched where the pattern is (strong peaks) and four caught 4 px
    to the side on an occluder's edge (weak peaks, agreeing with one another): the four
    are the mismatches, and the pose is the six's."""
    tracker = FloTracker(CAM)
    pose = (1.55, 0.08, 0.1)
    true_px = tracker._project(pose, tracker.model)
    meas = true_px.copy()
    wrong = np.array([0, 1, 4, 5])
    meas[wrong, 0] += 4.0
    scores = np.full(10, 0.93)
    scores[wrong] = 0.66
    fit = tracker.projector.at_pose(tracker.model, np.array(pose))
    tracker._jac = fit[1]
    t = tracker._image_tangents(pose, tracker._jac)
    start = (1.56, 0.085, 0.12)
    matched, got = tracker._consistent(meas, np.ones(10, bool), scores, t, start)
    assert matched.tolist() == [i not in wrong for i in range(10)]
    assert math.hypot(got[0] - pose[0], got[1] - pose[1]) < 0.002
    assert abs(got[2] - pose[2]) < math.radians(0.5)


def test_vision_experiment_tracking_holds_flo_on_the_seeds_it_lost():
    """The tracking part of `abba experiment vision` on seeds 5, 32, 37 and 38: before
    the fixes Flo was lost (3-4 frames) and held at a wrong heading (14.6, 26.9, 16.2
    and 20.7 deg mean error). Now none is lost and the errors are a few mm and about a
    degree (seed 5: 2.1 mm, 0.92 deg)."""
    for seed in (5, 32, 37, 38):
        rng = [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(5)][4]
        pos, head, lost = flo_tracking(CAM, rng)
        assert lost == 0, seed
        assert pos < 0.005, (seed, pos)
        assert head < 2.0, (seed, head)


def test_the_front_square_tells_the_pattern_from_its_half_turn():
    """The pattern and its half-turn differ by the black square near the front only:
    the acquisition's pose is turned half round when the frame is dark where that
    pose puts the board's white back and light at its front, and left as it is the
    other way round; with neither (or both) the acquisition cannot tell (None)."""
    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(9))
    finder = PatternFinder(CAM, FloTracker(CAM).plane)
    cam = (6.0, 6.0, 0.0)
    for deg in (20, 110, 250):
        flo = (8.0, 6.1, math.radians(deg))
        image = renderer.render(Scene(solids=[flo_prism(flo)], flo_pose=flo,
                                      size=(12.0, 12.0)), cam, light=0.7).image
        board = marker.to_world(flo, np.array([[0.16, 0.12], [-0.16, 0.12], [-0.16, -0.12],
                                               [0.16, -0.12]]))
        px, _ = CAM.world_to_pixels(cam, np.column_stack([board, np.full(4, FLO_HEIGHT)]))
        (u0, v0), (u1, v1) = px.min(axis=0).astype(int), px.max(axis=0).astype(int)
        roi, values = finder._roi(image, u0, v0, u1 - u0 + 1, v1 - v0 + 1)
        pose = np.array([2.0, 0.1, flo[2]])
        black, white = 0.6 * CARPET * 0.7, 1.65 * CARPET * 0.7
        assert _square_behind(roi, values, pose, black, white) is False, deg
        assert _square_behind(roi, values, pose + (0.0, 0.0, math.pi), black, white) is True
        # both places mid-grey (a pose off the board): it cannot be told
        grey = values.copy()
        grey[:, 0] = CARPET * 0.7 * 1.1
        assert _square_behind(roi, grey, pose, black, white) is None
        # the front black and the back black too (reading both ways): nor here
        grey[:, 0] = CARPET * 0.7 * 0.2
        assert _square_behind(roi, grey, pose, black, white) is None
