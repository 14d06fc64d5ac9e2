"""Behaviour of the vision that a mutation review of `vision/` found unpinned (each test
fails on at least one mutant the rest of tests/vision let through): rays that miss a
plane and the horizon mask from the geometry, points behind the camera, the robot
frame; the Kalman bank's scalar noise against filterpy; the marker's texel layout; the
weighted rigid fit; the pole detector's feet and open floor; the free-space grid's
centres, median, polynomial, masked cells, texture test and carpet spread; the interest
operator's small parts and screens; the acquisition's lighting, regions, area, square
check and board centres; the tracker's gate, resets, matching and heading hypotheses;
and what the renderer labels and hides."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vision import flo_acquire, marker
from vision.camera import CameraModel, PlaneMap, relative
from vision.flo_tracker import FloTracker
from vision.freespace import FreeSpace, Segmentation
from vision.kalman_bank import KalmanBank, constant_velocity
from vision.pattern_fit import PlaneProjector, finite_or_zero, rigid_fit
from vision.scene import FLO_HEIGHT

from .filterpy_reference import reference_filters

CAM = CameraModel()
Pose = tuple[float, float, float]
CX, CY = 159.5, 119.5
"""The default camera's principal point (px)."""


def _floor_hit(camera: CameraModel, pixels: np.ndarray) -> np.ndarray:
    """Where the ray of each distorted pixel meets the floor, for the camera at the
    origin heading along +x (NaN where the ray does not go down), from the geometry:
    the camera's right is -y, its down is -(sin t forward + cos t up), its axis is
    cos t forward - sin t up."""
    f = camera.focal
    cx, cy = camera.centre
    e = np.asarray(pixels, dtype=float) - (cx, cy)
    ideal = e * (1.0 + camera.k1 / f ** 2 * (e ** 2).sum(axis=1))[:, None]
    a, b = ideal[:, 0] / f, ideal[:, 1] / f
    t = camera.tilt
    # ray = a right + b down + axis, in the world (x forward, y left, z up)
    rx = -b * math.sin(t) + math.cos(t)
    ry = -a
    rz = -b * math.cos(t) - math.sin(t)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(rz < 0.0, camera.height / -rz, np.nan)
    return np.column_stack([s * rx, s * ry])


# -- the camera ---------------------------------------------------------------------


def test_a_point_behind_the_camera_is_not_in_the_frame():
    """A point 2 m behind the camera and 2 m up would project into the frame if its
    negative depth were let through (v = 143.7); it is not inside, its pixel NaN."""
    px, inside = CAM.world_to_pixels((0.0, 0.0, 0.0), np.array([[-2.0, 0.0, 2.0],
                                                                [2.0, 0.0, 0.0]]))
    assert inside.tolist() == [False, True]
    assert np.isnan(px[0]).all() and np.isfinite(px[1]).all()


