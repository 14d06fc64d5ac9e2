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


def _heading_errors(params: TrackerParams, distance: float, heading_deg: float,
                    turns_deg: list[float]) -> tuple[list[float], int]:
    """Heading errors (deg), frame by frame (180 where Flo was lost), of Flo standing
    `distance` m ahead and turning by `turns_deg[k]` before frame k; and how many times
    the tracker acquired it."""
    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(3))
    tracker = FloTracker(CAM, params)
    cam = (6.0, 6.0, 0.0)
    errors, heading = [], heading_deg
    for turn in turns_deg:
        heading += turn
        flo = (6.0 + distance, 6.1, math.radians(heading))
        image = renderer.render(Scene(solids=[flo_prism(flo)], flo_pose=flo,
                                      size=(12.0, 12.0)), cam).image
        est = tracker.update(image, CARPET)
        errors.append(180.0 if est is None else
                      math.degrees(math.remainder(est.heading - flo[2], 2 * math.pi)))
    return errors, tracker.acquisitions


NONE = TrackerParams(heading_hypotheses_deg=())
RATE = 6.9
"""Flo's fastest turn, 1.2 rad/s while it follows a wall, in degrees a frame (10 Hz)."""


@pytest.mark.parametrize("heading_deg", [60.0, 90.0])
def test_a_turn_is_followed_with_the_heading_hypotheses(heading_deg):
    """Flo 2 m off, still, then turning at its fastest for 1.5 s, then still. Without
    hypotheses the templates, imaged at a heading that lags, match weakly: the lag grows
    past 15 deg and Flo is lost and acquired again. Imaged also at the heading +-8 and
    +-16 deg, they find the turn: the estimate stays within a few degrees."""
    turns = [0.0] * 3 + [RATE] * 15 + [0.0] * 10
    lagging, acquired = _heading_errors(NONE, 2.0, heading_deg, turns)
    assert max(abs(e) for e in lagging) > 15.0 and acquired > 1
    errors, acquired = _heading_errors(TrackerParams(), 2.0, heading_deg, turns)
    assert acquired == 1
    assert max(abs(e) for e in errors) < 10.0, errors        # 8.3 and 6.8
    assert np.mean(np.abs(errors)) < 3.0                       # 7 without


def test_a_turn_and_its_reverse_are_followed():
    """Flo turns at its fastest for ten frames, then back as fast. Moving only the
    filters' positions to the turn left their velocities to fight the next frames, and
    the estimate ran away (about 100 deg off here; found by a review); moved with half the
    jump in their velocities (`hypothesis_velocity`), it stays within a few degrees."""
    turns = [0.0] * 3 + [RATE] * 10 + [-RATE] * 10 + [0.0] * 5
    errors, acquired = _heading_errors(TrackerParams(), 2.0, 60.0, turns)
    assert acquired == 1
    assert max(abs(e) for e in errors) < 10.0, errors        # 3.7
    positions_only = TrackerParams(hypothesis_velocity=0.0)
    assert max(abs(e) for e in _heading_errors(positions_only, 2.0, 60.0, turns)[0]) > 45.0


def test_a_still_flo_keeps_its_predicted_heading(monkeypatch):
    """Flo standing still 1.5 m off, the hypotheses tried in every frame (even with all
    six lengthwise templates matching): no turn beats the prediction, so the estimate
    is the same as with none."""
    tried: list[bool] = []
    inner = FloTracker._heading_hypotheses

    def counted(self, image, pose):
        found = inner(self, image, pose)
        tried.append(found is not None)
        return found

    monkeypatch.setattr(FloTracker, "_heading_hypotheses", counted)
    errors, _ = _heading_errors(TrackerParams(hypotheses_below=7), 1.5, 30.0, [0.0] * 8)
    assert len(tried) == 8 and not any(tried)
    assert errors == _heading_errors(NONE, 1.5, 30.0, [0.0] * 8)[0]
    assert max(abs(e) for e in errors) < 1.0


def test_hypotheses_must_come_in_rounds():
    with pytest.raises(ValueError, match="rounds of offsets"):
        TrackerParams(heading_hypotheses_deg=(8.0, -8.0))
    assert TrackerParams(heading_hypotheses_deg=((5, -5),)).heading_hypotheses_deg == ((5, -5),)
    with pytest.raises(ValueError, match="rounds of offsets"):
        TrackerParams(heading_hypotheses_deg=((8.0, "16"),))
