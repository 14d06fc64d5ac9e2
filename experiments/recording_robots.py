"""The robots in a Rerun recording: bodies, Flo's sensors, Joh's camera and its vision.

Tracks that `experiments.recording.Recorder` samples and sends (each keeps its samples
in flat buffers with their own time index and sends them as columns, one chunk per
entity): `BodyTrack` (a body's true pose; a parked one only when it moves), `FloTrack`
(Flo's body, odometry, whiskers, brush and wall estimate; entities in the Recorder's
docstring) and `CameraTrack`.

`CameraTrack.of(joh, every)` watches a Joh that has a camera (`robots.joh.Joh`: its
`last_image`, its `state.percept` and its `vision`); the Recorder asks it after a tick
whether a new frame was taken (`fresh`), lets it `sample` the frame (at most one every
`every` ticks) and has it `send` the buffered frames. Its entities, in the frame's pixels
(u right, v down, 320 x 240, lens distortion included, as the vision sees them):

    joh/camera/image        the frame as a JPEG (EncodedImage): grey levels [0, 1] x 255
    joh/camera/free_space   Boxes2D, one per window of the free-space grid that the horizon
                            mask leaves (centres and sizes static), coloured per frame:
                            free green, not free red (the segmentation, before Joh's own
                            opening and the cells it ignores near litter and Flo)
    joh/camera/litter       Points2D: the interest operator's litter detections, labelled
                            with their size on the floor (it runs only near a reported pile)
    joh/camera/flo          Points2D: the ten templates of Flo's pattern where the tracker's
                            Kalman filters put them, labelled 0-9; those matched this frame
                            green, the others (occluded, mismatched) orange; none when Flo
                            is not tracked

Cost: a JPEG of the frame takes ~0.15 ms and ~11 kB (quality 75; the raw frame would be
77 kB), against ~5 ms for rendering and vision; at the default 2 Hz a 600 s hand-off
adds ~13 MB to the file.
"""

from __future__ import annotations

from array import array
from typing import Any

import cv2
import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb

from robots.pose import Pose, to_robot

ROBOT_COLOURS = {
    "flo": (80, 170, 255), "joh": (120, 230, 120), "odometry": (255, 255, 255),
    "brush": (80, 220, 220), "wall_estimate": (255, 230, 0),
}
WALL_SEGMENT_M = 0.6
"""Length of the drawn wall estimate, centred on the foot of the perpendicular."""
JPEG_QUALITY = 75
FREE_RGBA = (60, 210, 60, 110)
OCCUPIED_RGBA = (240, 60, 60, 170)
MATCHED_RGB = (60, 230, 60)
UNMATCHED_RGB = (255, 150, 0)
LITTER_RGB = (255, 230, 0)
"""Joh's camera overlays: free and not-free cells, matched and unmatched templates, litter."""
_STRIP_TYPE = rr.components.LineStrip2DBatch([[(0.0, 0.0), (1.0, 1.0)]]).as_arrow_array().type


def _drive(robot: Any) -> Any:
    """A robot's drive: Flo keeps its body under `.body`; Joh (a body) has it directly."""
    return getattr(robot, "body", robot).drive


def closed_strip(corners: np.ndarray) -> np.ndarray:
    """A polygon's corners (n, 2) with the first repeated: a closed line strip."""
    return np.vstack([corners, corners[:1]])


