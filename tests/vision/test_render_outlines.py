"""The renderer's compiled prism outlines against a plain per-prism reference: each
prism clipped at the near plane edge by edge, its points projected, its hull filled."""

from __future__ import annotations

import itertools

import cv2
import numpy as np

from vision.camera import CameraModel
from vision.render import _CLIP_HI, _CLIP_LO, _FILL_SHIFT, MARGIN, NEAR, Renderer
from vision.scene import Prism, Scene, disc

CAM = CameraModel()


def _box(x: float, y: float, half: float, height: float) -> Prism:
    footprint = np.array([[x - half, y - half], [x + half, y - half], [x + half, y + half],
                          [x - half, y + half]])
    return Prism(footprint, height, 0.3)


def _reference_points(prism: Prism, pose) -> np.ndarray | None:
    """Canvas pixels (float) of the prism's visible outline, or None if it is wholly
    behind the near plane or its points' box misses the canvas."""
    cam = CAM.to_camera(pose, prism.vertices)
    k = len(prism.vertices) // 2
    front = cam[:, 2] > NEAR
    if not front.any():
        return None
    points = [p for p, f in zip(cam, front, strict=True) if f]
    edges = [(i, (i + 1) % k) for i in range(k)] + [(k + i, k + (i + 1) % k) for i in range(k)] \
        + [(i, i + k) for i in range(k)]
    for a, b in edges:
        if front[a] != front[b]:
            t = (NEAR - cam[a, 2]) / (cam[b, 2] - cam[a, 2])
            points.append(cam[a] + t * (cam[b] - cam[a]))
    p = np.array(points)
    cx, cy = CAM.centre
    px = np.column_stack([CAM.focal * p[:, 0] / p[:, 2] + cx, CAM.focal * p[:, 1] / p[:, 2] + cy])
    px = np.clip(px + MARGIN, _CLIP_LO, _CLIP_HI)
    w, h = CAM.width + 2 * MARGIN, CAM.height_px + 2 * MARGIN
    lo, hi = px.min(axis=0), px.max(axis=0)
    if hi[0] < 0 or lo[0] > w or hi[1] < 0 or lo[1] > h:
        return None
    return px


def _filled(hull: np.ndarray) -> np.ndarray:
    canvas = np.zeros((CAM.height_px + 2 * MARGIN, CAM.width + 2 * MARGIN), np.uint8)
    cv2.fillConvexPoly(canvas, hull.astype(np.int32), 1, cv2.LINE_8, _FILL_SHIFT)
    return canvas


def test_outlines_equal_a_per_prism_near_plane_clip():
    """Boxes all round a camera that stands among them (some behind it, some cut by
    the near plane, one it almost touches), from many poses: the same prisms are drawn,
    and each fills the same pixels as the reference hull (to a pixel's rounding)."""
    renderer = Renderer(CAM, (6.0, 6.0), np.random.default_rng(0))
    rng = np.random.default_rng(21)
    prisms = [_box(x, y, 0.3, h) for (x, y), h in zip(
        itertools.product((1.0, 2.5, 4.0), (1.0, 2.5, 4.0)), rng.uniform(0.2, 1.5, 9),
        strict=True)]
    drawn = cut = 0
    for _ in range(40):
        pose = (rng.uniform(1.4, 3.6), rng.uniform(1.4, 3.6), rng.uniform(-np.pi, np.pi))
        hulls = renderer._outlines(prisms, pose)
        for prism, hull in zip(prisms, hulls, strict=True):
            ref = _reference_points(prism, pose)
            assert (hull is None) == (ref is None)
            if ref is None:
                continue
            drawn += 1
            cam_z = CAM.to_camera(pose, prism.vertices)[:, 2]
            cut += bool((cam_z <= NEAR).any())
            want = _filled(cv2.convexHull(np.rint(ref * (1 << _FILL_SHIFT)).astype(np.int32)))
            got = _filled(hull)
            scale = 1 << _FILL_SHIFT
            assert hull.min() >= _CLIP_LO * scale and hull.max() <= _CLIP_HI * scale
            assert np.count_nonzero(want != got) <= 2 + 0.002 * np.count_nonzero(want)
    assert drawn >= 80 and cut >= 10