def test_rays_that_never_reach_a_plane_give_nan():
    """A pixel far above the frame looks up: it never meets the floor or Flo's top
    (NaN), but meets a plane above the camera (a ceiling 1 m up); the image centre
    looks down and meets the floor but not the ceiling."""
    up, centre = (CX, -400.0), (CX, CY)
    pixels = np.array([up, centre])
    for h in (0.0, FLO_HEIGHT):
        xy = CAM.pixels_to_plane((0.0, 0.0, 0.0), pixels, h)
        assert np.isnan(xy[0]).all() and np.isfinite(xy[1]).all()
    ceiling = CAM.pixels_to_plane((0.0, 0.0, 0.0), pixels, 1.0)
    assert np.isfinite(ceiling[0]).all() and np.isnan(ceiling[1]).all()
    assert ceiling[0, 0] > 0.0                           # ahead, not behind
    # and where a ray meets the floor, it is where the geometry says
    below = np.random.default_rng(30).uniform((0.0, 40.0), (319.0, 239.0), (30, 2))
    np.testing.assert_allclose(CAM.pixels_to_plane((0.0, 0.0, 0.0), below),
                               _floor_hit(CAM, below), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("tilt_deg", [30.0, 12.0])
def test_the_horizon_mask_is_the_rays_missing_the_floor_or_beyond_max_range(tilt_deg):
    """Every pixel's ray worked out from the geometry: masked where it does not go down
    or meets the floor beyond `max_range`. Tilted 12 deg the top rows look above the
    horizon (masked because they never meet the floor), at 30 deg the top rows meet it
    beyond 4.5 m."""
    camera = CameraModel(tilt=math.radians(tilt_deg))
    v, u = np.mgrid[0:camera.height_px, 0:camera.width].astype(float)
    hit = _floor_hit(camera, np.column_stack([u.ravel(), v.ravel()]))
    dist = np.hypot(hit[:, 0], hit[:, 1])
    want = (~np.isfinite(dist) | (dist > camera.max_range)).reshape(v.shape)
    mask = camera.horizon_mask()
    np.testing.assert_array_equal(mask, want)
    assert mask[0].all() and not mask[-1].any()
    assert np.isnan(hit[0, 0]) == (tilt_deg == 12.0)    # the top-left corner's ray


def test_relative_puts_world_points_in_the_robots_frame():
    """Heading 90 deg (facing +y): a point 1 m further along +y is 1 m ahead, one 1 m
    along -x is 1 m to the left, one along +x 2 m to the right."""
    local = relative((1.0, 2.0, math.pi / 2), np.array([[1.0, 3.0], [0.0, 2.0], [3.0, 2.0]]))
    np.testing.assert_allclose(local, [[1.0, 0.0], [0.0, 1.0], [0.0, -2.0]], atol=1e-12)


# -- the Kalman bank ----------------------------------------------------------------


def test_a_scalar_noise_updates_every_filter_as_filterpy_does():
    """`update` with a variance (not a covariance) and no mask: every filter updated with
    R = r I, as filterpy's filter with that R; the position variance is the trace of
    the position block."""
    rng = np.random.default_rng(32)
    start = rng.uniform(50.0, 250.0, (4, 2))
    bank = KalmanBank(start, 0.1, 150.0)
    f, q = constant_velocity(0.1, 150.0)
    refs = reference_filters(start, f, q, 2.5 * np.eye(2))
    for _ in range(5):
        bank.predict()
        z = bank.positions + rng.normal(0.0, 2.0, (4, 2))
        bank.update(z, 2.5)
        for i, kf in enumerate(refs):
            kf.predict()
            kf.update(z[i].reshape(2, 1))
            np.testing.assert_allclose(bank.x[i], kf.x.ravel(), atol=1e-9)
            np.testing.assert_allclose(bank.P[i], kf.P, atol=1e-9)
    np.testing.assert_allclose(bank.position_variance(),
                               [kf.P[0, 0] + kf.P[1, 1] for kf in refs], rtol=1e-12)


# -- the marker pattern -------------------------------------------------------------


def _texel(points: np.ndarray) -> np.ndarray:
    """The pattern's grey level at Flo-frame points (n, 2), through `flo_to_texel`."""
    tex = marker.texture()
    h = marker.flo_to_texel()
    p = np.asarray(points, dtype=float) @ h[:2, :2].T + h[:2, 2]
    return tex[np.rint(p[:, 1]).astype(int), np.rint(p[:, 0]).astype(int)]


def test_the_square_is_at_the_front_and_the_texels_run_as_documented():
    """The black square lies ahead of the centre (+x), the back there is white; Flo-frame
    (x, y) go to texel column (x + 0.16) / 0.002 - 0.5 and row (0.12 - y) / 0.002 - 0.5."""
    black, white = marker.texture().min(), marker.texture().max()
    assert _texel(np.array([[0.0625, 0.0], [-0.0625, 0.0]])).tolist() == [black, white]
    p = marker.flo_to_texel() @ np.array([0.1, 0.1, 1.0])
    np.testing.assert_allclose(p, [129.5, 9.5, 1.0], atol=1e-9)
    np.testing.assert_allclose(marker.flo_to_world((1.0, 2.0, math.pi / 2)) @ [0.1, 0.0, 1.0],
                               [1.0, 2.1, 1.0], atol=1e-12)


# -- the pattern fit ----------------------------------------------------------------


def _weighted_procrustes(model: np.ndarray, points: np.ndarray, w: np.ndarray
                         ) -> tuple[float, float, float]:
    """The weighted rigid fit by the Kabsch SVD (rotation R, translation t minimising
    sum w |R m + t - p|^2)."""
    w = w / w.sum()
    mc, pc = w @ model, w @ points
    cov = ((points - pc) * w[:, None]).T @ (model - mc)
    u, _, vt = np.linalg.svd(cov)
    d = np.sign(np.linalg.det(u @ vt))
    r = u @ np.diag([1.0, d]) @ vt
    t = pc - r @ mc
    return float(t[0]), float(t[1]), math.atan2(r[1, 0], r[0, 0])


def test_a_weighted_rigid_fit_is_the_weighted_procrustes_solution():
    """Noisy points, very unequal weights: the closed form equals the SVD solution."""
    rng = np.random.default_rng(33)
    model = marker.TEMPLATE_POINTS
    for _ in range(5):
        pose = (rng.uniform(1, 2), rng.uniform(-0.5, 0.5), rng.uniform(-math.pi, math.pi))
        pts = marker.to_world(pose, model) + rng.normal(0.0, 0.01, model.shape)
        w = rng.uniform(0.05, 3.0, len(model))
        assert rigid_fit(model, pts, w) == pytest.approx(_weighted_procrustes(model, pts, w),
                                                         abs=1e-12)


def test_nan_entries_become_zero_and_nothing_else_changes():
    """An unmatched pixel (NaN) adds nothing to a residual: it reads 0, not 1."""
    a = np.array([[1.5, np.nan], [np.nan, -2.0]])
    np.testing.assert_array_equal(finite_or_zero(a), [[1.5, 0.0], [0.0, -2.0]])


def test_many_points_behind_the_camera_project_to_nan():
    """The numpy path of the projector (more than 16 points), as the compiled one: a
    point behind the camera has no pixel."""
    proj = PlaneProjector(CAM, CAM.plane_homography((0.0, 0.0, 0.0), FLO_HEIGHT))
    pts = np.column_stack([np.linspace(-3.0, 3.0, 20), np.zeros(20)])
    px = proj(pts)
    # depth along the optical axis: x cos 30 + (0.6 - 0.15) sin 30
    behind = pts[:, 0] * math.cos(math.radians(30)) + 0.45 * 0.5 <= 0.0
    assert behind.sum() == 9
    assert np.isnan(px[behind]).all() and np.isfinite(px[~behind]).all()
    np.testing.assert_array_equal(np.isnan(proj(pts[:10])), np.isnan(px[:10]))


# -- landmarks ------------------------------------------------------------------------


def _segmentation(free: np.ndarray, masked: np.ndarray) -> Segmentation:
    """A Segmentation with the given free and masked cells (the rest is not read)."""
    zeros = np.zeros(free.shape)
    return Segmentation(np.ones((120, 160), np.float32), 1.0, zeros, zeros, free, masked)


def test_a_foot_is_the_bottom_of_a_run_that_hides_the_floor_behind_it():
    """Columns by hand (the grid is 29 x 39; row 20's floor is 0.72 m off, row 8's
    1.64 m): one blocked cell with floor on both sides is flat litter (no foot); a run
    from row 20 up to row 8 hides 0.9 m of floor (foot at 20); a short run from 20 up
    to the horizon mask ends the view (foot at 20); a run down to the frame's bottom
    has no floor seen below it (no foot)."""
    from vision.freespace import make_grid
    from vision.landmarks import PoleDetector

    grid = make_grid(CAM)
    det = PoleDetector(CAM, grid)
    free = np.ones((grid.rows, grid.cols), bool)
    masked = np.zeros_like(free)
    free[20, 5] = False                                   # litter
    free[8:21, 10] = False                                # a standing obstacle
    masked[:14, 15], free[:21, 15] = True, False          # a short run under the mask
    masked[:15, 20], free[:, 20] = True, False            # blocked to the bottom
    assert det.cell_range[8, 10] >= det.cell_range[20, 10] + 0.6
    assert det.cell_range[14, 15] < det.cell_range[20, 15] + 0.6
    feet = det.feet(_segmentation(free, masked))
    assert (feet[5], feet[10], feet[15], feet[20]) == (-1, 20, 20, -1)
    assert (np.delete(feet, [5, 10, 15, 20]) == -1).all()


def test_the_floor_beside_a_pole_is_open_only_out_to_clear_m_and_only_where_seen():
    """`_open` for a pole 1 m off (looking out to 1.5 m): a blocked cell 3 m off beside
    it does not close it; with the camera tilted 12 deg the top cells see no floor
    (NaN range), so it cannot say the floor is open."""
    from vision.freespace import make_grid
    from vision.landmarks import PoleDetector

    grid = make_grid(CAM)
    free = np.ones((grid.rows, grid.cols), bool)
    masked = np.zeros_like(free)
    det = PoleDetector(CAM, grid)
    assert det._open(_segmentation(free, masked), 10, 14, 1.0)
    far = free.copy()
    far[2, 10] = False                                    # 3.2 m off
    assert det.cell_range[2, 10] > 1.5
    assert det._open(_segmentation(far, masked), 10, 14, 1.0)
    near = free.copy()
    near[11, 14] = False                                  # 1.3 m off
    assert not det._open(_segmentation(near, masked), 10, 14, 1.0)
    low = PoleDetector(CameraModel(tilt=math.radians(12.0)), grid)
    assert np.isnan(low.cell_range[0, 10])
    assert not low._open(_segmentation(free, masked), 10, 14, 1.0)


# -- free space -----------------------------------------------------------------------


@settings(max_examples=80, deadline=None)
@given(st.lists(st.floats(-100.0, 100.0, width=32), min_size=1, max_size=40))
def test_the_median_by_partial_sort_is_numpys(values: list[float]):
    """Odd and even counts alike: the brightness is the windows' median, not the upper
    or a mean of the lower two."""
    from vision.freespace import _median

    a = np.array(values, np.float32)
    assert float(_median(a)) == pytest.approx(float(np.median(a)), rel=1e-6, abs=1e-6)


def test_the_polynomial_terms_are_the_cubic_monomials_of_the_cells_positions():
    """On a 3 x 4 grid: ten monomials x^i y^j (i + j <= 3), x running over the columns
    and y over the rows from -1 to 1, cells row by row."""
    from vision.freespace import Grid, _poly_terms

    terms = _poly_terms(Grid(3, 4))
    assert terms.shape == (12, 10)
    x = np.tile(np.linspace(-1, 1, 4), 3)
    y = np.repeat(np.linspace(-1, 1, 3), 4)
    want = [x ** i * y ** j for i in range(4) for j in range(4 - i)]
    np.testing.assert_allclose(terms, np.column_stack(want), atol=1e-12)


@pytest.fixture(scope="module")
def freespace() -> FreeSpace:
    return FreeSpace.calibrate(CAM, np.random.default_rng(5))


def test_bare_carpet_comes_out_near_one_everywhere_and_masked_cells_never_free(freespace):
    """The lens-distortion normalisation: on bare carpet the raw values of the top band
    of the grid (far off) are under nine tenths of the bottom band's, the normalised
    ones within 10 % of 1 in every band; masked cells are never free."""
    from vision.render import Renderer
    from vision.scene import Scene

    renderer = Renderer(CAM, (8.0, 8.0), np.random.default_rng(40))
    rng = np.random.default_rng(41)
    for light in (1.0, 0.6):
        pose = (4.0 + rng.uniform(-1, 1), 4.0 + rng.uniform(-1, 1), rng.uniform(-3, 3))
        seg = freespace.segment(renderer.render(Scene(size=(8.0, 8.0)), pose, light).image)
        ok = ~seg.masked
        raw = [seg.raw[b][ok[b]].mean() for b in (slice(0, 10), slice(20, 29))]
        assert raw[0] < 0.9 * raw[1]
        for band in (slice(0, 10), slice(10, 20), slice(20, 29)):
            assert seg.value[band][ok[band]].mean() == pytest.approx(1.0, abs=0.1)
        assert seg.masked.any() and not (seg.free & seg.masked).any()


# -- the interest operator ----------------------------------------------------------


def test_a_detections_local_position_is_in_the_cameras_frame():
    """Camera at (1, 2) facing +y: a point at (0, 3) is 1 m ahead and 1 m to the left."""
    from vision.interest import _local

    assert _local((1.0, 2.0, math.pi / 2), np.array([0.0, 3.0])) == pytest.approx((1.0, 1.0))
    assert _local((1.0, 2.0, math.pi / 2), np.array([2.0, 2.0])) == pytest.approx((0.0, -1.0))


def test_a_regions_spread_is_its_widest_extent_and_nan_off_the_floor():
    """Region 0: two points 0.1 m apart along x, and one 0.05 m up (widest 0.1 m, along x
    or the diagonal near it); region 1 has a point off the floor (NaN); region 2 has no
    points."""
    from vision.interest import _DIRECTIONS, _spreads

    pts = np.array([[0.0, 0.0], [0.1, 0.0], [0.05, 0.05], [1.0, 1.0], [np.nan, np.nan]])
    size = _spreads(pts, np.array([0, 0, 0, 1, 1], np.int64), 3, _DIRECTIONS)
    assert size[0] == pytest.approx(0.1, abs=1e-12)
    assert np.isnan(size[1]) and np.isnan(size[2])


# -- acquisition ---------------------------------------------------------------------


def _flo_frame(flo: Pose, cam: Pose = (6.0, 6.0, 0.0), light: float = 0.7,
               seed: int = 9) -> np.ndarray:
    from vision.render import Renderer
    from vision.scene import Scene, flo_prism

    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(seed))
    return renderer.render(Scene(solids=[flo_prism(flo)], flo_pose=flo, size=(12.0, 12.0)),
                           cam, light=light).image


