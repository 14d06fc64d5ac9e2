"""The interest operator's litter tests against rendered frames with known litter: the
far-off colour level from bare carpet's spread, the surround test, and a floor extent
that does not depend on the camera's heading."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vision import interest
from vision.camera import CameraModel
from vision.flo_tracker import FloTracker
from vision.freespace import FreeSpace
from vision.interest import InterestOperator, InterestParams
from vision.render import Renderer
from vision.scene import FLO_HEIGHT, WALL, Prism, Scene, flo_prism

CAM = CameraModel()
ROOM = (8.0, 8.0)


@pytest.fixture(scope="module")
def freespace() -> FreeSpace:
    return FreeSpace.calibrate(CAM, np.random.default_rng(5))


def _operator(freespace: FreeSpace, **params: float) -> InterestOperator:
    return InterestOperator(CAM, freespace.grid, InterestParams(**params),
                            carpet_spread=freespace.carpet_spread)


def _ahead(pose, distance: float, bearing: float) -> np.ndarray:
    a = pose[2] + bearing
    return np.array([pose[0] + distance * math.cos(a), pose[1] + distance * math.sin(a)])


def test_carpet_spread_is_bare_carpets_spread_row_by_row(freespace):
    """Per band of eight half-resolution rows, the calibrated spread equals the standard
    deviation of the normalised pixels of other bare-carpet frames (within 10 %), and
    far off (the top rows, 2-4.5 m) it is under four fifths of the near rows'."""
    renderer = Renderer(CAM, ROOM, np.random.default_rng(8))
    rng = np.random.default_rng(9)
    halves = np.stack([freespace.segment(renderer.render(Scene(size=ROOM), (
        4.0 + rng.uniform(-1, 1), 4.0 + rng.uniform(-1, 1), rng.uniform(-3, 3))).image).half
        for _ in range(12)])
    spread = freespace.carpet_spread
    assert spread.shape == (halves.shape[1],)
    for r in range(8, halves.shape[1], 8):
        keep = ~freespace.half_mask[r:r + 8]
        want = halves[:, r:r + 8][:, keep].std()
        assert spread[r:r + 8].mean() == pytest.approx(want, rel=0.10)
    assert spread[8:24].mean() < 0.8 * spread[-40:].mean()


def test_small_piles_far_off_are_found(freespace):
    """Eight-particle piles 2.1-2.45 m ahead, where a particle covers under half a
    half-resolution pixel and no pixel of most reaches `litter_min` (1.6): 17 of these
    20 are found at the far-off level (at least 15 asked), 6 were with the level 1.6
    everywhere (before the far-off level)."""
    renderer = Renderer(CAM, ROOM, np.random.default_rng(2))
    rng = np.random.default_rng(3)
    operator = _operator(freespace)
    found = 0
    for _ in range(20):
        pose = (rng.uniform(2.0, 3.0), rng.uniform(2.0, 6.0), rng.uniform(-0.5, 0.5))
        pile = _ahead(pose, rng.uniform(2.1, 2.45), rng.uniform(-0.35, 0.35))
        scene = Scene(litter=rng.normal(pile, 0.025, (8, 2)), size=ROOM)
        seg = freespace.segment(renderer.render(scene, pose).image)
        dets = operator.detect(seg, freespace.threshold, pose)
        found += any(math.dist(d.world, pile) < 0.15 for d in dets)
    assert found >= 15


def test_a_wall_far_off_is_not_taken_for_litter(freespace, monkeypatch):
    """A wall 1.4-1.7 m ahead, lighter than the carpet (1.48 times) and speckled by
    noise about the far-off level: no detections. Without the test that a region stands
    out from what lies about it (`_stand_out`), its speckles gave some in 5 of these 12
    frames."""
    wall = Prism(np.array([[6.0, -1.0], [6.1, -1.0], [6.1, 9.0], [6.0, 9.0]]), 1.2, WALL)
    renderer = Renderer(CAM, ROOM, np.random.default_rng(4))
    rng = np.random.default_rng(5)
    operator = _operator(freespace)
    segs = []
    for _ in range(12):
        pose = (rng.uniform(4.3, 4.6), rng.uniform(2.0, 6.0), rng.uniform(-0.3, 0.3))
        seg = freespace.segment(renderer.render(Scene(walls=[wall], size=ROOM), pose).image)
        assert operator.detect(seg, freespace.threshold, pose) == []
        segs.append((seg, pose))
    monkeypatch.setattr(interest, "_stand_out",
                        lambda half, bright, boxes, excess, r: np.ones(len(boxes), bool))
    speckled = sum(bool(operator.detect(seg, freespace.threshold, pose)) for seg, pose in segs)
    assert speckled >= 4


