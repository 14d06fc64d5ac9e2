"""`abba experiment vision`: Joh's vision measured on rendered frames with ground truth
(ABBA paper, section 2.2; issue 5's figures).

- `free_space_accuracy` per lighting level (1.0, 0.7, 0.5): the share of grid cells whose
  free / not-free verdict matches the label image. A cell is truly free when under 5 %
  of its window is anything but carpet, truly occupied from 25 %; cells in between
  (a window on an object's edge has no right answer) and masked cells are left out, and
  `free_space_ambiguous_fraction` says how many that was. `free_space_flo_missed`: the
  share of the cells at least half on Flo (at all three levels) called free, for
  safety: Flo's grey body is about as bright as the carpet's darker weave.
- `litter_recall`: piles (6-24 particles, 2.5 cm spread) placed evenly over the floor
  in view 0.6-2.5 m ahead, in frames at the three lighting levels in turn, found when a
  detection lies within 15 cm of the pile's centre; a pile counts when it is in view,
  at least half its particles visible (the pixel nearest each one's centre labelled
  litter). `litter_recall_by_distance_m` gives it per distance band.
  `litter_false_positive_rate`: the share of detections within 2.5 m with no litter
  particle (the piles' or the room's) within 5 cm.
- `flo_position_error_m`, `flo_heading_error_deg`: mean errors of the tracked pose of Flo
  1.5 m ahead, moving and turning, with 2 of the 10 templates occluded (painted over
  with carpet grey) after the first second.

The frames are views of the scenario's room (default `lab`) with its furniture, walls,
people and Flo, from random poses on open floor; every draw comes from the seed.
"""

from __future__ import annotations

import math
from typing import Any

import cv2
import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from experiments.scenarios import resolve_scenario
from vision import marker
from vision.camera import CameraModel
from vision.flo_tracker import FloTracker
from vision.freespace import STRIDE, WINDOW, FreeSpace
from vision.interest import InterestOperator
from vision.render import LABELS, Renderer
from vision.scene import CARPET, FLO_HEIGHT, Scene, SceneBuilder, flo_prism
from world import World

LIGHTS = (1.0, 0.7, 0.5)
FRAMES_PER_LIGHT = 24
LITTER_FRAMES = 120
NEAR_M = 0.6
RANGE_M = 2.5
BANDS_M = (0.6, 1.2, 1.8, 2.5)
MATCH_M = 0.15
"""A pile is found when a detection lies this near its centre."""
IN_VIEW = 0.5
"""A pile is in view when this share of its particles is (`_visible`)."""
FALSE_M = 0.05
"""A detection is false when no litter particle lies this near it."""


def _open_poses(world: World, rng: np.random.Generator, n: int,
                clearance: float = 0.5) -> list[tuple[float, float, float]]:
    w, h = world.scenario.size
    out = []
    while len(out) < n:
        p = (float(rng.uniform(0.5, w - 0.5)), float(rng.uniform(0.5, h - 0.5)),
             float(rng.uniform(-math.pi, math.pi)))
        if world.distance_to_obstacles(p[:2]) >= clearance and not _near_people(world, p):
            out.append(p)
    return out


def _near_people(world: World, p: tuple[float, float, float]) -> bool:
    people = world.people_positions()
    return bool(len(people)) and bool(np.min(np.hypot(*(people - p[:2]).T)) < 0.6)


def _piles_ahead(world: World, camera: CameraModel, mask: np.ndarray,
                 pose: tuple[float, float, float], rng: np.random.Generator,
                 n: int = 3) -> list[np.ndarray]:
    """Up to `n` pile centres spread evenly over the floor the camera sees between
    `NEAR_M` and `RANGE_M` (their distance drawn with density proportional to it, kept
    where the centre's pixel is in the frame and not in the horizon `mask`), 0.3 m from
    furniture and walls and 0.5 m from one another."""
    piles: list[np.ndarray] = []
    for _ in range(n):
        d = math.sqrt(rng.uniform(NEAR_M ** 2, RANGE_M ** 2))
        a = rng.uniform(-0.6, 0.6)
        c = np.array(pose[:2]) + d * np.array([math.cos(pose[2] + a), math.sin(pose[2] + a)])
        px, inside = camera.world_to_pixels(pose, np.array([[c[0], c[1], 0.0]]))
        if not inside[0] or mask[min(int(np.rint(px[0, 1])), mask.shape[0] - 1),
                                 min(int(np.rint(px[0, 0])), mask.shape[1] - 1)]:
            continue
        if world.distance_to_obstacles(c) < 0.3 or not world.inside_room(c):
            continue
        if any(np.hypot(*(q - c)) < 0.5 for q in piles):
            continue
        piles.append(c)
    return piles