@pytest.fixture(scope="module")
def tracker_plane() -> PlaneMap:
    return FloTracker(CAM).plane


def test_the_acquired_heading_is_wrapped_and_a_weak_best_is_refused(tracker_plane):
    """Flo heading 3.0 rad (172 deg) 1.7 m off: the pose's heading lies in [-pi, pi] and
    is Flo's; asked for a correlation of 0.999 the same frame gives no pose, though the
    best candidate's score is kept."""
    from vision.flo_acquire import AcquireParams, PatternFinder
    from vision.scene import CARPET

    for heading in (3.0, -2.9):
        image = _flo_frame((7.7, 6.2, heading))
        pose = PatternFinder(CAM, tracker_plane).find(image, CARPET * 0.7)
        assert pose is not None and -math.pi <= pose[2] <= math.pi
        assert abs(math.remainder(pose[2] - heading, 2 * math.pi)) < math.radians(6)
    strict = PatternFinder(CAM, tracker_plane, AcquireParams(min_score=0.999))
    assert strict.find(image, CARPET * 0.7) is None
    assert 0.3 < strict.score < 0.999


def test_a_front_that_cannot_be_told_from_the_back_gives_no_pose(tracker_plane, monkeypatch):
    """When the front square's place reads neither way (`_square_behind` None) the
    region gives no pose at all, rather than one that may be half a turn off."""
    from vision.flo_acquire import PatternFinder
    from vision.scene import CARPET

    image = _flo_frame((7.7, 6.2, 0.5))
    finder = PatternFinder(CAM, tracker_plane)
    assert finder.find(image, CARPET * 0.7) is not None
    monkeypatch.setattr(flo_acquire, "_square_behind", lambda *args: None)
    assert finder.find(image, CARPET * 0.7) is None


