"""Joh: the camera-and-vacuum robot, run by its ABBA network (robots/joh.yaml).

Joh watches Flo and vacuums the piles Flo leaves (ABBA paper, seed 001: section 2.2 and
the experiment opening section 2). This module assembles Joh's body (robots.bodies), its
camera and vision (`vision.Vision` on frames rendered from the world at `camera_hz`), its
radio inbox, its feature detectors (FDs: conditions with confidences) and the behaviours
of its competence modules (CMs, robots.joh_behaviours) under a `NetworkController`.

The hand-off: when Flo's "dump_done" announcement arrives (the pile's offset in Flo's
frame) and Joh has seen Flo within `seen_hold_s`, Joh puts the pile in its own
(odometry) frame from the tracked pose of Flo relative to its camera and the reported
offset (`pile_from_announcement`); the pile is then Joh's target.

Joh's chassis clears litter: its disc does not push particles, so it can drive over a
pile and the vacuum under it takes them in (the vacuum works only with Joh's centre
>= 0.3 m from walls and furniture: `robots.tools.Vacuum`).

Only the camera frame is made from ground truth (it is the sensor); Flo's true pose
enters the rendered scene, never Joh's decisions. `PileLedger` keeps the ground truth of
each announced pile for the summary only.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pymunk

from abba.trace import EventTrace
from robots.bodies import JOH_RADIUS, make_joh_body
from robots.controller import NetworkController, behaviour_summary
from robots.drive import DriveNoise
from robots.joh_behaviours import joh_behaviours
from robots.networks import NETWORK_FILES, load_network
from robots.radio import Message, Radio
from vision import CameraModel, Percept, Renderer, SceneBuilder, Vision
from vision.camera import relative
from world.lighting import light_level
from world.physics import ALL_CATEGORIES, CAT_LITTER, CAT_ROBOT, shape_filter

Pose3 = tuple[float, float, float]
_OPEN = np.ones((2, 2), np.uint8)


@dataclass(frozen=True)
class JohConfig:
    """Joh's camera, behaviour and FD settings (SI units)."""

    camera_hz: float = 10.0
    """Frames per second (the paper's vision system ran at frame rate; between frames the
    tracker predicts with Joh's odometry: ego motion)."""
    seen_hold_s: float = 0.5
    """Flo counts as seen this long after the last frame that tracked it."""
    ahead_near_m: float = 0.45
    ahead_far_m: float = 1.0
    ahead_half_width_m: float = 0.28
    """The floor strip ahead (camera frame) whose free-space cells make FreeAhead."""
    free_needed: float = 0.8
    """TrackFlo drives forward only while at least this share of the strip is free."""
    free_on: float = 0.9
    free_off: float = 0.7
    """FreeAhead with hysteresis: it becomes true when the free share of the strip
    reaches `free_on` and false when it drops below `free_off` (a share hovering about
    one threshold would flip the FD, and the network, every frame)."""
    flo_ignore_m: float = 0.35
    """Cells this close to Flo's tracked position count as free: Flo is what TrackFlo
    keeps its distance from, not an obstacle to turn away from."""
    litter_ignore_m: float = 0.15
    """Cells this close to a litter detection count as free (litter is not an obstacle)."""
    track_distance_m: float = 1.2
    """TrackFlo keeps about this far from Flo (the tracker holds Flo to ~2.5 m)."""
    look_within_m: float = 2.0
    """The interest operator runs only this close to the reported pile."""
    near_pile_m: float = 1.0
    """GoToPile stops this far from the reported pile, so the pile is in view."""
    pile_match_m: float = 0.2
    """LitterSeen: a detection within this of the reported pile (the reported place is
    good to a few cm when Flo was tracked well; other litter lies nearer walls)."""
    litter_gate_m: float = 0.25
    """Once a pile is located, only detections this close to it (and within
    `pile_match_m` of the reported place) update it: others nearby are other litter, and
    following them would lead Joh off the pile."""
    clean_hold_s: float = 2.0
    goto_timeout_s: float = 60.0
    search_timeout_s: float = 6.0
    """Then Joh servos onto the reported place itself, blind (the pile may lie where the
    interest operator cannot single it out, against a wall or furniture)."""
    servo_timeout_s: float = 25.0
    vacuum_s: float = 7.0
    reject_within_m: float = 0.35
    against_backoff_m: float = 0.13
    backoff_m: float = 0.20
    backoff_turn_rad: float = math.radians(70.0)
    wander_hop_m: float = 0.6

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> JohConfig:
        known = {f.name for f in fields(cls)}
        unknown = set(values) - known
        if unknown:
            raise ValueError(f"unknown Joh setting {sorted(unknown)[0]!r}")
        return cls(**{k: float(v) for k, v in values.items()})