def test_stand_out_against_a_plain_reading(freespace):
    """The compiled test against numpy on random images and boxes: the brightest
    litter-coloured pixel in the box against the mean of the others in a frame 3 px
    wide about it."""
    rng = np.random.default_rng(12)
    for _ in range(50):
        half = rng.uniform(0.5, 2.5, (30, 40)).astype(np.float32)
        bright = half > 1.6
        x, y = int(rng.integers(0, 38)), int(rng.integers(0, 28))
        w, h = int(rng.integers(1, 40 - x)), int(rng.integers(1, 30 - y))
        box = np.array([[x, y, w, h]], np.int64)
        if not bright[y:y + h, x:x + w].any():
            continue
        excess = float(rng.uniform(0.2, 0.8))
        ring = ~bright[max(y - 3, 0):y + h + 3, max(x - 3, 0):x + w + 3].copy()
        ring[y - max(y - 3, 0):y - max(y - 3, 0) + h, x - max(x - 3, 0):x - max(x - 3, 0) + w] = False
        patch = half[max(y - 3, 0):y + h + 3, max(x - 3, 0):x + w + 3]
        peak = half[y:y + h, x:x + w][bright[y:y + h, x:x + w]].max()
        want = bool(ring.any()) and peak >= patch[ring].astype(float).mean() + excess
        assert interest._stand_out(half, bright, box, np.array([excess]), 3)[0] == want


def test_a_piles_floor_extent_does_not_depend_on_the_cameras_heading(freespace):
    """The same pile in the same place relative to the camera, the camera turned to
    four headings: the sizes agree within 5 % (0.107-0.108 m; measured along the
    world's axes, as before, they were 0.161-0.181 m)."""
    renderer = Renderer(CAM, ROOM, np.random.default_rng(6))
    operator = _operator(freespace)
    offsets = np.random.default_rng(7).normal(0.0, 0.03, (20, 2))
    sizes = []
    for heading in (0.0, math.pi / 8, math.pi / 4, math.pi / 2):
        pose = (4.0, 4.0, heading)
        c, s = math.cos(heading), math.sin(heading)
        pile = _ahead(pose, 1.4, 0.1) + offsets @ np.array([[c, s], [-s, c]])
        seg = freespace.segment(renderer.render(Scene(litter=pile, size=ROOM), pose).image)
        dets = operator.detect(seg, freespace.threshold, pose)
        main = max(dets, key=lambda d: d.pixels)
        assert math.dist(main.world, pile.mean(axis=0)) < 0.03
        sizes.append(main.size_m)
    assert max(sizes) <= 1.05 * min(sizes)
    assert 0.08 < min(sizes) < 0.2


def test_a_regions_pixel_is_its_half_resolution_centroid_at_full_resolution(freespace):
    """Half-resolution pixel u covers full-resolution pixels 2u and 2u + 1, so its centre
    is at 2u + 0.5: two pixels u = 100, 101 on row v = 90 have their centroid at
    (100.5, 90), full resolution (201.5, 180.5)."""
    operator = _operator(freespace)
    found = operator._locate((1.0, 1.0, 0.0), np.array([7]), np.array([7, 7]),
                             np.array([100.0, 101.0]), np.array([90.0, 90.0]))
    assert len(found) == 1 and found[0].pixel == (201.5, 180.5)
    floor = CAM.pixels_to_plane((1.0, 1.0, 0.0), np.array([[201.5, 180.5]]))[0]
    assert found[0].world == pytest.approx(tuple(floor))