def test_the_square_is_not_read_from_a_single_pixel():
    """Pose at the origin heading 0: one black pixel at the front square's place is too
    few to read (None); two are read (the pose stands)."""
    from vision.flo_acquire import _square_behind

    def rows(points: list[tuple[float, float]], grey: float):
        xy1 = np.array([[x, y, 1.0] for x, y in points], np.float32)
        values = np.array([[grey, grey * grey, 1.0]] * len(points), np.float32)
        return xy1, values

    one = rows([(0.06, 0.0), (0.0, 0.0)], 0.05)
    assert _square_behind(*one, np.zeros(3), 0.25, 0.7) is None
    two = rows([(0.06, 0.0), (0.07, 0.01)], 0.05)
    assert _square_behind(*two, np.zeros(3), 0.25, 0.7) is False


def test_a_candidate_covering_under_thirty_pixels_is_not_scored(tracker_plane):
    """Candidates with 20 of the frame's pixels on the board score -1; with 40, their
    correlation."""
    from vision.flo_acquire import PatternFinder

    finder = PatternFinder(CAM, tracker_plane)
    rng = np.random.default_rng(35)
    for n, scored in ((20, False), (40, True)):
        pts = rng.uniform((-0.14, -0.1), (0.14, 0.1), (n, 2)) + (1.6, 0.0)
        grey = rng.uniform(0.0, 1.0, n)
        xy1 = np.column_stack([pts, np.ones(n)]).astype(np.float32)
        values = np.column_stack([grey, grey * grey, np.ones(n)]).astype(np.float32)
        got = finder._scores(xy1, values, np.array([[1.6, 0.0]]), np.array([0.0]))
        assert (got[0] != -1.0) == scored


# -- the tracker -----------------------------------------------------------------------


def test_ego_motion_that_loses_the_points_resets_the_tracker():
    """Filters above the horizon of Flo's top (their rays miss it) or a camera moved 3 m
    forward past Flo (the points behind it): the tracker lets go rather than keep NaN
    or mirrored positions."""
    tracker = FloTracker(CAM)
    pose = (1.5, 0.1, 0.4)
    tracker.bank = KalmanBank(np.full((10, 2), (160.0, -500.0)), 0.1, 150.0)
    tracker.ego_motion(0.01, 0.0, 0.0)
    assert tracker.bank is None
    tracker.bank = KalmanBank(tracker._project(pose, tracker.model), 0.1, 150.0)
    tracker.ego_motion(3.0, 0.0, 0.0)
    assert tracker.bank is None


