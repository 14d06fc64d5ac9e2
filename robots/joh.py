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
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pymunk

from abba.trace import EventTrace
from robots.bodies import JOH_RADIUS, make_joh_body
from robots.controller import NetworkController, behaviour_summary
from robots.drive import DriveNoise
from robots.joh_behaviours import joh_behaviours
from robots.networks import NETWORK_FILES, load_network
from robots.radio import Message, Radio
from robots.raycast import RayCaster
from robots.settings import settings_from_mapping
from vision import CameraModel, Percept, Renderer, SceneBuilder, Vision
from vision.camera import relative
from vision.jit import kernel
from world.lighting import light_level
from world.physics import ALL_CATEGORIES, CAT_LITTER, CAT_ROBOT, shape_filter

Pose3 = tuple[float, float, float]
_NO_POINTS = np.zeros((0, 2))
_CLEAR_HEADINGS = np.linspace(-1.5, 1.5, 31).tolist()
"""The headings (rad, from Joh's) `Joh.steer_clear` may choose from."""


def open_cells(occupied: np.ndarray) -> np.ndarray:
    """The opening of a grid of occupied cells (uint8, 1 occupied) by a 2 x 2 square: the
    cells of every 2 x 2 block of the grid that is all occupied, so lone cells and lines
    one cell wide go and larger obstacles stay where they are (`_opening`)."""
    return _opening(np.asarray(occupied) != 0).astype(np.uint8)


@kernel
def _opening(occupied: np.ndarray) -> np.ndarray:
    """`open_cells` on a boolean grid, compiled: each block's lower-right corner marked
    where the block is all occupied (an erosion), then every cell of a marked block kept
    (a dilation the other way). OpenCV's `morphologyEx(MORPH_OPEN)` with an even square
    does not mirror the anchor for the dilation, which moves what it keeps a cell down
    and right."""
    rows, cols = occupied.shape
    o = occupied
    full = np.zeros((rows + 1, cols + 1), np.bool_)   # full[i, j]: block (i-1..i, j-1..j)
    for i in range(1, rows):
        for j in range(1, cols):
            full[i, j] = o[i - 1, j - 1] & o[i - 1, j] & o[i, j - 1] & o[i, j]
    out = np.empty((rows, cols), np.bool_)
    for i in range(rows):
        for j in range(cols):
            out[i, j] = full[i, j] | full[i + 1, j] | full[i, j + 1] | full[i + 1, j + 1]
    return out