def _disc_pile(centre: np.ndarray, diameter: float, spacing: float = 0.02) -> np.ndarray:
    """Particles on a square grid `spacing` apart filling a disc of `diameter` (m)."""
    r = diameter / 2
    steps = np.arange(-r, r + 1e-9, spacing)
    xy = np.array([(x, y) for x in steps for y in steps if x * x + y * y <= r * r])
    return centre + xy


@pytest.mark.parametrize("distance", [1.0, 1.3])
def test_the_size_cut_keeps_a_pile_of_0_26_m_and_drops_one_of_0_34_m(freespace, distance):
    """A pile's floor extent is its diameter within 2 cm (measured with no cut), and
    `max_size_m` (0.30 m) keeps the 0.26 m pile and drops the 0.34 m one."""
    renderer = Renderer(CAM, ROOM, np.random.default_rng(6))
    pose = (3.0, 4.0, 0.0)
    centre = np.array([3.0 + distance, 4.0])
    uncut = _operator(freespace, max_size_m=10.0)
    for diameter, kept in ((0.26, True), (0.34, False)):
        scene = Scene(litter=_disc_pile(centre, diameter), size=ROOM)
        seg = freespace.segment(renderer.render(scene, pose).image)
        measured = [d for d in uncut.detect(seg, freespace.threshold, pose)
                    if math.dist(d.world, centre) < 0.05]
        assert len(measured) == 1 and measured[0].size_m == pytest.approx(diameter, abs=0.02)
        found = _operator(freespace).detect(seg, freespace.threshold, pose)
        assert any(math.dist(d.world, centre) < 0.05 for d in found) == kept


def test_a_piece_of_flos_pattern_far_off_is_dropped_by_flos_track(freespace):
    """Flo 1.95 m ahead: a white piece of its pattern passes the size cut (0.29 m on
    the floor, 0.63 m beyond Flo, where the ray through it meets the floor); the ray
    meets the height of Flo's top within a few cm of the tracked centre, so `off_flo`
    drops it, while a pile on the floor 0.5 m to Flo's side stays."""
    pose, flo = (2.0, 4.0, 0.0), (3.95, 3.98, 0.45)
    pile = _disc_pile(np.array([3.95, 4.5]), 0.14)
    frame = Renderer(CAM, ROOM, np.random.default_rng(61)).render(
        Scene(solids=[flo_prism(flo)], litter=pile, flo_pose=flo, size=ROOM), pose)
    seg = freespace.segment(frame.image)
    op = _operator(freespace)
    found = op.detect(seg, freespace.threshold, pose)
    on_flo = [d for d in found if math.dist(d.world, (4.58, 3.97)) < 0.05]
    assert len(on_flo) == 1 and on_flo[0].size_m == pytest.approx(0.286, abs=0.01)
    k = (CAM.height - FLO_HEIGHT) / CAM.height
    top = (k * on_flo[0].local[0], k * on_flo[0].local[1])
    assert math.dist(top, (1.95, -0.02)) < 0.05          # on Flo's top, not beyond it
    est = FloTracker(CAM).update(frame.image, seg.brightness)
    assert est is not None and math.dist((est.x, est.y), (1.95, -0.02)) < 0.05
    kept = op.off_flo(found, (est.x, est.y))
    assert [d for d in kept if math.dist(d.world, (4.58, 3.97)) < 0.05] == []
    assert sum(math.dist(d.world, (3.95, 4.5)) < 0.05 for d in kept) == 1
    assert len(kept) == len(found) - 1
    assert op.off_flo(found, None) == found


def test_off_flo_keeps_litter_just_beyond_the_ring_about_flo(freespace):
    """`off_flo` by hand: Flo 2 m ahead; a floor point whose ray meets Flo's top 0.20 m
    from its centre is dropped (radius 0.18 + margin 0.03), one at 0.22 m kept."""
    k = (CAM.height - FLO_HEIGHT) / CAM.height

    def at(top_x: float) -> interest.Detection:
        local = (top_x / k, 0.0)
        return interest.Detection((0.0, 0.0), local, local, 4, 0.05)

    op = _operator(freespace)
    near, far = at(2.20), at(2.22)
    assert op.off_flo([near, far], (2.0, 0.0)) == [far]