def test_templates_are_searched_about_their_rounded_predictions_and_flat_ones_not_at_all():
    """With no search radius the match is the prediction rounded to the pixel (100.6
    goes to 101, not 100); templates imaged where Flo is not (plain carpet, flat) are
    not matched (NaN, score 0)."""
    from vision.scene import CARPET

    tracker = FloTracker(CAM)
    flo = (7.5, 6.0, 0.3)
    image = _flo_frame(flo, light=1.0, seed=12)
    pose = (1.5, 0.0, 0.3)
    pred = tracker._project(pose, tracker.model) + 0.6
    meas, scores = tracker._match(image, pred, pose, search=0)
    np.testing.assert_array_equal(meas, np.rint(pred))
    far = np.column_stack([np.linspace(20.0, 60.0, 10), np.full(10, 220.0)])
    meas, scores = tracker._match(image, far, pose)
    assert np.isnan(meas).all() and (scores == 0.0).all()
    assert image[215:226, 10:70].std() > 0.005 and abs(image[215:226, 10:70].mean()
                                                       - CARPET) < 0.05


# -- the renderer ---------------------------------------------------------------------


def test_one_particle_is_labelled_litter_where_it_is_painted():
    """A single particle: its texels are the ones nearest it (their centres within half
    a texel of it on average, as the floor warp places them), the label image marks
    litter there, and the masked pixels are labelled 255."""
    from vision.render import LABELS, TEXEL, Renderer
    from vision.scene import Scene

    r = Renderer(CAM, (4.0, 4.0), np.random.default_rng(38))
    particle = np.array([[2.003, 1.004]])
    frame = r.render(Scene(litter=particle, size=(4.0, 4.0)), (1.0, 1.0, 0.0), truth=True)
    rows, cols = np.nonzero(r._cover)
    assert len(rows) == 5
    centres = np.column_stack([cols, rows, np.ones(5)]) @ r._texel_to_world.T
    assert np.abs(centres[:, :2].mean(axis=0) - particle[0]).max() <= TEXEL / 2 + 1e-9
    (u, v), = CAM.world_to_pixels((1.0, 1.0, 0.0), np.array([[2.003, 1.004, 0.0]]))[0]
    assert (frame.labels[int(v) - 2:int(v) + 3, int(u) - 2:int(u) + 3] == LABELS["litter"]).any()
    assert (frame.labels[r.mask] == 255).all()
    assert (frame.labels[~r.mask] != 255).all()


def test_a_box_in_front_of_flo_hides_its_pattern():
    """A tall box between the camera and Flo: no pixel labelled obstacle shows the
    pattern's white (the pattern is warped on as Flo is painted, before the box)."""
    from vision.render import LABELS, Renderer
    from vision.scene import Prism, Scene, flo_prism

    r = Renderer(CAM, (12.0, 12.0), np.random.default_rng(40))
    flo = (7.5, 6.0, 0.3)
    box = Prism(np.array([[6.9, 5.95], [7.0, 5.95], [7.0, 6.2], [6.9, 6.2]]), 0.5, 0.22)
    frame = r.render(Scene(solids=[flo_prism(flo), box], flo_pose=flo, size=(12.0, 12.0)),
                     (6.0, 6.0, 0.0), truth=True)
    on_box = frame.labels == LABELS["obstacle"]
    assert on_box.sum() > 500 and (frame.labels == LABELS["flo"]).sum() > 100
    assert frame.image[on_box].max() < 0.4
    assert frame.image[frame.labels == LABELS["flo"]].max() > 0.8   # the pattern beside it


def test_window_centres_are_the_middles_of_their_sixteen_pixels():
    """Cell (i, j) covers full-resolution pixels 8 j .. 8 j + 15 across and 8 i .. 8 i + 15
    down: its centre is (8 j + 7.5, 8 i + 7.5)."""
    from vision.freespace import make_grid

    centres = make_grid(CAM).centres_full()
    assert centres.shape == (29, 39, 2)
    for i, j in ((0, 0), (28, 38), (11, 5)):
        assert tuple(centres[i, j]) == (8 * j + 7.5, 8 * i + 7.5)


def test_a_frame_without_carpet_takes_the_calibrated_carpet_brightness(freespace):
    """A grey wall 0.4 m ahead fills the view: no window looks like carpet, and the
    brightness is the calibrated carpet level (about the carpet's grey, 0.42), not 1."""
    from vision.render import Renderer
    from vision.scene import Prism, Scene

    renderer = Renderer(CAM, (6.0, 6.0), np.random.default_rng(8))
    wall = Prism(np.array([[2.6, 0.0], [2.8, 0.0], [2.8, 6.0], [2.6, 6.0]]), 1.2, 0.6)
    seg = freespace.segment(renderer.render(Scene(solids=[wall], size=(6.0, 6.0)),
                                            (2.2, 3.0, 0.0), light=0.7).image)
    assert seg.brightness == freespace.reference
    assert freespace.reference == pytest.approx(0.42, abs=0.03)


def test_masked_cells_are_not_free_even_where_the_frame_shows_carpet(freespace):
    """A camera that does not black out the masked pixels (here: carpet copied into
    them from the frame's bottom rows): the masked cells stay neither free nor counted,
    and downstream the masked half-resolution pixels read as plain carpet (1)."""
    from vision.render import Renderer
    from vision.scene import Scene

    renderer = Renderer(CAM, (8.0, 8.0), np.random.default_rng(42))
    image = renderer.render(Scene(size=(8.0, 8.0)), (4.0, 4.0, 0.5)).image
    rows = np.flatnonzero(renderer.mask.any(axis=1))
    filled = image.copy()
    filled[rows] = image[-len(rows):]                      # carpet from the bottom
    seg = freespace.segment(filled)
    assert seg.masked.sum() > 30
    assert not (seg.free & seg.masked).any()
    np.testing.assert_array_equal(seg.half[freespace.half_mask], 1.0)
    assert seg.free[~seg.masked].mean() > 0.9


