"""One frame through Joh's vision: segmentation, interest operator and Flo tracking.

`Vision(camera, rng)` calibrates the free-space matcher on bare carpet once; then
`vision.process(image, pose, ego)` gives a `Percept`: the segmentation (free-space grid),
the litter detections and Flo's estimated pose relative to the camera. `pose` is the
camera's pose as the robot believes it (odometry) and is used only to put detections
in that frame; `ego` is the camera's motion since the last frame, for the tracker.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vision.camera import CameraModel
from vision.flo_tracker import FloEstimate, FloTracker
from vision.freespace import FreeSpace, Segmentation
from vision.interest import Detection, InterestOperator


@dataclass
class Percept:
    """What one frame gave."""

    segmentation: Segmentation
    litter: list[Detection] = field(default_factory=list)
    flo: FloEstimate | None = None


class Vision:
    """The calibrated pipeline of one camera."""

    def __init__(self, camera: CameraModel, rng: np.random.Generator,
                 frame_dt: float = 0.1) -> None:
        self.camera = camera
        self.freespace = FreeSpace.calibrate(camera, rng)
        self.interest = InterestOperator(camera, self.freespace.grid,
                                         carpet_spread=self.freespace.carpet_spread)
        self.tracker = FloTracker(camera, dt=frame_dt)

    def process(self, image: np.ndarray, pose: tuple[float, float, float],
                ego: tuple[float, float, float] | None = None, track: bool = True) -> Percept:
        seg = self.freespace.segment(image)
        litter = self.interest.detect(seg, self.freespace.threshold, pose)
        flo = None
        if track:
            if ego is not None:
                self.tracker.ego_motion(*ego)
            flo = self.tracker.update(image, seg.brightness)
            if flo is not None:     # a piece of Flo's pattern is not litter
                litter = self.interest.off_flo(litter, (flo.x, flo.y))
        return Percept(seg, litter, flo)
