"""Flo's tracker when Flo turns faster than its filters predict (`_heading_hypotheses`)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vision.camera import CameraModel
from vision.flo_tracker import FloTracker, TrackerParams
from vision.render import Renderer
from vision.scene import CARPET, Scene, flo_prism

CAM = CameraModel()


def _heading_errors(hypotheses: tuple[float, ...], distance: float, heading_deg: float,
                    turn_deg: float) -> list[float]:
    """Heading errors (deg) in the five frames after Flo, tracked for three frames
    standing `distance` m ahead, turns by `turn_deg` from one frame to the next."""
    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(3))
    tracker = FloTracker(CAM, TrackerParams(heading_hypotheses_deg=hypotheses))
    cam = (6.0, 6.0, 0.0)
    errors = []
    for k in range(8):
        heading = math.radians(heading_deg + (turn_deg if k >= 3 else 0.0))
        flo = (6.0 + distance, 6.1, heading)
        image = renderer.render(Scene(solids=[flo_prism(flo)], flo_pose=flo,
                                      size=(12.0, 12.0)), cam).image
        est = tracker.update(image, CARPET)
        assert est is not None, f"lost Flo at frame {k}"
        if k >= 3:
            errors.append(math.degrees(math.remainder(est.heading - heading, 2 * math.pi)))
    assert tracker.acquisitions == 1          # tracked through the turn, not re-acquired
    return errors


@pytest.mark.parametrize(("distance", "heading_deg"), [(1.8, 90.0), (2.0, 60.0)])
def test_a_sudden_turn_is_caught_at_once_by_the_heading_hypotheses(distance, heading_deg):
    """A 14 deg turn in one frame: imaged at the old heading, the corners and short
    sides match weakly and the filters lag by 9-14 deg for two or three frames (without
    hypotheses); imaging the templates at the heading +-8 and +-16 deg finds the turn
    in the frame it happens."""
    lagging = _heading_errors((), distance, heading_deg, 14.0)
    assert abs(lagging[0]) > 9.0 and abs(lagging[1]) > 5.0
    caught = _heading_errors(TrackerParams().heading_hypotheses_deg, distance,
                             heading_deg, 14.0)
    assert max(abs(e) for e in caught) < 3.5, caught


def test_a_still_flo_keeps_its_predicted_heading():
    """Flo standing still 1.5 m off, its templates matching well: no hypothesis
    replaces the prediction, so the estimate is the same as with none."""
    with_h = _heading_errors(TrackerParams().heading_hypotheses_deg, 1.5, 30.0, 0.0)
    without = _heading_errors((), 1.5, 30.0, 0.0)
    assert with_h == without
    assert max(abs(e) for e in with_h) < 1.0