def test_a_flat_window_is_not_textured_whatever_its_blocks(freespace):
    """`textured` asks both: a cell whose window contrast is under `texture_min` of the
    carpet's is not textured even with blocks of full contrast, and the other way
    round; with both at the carpet's contrast it is."""
    from vision.freespace import Windows

    n = freespace.contrast.size
    ones = np.ones(n, np.float32)
    carpet, blocks = freespace.contrast, freespace.block_contrast

    def textured(ratio: np.ndarray, flattest: np.ndarray) -> np.ndarray:
        win = Windows(None, ones, ones, ratio.astype(np.float32), None,
                      flattest.astype(np.float32))
        return freespace.textured(win)

    assert freespace.texture_min > 0.3 and freespace.block_texture_min > 0.3
    assert textured(carpet, blocks).all()
    assert not textured(0.5 * freespace.texture_min * carpet, blocks).any()
    assert not textured(carpet, 0.5 * freespace.block_texture_min * blocks).any()


def test_the_carpet_spread_per_row_leaves_out_masked_pixels():
    """Two frames of three rows: row 0 partly masked (the masked pixels 0), row 1
    unmasked, row 2 wholly masked (it takes row 1's spread)."""
    from vision.freespace import _row_spread

    rng = np.random.default_rng(43)
    halves = rng.normal(1.0, 0.1, (2, 3, 20))
    mask = np.zeros((3, 20), bool)
    mask[0, :8] = True
    mask[2] = True
    halves[:, mask] = 0.0
    spread = _row_spread(halves, mask)
    np.testing.assert_allclose(spread[:2], [halves[:, 0, 8:].std(), halves[:, 1].std()],
                               rtol=1e-6)
    assert spread[2] == spread[1]


def test_flos_pattern_is_one_region_with_its_black_not_white_pieces_of_litter(freespace):
    """Flo about 1-2 m ahead at three poses: no detections, because the pattern's very
    dark pixels join its white pieces into one region the size of the board. Joined by
    nothing (`pattern_dark` below 0) the white pieces are taken for litter in each."""
    from vision.interest import InterestOperator, InterestParams
    from vision.render import Renderer
    from vision.scene import Scene, flo_prism

    pose = (2.0, 4.0, 0.0)
    plain = InterestOperator(CAM, freespace.grid, carpet_spread=freespace.carpet_spread)
    unjoined = InterestOperator(CAM, freespace.grid, InterestParams(pattern_dark=-1.0),
                                carpet_spread=freespace.carpet_spread)
    for flo in ((3.26, 3.62, -2.67), (2.98, 3.65, -1.85), (3.9, 3.98, 2.49)):
        renderer = Renderer(CAM, (8.0, 8.0), np.random.default_rng(61))
        seg = freespace.segment(renderer.render(Scene(solids=[flo_prism(flo)], flo_pose=flo,
                                                      size=(8.0, 8.0)), pose).image)
        assert plain.detect(seg, freespace.threshold, pose) == []
        assert unjoined.detect(seg, freespace.threshold, pose) != []


def test_a_large_objects_interior_is_a_flat_plateau_of_the_response(freespace):
    """A 12 x 12 block of cells reading 4-9 times the threshold (uneven inside): clipped
    at 4 times the threshold the block is flat, so the response is 0 away from its edge;
    a single cell at 4 times the threshold on carpet peaks above `min_response`."""
    from vision.interest import InterestOperator

    op = InterestOperator(CAM, freespace.grid)
    thr = freespace.threshold
    rng = np.random.default_rng(44)
    value = np.ones((29, 39))
    value[6:18, 10:22] = rng.uniform(4.0, 9.0, (12, 12)) * thr
    value[24, 30] = 4.0 * thr
    seg = _segmentation(np.ones((29, 39), bool), np.zeros((29, 39), bool))
    seg.value = value
    resp = op.response(seg, thr)
    assert np.abs(resp[9:15, 13:19]).max() < 0.05          # the edge leaks in a little
    assert resp[24, 30] > op.params.min_response


def test_one_litter_coloured_pixel_is_not_litter_and_two_are(freespace):
    """A synthetic frame: plain carpet (1) with litter-coloured (2.0) half-resolution
    pixels at row 60, and the grid's response peaking at their cell (14, 19). One
    pixel (a region of five after the dilation) is too few (`min_pixels` 2); two side by
    side are a detection, on the floor where their centroid looks."""
    from vision.interest import InterestOperator

    op = InterestOperator(CAM, freespace.grid)
    thr = freespace.threshold
    value = np.ones((29, 39))
    value[14, 19] = 4.0 * thr
    found = []
    for cols in ([80], [80, 81]):
        seg = _segmentation(np.ones((29, 39), bool), np.zeros((29, 39), bool))
        seg.value = value
        seg.half = np.ones((120, 160), np.float32)
        seg.half[60, cols] = 2.0
        found.append(op.detect(seg, thr, (0.0, 0.0, 0.0)))
    assert found[0] == []
    assert len(found[1]) == 1 and found[1][0].pixels == 2
    assert found[1][0].pixel == (2 * 80.5 + 0.5, 2 * 60 + 0.5)