def _ray_cast_depth(prism: Prism, pose, du: float = 0.0, dv: float = 0.0) -> np.ndarray:
    """Per canvas pixel, the ray parameter (depth along the optical axis) where its ray
    (through the pixel's centre moved by du, dv) enters the prism beyond the near
    plane, inf where it misses: the ray clipped against the prism's faces and the near
    plane (Cyrus-Beck), in the camera's frame. Independent of the renderer's
    projection, hull and paint order."""
    cam = CAM.to_camera(pose, prism.vertices)
    k = len(cam) // 2
    base, top = cam[:k], cam[k:]
    inside = cam.mean(axis=0)
    planes = []                                           # (normal, offset): n.x <= c
    faces = [(base[i], base[(i + 1) % k], top[i]) for i in range(k)]
    faces += [(base[0], base[1], base[2]), (top[0], top[1], top[2])]
    for a, b, c in faces:
        n = np.cross(b - a, c - a)
        if n @ inside > n @ a:
            n = -n
        planes.append((n, n @ a))
    planes.append((np.array([0.0, 0.0, -1.0]), -NEAR))      # z >= NEAR
    w, h = CAM.width + 2 * MARGIN, CAM.height_px + 2 * MARGIN
    v, u = np.mgrid[0:h, 0:w].astype(float)
    cx, cy = CAM.centre
    d = np.stack([(u + du - MARGIN - cx) / CAM.focal, (v + dv - MARGIN - cy) / CAM.focal,
                  np.ones_like(u)], axis=-1)
    t0, t1 = np.zeros_like(u), np.full_like(u, np.inf)
    for n, c in planes:                                   # the ray x = t d, t >= 0
        dn = d @ n
        with np.errstate(divide="ignore", invalid="ignore"):
            t = c / dn
        t1 = np.where(dn > 0, np.minimum(t1, t), t1)
        t0 = np.where(dn < 0, np.maximum(t0, t), t0)
        t1 = np.where((dn == 0) & (c < 0), -1.0, t1)
    return np.where(t0 < t1, t0, np.inf)


def _ray_cast_mask(prism: Prism, pose, du: float = 0.0, dv: float = 0.0) -> np.ndarray:
    """Canvas pixels whose ray meets the prism beyond the near plane (`_ray_cast_depth`)."""
    return np.isfinite(_ray_cast_depth(prism, pose, du, dv)).astype(np.uint8)


def test_a_wall_beside_the_camera_covers_only_what_it_hides():
    """A long wall the camera stands beside and looks along (its near end level with the
    camera, just in front of the near plane, projects tens of thousands of pixels out):
    its filled outline covers the pixels whose rays meet it and no others, but for
    pixels within a pixel (across or down) of the true outline, which OpenCV fills or
    not as its edges' lines take them. Clamping those vertices to a few canvas widths
    bent the outline's edges over the floor in front of the wall (17,616 pixels wrong
    in one of these poses)."""
    renderer = Renderer(CAM, (6.0, 6.0), np.random.default_rng(0))
    wall = Prism(np.array([[-1.0, 0.0], [6.0, 0.0], [6.0, -0.1], [-1.0, -0.1]]), 0.5, 0.6)
    rng = np.random.default_rng(3)
    for _ in range(30):
        pose = (rng.uniform(0.0, 2.0), rng.uniform(0.06, 0.6), rng.uniform(-1.2, 0.2))
        (hull,) = renderer._outlines([wall], pose)
        want = _ray_cast_mask(wall, pose)
        got = np.zeros_like(want) if hull is None else _filled(hull)
        near_edge = np.zeros(want.shape, dtype=bool)
        for du, dv in ((1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)):
            near_edge |= _ray_cast_mask(wall, pose, du, dv) != want
        wrong = (want != got) & ~near_edge
        assert not wrong.any(), f"{int(wrong.sum())} pixels wrong at pose {pose}"
        assert want.any()


def _nearest_ids(prisms: list[Prism], pose) -> np.ndarray:
    """Per canvas pixel, 1 + the index of the prism its ray meets first, 0 for none."""
    depth = np.stack([_ray_cast_depth(p, pose) for p in prisms])
    return np.where(np.isfinite(depth).any(axis=0), depth.argmin(axis=0) + 1, 0)


def _painted_ids(renderer: Renderer, walls: list[Prism], solids: list[Prism],
                 pose) -> np.ndarray:
    """The renderer's painting of the prisms, each filled with 1 + its index (walls
    first) in place of its albedo."""
    prisms = walls + solids
    tagged = [Prism(p.footprint, p.height, float(i + 1), p.kind) for i, p in enumerate(prisms)]
    canvas = np.zeros((CAM.height_px + 2 * MARGIN, CAM.width + 2 * MARGIN), np.float32)
    renderer._draw_solids(canvas, None, Scene(walls=tagged[:len(walls)],
                                              solids=tagged[len(walls):]), pose)
    return np.rint(canvas).astype(int)


def _wrong_away_from_edges(prisms: list[Prism], got: np.ndarray, pose) -> np.ndarray:
    """Pixels where the painting differs from the nearest prism along the ray, leaving
    out those within a pixel (across, down or diagonally) of an outline, which OpenCV's
    fill takes or not as its edges' lines do."""
    want = _nearest_ids(prisms, pose)
    pad = np.pad(want, 1, mode="edge")
    h, w = want.shape
    near_edge = np.zeros(want.shape, dtype=bool)
    for dy, dx in itertools.product((0, 1, 2), repeat=2):
        near_edge |= pad[dy:dy + h, dx:dx + w] != want
    return (want != got) & ~near_edge


