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


def _tracking_still_flo() -> tuple[FloTracker, np.ndarray, tuple[float, float, float]]:
    """A tracker that has followed a still Flo 2 m off for five frames; its last image
    and predicted pose."""
    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(3))
    tracker = FloTracker(CAM, TrackerParams())
    flo = (8.0, 6.1, math.radians(60.0))
    scene = Scene(solids=[flo_prism(flo)], flo_pose=flo, size=(12.0, 12.0))
    for _ in range(5):
        image = renderer.render(scene, (6.0, 6.0, 0.0)).image
        est = tracker.update(image, CARPET)
    assert est is not None
    return tracker, image, (est.x, est.y, est.heading)


def _scripted_match(tracker, monkeypatch, scores_at):
    """Replace the tracker's template match by one that finds every template where it
    was asked to look, with `scores_at(offset_deg)` (10 scores) at each turn of the
    predicted heading; returns the turns (deg) tried, in order."""
    tried: list[int] = []
    base = {}

    def match(image, pixels, pose, search=None):
        if "heading" not in base:
            base["heading"] = pose[2]
        offset = round(math.degrees(pose[2] - base["heading"]))
        tried.append(offset)
        return np.array(pixels, dtype=float), np.asarray(scores_at(offset), dtype=float)

    monkeypatch.setattr(tracker, "_match", match)
    return tried


def test_a_turn_gaining_on_average_but_not_lengthwise_is_refused(monkeypatch):
    """+8 deg scores 0.05 more on average, but all of it on the long sides' middles:
    the corners and short sides (`_LENGTHWISE`), which a turn changes most, lose. Such
    a turn is noise on the long sides, not Flo's heading: the prediction stands."""
    from vision.flo_tracker import _LENGTHWISE

    tracker, image, pose = _tracking_still_flo()
    lengthwise = np.zeros(10, dtype=bool)
    lengthwise[np.asarray(_LENGTHWISE)] = True
    assert lengthwise.sum() == 6

    def scores_at(offset):
        if offset == 8:   # 6 x -0.05 + 4 x +0.2: a mean gain of 0.05 > 0.03
            return np.where(lengthwise, 0.45, 0.70)
        return np.full(10, 0.5)

    _scripted_match(tracker, monkeypatch, scores_at)
    assert tracker._heading_hypotheses(image, pose) is None


def test_the_second_round_goes_on_the_way_the_first_won(monkeypatch):
    """+8 beats the prediction and -8: the second round tries +16 only (not -16, which
    would score best of all but lies the other way), and +16, beating +8, is taken (the
    filters then move to it, and a final full match follows)."""
    tracker, image, pose = _tracking_still_flo()
    gains = {0: 0.5, 8: 0.6, -8: 0.5, 16: 0.7, -16: 0.9}
    tried = _scripted_match(tracker, monkeypatch, lambda offset: np.full(10, gains[offset]))
    found = tracker._heading_hypotheses(image, pose)
    assert tried[:4] == [0, -8, 8, 16] and -16 not in tried
    assert found is not None
    assert math.degrees(found[0][2] - pose[2]) == pytest.approx(16.0, abs=3.0)