def test_acquisition_follows_the_lighting_down_to_a_third(tracker_plane):
    """Flo 1.6 m off under lighting 0.3, 0.5 and 1: the very dark and very bright levels
    are multiples of the frame's brightness, so the carpet (0.13 at lighting 0.3) is not
    taken for the band's black, and Flo is found in each."""
    from vision.flo_acquire import PatternFinder
    from vision.scene import CARPET

    finder = PatternFinder(CAM, tracker_plane)
    for light in (0.3, 0.5, 1.0):
        pose = finder.find(_flo_frame((7.6, 6.1, 0.8), light=light), CARPET * light)
        assert pose is not None, light
        assert math.hypot(pose[0] - 1.6, pose[1] - 0.1) < 0.03
        assert abs(pose[2] - 0.8) < math.radians(6)


def test_of_two_candidate_regions_the_better_match_is_flo(tracker_plane):
    """A card half white, half black pasted in the frame's lower left (a larger region
    than Flo's board): alone it passes for a pattern (correlation about 0.57); beside
    Flo, Flo's better match (about 0.8) is the pose, whichever region is larger."""
    from vision.flo_acquire import PatternFinder
    from vision.render import Renderer
    from vision.scene import CARPET, Scene

    finder = PatternFinder(CAM, tracker_plane)

    def card(image: np.ndarray) -> np.ndarray:
        out = image.copy()
        out[150:200, 10:80] = 0.95
        out[150:200, 45:80] = 0.05
        return out

    bare = Renderer(CAM, (12.0, 12.0), np.random.default_rng(9)).render(
        Scene(size=(12.0, 12.0)), (6.0, 6.0, 0.0)).image
    alone = finder.find(card(bare), CARPET)
    assert alone is not None and finder.score < 0.7
    pose = finder.find(card(_flo_frame((7.6, 6.1, 0.8), light=1.0)), CARPET)
    assert pose is not None and finder.score > 0.75
    assert math.hypot(pose[0] - 1.6, pose[1] - 0.1) < 0.03


def test_a_strong_match_beyond_the_gate_is_not_used():
    """Four templates matched, one of them 12 px off its prediction (the gate is 8 px):
    with so few the consistency test cannot judge them (it needs more than
    `min_points`), so the gate alone keeps that one out."""
    tracker = FloTracker(CAM)
    pose = (1.5, 0.05, 0.3)
    pixels, jac = tracker.projector.at_pose(tracker.model, np.array(pose))
    tracker.bank = KalmanBank(pixels, 0.1, 150.0)
    tracker._jac = jac
    meas = np.full((10, 2), np.nan)
    meas[:4] = pixels[:4]
    meas[3] += (12.0, 0.0)                               # a corner: no band to slide along
    scores = np.where(np.isfinite(meas[:, 0]), 0.95, 0.0)
    tracker._updates(meas, scores, pose)
    assert tracker.matched.tolist() == [True, True, True] + [False] * 7


def test_a_far_board_whose_front_cannot_be_read_is_not_acquired_half_turned(tracker_plane):
    """Flo 3 m off, heading -2.7 rad: the whole board's correlation prefers the
    half-turn (172 deg off without the front-square check); the check cannot read the
    square there and refuses the pose rather than return it."""
    from vision.flo_acquire import AcquireParams, PatternFinder
    from vision.render import Renderer
    from vision.scene import CARPET, Scene, flo_prism

    flo = (9.0, 6.1, -2.7)
    image = Renderer(CAM, (12.0, 12.0), np.random.default_rng(150)).render(
        Scene(solids=[flo_prism(flo)], flo_pose=flo, size=(12.0, 12.0)), (6.0, 6.0, 0.0),
        light=0.7).image
    unchecked = PatternFinder(CAM, tracker_plane, AcquireParams(square_check=False))
    turned = unchecked.find(image, CARPET * 0.7)
    assert turned is not None and abs(math.remainder(turned[2] - flo[2], 2 * math.pi)) > 2.5
    assert PatternFinder(CAM, tracker_plane).find(image, CARPET * 0.7) is None


def test_the_horizon_masks_edge_does_not_make_a_region_beside_it_a_peak(freespace):
    """Cells reading 0.2 below masked rows 0-3 (which the response reads as 1): the
    response peaks on the masked edge, not beside it; two litter-coloured pixels in
    the first unmasked row are not kept for that masked peak."""
    from vision.interest import InterestOperator

    op = InterestOperator(CAM, freespace.grid)
    masked = np.zeros((29, 39), bool)
    masked[:4] = True
    seg = _segmentation(np.ones((29, 39), bool) & ~masked, masked)
    seg.value = np.full((29, 39), 0.2)
    seg.half = np.ones((120, 160), np.float32)
    seg.half[20, [80, 81]] = 2.0                           # the window of cell row 4
    resp = op.response(seg, freespace.threshold)
    assert resp[3, 19] > op.params.min_response and resp[4:6, 18:21].max() < 0.0
    assert op.detect(seg, freespace.threshold, (0.0, 0.0, 0.0)) == []
    # the same pixels with their cell peaking (a bump of 4 thresholds) are kept
    seg.value[5, 19] = 4.0 * freespace.threshold
    seg.half[20, [80, 81]] = 1.0
    seg.half[24, [80, 81]] = 2.0
    assert len(op.detect(seg, freespace.threshold, (0.0, 0.0, 0.0))) == 1