def lerp(t: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Colours (..., 3) uint8 from `lo` (t <= 0) to `hi` (t >= 1); NaN counts as 0."""
    t = np.clip(np.nan_to_num(t), 0.0, 1.0)[..., None]
    return (lo + t * (hi - lo)).astype(np.uint8)


def _to_world(poses: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Robot-frame points (K, 2), or (T, K, 2) one set per pose, at poses (T, 3): (T, K, 2)."""
    c, s = np.cos(poses[:, 2:3]), np.sin(poses[:, 2:3])
    x, y = local[..., 0], local[..., 1]
    return np.stack([c * x - s * y + poses[:, 0:1], s * x + c * y + poses[:, 1:2]], axis=-1)


def _strips(points: np.ndarray) -> pa.Array:
    """Line strips (S, P, 2), P points each, as the Arrow array LineStrips2D stores.

    Rerun's own conversion walks the strips in Python; an Arrow array of the component's
    type is taken as it is (`rerun._baseclasses.BaseBatch`)."""
    s, p = points.shape[:2]
    flat = pa.array(np.ascontiguousarray(points, dtype=np.float32).reshape(-1))
    inner = pa.FixedSizeListArray.from_arrays(flat, type=_STRIP_TYPE.value_type)
    offsets = pa.array(np.arange(0, s * p + 1, p, dtype=np.int32))
    return pa.ListArray.from_arrays(offsets, inner, type=_STRIP_TYPE)


def flat_rows(buf: array, width: int) -> np.ndarray:
    """The rows (n, width) of a flat float buffer, without copying."""
    return np.frombuffer(buf, dtype=float).reshape(-1, width)


def time_columns(times: Any, ticks: Any) -> list[rr.TimeColumn]:
    """Time columns from numpy arrays (rerun converts a list of durations one by one)."""
    return [rr.TimeColumn("sim_time", duration=np.asarray(times, dtype=float)),
            rr.TimeColumn("tick", sequence=np.asarray(ticks, dtype=np.int64))]


class TimeIndex:
    """Times and ticks of buffered samples, flat (no per-tick Python objects)."""

    def __init__(self) -> None:
        self.times, self.ticks = array("d"), array("q")

    def add(self, t: float, tick: int) -> None:
        self.times.append(t)
        self.ticks.append(tick)

    def __len__(self) -> int:
        return len(self.ticks)

    def take(self) -> list[rr.TimeColumn]:
        """The time columns of the buffered samples; the buffer starts again empty."""
        index = time_columns(self.times, self.ticks)
        self.times, self.ticks = array("d"), array("q")
        return index


class BodyTrack:
    """A robot body: its true pose at every lab sample where it moved (a parked robot
    gives one row)."""

    def __init__(self, name: str, robot: Any) -> None:
        self.name = name
        self.drive = _drive(robot)
        self.radius = float(self.drive.radius)
        self.width = 3
        self.index = TimeIndex()
        self.rows = array("d")  # flat rows: no per-tick Python objects (and no GC work)
        self._last: Any = None

    def log_static(self, rec: rr.RecordingStream) -> None:
        r, colour = self.radius, [ROBOT_COLOURS[self.name]]
        rec.log(f"lab/{self.name}/body",
                rr.Ellipses2D.from_fields(half_sizes=[(r, r)], colors=colour, labels=[self.name]),
                rr.Arrows2D.from_fields(colors=colour), static=True)

    def sample(self, t: float, tick: int) -> None:
        # The pose the drive read from the body after this tick's physics (what the
        # whiskers use): the true pose, without another round trip to pymunk.
        pose = tuple(self.drive.last_pose)
        if pose != self._last:
            self._last = pose
            self.index.add(t, tick)
            self.rows.extend(pose)

    def send(self, rec: rr.RecordingStream) -> None:
        if self.index:
            data, self.rows = flat_rows(self.rows, self.width), array("d")
            self._send(rec, self.index.take(), data)

    def _send(self, rec: rr.RecordingStream, index: list[rr.TimeColumn], data: np.ndarray) -> None:
        poses = data[:, :3]
        heading = 1.6 * self.radius * np.stack([np.cos(poses[:, 2]), np.sin(poses[:, 2])], axis=1)
        rec.send_columns(f"lab/{self.name}/body", index, [
            *rr.Ellipses2D.columns(centers=poses[:, :2]),
            *rr.Arrows2D.columns(origins=poses[:, :2], vectors=heading)])


class FloTrack(BodyTrack):
    """Flo's body and sensors: odometry, whiskers, brush region, wall estimate."""

    def __init__(self, flo: Any) -> None:
        super().__init__("flo", flo)
        self.body = body = flo.body
        origin = Pose(0.0, 0.0, 0.0)
        self.whiskers = np.array([w.segment(origin) for w in body.whiskers.whiskers], dtype=float)
        pose = self.drive.true_pose  # the scoop in Flo's frame, from where it is now
        self.brush = closed_strip(np.array([to_robot(pose, x, y)
                                      for x, y in body.brush.region_polygon()], dtype=float))
        self.width = 6 + len(self.whiskers) + 4

    def log_static(self, rec: rr.RecordingStream) -> None:
        super().log_static(rec)
        rec.log("lab/flo/odometry", rr.Points2D.from_fields(
            radii=[0.02], colors=[ROBOT_COLOURS["odometry"]]), static=True)
        rec.log("lab/flo/brush", rr.LineStrips2D.from_fields(
            colors=[ROBOT_COLOURS["brush"]], radii=[0.005]), static=True)
        rec.log("lab/flo/whiskers", rr.LineStrips2D.from_fields(radii=[0.004]), static=True)
        rec.log("lab/flo/wall_estimate", rr.LineStrips2D.from_fields(radii=[0.008]), static=True)

    def sample(self, t: float, tick: int) -> None:
        b, drive = self.body, self.drive
        est = b.wall.estimate
        self.index.add(t, tick)
        self.rows.extend((*drive.last_pose, *drive.odometry_pose, *b.whiskers.deflections,
                          est.d, est.alpha, est.seen, est.confidence))

    def _send(self, rec: rr.RecordingStream, index: list[rr.TimeColumn], data: np.ndarray) -> None:
        """`data` rows: true pose (3), odometry pose (3), deflections, d, alpha, seen, conf."""
        super()._send(rec, index, data)
        n_w, t, poses = len(self.whiskers), len(data), data[:, :3]
        rec.send_columns("lab/flo/odometry", index, rr.Points2D.columns(positions=data[:, 3:5]))
        rays = _to_world(poses, self.whiskers.reshape(-1, 2)).reshape(t * n_w, 2, 2)
        colours = lerp(data[:, 6:6 + n_w].reshape(-1), np.array([170.0, 170.0, 170.0]),
                       np.array([255.0, 40.0, 40.0]))
        rec.send_columns("lab/flo/whiskers", index, rr.LineStrips2D.columns(
            strips=_strips(rays), colors=colours).partition(np.full(t, n_w)))
        rec.send_columns("lab/flo/brush", index,
                         rr.LineStrips2D.columns(strips=_strips(_to_world(poses, self.brush))))
        seen = data[:, -2] > 0.5
        d, alpha, conf = data[seen, -4], data[seen, -3], data[seen, -1]
        rec.send_columns("lab/flo/wall_estimate", index, self._wall(
            poses[seen], d, alpha, conf).partition(seen.astype(np.int64)))

    @staticmethod
    def _wall(poses: np.ndarray, d: np.ndarray, alpha: np.ndarray,
              conf: np.ndarray) -> rr.ComponentColumnList:
        """The estimated wall {p : n . p = d}, n = (-sin alpha, cos alpha) in Flo's frame
        (robots.wall_model), as a segment in the world; opacity grows with confidence."""
        foot = d[:, None] * np.stack([-np.sin(alpha), np.cos(alpha)], axis=1)
        along = 0.5 * WALL_SEGMENT_M * np.stack([np.cos(alpha), np.sin(alpha)], axis=1)
        world = _to_world(poses, np.stack([foot - along, foot + along], axis=1))
        rgba = np.empty((len(conf), 4), dtype=np.uint8)
        rgba[:, :3] = ROBOT_COLOURS["wall_estimate"]
        rgba[:, 3] = (80 + 175 * np.clip(conf, 0.0, 1.0)).astype(np.uint8)
        return rr.LineStrips2D.columns(strips=_strips(world), colors=rgba)



class CameraTrack:
    """Joh's logged frames: the JPEG, the free cells, litter and template pixels."""

    def __init__(self, joh: Any, every: int) -> None:
        self.joh = joh
        self.every = every
        vision = joh.vision
        self.tracker = vision.tracker
        grid = vision.freespace.grid
        self.shown = ~np.asarray(vision.freespace.masked, dtype=bool).ravel()
        self.centres = grid.centres_full().reshape(-1, 2)[self.shown]
        # windows overlap (16 px every 8 px; the grid's stride is in half-resolution
        # pixels): draw each as its own 8 px share, inset a pixel
        self.half_size = float(grid.stride) - 1.0
        camera = getattr(joh, "camera", None)
        self.size = (int(getattr(camera, "width", 320)), int(getattr(camera, "height_px", 240)))
        self.last: Any = joh.last_image
        self.next_tick = 0
        self.index = TimeIndex()
        self.jpegs: list[bytes] = []
        self.free: list[np.ndarray] = []
        self.litter: list[np.ndarray] = []
        self.litter_labels: list[str] = []
        self.templates: list[np.ndarray] = []
        self.matched: list[np.ndarray] = []

    @classmethod
    def of(cls, robot: Any, every: int) -> CameraTrack | None:
        """A track if `robot` has a camera and the vision this track reads (Joh parked in
        `lab` has neither); None otherwise, so a change there costs the camera view only."""
        needs = {"": ("last_image", "state", "vision"), "vision": ("freespace", "tracker"),
                 "vision.freespace": ("grid", "masked"), "vision.tracker": ("points", "matched")}
        for owner, names in needs.items():
            obj = robot
            for part in filter(None, owner.split(".")):
                obj = getattr(obj, part, None)
            if obj is None or not all(hasattr(obj, n) for n in names):
                return None
        return cls(robot, every)

    def view(self) -> rrb.Spatial2DView:
        w, h = self.size
        return rrb.Spatial2DView(name="Joh's camera", origin="joh/camera",
                                 visual_bounds=rrb.VisualBounds2D(x_range=[0, w],
                                                                  y_range=[0, h]))

    def log_static(self, rec: rr.RecordingStream) -> None:
        rec.log("joh/camera/free_space", rr.Boxes2D.from_fields(
            centers=self.centres, half_sizes=np.full((len(self.centres), 2), self.half_size),
            radii=[0.5]), static=True)
        rec.log("joh/camera/litter", rr.Points2D.from_fields(
            radii=[4.0], colors=[LITTER_RGB], show_labels=True), static=True)
        rec.log("joh/camera/flo", rr.Points2D.from_fields(
            radii=[2.5], labels=[str(i) for i in range(10)], show_labels=True), static=True)

    def fresh(self) -> bool:
        """Joh took a frame since the last look (its image is a new array each frame)."""
        return self.joh.last_image is not self.last

    def sample(self, t: float, tick: int) -> None:
        """Buffer the new frame if `every` ticks have passed since the last one logged."""
        image = self.last = self.joh.last_image
        percept = getattr(self.joh.state, "percept", None)
        if tick < self.next_tick or image is None or percept is None:
            return
        self.next_tick = tick + self.every
        grey = cv2.convertScaleAbs(image, alpha=255.0)
        ok, jpeg = cv2.imencode(".jpg", grey, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
        if not ok:
            return
        self.index.add(t, tick)
        self.jpegs.append(jpeg.tobytes())
        self.free.append(np.asarray(percept.segmentation.free, dtype=bool).ravel()[self.shown])
        dets = list(percept.litter)
        self.litter.append(np.array([d.pixel for d in dets], dtype=float).reshape(-1, 2))
        self.litter_labels += [f"{100 * d.size_m:.0f} cm" for d in dets]
        tracker = self.tracker
        points = np.asarray(tracker.points(), dtype=float).reshape(-1, 2)
        self.templates.append(points)
        self.matched.append(np.asarray(tracker.matched, dtype=bool)[:len(points)])

    def send(self, rec: rr.RecordingStream) -> None:
        """The buffered frames as columns, one chunk per entity."""
        n = len(self.jpegs)
        if not n:
            return
        index = self.index.take()
        rec.send_columns("joh/camera/image", index, rr.EncodedImage.columns(
            blob=self.jpegs, media_type=["image/jpeg"] * n))
        rgba = np.where(np.concatenate(self.free)[:, None], np.array(FREE_RGBA, np.uint8),
                        np.array(OCCUPIED_RGBA, np.uint8))
        rec.send_columns("joh/camera/free_space", index, rr.Boxes2D.columns(
            colors=rgba).partition(np.full(n, len(self.centres))))
        rec.send_columns("joh/camera/litter", index, rr.Points2D.columns(
            positions=np.concatenate(self.litter), labels=self.litter_labels).partition(
            [len(p) for p in self.litter]))
        matched = np.concatenate(self.matched)
        colours = np.where(matched[:, None], np.array(MATCHED_RGB, np.uint8),
                           np.array(UNMATCHED_RGB, np.uint8))
        rec.send_columns("joh/camera/flo", index, rr.Points2D.columns(
            positions=np.concatenate(self.templates), colors=colours).partition(
            [len(p) for p in self.templates]))
        self.jpegs, self.free, self.litter, self.litter_labels = [], [], [], []
        self.templates, self.matched = [], []