def _visible(camera: CameraModel, pose: tuple[float, float, float], labels: np.ndarray,
             points: np.ndarray) -> np.ndarray:
    """Which litter particles (n, 2) are in view: the pixel nearest each one's centre
    is labelled litter."""
    px, inside = camera.world_to_pixels(pose, np.column_stack([points, np.zeros(len(points))]))
    h, w = labels.shape
    u = np.clip(np.rint(px[:, 0]), 0, w - 1).astype(int)
    v = np.clip(np.rint(px[:, 1]), 0, h - 1).astype(int)
    return inside & (labels[v, u] == LABELS["litter"])


def _cell_share(pixels: np.ndarray) -> np.ndarray:
    """The share of each grid cell's window that `pixels` (a boolean image) covers."""
    h, w = pixels.shape
    half = cv2.resize(pixels.astype(np.float32), (w // 2, h // 2),
                      interpolation=cv2.INTER_AREA)
    return sliding_window_view(half, (WINDOW, WINDOW))[::STRIDE, ::STRIDE].mean(axis=(2, 3))


def _cell_truth(labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(truly free, truly occupied) per grid cell from a label image."""
    frac = _cell_share((labels != LABELS["floor"]) & (labels != 255))
    return frac < 0.05, frac >= 0.25


def _scene(builder: SceneBuilder, world: World, flo_pose, extra: list[np.ndarray],
           rng: np.random.Generator) -> tuple[Scene, list[np.ndarray]]:
    """The scene with the room's litter and a pile (6-24 particles, 2.5 cm spread) at
    each of `extra`, and each pile's particles."""
    scene = builder.scene(flo_pose)
    heaps = [rng.normal(c, 0.025, (int(rng.integers(6, 25)), 2)) for c in extra]
    scene.litter = np.vstack([world.litter_positions(), *heaps]) if heaps \
        else np.asarray(world.litter_positions())
    return scene, heaps


def free_space(world, builder, renderer, fs, rng
               ) -> tuple[dict[str, float], float, float | None]:
    """Accuracy per lighting level, the mean ambiguous share, and the share of cells at
    least half on Flo called free (None if Flo was never that near)."""
    acc, ambiguous = {}, []
    on_flo = flo_free = 0
    for light in LIGHTS:
        right = total = 0
        for pose in _open_poses(world, rng, FRAMES_PER_LIGHT):
            scene, _ = _scene(builder, world, _flo_near(world, pose, rng), _piles_ahead(
                world, renderer.camera, renderer.mask, pose, rng), rng)
            frame = renderer.render(scene, pose, light=light, truth=True)
            seg = fs.segment(frame.image)
            free, occupied = _cell_truth(frame.labels)
            valid = ~seg.masked & (free | occupied)
            right += int(np.count_nonzero(seg.free[valid] == free[valid]))
            total += int(np.count_nonzero(valid))
            ambiguous.append(1.0 - valid.sum() / max((~seg.masked).sum(), 1))
            flo = (_cell_share(frame.labels == LABELS["flo"]) >= 0.5) & ~seg.masked
            on_flo += int(np.count_nonzero(flo))
            flo_free += int(np.count_nonzero(flo & seg.free))
        acc[f"{light:.1f}"] = round(right / total, 4)
    missed = round(flo_free / on_flo, 4) if on_flo else None
    return acc, round(float(np.mean(ambiguous)), 4), missed


def _flo_near(world: World, pose, rng) -> tuple[float, float, float] | None:
    """Flo somewhere 1-3 m ahead on open floor, half the time."""
    if rng.random() < 0.5:
        return None
    d, a = rng.uniform(1.0, 3.0), rng.uniform(-0.4, 0.4)
    x, y = pose[0] + d * math.cos(pose[2] + a), pose[1] + d * math.sin(pose[2] + a)
    if world.distance_to_obstacles((x, y)) < 0.3 or _near_people(world, (x, y, 0.0)):
        return None                       # Flo is not placed in furniture nor in a person
    return (x, y, float(rng.uniform(-math.pi, math.pi)))


def litter(world, builder, renderer, fs, camera, rng
           ) -> tuple[float, float, int, dict[str, float | None]]:
    """Recall over the piles in view, the false-positive rate of the detections within
    `RANGE_M`, how many piles were in view, and the recall by distance band."""
    op = InterestOperator(camera, fs.grid, carpet_spread=fs.carpet_spread)
    false = near = 0
    piles_seen: list[tuple[float, bool]] = []              # (distance, found)
    for k, pose in enumerate(_open_poses(world, rng, LITTER_FRAMES)):
        piles = _piles_ahead(world, camera, renderer.mask, pose, rng)
        scene, heaps = _scene(builder, world, _flo_near(world, pose, rng), piles, rng)
        frame = renderer.render(scene, pose, light=LIGHTS[k % len(LIGHTS)], truth=True)
        dets = op.detect(fs.segment(frame.image), fs.threshold, pose)
        at = np.array([d.world for d in dets]).reshape(-1, 2)
        for c, heap in zip(piles, heaps, strict=True):
            if _visible(camera, pose, frame.labels, heap).mean() < IN_VIEW:
                continue
            hit = bool(len(at)) and float(np.min(np.hypot(*(at - c).T))) < MATCH_M
            piles_seen.append((math.hypot(c[0] - pose[0], c[1] - pose[1]), hit))
        for d in dets:
            if math.hypot(d.world[0] - pose[0], d.world[1] - pose[1]) > RANGE_M:
                continue
            near += 1
            false += np.min(np.hypot(*(scene.litter - np.array(d.world)).T)) > FALSE_M
    dist = np.array([d for d, _ in piles_seen])
    hit = np.array([h for _, h in piles_seen], dtype=bool)
    bands = {}
    for lo, hi in zip(BANDS_M[:-1], BANDS_M[1:], strict=True):
        inside = (dist >= lo) & (dist < hi)
        bands[f"{lo:.1f}-{hi:.1f}"] = round(float(hit[inside].mean()), 4) \
            if inside.any() else None
    return float(hit.mean()) if len(hit) else 0.0, false / max(near, 1), len(hit), bands


def flo_tracking(camera, rng, frames: int = 60, occlude: tuple[int, ...] = (0, 5)
                 ) -> tuple[float, float, int]:
    """Mean position (m) and heading (deg) errors of the tracked pose, Flo about 1.5 m
    ahead, after the first second; frames where it was lost count in the third value."""
    renderer = Renderer(camera, (12.0, 12.0), rng)
    tracker = FloTracker(camera)
    cam = (6.0, 6.0, 0.0)
    light = 0.7
    pos, head, lost = [], [], 0
    phase = rng.uniform(0, 2 * math.pi)
    for k in range(frames):
        t = 0.1 * k
        flo = (cam[0] + 1.5 + 0.1 * math.sin(0.5 * t + phase),
               cam[1] + 0.4 * math.sin(0.3 * t + phase), phase + 0.25 * t)
        scene = Scene(solids=[flo_prism(flo)], flo_pose=flo, size=(12.0, 12.0))
        image = renderer.render(scene, cam, light=light).image
        if k >= 10:
            pts = marker.to_world(flo, marker.TEMPLATE_POINTS[list(occlude)])
            px, _ = camera.world_to_pixels(cam, np.column_stack([pts, np.full(len(pts),
                                                                              FLO_HEIGHT)]))
            for u, v in px:
                image[int(v) - 6:int(v) + 7, int(u) - 7:int(u) + 8] = CARPET * light
        est = tracker.update(image, CARPET * light)
        if k < 10:
            continue
        if est is None:
            lost += 1
            continue
        pos.append(math.hypot(est.x - (flo[0] - cam[0]), est.y - (flo[1] - cam[1])))
        head.append(abs(math.degrees(math.remainder(est.heading - flo[2], 2 * math.pi))))
    return float(np.mean(pos)), float(np.mean(head)), lost


def run(seed: int, scenario: str | None) -> dict[str, Any]:
    """The vision figures for one seed (the scenario's room, default `lab`)."""
    rng = np.random.default_rng(seed)
    world_rng, cal_rng, render_rng, draw_rng, flo_rng = (
        np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(5))
    del rng
    world = World(resolve_scenario(scenario or "lab"), world_rng)
    camera = CameraModel()
    fs = FreeSpace.calibrate(camera, cal_rng)
    renderer = Renderer(camera, world.scenario.size, render_rng)
    builder = SceneBuilder(world)
    accuracy, ambiguous, flo_missed = free_space(world, builder, renderer, fs, draw_rng)
    recall, fp_rate, piles, by_band = litter(world, builder, renderer, fs, camera, draw_rng)
    pos_err, head_err, lost = flo_tracking(camera, flo_rng)
    return {
        "seed": seed,
        "scenario": world.scenario.name,
        "free_space_accuracy": accuracy,
        "free_space_ambiguous_fraction": ambiguous,
        "free_space_flo_missed": flo_missed,
        "free_space_threshold": round(fs.threshold, 3),
        "litter_recall": round(recall, 4),
        "litter_false_positive_rate": round(fp_rate, 4),
        "litter_piles_in_view": piles,
        "litter_recall_by_distance_m": by_band,
        "flo_position_error_m": round(pos_err, 4),
        "flo_heading_error_deg": round(head_err, 3),
        "flo_frames_lost": lost,
    }
