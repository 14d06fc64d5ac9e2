"""Joh's camera and vision (ABBA paper, section 2.2).

- `vision.camera`: the camera model (intrinsics, radial lens distortion, homographies);
- `vision.scene`, `vision.render`: what the camera sees and the rendered frame;
- `vision.freespace`: free-floor segmentation by template matching against carpet;
- `vision.interest`: the interest operator (isolated litter-coloured objects);
- `vision.marker`, `vision.flo_tracker`: Flo's pattern and its tracking by ten templates
  and a network of Kalman filters (`vision.kalman_bank`), acquired from one frame by
  `vision.flo_acquire`, its pose fitted in the image by `vision.pattern_fit`;
- `vision.pipeline`: one frame through all of it.

`vision` imports only from `world` (DESIGN.md); robots pass poses in as plain tuples.
"""

from vision.camera import CameraModel
from vision.flo_tracker import FloEstimate, FloTracker
from vision.freespace import FreeSpace, Segmentation
from vision.interest import Detection, InterestOperator
from vision.pipeline import Percept, Vision
from vision.render import Frame, Renderer
from vision.scene import Scene, SceneBuilder, scene_from_world

__all__ = ["CameraModel", "Detection", "FloEstimate", "FloTracker", "Frame", "FreeSpace",
           "InterestOperator", "Percept", "Renderer", "Scene", "SceneBuilder",
           "Segmentation", "Vision", "scene_from_world"]