@dataclass
class JohState:
    """Joh's internal state that FDs read (FDs may read the state of CMs: paper 3.1)."""

    percept: Percept | None = None
    frame_pose: Pose3 = (0.0, 0.0, 0.0)
    """Camera pose (odometry frame) of the last frame."""
    flo_seen_t: float = -math.inf
    flo: tuple[float, float, float] | None = None
    """Flo's last tracked pose relative to the camera (x forward, y left, heading)."""
    flo_frame_pose: Pose3 = (0.0, 0.0, 0.0)
    flo_odometry: tuple[float, float] | None = None
    """Where Flo was last seen, in Joh's odometry frame (Wander heads there)."""
    free_ahead: float = 1.0
    free_left: float = 1.0
    free_right: float = 1.0
    free: bool = True
    """FreeAhead, latched with hysteresis."""
    bumped: bool = False
    bump_bearing: float = 0.0
    target: tuple[float, float] | None = None
    """The reported pile (odometry frame)."""
    near: bool = False
    litter: tuple[float, float] | None = None
    """The litter being servoed on (odometry frame), from the last detection of it."""
    litter_seen_t: float = -math.inf
    on_pile: bool = False
    against: bool = False
    """The pile lies against a wall or furniture (Joh bumped at it once)."""
    last_clean_t: float = -math.inf
    rejected: list[tuple[float, float]] = field(default_factory=list)
    """Litter-looking things that bumped Joh (books): never servoed on again."""
    dump_started_t: float = -math.inf
    queue: list[tuple[tuple[float, float], int]] = field(default_factory=list)
    """Piles reported while Joh was busy with another: (position, ledger index)."""
    target_index: int = -1
    """The target's entry in the `PileLedger` (-1: none)."""


def pile_from_announcement(camera_pose: Pose3, flo: tuple[float, float, float],
                           offset: tuple[float, float]) -> tuple[float, float]:
    """The pile in the frame of `camera_pose` (Joh's odometry frame): Flo's pose relative
    to the camera (x forward, y left, heading) composed with the pile's offset in Flo's
    frame (x forward, y left), then with the camera's pose."""
    fx, fy, fh = flo
    ox, oy = offset
    px = fx + math.cos(fh) * ox - math.sin(fh) * oy
    py = fy + math.sin(fh) * ox + math.cos(fh) * oy
    cx, cy, ch = camera_pose
    return (cx + math.cos(ch) * px - math.sin(ch) * py,
            cy + math.sin(ch) * px + math.cos(ch) * py)


@dataclass
class PileLedger:
    """Ground truth of the announced piles, for the summary (never read by behaviours):
    for each dump_done received, whether Joh saw Flo, whether it located the pile, and
    the ids of the particles within `radius` of the true pile."""

    radius: float = 0.2
    piles: list[dict[str, Any]] = field(default_factory=list)

    def note(self, world, true_point: tuple[float, float], seen: bool, t: float) -> None:
        ids, pos = world.litter_ids(), world.litter_positions()
        near = np.hypot(pos[:, 0] - true_point[0], pos[:, 1] - true_point[1]) <= self.radius \
            if len(pos) else np.zeros(0, dtype=bool)
        self.piles.append({"t": round(t, 3), "seen": seen, "located": False,
                           "point": (round(true_point[0], 3), round(true_point[1], 3)),
                           "ids": ids[near].tolist()})

    def vacuumed(self, world, share: float = 0.5) -> list[bool]:
        """Per pile: at least `share` of its particles (and at least one) are gone."""
        left = set(world.litter_ids().tolist())
        out = []
        for p in self.piles:
            ids = p["ids"]
            gone = sum(1 for i in ids if i not in left)
            out.append(bool(ids) and gone >= share * len(ids))
        return out


