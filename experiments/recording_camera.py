"""Joh's camera in a Rerun recording: the frame and what Joh's vision made of it.

`CameraTrack.of(joh, every)` watches a Joh that has a camera (`robots.joh.Joh`: its
`last_image`, its `state.percept` and its `vision`); `experiments.recording.Recorder`
asks it after a tick whether a new frame was taken (`fresh`), lets it `sample` the frame
at most once every `every` ticks, and has it `send` the buffered frames as columns.

Entities, in the frame's pixels (u right, v down, 320 x 240, lens distortion included,
as the vision sees them; FD = feature detector):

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

Cost: a JPEG of the frame takes ~0.15 ms and ~11 kB (quality 75), against ~5 ms for
rendering and vision; everything is buffered and sent with the other columns.
"""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np
import rerun as rr
import rerun.blueprint as rrb

JPEG_QUALITY = 75
FREE_RGBA = (60, 210, 60, 110)
OCCUPIED_RGBA = (240, 60, 60, 170)
MATCHED_RGB = (60, 230, 60)
UNMATCHED_RGB = (255, 150, 0)
LITTER_RGB = (255, 230, 0)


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
        # windows overlap (16 px every 8 px): draw each as its 8 px share, inset a pixel
        self.half_size = float(grid.stride) - 1.0
        camera = getattr(joh, "camera", None)
        self.size = (int(getattr(camera, "width", 320)), int(getattr(camera, "height_px", 240)))
        self.last: Any = joh.last_image
        self.next_tick = 0
        self.jpegs: list[bytes] = []
        self.free: list[np.ndarray] = []
        self.litter: list[np.ndarray] = []
        self.litter_labels: list[str] = []
        self.templates: list[np.ndarray] = []
        self.matched: list[np.ndarray] = []

    @classmethod
    def of(cls, robot: Any, every: int) -> CameraTrack | None:
        """A track if `robot` has a camera and vision (Joh parked in `lab` has neither)."""
        vision = getattr(robot, "vision", None)
        if not hasattr(robot, "last_image") or vision is None or not hasattr(robot, "state"):
            return None
        if not all(hasattr(vision, a) for a in ("freespace", "tracker")):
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

    def sample(self, tick: int) -> bool:
        """Buffer the new frame if `every` ticks have passed since the last one logged;
        True if it was (the caller keeps the time index)."""
        image = self.last = self.joh.last_image
        percept = getattr(self.joh.state, "percept", None)
        if tick < self.next_tick or image is None or percept is None:
            return False
        self.next_tick = tick + self.every
        grey = cv2.convertScaleAbs(image, alpha=255.0)
        ok, jpeg = cv2.imencode(".jpg", grey, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
        if not ok:
            return False
        self.jpegs.append(jpeg.tobytes())
        self.free.append(np.asarray(percept.segmentation.free, dtype=bool).ravel()[self.shown])
        dets = list(percept.litter)
        self.litter.append(np.array([d.pixel for d in dets], dtype=float).reshape(-1, 2))
        self.litter_labels += [f"{100 * d.size_m:.0f} cm" for d in dets]
        tracker = self.tracker
        points = np.asarray(tracker.points(), dtype=float).reshape(-1, 2)
        self.templates.append(points)
        self.matched.append(np.asarray(tracker.matched, dtype=bool)[:len(points)])
        return True

    def send(self, rec: rr.RecordingStream, index: list[rr.TimeColumn]) -> None:
        """The buffered frames as columns (`index`: their times), one chunk per entity."""
        n = len(self.jpegs)
        if not n:
            return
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