def test_board_centres_lie_where_the_board_reaches_from_either_end_of_the_region():
    """Points over x 0-0.2 m, y -0.05-0.05 m (one heavier corner pulls the centroid off):
    heading 0, the board's centre can be at the extent's middle (0.1, 0), or 0.16 m
    (half the board's length) in from either end (0.16 and 0.04), and across 0.12 m in
    (0.07 and -0.07): nine places, the centroid's offset nowhere. Heading 90 deg swaps
    the axes; an extent longer than the board leaves its middle only."""
    from vision.flo_acquire import _board_centres

    xs, ys = np.meshgrid([0.0, 0.1, 0.2], [-0.05, 0.0, 0.05])
    pts = np.vstack([np.column_stack([xs.ravel(), ys.ravel()]), [[0.2, 0.05]] * 3])
    centre = pts.mean(axis=0)
    got = _board_centres(pts, centre, np.array([0.0, math.pi / 2]))
    want0 = [(x, y) for x in (0.1, 0.16, 0.04) for y in (0.0, 0.07, -0.07)]
    np.testing.assert_allclose(got[0], want0, atol=1e-12)
    # facing +y the length runs along y, and across (to the left, -x) the low end is
    # x = 0.2: 0.12 m in from it is x = 0.08
    want90 = [(x, y) for y in (0.0, 0.16 - 0.05, 0.05 - 0.16) for x in (0.1, 0.08, 0.12)]
    np.testing.assert_allclose(got[1], want90, atol=1e-12)
    long = pts * (2.0, 1.0)                                # 0.4 m along x
    got = _board_centres(long, long.mean(axis=0), np.array([0.0]))
    np.testing.assert_allclose(got[0, :, 0], 0.2, atol=1e-12)


def test_a_board_four_times_the_area_is_not_flos(tracker_plane):
    """The pattern warped onto the plane of Flo's top at twice its size: its region
    covers four times the board's area (over `max_area`, 1.6), so it is not scored and
    nothing is acquired; at its own size the same warp is acquired where it lies."""
    import cv2

    from vision.flo_acquire import PatternFinder
    from vision.render import Renderer
    from vision.scene import CARPET, Scene

    finder = PatternFinder(CAM, tracker_plane)
    bare = Renderer(CAM, (12.0, 12.0), np.random.default_rng(9)).render(
        Scene(size=(12.0, 12.0)), (6.0, 6.0, 0.0)).image
    for scale, found in ((1.0, True), (2.0, False)):
        image = bare.copy()
        h = CAM.plane_homography((0.0, 0.0, 0.0), FLO_HEIGHT) \
            @ marker.flo_to_world((1.8, 0.1, 0.5)) @ np.diag([scale, scale, 1.0]) \
            @ np.linalg.inv(marker.flo_to_texel())
        cv2.warpPerspective(marker.texture(), h, (320, 240), dst=image,
                            flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_TRANSPARENT)
        pose = finder.find(image, CARPET)
        assert (pose is not None) == found
        if found:
            assert math.hypot(pose[0] - 1.8, pose[1] - 0.1) < 0.03
        else:
            assert finder.score == 0.0


def _still_flo_tracker() -> tuple[FloTracker, np.ndarray, Pose]:
    """A tracker that has followed a still Flo 2 m off for five frames, its last frame
    and estimate."""
    from vision.render import Renderer
    from vision.scene import CARPET, Scene, flo_prism

    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(3))
    tracker = FloTracker(CAM)
    flo = (8.0, 6.1, math.radians(60.0))
    for _ in range(5):
        image = renderer.render(Scene(solids=[flo_prism(flo)], flo_pose=flo,
                                      size=(12.0, 12.0)), (6.0, 6.0, 0.0)).image
        est = tracker.update(image, CARPET)
    assert est is not None
    return tracker, image, (est.x, est.y, est.heading)


def _scripted(tracker: FloTracker, monkeypatch: pytest.MonkeyPatch,
              scores_at: Callable[[int], np.ndarray], lost: tuple[int, ...] = ()) -> None:
    """The tracker's match replaced by one finding every template where asked, but the
    `lost` ones (NaN), with `scores_at(offset_deg)` at each turn of the heading."""
    base: dict[str, float] = {}

    def match(image: np.ndarray, pixels: np.ndarray, pose: Pose, search: int | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
        base.setdefault("heading", pose[2])
        offset = round(math.degrees(pose[2] - base["heading"]))
        meas = np.array(pixels, dtype=float)
        meas[list(lost)] = np.nan
        return meas, np.asarray(scores_at(offset), dtype=float)

    monkeypatch.setattr(tracker, "_match", match)


def test_a_hypothesis_gain_is_averaged_over_the_templates_matched_both_ways(monkeypatch):
    """The four long-side templates found at neither heading: +8 deg gains 0.04 on each
    of the other six, a mean of 0.04 over the six matched both ways (above the 0.03
    asked; over all ten it would be 0.024): the turn is taken."""
    tracker, image, pose = _still_flo_tracker()
    _scripted(tracker, monkeypatch, lambda offset: np.full(10, 0.54 if offset == 8 else 0.5),
              lost=(4, 5, 6, 7))
    found = tracker._heading_hypotheses(image, pose)
    assert found is not None
    assert math.degrees(found[0][2] - pose[2]) == pytest.approx(8.0, abs=3.0)


def test_a_hypothesis_whose_fit_fails_leaves_the_filters_as_they_were(monkeypatch):
    """+8 deg wins, the filters are moved to it, and the fit there fails: they are put
    back (positions and velocities) and the prediction stands."""
    tracker, image, pose = _still_flo_tracker()
    _scripted(tracker, monkeypatch, lambda offset: np.full(10, 0.7 if offset == 8 else 0.5))
    before = tracker.bank.x.copy()
    monkeypatch.setattr(tracker, "_fit_filters", lambda pose, iterations=4: None)
    assert tracker._heading_hypotheses(image, pose) is None
    np.testing.assert_array_equal(tracker.bank.x, before)