@kernel
def _free_cells(free: np.ndarray, masked: np.ndarray, cell_x: np.ndarray,
                cell_y: np.ndarray, litter: np.ndarray, litter_r2: float,
                contacts: np.ndarray, contact_r2: float, flo: np.ndarray, flo_r2: float,
                members: np.ndarray, starts: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """`Joh._free_space`'s cells, compiled: the free-space grid's cells (flat) free after
    the opening of the occupied ones (neither free nor masked), then free within
    sqrt(`litter_r2`) of a point of `litter` (k, 2), not free within sqrt(`contact_r2`)
    of one of `contacts`, free within sqrt(`flo_r2`) of `flo` (0 or 1 points; all in the
    camera frame, as the cells' floor points `cell_x`, `cell_y`); and, in `counts`, how
    many cells of each set (set s: `members[starts[s]:starts[s + 1]]`) are free. The
    squared distances are numpy's (dx * dx + dy * dy, the least over the points), so
    the cells are those of the numpy form."""
    out = ~_opening(~(free | masked)).ravel()
    _near(out, cell_x, cell_y, litter, litter_r2, True)
    _near(out, cell_x, cell_y, contacts, contact_r2, False)
    _near(out, cell_x, cell_y, flo, flo_r2, True)
    for s in range(len(starts) - 1):
        total = 0
        for k in range(starts[s], starts[s + 1]):
            total += out[members[k]]
        counts[s] = total
    return out


@kernel
def _near(cells: np.ndarray, cell_x: np.ndarray, cell_y: np.ndarray, points: np.ndarray,
          r2: float, value: bool) -> None:
    """Set `cells` to `value` where the nearest of `points` (k, 2) is within sqrt(`r2`)
    of the cell's floor point (none: nothing changes)."""
    if points.shape[0] == 0:
        return
    for c in range(cells.shape[0]):
        best = np.inf
        for k in range(points.shape[0]):
            dx, dy = cell_x[c] - points[k, 0], cell_y[c] - points[k, 1]
            d2 = dx * dx + dy * dy
            if d2 < best or d2 != d2:      # numpy's least: a NaN wins
                best = d2
        # numpy's comparisons, NaN included: `cells |= d2 <= r2`, `cells &= d2 > r2`
        if value:
            if best <= r2:
                cells[c] = True
        elif not best > r2:
            cells[c] = False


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
    """The floor strip ahead (camera frame) whose free-space cells say whether the way
    ahead is free."""
    steer_max_rad: float = 0.45
    steer_directions: int = 13
    """Steering corridors (the strip's size) along this many directions across the
    view: GoToPile and a far ServoLitter drive along the free one nearest the goal."""
    free_needed: float = 0.8
    """TrackFlo drives forward only while at least this share of the strip is free."""
    free_on: float = 0.93
    """A corridor is free when at least this share of its cells is (litter lying about
    spoils a cell or two, and the opening in `_free_space` drops those; a book, flat and
    small, covers a fifth of a corridor: at 0.8 Joh drove into it)."""
    detour_m: float = 0.4
    """AvoidObstacle, once a corridor is free, drives along it this far before handing
    back (turning back to the goal at once would face the obstacle again)."""
    flo_ignore_m: float = 0.35
    """Cells this close to Flo's tracked position count as free: Flo is what TrackFlo
    keeps its distance from, not an obstacle to turn away from."""
    litter_ignore_m: float = 0.15
    litter_small_m: float = 0.15
    """Cells this close to a litter detection smaller than `litter_small_m` count as free
    (litter is not an obstacle; a book, litter-coloured but bigger, is)."""
    contact_block_m: float = 0.2
    """Cells this close to where a bump met something count as not free."""
    contact_memory_s: float = 60.0
    """What a bump met with no pile to go to (a book, below the view, met while
    wandering) is remembered this long, or until a pile is reported; without it Joh
    drove into the same book every 6 s for a minute."""
    track_near_m: float = 0.9
    track_far_m: float = 2.1
    """TrackFlo keeps Flo between these distances (m, from Joh's centre), turning on the
    spot in between: Joh stays out in the room, from where it sees Flo go round the
    walls, instead of chasing it into corners."""
    look_within_m: float = 2.0
    """The interest operator runs only this close to the reported pile."""
    near_pile_m: float = 1.0
    """GoToPile stops this far from the reported pile, so the pile is in view."""
    pile_match_m: float = 0.2
    """LitterSeen: a detection within this of the reported pile (the reported place is
    good to a few cm when Flo was tracked well; other litter lies nearer walls)."""
    litter_gate_m: float = 0.1
    """Once a pile is located, only detections this close to it (and within
    `pile_match_m` of the reported place) update it: others nearby are other litter, and
    following them would lead Joh off the pile (a pile in full view moves 1-2 cm from
    frame to frame; with 0.25 m Joh once took a stray particle 0.16 m off for the pile,
    and vacuumed 0.25 m from it)."""
    litter_partial_m: float = 0.7
    """A located pile is not updated from detections nearer than this ahead of the
    camera: the frame's bottom edge (0.45 m ahead) cuts such a pile, and its detection's
    centroid slides off it. Joh drives the last stretch to the estimate from farther
    out, by odometry."""
    clean_hold_s: float = 2.0
    goto_timeout_s: float = 60.0
    search_timeout_s: float = 6.0
    """Then Joh servos onto the reported place itself, blind (the pile may lie where the
    interest operator cannot single it out, against a wall or furniture)."""
    servo_timeout_s: float = 25.0
    servo_steer_m: float = 0.8
    servo_straight_m: float = 0.35
    """Farther than `servo_steer_m` from the litter (or than `servo_straight_m`, after a
    bump on the way), ServoLitter steers round obstacles."""
    vacuum_s: float = 7.0
    look_back_m: float = 0.8
    """After the circle Vacuum backs this far off the pile (the vacuum on) and turns to
    it: what is left of it (a heap's tail beyond the nozzle's reach, up to 0.2 m from
    the pile) is then at least 0.5 m ahead of the camera (0.1 m ahead of Joh's centre),
    past the 0.45 m the frame's bottom edge leaves blind."""
    looks_back: int = 2
    """How often, at most, Vacuum goes back for what it left of one pile."""
    probe_m: float = 0.12
    """On the pile, ServoLitter creeps `probe_m` on: a bump there means the pile lies
    against a wall or furniture (Flo dumps against what it meets), too near for the
    vacuum, which works only with Joh's centre 0.3 m from them."""
    reject_within_m: float = 0.35
    against_backoff_m: float = 0.115
    """From the bump (Joh's centre 0.2 m from the obstacle) back to 0.315 m: just past the
    vacuum's 0.3 m clearance, so the nozzle (0.12 m) reaches 0.195 m from it."""
    backoff_m: float = 0.20
    backoff_turn_rad: float = math.radians(70.0)
    wander_hop_m: float = 0.6
    flo_speed_mps: float = 0.15
    flo_lead_max_m: float = 1.0
    flo_forget_s: float = 60.0
    """Wander looks where Flo should be: where it was last seen, moved on along its heading
    at `flo_speed_mps` (Flo sweeps at ~0.15-0.2 m/s) by at most `flo_lead_max_m`, for
    `flo_forget_s` after it was last seen."""
    home_m: float = 0.4
    """Wander goes back to within this of the watch post (Joh's start)."""
    flo_bump_s: float = 3.0
    flo_bump_m: float = 0.4
    """A bump within `flo_bump_s` of seeing Flo, where Flo's centre was seen (or should be
    by now) within `flo_bump_m` of the point the bump met, met Flo: neither a wall the
    pile lies against nor a book (from close up Flo is below the view)."""

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> JohConfig:
        return settings_from_mapping(cls, values, "Joh")


@dataclass
class JohState:
    """Joh's internal state that FDs read (FDs may read the state of CMs: paper 3.1)."""

    percept: Percept | None = None
    looking_back: bool = False
    """Vacuum has backed off the pile and looks for what it left (the interest operator
    runs although Joh is on the pile)."""
    looks_back: int = 0
    """How often Vacuum looked back at this target and went for what was left."""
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
    corridor_free: np.ndarray = field(default_factory=lambda: np.ones(1))
    """Free share of each steering corridor in the last frame."""
    free_cells: np.ndarray | None = None
    """Which cells of the last frame's free-space grid were free (flat; None before
    the first frame)."""
    open_dirs: list[float] = field(default_factory=list)
    """Directions (rad, from the last frame's heading) of the corridors open to drive."""
    wants_forward: bool = False
    want_heading: float = 0.0
    """The running behaviour means to drive on, towards this heading (odometry frame; set
    by the behaviours through `drive_on`)."""
    blocked: bool = False
    """Blocked, latched: Joh means to drive on and no corridor near the way it wants is
    free; AvoidObstacle clears it once it has gone round."""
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
    home: tuple[float, float] = (0.0, 0.0)
    """The watch post: where Joh started (odometry frame)."""
    obstacle: tuple[float, float] | None = None
    """Where the bump met the wall or furniture the pile lies against (odometry frame)."""
    contacts: list[tuple[float, float]] = field(default_factory=list)
    """Where bumps met something on the way to the current pile or, with none, in the
    last `contact_memory_s` (odometry frame)."""
    contact_times: list[float] = field(default_factory=list)
    """When each of `contacts` was met."""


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


VACUUMED_SHARE = 0.8
"""A pile is vacuumed when Joh took this share of its particles while it was the target."""


@dataclass
class PileLedger:
    """Ground truth of the announced piles, for the summary (never read by behaviours):
    for each dump_done sent (heard or lost on the way), whether Joh saw Flo, whether it
    located the pile, the ids of the pile's particles (those the dump left, from the
    message's ground truth; else those within `radius` of the true pile) and those Joh
    took while the pile was its target."""

    radius: float = 0.2
    piles: list[dict[str, Any]] = field(default_factory=list)

    def note(self, world, true_point: tuple[float, float], seen: bool, t: float,
             ids: list[int] | None = None, received: bool = True) -> None:
        if ids is None:
            pos = world.litter_positions()
            near = np.hypot(pos[:, 0] - true_point[0], pos[:, 1] - true_point[1]) \
                <= self.radius if len(pos) else np.zeros(0, dtype=bool)
            ids = world.litter_ids()[near].tolist()
        self.piles.append({"t": round(t, 3), "seen": seen, "received": received,
                           "located": False,
                           "point": (round(true_point[0], 3), round(true_point[1], 3)),
                           "ids": [int(i) for i in ids], "taken": []})

    def took(self, index: int, ids: list[int]) -> None:
        """Joh's vacuum took `ids` while pile `index` was its target."""
        if 0 <= index < len(self.piles):
            pile = self.piles[index]
            own = set(pile["ids"])
            pile["taken"].extend(i for i in ids if i in own)

    def vacuumed(self, share: float = VACUUMED_SHARE) -> list[bool]:
        """Per pile: Joh took at least `share` of its particles (and at least one) while
        it was the target."""
        return [bool(p["ids"]) and len(p["taken"]) >= share * len(p["ids"])
                for p in self.piles]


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
        if radio is not None:
            radio.keep_lost = True            # for the ledger (`note_lost`)
        self.flo_pose = flo_pose
        self.trace = trace
        self.dt = dt
        self.t = 0.0
        self.odometry_distance = 0.0
        self.state = JohState(home=(float(pose[0]), float(pose[1])))
        self.ledger = PileLedger()
        self._heard_dumps: set[int] = set()
        """The numbers of the dumps whose dump_done Joh heard (it acts on the first copy)."""
        self.counts = {"announcements": 0, "received_while_seen": 0, "piles_located": 0,
                       "frames": 0, "frames_flo_seen": 0, "bumps": 0}
        mount = self.body.camera
        self.camera = CameraModel(fov=mount.fov, height=mount.height, tilt=mount.tilt)
        self.frame_every = max(1, int(round(1.0 / (c.camera_hz * dt))))
        latency = radio.params.latency_s if radio is not None else 0.0
        self._sightings: deque[tuple[float, Pose3, Pose3]] = deque(maxlen=2 + math.ceil(
            (latency + c.seen_hold_s) / (self.frame_every * dt)))
        """The last frames that tracked Flo: (time, camera odometry pose, Flo relative to
        the camera), so that an announcement is put where Flo was when it was sent."""
        self._flo_truth: deque[tuple[float, Pose3 | None]] = deque(
            maxlen=2 + math.ceil(latency / dt))
        """Flo's true pose, tick by tick over the radio's latency (for the ledger only)."""
        self.vision = Vision(self.camera, vision_rng, frame_dt=self.frame_every * dt)
        self.renderer = Renderer(self.camera, tuple(world.scenario.size), vision_rng)
        self.scenes = SceneBuilder(world)
        self._litter_box = RayCaster(pymunk.ShapeFilter(mask=CAT_LITTER))
        """Box queries for the litter about the vacuum (`_vacuum`)."""
        self._ahead = self._ahead_cells()
        self._strip_cells = [float(np.count_nonzero(m)) for m in self._ahead]
        # the cells of each corridor, then of the strip and its halves, as one list
        sets = [*self._corridors, *self._ahead]
        self._set_members = np.concatenate([np.flatnonzero(m) for m in sets]).astype(np.int64)
        self._set_starts = np.cumsum([0, *(np.count_nonzero(m) for m in sets)]).astype(np.int64)
        masked = self.vision.freespace.masked
        _free_cells(~masked, masked, self._cell_x, self._cell_y, _NO_POINTS, 0.0, _NO_POINTS,
                    0.0, _NO_POINTS, 0.0, self._set_members, self._set_starts,
                    np.empty(len(sets), np.int64))   # compiled (or loaded) now, not mid-episode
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
        self._cell_x, self._cell_y = np.ascontiguousarray(x), np.ascontiguousarray(y)
        # corridors Joh's width wide along directions across the view, for steering
        usable = ok & ~self.vision.freespace.masked.ravel()
        self._dirs = np.linspace(-c.steer_max_rad, c.steer_max_rad, c.steer_directions)
        cs, sn = np.cos(self._dirs)[:, None], np.sin(self._dirs)[:, None]
        along = x[None, :] * cs + y[None, :] * sn
        across = -x[None, :] * sn + y[None, :] * cs
        corridors = usable[None, :] & (along >= c.ahead_near_m) & (along <= c.ahead_far_m) \
            & (np.abs(across) <= c.ahead_half_width_m)
        self._corridors = corridors
        self._corridor_cells = np.maximum(corridors.sum(axis=1), 1).astype(np.float32)
        return strip, strip & (y > 0), strip & (y <= 0)

    def _turned(self) -> float:
        """How far (rad) Joh has turned since the last frame."""
        return math.remainder(self.odometry_pose()[2] - self.state.frame_pose[2], 2 * math.pi)

    def in_view(self, bearing: float) -> bool:
        """Whether a goal at `bearing` (rad, from Joh's heading) lies within the steering
        corridors of the last frame."""
        return abs(bearing + self._turned()) <= self.config.steer_max_rad

    def steer(self, bearing: float) -> float | None:
        """A heading to drive on towards a goal at `bearing` (rad, from Joh's heading):
        the goal's own when it is out of view (`in_view`: turn to it first), else the
        open corridor (`JohState.open_dirs`, from the last frame) nearest to it; None
        when none is."""
        if not self.in_view(bearing):
            return bearing
        if not self.state.open_dirs:
            return None
        turned = self._turned()
        b = bearing + turned                 # the goal's bearing from the frame's heading
        return min(self.state.open_dirs, key=lambda d: abs(d - b)) - turned

    def _forget_old_contacts(self) -> None:
        """Drop what bumps met more than `contact_memory_s` ago while Joh had no pile
        to go to (the way to a pile keeps its own until the pile is done)."""
        s = self.state
        if s.target is not None or not s.contacts:
            return
        since = self.t - self.config.contact_memory_s
        kept = [i for i, t in enumerate(s.contact_times) if t >= since]
        if len(kept) < len(s.contacts):
            s.contacts = [s.contacts[i] for i in kept]
            s.contact_times = [s.contact_times[i] for i in kept]

    def _open_corridors(self, pose: Pose3) -> None:
        """The corridors free in this frame and clear of what bumped Joh on the way (from
        close up, below the view, it would not be seen), as directions from the camera's
        heading: what `steer` chooses from until the next frame."""
        c, s = self.config, self.state
        ok = s.corridor_free >= c.free_on
        if s.contacts:
            local = relative(pose, np.array(s.contacts))
            cs, sn = np.cos(self._dirs)[:, None], np.sin(self._dirs)[:, None]
            along = local[None, :, 0] * cs + local[None, :, 1] * sn
            across = -local[None, :, 0] * sn + local[None, :, 1] * cs
            hit = (along > 0.0) & (along < c.ahead_far_m) \
                & (np.abs(across) < c.ahead_half_width_m + 0.5 * c.contact_block_m)
            ok &= ~hit.any(axis=1)
        s.open_dirs = self._dirs[ok].tolist()

    def steer_clear(self, bearing: float, reach: float) -> float | None:
        """Near the pile, where walls and furniture fill the view and free space says
        little: the goal's own heading (`bearing`, rad from Joh's heading) unless a bump
        on the way to this pile met something that way within `reach`; then the heading
        nearest to it that passes what was met; None if none does."""
        s = self.state
        if not s.contacts:
            return bearing
        x, y, th = self.odometry_pose()
        local = relative((x, y, th), np.array(s.contacts))
        half = JOH_RADIUS + 0.5 * self.config.contact_block_m
        # what was met is remembered, not seen: any heading will do, in view or not
        for h in sorted([bearing, *_CLEAR_HEADINGS], key=lambda d: abs(d - bearing)):
            along = local[:, 0] * math.cos(h) + local[:, 1] * math.sin(h)
            across = -local[:, 0] * math.sin(h) + local[:, 1] * math.cos(h)
            if not ((along > 0.0) & (along < reach) & (np.abs(across) < half)).any():
                return h
        return None

    def flo_at_bump(self, bearing: float) -> bool:
        """The bump (at `bearing`, rad from Joh's heading) met Flo: Flo was seen within
        `flo_bump_s`, and where it was seen or should be by now lies within `flo_bump_m`
        of the point the bump met (odometry frame)."""
        s, c = self.state, self.config
        if s.flo_odometry is None or self.t - s.flo_seen_t > c.flo_bump_s:
            return False
        x, y, th = self.odometry_pose()
        r = self.body.drive.radius
        hit = (x + r * math.cos(th + bearing), y + r * math.sin(th + bearing))
        places = [s.flo_odometry, self.flo_expected()]
        return any(p is not None and math.hypot(p[0] - hit[0], p[1] - hit[1]) <= c.flo_bump_m
                   for p in places)

    # ---- poses
    def odometry_pose(self) -> Pose3:
        p = self.body.drive.odometry_pose
        return (p.x, p.y, p.theta)

    def camera_odometry_pose(self) -> Pose3:
        x, y, th = self.odometry_pose()
        f = self.body.camera.forward
        return (x + f * math.cos(th), y + f * math.sin(th), th)

    def flo_expected(self) -> tuple[float, float] | None:
        """Where Flo should be by now (odometry frame): where it was last seen, moved on
        along its tracked heading at about its sweeping speed (at most
        `flo_lead_max_m`); None if Flo was never seen or not for `flo_forget_s`."""
        s, c = self.state, self.config
        if s.flo_odometry is None or s.flo is None or self.t - s.flo_seen_t > c.flo_forget_s:
            return None
        heading = s.flo[2] + s.flo_frame_pose[2]
        lead = min(c.flo_speed_mps * (self.t - s.flo_seen_t), c.flo_lead_max_m)
        x, y = s.flo_odometry
        return x + lead * math.cos(heading), y + lead * math.sin(heading)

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
            self._flo_truth.append((t, self.flo_pose()))
            for message in self.radio.receive(t):
                self.hear(message)
            for message in self.radio.lost_by(t):
                self.note_lost(message)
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
        # the camera's motion since the last frame, in that frame's axes
        c, s = math.cos(pth), math.sin(pth)
        ex, ey = pose[0] - px, pose[1] - py
        d = (c * ex + s * ey, -s * ex + c * ey)
        dth = math.remainder(pose[2] - pth, 2 * math.pi)
        # the pipeline of `Vision.process`, with the interest operator only when there is
        # a pile to look for (it is a fifth of a frame's cost)
        vision = self.vision
        seg = vision.freespace.segment(image)
        litter = vision.interest.detect(seg, vision.freespace.threshold, pose) \
            if self._looking_for_litter() else []
        vision.tracker.ego_motion(float(d[0]), float(d[1]), dth)
        flo = vision.tracker.update(image, seg.brightness)
        if flo is not None and litter:      # a piece of Flo's pattern is not litter
            litter = vision.interest.off_flo(litter, (flo.x, flo.y))
        percept = Percept(seg, litter, flo)
        state.percept, state.frame_pose, self.last_image = percept, pose, image
        self.counts["frames"] += 1
        if percept.flo is not None:
            f = percept.flo
            state.flo, state.flo_seen_t, state.flo_frame_pose = (f.x, f.y, f.heading), \
                self.t, pose
            self._sightings.append((self.t, pose, state.flo))
            self.counts["frames_flo_seen"] += 1
            fx, fy = pose[0] + math.cos(pose[2]) * f.x - math.sin(pose[2]) * f.y, \
                pose[1] + math.sin(pose[2]) * f.x + math.cos(pose[2]) * f.y
            state.flo_odometry = (fx, fy)
        self._forget_old_contacts()
        self._free_space(percept)
        self._open_corridors(pose)
        self._litter(percept)

    def _looking_for_litter(self) -> bool:
        """A pile is the target, Joh is not on it yet and it is close enough to be seen
        (the interest operator is a fifth of a frame's cost)."""
        s = self.state
        if s.looking_back:
            return True
        if s.target is None or s.on_pile:
            return False
        x, y, _ = self.odometry_pose()
        return s.near or math.hypot(s.target[0] - x, s.target[1] - y) <= self.config.look_within_m

    def _free_space(self, percept: Percept) -> None:
        """The way ahead from the free-space grid (litter and Flo count as free)."""
        seg, state, c = percept.segmentation, self.state, self.config
        # a lone litter particle spoils a window or two; an obstacle many: an opening of
        # the occupied cells keeps only the latter (all in one compiled call, `_free_cells`)
        small = [d.local for d in percept.litter if d.size_m < c.litter_small_m]
        litter = np.array(small) if small else _NO_POINTS
        # what bumped Joh stays an obstacle, however litter-like it looks
        contacts = relative(state.frame_pose, np.array(state.contacts)) if state.contacts \
            else _NO_POINTS
        f = percept.flo
        flo = np.array([[f.x, f.y]]) if f is not None else _NO_POINTS
        counts = np.empty(len(self._set_starts) - 1, np.int64)
        state.free_cells = _free_cells(seg.free, seg.masked, self._cell_x, self._cell_y,
                                       litter, c.litter_ignore_m ** 2, contacts,
                                       c.contact_block_m ** 2, flo, c.flo_ignore_m ** 2,
                                       self._set_members, self._set_starts, counts)
        n = len(self._dirs)
        state.corridor_free = counts[:n].astype(np.float32) / self._corridor_cells
        # the strip's free share and its halves' (an empty one reads free)
        state.free_ahead, state.free_left, state.free_right = [
            n_free / cells if cells > 0 else 1.0
            for n_free, cells in zip(counts[n:].tolist(), self._strip_cells, strict=True)]

    def free_ahead_within(self, reach_m: float) -> float:
        """The free share of the last frame's strip ahead (`JohState.free_ahead`) over
        its cells at most `reach_m` ahead of the camera: what lies beyond a goal that
        near does not stand in the way. 1.0 when no cell is that near."""
        s = self.state
        if s.free_cells is None:
            return s.free_ahead
        cells = self._ahead[0] & (self._cell_floor[:, 0] <= reach_m)
        n = int(np.count_nonzero(cells))
        return 1.0 if n == 0 else int(np.count_nonzero(s.free_cells[cells])) / n

    def _litter(self, percept: Percept) -> None:
        """Keep the litter being servoed on up to date: the detection nearest to it within
        `litter_gate_m` and at least `litter_partial_m` ahead (or, at first, the one
        nearest the reported pile within `pile_match_m`)."""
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
            if state.litter is not None and det.local[0] < c.litter_partial_m:
                continue                   # cut by the frame's edge: its centroid slides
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
        dump = message.payload.get("dump")
        if dump is not None:
            if dump in self._heard_dumps:
                return                     # a later copy of an announcement heard
            self._heard_dumps.add(dump)
        self.counts["announcements"] += 1
        # the offset is from where Flo was when it sent the message: the radio's latency
        # later it has moved on, so Flo is taken from the frame nearest the sending
        sighting = self._sighting_at(message.sent_s)
        index = self._note_pile(message, received=True)
        if sighting is None:
            self.trace.record(self.t, "joh", "announcement", seen=False)
            return
        self.counts["received_while_seen"] += 1
        offset = (float(message.payload["dx"]), float(message.payload["dy"]))
        _, frame_pose, flo = sighting
        point = pile_from_announcement(frame_pose, flo, offset)
        self.trace.record(self.t, "joh", "announcement", seen=True, x=round(point[0], 3),
                          y=round(point[1], 3))
        if state.target is None:
            self.set_target(point, index)
        else:
            state.queue.append((point, index))

    def note_lost(self, message: Message) -> None:
        """Ground truth only: a dump_done the radio lost, at the time it would have
        arrived (Joh itself never knows of it). A dump sent in copies is lost when its
        last copy is and none was heard (seen, then, as at that copy's sending)."""
        if message.kind != "dump_done":
            return
        payload = message.payload
        dump = payload.get("dump")
        if dump is not None and (dump in self._heard_dumps
                                 or payload.get("copy", 0) < payload.get("copies", 1) - 1):
            return
        self._note_pile(message, received=False)

    def _note_pile(self, message: Message, received: bool) -> int:
        """The ledger's entry for a dump_done, and its index (-1: none, without Flo's
        true pose): seen when a frame tracked Flo within `seen_hold_s` of the sending,
        the true pile where the offset puts it from Flo's true pose at the sending."""
        true_flo = self._true_flo_at(message.sent_s)
        if true_flo is None:
            return -1
        offset = (float(message.payload["dx"]), float(message.payload["dy"]))
        point = pile_from_announcement(true_flo, (0.0, 0.0, 0.0), offset)
        self.ledger.note(self.world, point, self._sighting_at(message.sent_s) is not None,
                         self.t, message.truth.get("ids"), received)
        return len(self.ledger.piles) - 1

    def _sighting_at(self, t: float) -> tuple[float, Pose3, Pose3] | None:
        """The frame that tracked Flo nearest to time `t` (the later of two as near), if
        one lies within `seen_hold_s` of it."""
        best = None
        for sighting in self._sightings:
            gap = abs(sighting[0] - t)
            if gap <= self.config.seen_hold_s and (best is None or gap <= abs(best[0] - t)):
                best = sighting
        return best

    def _true_flo_at(self, t: float) -> Pose3 | None:
        """Flo's true pose at time `t` (the last tick at or before it), for the ledger."""
        at = None
        for when, pose in self._flo_truth:
            if when <= t + 1e-9 or at is None:
                at = pose
        return at if self._flo_truth else self.flo_pose()

    def set_target(self, point: tuple[float, float], index: int) -> None:
        s = self.state
        s.target, s.target_index = point, index
        s.looks_back = 0
        s.near, s.litter, s.on_pile, s.against = False, None, False, False
        s.obstacle = None
        s.contacts, s.contact_times = [], []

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
        # the clearance check costs a distance query: only when litter is under Joh; and
        # reading every particle's position costs more than a box query for those that
        # can be (a particle within reach has its centre, so its box, in the square about
        # the vacuum), tested as numpy tested them all
        x, y = vac.body.position
        r2 = vac.radius ** 2
        for shape in self._litter_box.shapes_in_square(self.space, x, y, vac.radius):
            px, py = shape.body.position
            dx, dy = px - x, py - y
            if dx * dx + dy * dy <= r2:
                break
        else:
            return
        ids = vac.collect(self.world.litter_positions(), self.world.distance_to_obstacles,
                          self.world.litter_ids())
        if ids:
            self.world.collect(ids)
            self.ledger.took(self.state.target_index, ids)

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
        if not s.wants_forward or s.near:
            s.blocked = False     # nothing to go round (near the pile, piles lie by walls)
        elif not s.blocked:
            bearing = math.remainder(s.want_heading - self.odometry_pose()[2], 2 * math.pi)
            s.blocked = self.steer(bearing) is None
        return {"Blocked": 1.0 if s.blocked else 0.0, "FloSeen": 1.0 if seen else 0.0,
                "Bumped": 1.0 if s.bumped else 0.0,
                "PileReported": 1.0 if s.target is not None else 0.0,
                "NearPile": 1.0 if s.near else 0.0,
                "LitterSeen": 1.0 if s.litter is not None else 0.0,
                "OnPile": 1.0 if s.on_pile else 0.0,
                "Clean": 1.0 if self.t - s.last_clean_t <= c.clean_hold_s else 0.0}

    # ---- summary
    def summary(self, piles_announced: int) -> dict[str, Any]:
        ctl, drive = self.controller, self.body.drive
        piles = self.ledger.piles
        vacuumed = self.ledger.vacuumed()
        seen = [p for p, v in zip(piles, vacuumed, strict=True) if p["seen"]]
        return {
            **behaviour_summary(ctl, drive),
            "piles_announced": piles_announced,
            "announcements_received": self.counts["announcements"],
            "announced_while_seen": len(seen),
            "received_while_seen": self.counts["received_while_seen"],
            "piles_located": self.counts["piles_located"],
            "piles_vacuumed": sum(v for p, v in zip(piles, vacuumed, strict=True) if p["seen"]),
            "piles_vacuumed_any": sum(vacuumed),
            "vacuumed_share": VACUUMED_SHARE,
            "seen_pile_particles": sum(len(p["ids"]) for p in seen),
            "seen_pile_particles_taken": sum(len(p["taken"]) for p in seen),
            "empty_piles_while_seen": sum(1 for p in seen if not p["ids"]),
            "vacuumed_particles": self.body.vacuum.collected,
            "bumps": self.counts["bumps"],
            "frames": self.counts["frames"],
            "flo_seen_fraction": round(self.counts["frames_flo_seen"]
                                       / max(1, self.counts["frames"]), 4),
            "camera_hz": self.config.camera_hz,
        }


__all__ = ["JOH_RADIUS", "VACUUMED_SHARE", "Joh", "JohConfig", "JohState", "PileLedger",
           "pile_from_announcement"]