def _separated(a: np.ndarray, b: np.ndarray, gap: float) -> bool:
    """Whether some edge normal of two convex footprints parts them by `gap` (m)."""
    for poly in (a, b):
        for p, q in zip(poly, np.roll(poly, -1, axis=0), strict=True):
            n = np.array([p[1] - q[1], q[0] - p[0]]) / np.hypot(*(q - p))
            pa, pb = a @ n, b @ n
            if pa.max() + gap < pb.min() or pb.max() + gap < pa.min():
                return True
    return False


def _distance_to(footprint: np.ndarray, point: np.ndarray) -> float:
    """Distance (m) from a point outside a convex footprint to its nearest edge."""
    best = np.inf
    for p, q in zip(footprint, np.roll(footprint, -1, axis=0), strict=True):
        t = np.clip((point - p) @ (q - p) / ((q - p) @ (q - p)), 0.0, 1.0)
        best = min(best, float(np.hypot(*(p + t * (q - p) - point))))
    return best


def test_a_person_before_a_long_desk_hides_the_desk_whatever_the_centres():
    """A person between the camera and a long desk's far end, the person's centre
    farther than the desk's (2.20 m against 2.09): the person hides the desk's far end.
    Painted by the centres' distance, the desk went over the person."""
    renderer = Renderer(CAM, (6.0, 6.0), np.random.default_rng(0))
    desk = Prism(np.array([[1.0, 0.3], [3.0, 0.3], [3.0, 0.9], [1.0, 0.9]]), 0.75, 0.5)
    person = Prism(disc((2.2, 0.02), 0.25), 1.7, 0.3)
    pose = (0.0, 0.0, 0.2)
    assert np.hypot(*person.centre) > np.hypot(*desk.centre)
    got = _painted_ids(renderer, [], [desk, person], pose)
    want = _nearest_ids([desk, person], pose)
    hidden = (want == 2) & np.isfinite(_ray_cast_depth(desk, pose))
    assert hidden.sum() > 200                     # the person truly hides some desk
    assert not _wrong_away_from_edges([desk, person], got, pose).any()
    assert (got[hidden] == 2).mean() > 0.95


def _desk_and_person(rng: np.random.Generator) -> tuple[list[Prism], tuple]:
    """A long desk at random, a person beside its far half 1-21 cm off, and a camera
    off the desk's near end, further out on the person's side, looking along it:
    where painting by the centres' distance goes wrong (the person's centre is often
    the farther, yet the person hides the desk's far end)."""
    c, a = rng.uniform(2.0, 4.0, 2), rng.uniform(-np.pi, np.pi)
    long, short = rng.uniform(0.5, 0.9), rng.uniform(0.2, 0.4)
    along, across = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
    corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * (long, short)
    desk = Prism(corners @ np.column_stack([along, across]).T + c, rng.uniform(0.4, 1.0), 0.3)
    where = c + rng.uniform(0.0, 0.8) * long * along \
        + (short + 0.28 + rng.uniform(0.0, 0.2)) * across   # the octagon's corners: 0.271
    person = Prism(disc(tuple(where), 0.25), 1.7, 0.3)
    camera = c - (long + rng.uniform(0.4, 1.2)) * along \
        + (short + rng.uniform(0.2, 0.8)) * across
    look = np.arctan2(*(c + long * along - camera)[::-1]) + rng.uniform(-0.3, 0.3)
    return [desk, person], (float(camera[0]), float(camera[1]), float(look))


def test_painting_equals_the_nearest_prism_along_each_ray():
    """Long desks with a person beside each (`_desk_and_person`), inside four walls:
    every pixel away from an outline (and from the canvas' edge) shows the prism its
    ray meets first. The person hides part of the desk in 18 of these 40 views; painted
    by the centres' distance, 5 of them had pixels wrong (207-755)."""
    renderer = Renderer(CAM, (6.0, 6.0), np.random.default_rng(0))
    rng = np.random.default_rng(11)
    walls = [Prism(np.array(f, dtype=float), 1.0, 0.6) for f in (
        [[-0.1, -0.1], [6.1, -0.1], [6.1, 0.0], [-0.1, 0.0]],
        [[-0.1, 6.0], [6.1, 6.0], [6.1, 6.1], [-0.1, 6.1]],
        [[-0.1, 0.0], [0.0, 0.0], [0.0, 6.0], [-0.1, 6.0]],
        [[6.0, 0.0], [6.1, 0.0], [6.1, 6.0], [6.0, 6.0]])]
    hidden = 0
    for _ in range(40):
        solids, pose = _desk_and_person(rng)
        got = _painted_ids(renderer, walls, solids, pose)
        wrong = _wrong_away_from_edges(walls + solids, got, pose)[1:-1, 1:-1]
        assert not wrong.any(), f"{int(wrong.sum())} pixels wrong at pose {pose}"
        hidden += bool(((_nearest_ids(walls + solids, pose) == 6)
                        & np.isfinite(_ray_cast_depth(solids[0], pose))).sum() > 50)
    assert hidden >= 15