class Joh:
    """Joh in a world: body, camera and vision, radio inbox, FDs, network and behaviours."""

    def __init__(self, world, pose: Pose3, rng: np.random.Generator,
                 vision_rng: np.random.Generator, trace: EventTrace, noise: DriveNoise,
                 radio: Radio | None, flo_pose: Callable[[], Pose3 | None],
                 network_params: Mapping[str, Any] | None = None,
                 config: JohConfig | None = None, network_file: Path | None = None,
                 dt: float = 0.01, spread_every: int = 1) -> None:
        self.world = world
        self.space: pymunk.Space = world.space
        self.config = c = config or JohConfig()
        self.body = make_joh_body(self.space, pose, rng, noise)
        drive = self.body.drive
        # the chassis clears litter: particles pass under Joh, to the vacuum
        drive.shape.filter = shape_filter(CAT_ROBOT, ALL_CATEGORIES & ~CAT_LITTER, drive.group)
        self.radio = radio
        self.flo_pose = flo_pose
        self.trace = trace
        self.dt = dt
        self.t = 0.0
        self.odometry_distance = 0.0
        self.state = JohState()
        self.ledger = PileLedger()
        self.counts = {"announcements": 0, "announced_while_seen": 0, "piles_located": 0,
                       "frames": 0, "frames_flo_seen": 0, "bumps": 0}
        mount = self.body.camera
        self.camera = CameraModel(fov=mount.fov, height=mount.height, tilt=mount.tilt)
        self.frame_every = max(1, int(round(1.0 / (c.camera_hz * dt))))
        self.vision = Vision(self.camera, vision_rng, frame_dt=self.frame_every * dt)
        self.renderer = Renderer(self.camera, tuple(world.scenario.size), vision_rng)
        self.scenes = SceneBuilder(world)
        self._ahead = self._ahead_cells()
        self._ticks = 0
        self.last_image: np.ndarray | None = None
        self.network = load_network(network_file or NETWORK_FILES["joh"], network_params)
        self.controller = NetworkController("joh", self.network, Joh.detect, joh_behaviours(),
                                            trace, dt, spread_every)

    def _ahead_cells(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Floor positions (camera frame) of the free-space grid's cells and the masks of
        those in the strip ahead, its left and its right half."""
        grid = self.vision.freespace.grid
        centres = grid.centres_full().reshape(-1, 2)
        floor = self.camera.pixels_to_plane((0.0, 0.0, 0.0), centres, 0.0)
        c = self.config
        x, y = floor[:, 0], floor[:, 1]
        ok = np.isfinite(x) & np.isfinite(y)
        x, y = np.nan_to_num(x, nan=-1.0), np.nan_to_num(y, nan=99.0)
        strip = ok & (x >= c.ahead_near_m) & (x <= c.ahead_far_m) \
            & (np.abs(y) <= c.ahead_half_width_m) & ~self.vision.freespace.masked.ravel()
        self._cell_floor = np.column_stack([x, y])
        return strip, strip & (y > 0), strip & (y <= 0)

    # ---- poses
    def odometry_pose(self) -> Pose3:
        p = self.body.drive.odometry_pose
        return (p.x, p.y, p.theta)

    def camera_odometry_pose(self) -> Pose3:
        x, y, th = self.odometry_pose()
        f = self.body.camera.forward
        return (x + f * math.cos(th), y + f * math.sin(th), th)

    # ---- the tick
    def before_physics(self) -> None:
        self.body.before_physics(self.dt)

    def after_physics(self, t: float) -> None:
        """Sense (odometry, bump, radio, camera at its rate), vacuum, then FDs, network
        step and behaviour."""
        self.t = t
        self.body.after_physics(self.dt)
        ds, _ = self.body.drive.odometry_increment
        self.odometry_distance += abs(ds)
        if self.radio is not None:
            for message in self.radio.receive(t):
                self.hear(message)
        if self._ticks % self.frame_every == 0:
            self.look()
        self._ticks += 1
        self._vacuum()
        self.controller.tick(self, t)

    def look(self) -> None:
        """Render a frame from the true camera pose, under the scenario's light level now,
        and run the vision on it."""
        scene = self.scenes.scene(self.flo_pose())
        light = light_level(self.world.scenario.lighting, self.t)
        image = self.renderer.render(scene, tuple(self.body.camera_pose()), light=light).image
        pose = self.camera_odometry_pose()
        state = self.state
        px, py, pth = state.frame_pose
        d = relative((px, py, pth), np.array([pose[:2]]))[0]
        dth = math.remainder(pose[2] - pth, 2 * math.pi)
        # the pipeline of `Vision.process`, with the interest operator only when there is
        # a pile to look for (it is a fifth of a frame's cost)
        vision = self.vision
        seg = vision.freespace.segment(image)
        litter = vision.interest.detect(seg, vision.freespace.threshold, pose) \
            if self._looking_for_litter() else []
        vision.tracker.ego_motion(float(d[0]), float(d[1]), dth)
        percept = Percept(seg, litter, vision.tracker.update(image, seg.brightness))
        state.percept, state.frame_pose, self.last_image = percept, pose, image
        self.counts["frames"] += 1
        if percept.flo is not None:
            f = percept.flo
            state.flo, state.flo_seen_t, state.flo_frame_pose = (f.x, f.y, f.heading), \
                self.t, pose
            self.counts["frames_flo_seen"] += 1
            fx, fy = pose[0] + math.cos(pose[2]) * f.x - math.sin(pose[2]) * f.y, \
                pose[1] + math.sin(pose[2]) * f.x + math.cos(pose[2]) * f.y
            state.flo_odometry = (fx, fy)
        self._free_space(percept)
        self._litter(percept)

    def _looking_for_litter(self) -> bool:
        """A pile is the target, Joh is not on it yet and it is close enough to be seen
        (the interest operator is a fifth of a frame's cost)."""
        s = self.state
        if s.target is None or s.on_pile:
            return False
        x, y, _ = self.odometry_pose()
        return s.near or math.hypot(s.target[0] - x, s.target[1] - y) <= self.config.look_within_m

    def _free_space(self, percept: Percept) -> None:
        seg = percept.segmentation
        # a lone litter particle spoils a window or two; an obstacle many: an opening of
        # the occupied cells keeps only the latter
        occupied = (~seg.free & ~seg.masked).astype(np.uint8)
        occupied = cv2.morphologyEx(occupied, cv2.MORPH_OPEN, _OPEN)
        free = (occupied == 0).ravel()
        if percept.litter:
            pts = np.array([d.local for d in percept.litter])
            cells = self._cell_floor
            d2 = ((cells[:, None, :] - pts[None, :, :]) ** 2).sum(axis=2).min(axis=1)
            free |= d2 <= self.config.litter_ignore_m ** 2
        state = self.state
        if percept.flo is not None:
            f = percept.flo
            cells = self._cell_floor
            free |= (cells[:, 0] - f.x) ** 2 + (cells[:, 1] - f.y) ** 2 \
                <= self.config.flo_ignore_m ** 2
        strip, left, right = self._ahead
        state.free_ahead = float(free[strip].mean()) if strip.any() else 1.0
        state.free_left = float(free[left].mean()) if left.any() else 1.0
        state.free_right = float(free[right].mean()) if right.any() else 1.0
        c = self.config
        if state.free and state.free_ahead < c.free_off:
            state.free = False
        elif not state.free and state.free_ahead >= c.free_on:
            state.free = True

    def _litter(self, percept: Percept) -> None:
        """Keep the litter being servoed on up to date: the detection nearest to it (or,
        at first, nearest to the reported pile) within `pile_match_m`."""
        state = self.state
        if state.target is None or not percept.litter:
            return
        c = self.config
        ref = state.litter if state.litter is not None else state.target
        best, best_d = None, c.pile_match_m if state.litter is None else c.litter_gate_m
        for det in percept.litter:
            w = det.world
            if any(math.hypot(w[0] - r[0], w[1] - r[1]) < 0.3 for r in state.rejected):
                continue
            if math.hypot(w[0] - state.target[0], w[1] - state.target[1]) > c.pile_match_m:
                continue                   # not the reported pile: other litter about it
            d = math.hypot(w[0] - ref[0], w[1] - ref[1])
            if d < best_d:
                best, best_d = w, d
        if best is None:
            return
        if state.litter is None:
            self.counts["piles_located"] += 1
            if 0 <= state.target_index < len(self.ledger.piles):
                self.ledger.piles[state.target_index]["located"] = True
            self.trace.record(self.t, "joh", "pile_located", x=round(best[0], 3),
                              y=round(best[1], 3))
        state.litter, state.litter_seen_t = best, self.t

    def hear(self, message: Message) -> None:
        """A radio message from Flo."""
        state = self.state
        if message.kind == "dump_start":
            state.dump_started_t = self.t
            return
        if message.kind != "dump_done":
            return
        self.counts["announcements"] += 1
        seen = self.t - state.flo_seen_t <= self.config.seen_hold_s and state.flo is not None
        offset = (float(message.payload["dx"]), float(message.payload["dy"]))
        true_flo = self.flo_pose()
        index = len(self.ledger.piles)
        if true_flo is not None:
            self.ledger.note(self.world, pile_from_announcement(true_flo, (0.0, 0.0, 0.0),
                                                                offset), seen, self.t)
        if not seen:
            self.trace.record(self.t, "joh", "announcement", seen=False)
            return
        assert state.flo is not None
        self.counts["announced_while_seen"] += 1
        point = pile_from_announcement(state.flo_frame_pose, state.flo, offset)
        self.trace.record(self.t, "joh", "announcement", seen=True, x=round(point[0], 3),
                          y=round(point[1], 3))
        if state.target is None:
            self.set_target(point, index)
        else:
            state.queue.append((point, index))

    def set_target(self, point: tuple[float, float], index: int) -> None:
        s = self.state
        s.target, s.target_index = point, index
        s.near, s.litter, s.on_pile, s.against = False, None, False, False

    def drop_target(self, why: str) -> None:
        """Give the pile up (done, not found, or a book)."""
        s = self.state
        if s.target is not None:
            self.trace.record(self.t, "joh", "pile_dropped", why=why)
        s.target, s.target_index, s.near, s.litter, s.on_pile = None, -1, False, None, False
        s.against = False
        self.body.vacuum.off()
        if s.queue:
            self.set_target(*s.queue.pop(0))

    def _vacuum(self) -> None:
        vac = self.body.vacuum
        if not vac.active:
            return
        # the clearance check costs a distance query: only when litter is under Joh
        pos = self.world.litter_positions()
        if not len(pos):
            return
        x, y = vac.body.position
        if not (((pos[:, 0] - x) ** 2 + (pos[:, 1] - y) ** 2) <= vac.radius ** 2).any():
            return
        ids = vac.collect(self.world.litter_positions(), self.world.distance_to_obstacles,
                          self.world.litter_ids())
        if ids:
            self.world.collect(ids)

    # ---- feature detectors
    def detect(self) -> dict[str, float]:
        """Every FD's confidence for this tick."""
        c, s = self.config, self.state
        bump = self.body.bump.last
        if bump.pressed and not s.bumped:
            s.bumped, s.bump_bearing = True, bump.bearing or 0.0
            self.counts["bumps"] += 1
        seen = self.t - s.flo_seen_t <= c.seen_hold_s
        if s.target is not None and not s.near:
            x, y, _ = self.odometry_pose()
            s.near = math.hypot(s.target[0] - x, s.target[1] - y) <= c.near_pile_m
        return {"FreeAhead": 1.0 if s.free else 0.0, "FloSeen": 1.0 if seen else 0.0,
                "Bumped": 1.0 if s.bumped else 0.0,
                "PileReported": 1.0 if s.target is not None else 0.0,
                "NearPile": 1.0 if s.near else 0.0,
                "LitterSeen": 1.0 if s.litter is not None else 0.0,
                "OnPile": 1.0 if s.on_pile else 0.0,
                "Clean": 1.0 if self.t - s.last_clean_t <= c.clean_hold_s else 0.0}

    # ---- summary
    def summary(self, piles_announced: int) -> dict[str, Any]:
        ctl, drive = self.controller, self.body.drive
        vacuumed = self.ledger.vacuumed(self.world)
        seen = [p["seen"] for p in self.ledger.piles]
        return {
            **behaviour_summary(ctl, drive),
            "piles_announced": piles_announced,
            "announcements_received": self.counts["announcements"],
            "announced_while_seen": self.counts["announced_while_seen"],
            "piles_located": self.counts["piles_located"],
            "piles_vacuumed": sum(v for v, s in zip(vacuumed, seen, strict=True) if s),
            "piles_vacuumed_any": sum(vacuumed),
            "empty_piles_while_seen": sum(1 for p in self.ledger.piles
                                          if p["seen"] and not p["ids"]),
            "vacuumed_particles": self.body.vacuum.collected,
            "bumps": self.counts["bumps"],
            "frames": self.counts["frames"],
            "flo_seen_fraction": round(self.counts["frames_flo_seen"]
                                       / max(1, self.counts["frames"]), 4),
            "camera_hz": self.config.camera_hz,
        }


__all__ = ["JOH_RADIUS", "Joh", "JohConfig", "JohState", "PileLedger", "pile_from_announcement"]
