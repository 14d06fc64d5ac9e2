"""Joh's visual landmark: a thin pole on open floor is found where it stands, at both
lighting levels; a person, a desk, a litter pile and bare carpet are not poles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vision.camera import CameraModel
from vision.freespace import FreeSpace
from vision.landmarks import PoleDetector
from vision.render import Renderer
from vision.scene import Prism, Scene

CAM = CameraModel()
POSE = (2.0, 3.0, 0.0)


@pytest.fixture(scope="module")
def freespace() -> FreeSpace:
    return FreeSpace.calibrate(CAM, np.random.default_rng(5))


def box(cx: float, cy: float, w: float, d: float | None = None, h: float = 2.0) -> Prism:
    d = w if d is None else d
    return Prism(np.array([[cx - w / 2, cy - d / 2], [cx + w / 2, cy - d / 2],
                           [cx + w / 2, cy + d / 2], [cx - w / 2, cy + d / 2]]), h, 0.22)


def sightings(freespace: FreeSpace, scene: Scene, light: float, seed: int = 1):
    renderer = Renderer(CAM, (6.0, 6.0), np.random.default_rng(seed))
    seg = freespace.segment(renderer.render(scene, POSE, light=light).image)
    return PoleDetector(CAM, freespace.grid).detect(seg, POSE)


@pytest.mark.parametrize("light", [1.0, 0.5])
@pytest.mark.parametrize("pole", [(3.5, 3.0), (3.5, 3.4), (4.0, 2.5), (4.2, 2.8), (3.2, 3.0)])
def test_a_pole_is_found_where_it_stands(freespace, pole, light):
    found = sightings(freespace, Scene(solids=[box(*pole, 0.1)], size=(6.0, 6.0)), light)
    assert len(found) == 1
    s = found[0]
    assert math.dist(s.world, pole) < 0.08
    # in Joh's frame: x forward, y left, the foot's near side 0.05 m short of the centre
    assert s.local[0] == pytest.approx(pole[0] - POSE[0], abs=0.1)
    assert s.local[1] == pytest.approx(pole[1] - POSE[1], abs=0.08)
    assert 0.03 < s.width_m <= 0.25


def test_a_pole_beside_a_person_is_still_one_pole(freespace):
    scene = Scene(solids=[box(3.5, 3.0, 0.1), box(4.5, 2.2, 0.5, h=1.7)], size=(6.0, 6.0))
    found = sightings(freespace, scene, 1.0)
    assert [tuple(round(v, 1) for v in s.world) for s in found] == [(3.5, 3.0)]


@pytest.mark.parametrize("solids", [
    [box(3.5, 3.0, 0.5, h=1.7)],              # a person: too wide
    [box(3.8, 3.0, 0.8, 1.0, 0.75)],          # a desk
    [],                                       # bare carpet
], ids=["person", "desk", "carpet"])
def test_wide_obstacles_and_bare_floor_are_not_poles(freespace, solids):
    assert sightings(freespace, Scene(solids=solids, size=(6.0, 6.0)), 1.0) == []


def test_a_litter_pile_is_not_a_pole(freespace):
    rng = np.random.default_rng(3)
    scene = Scene(litter=rng.normal((3.5, 3.1), 0.03, (25, 2)), size=(6.0, 6.0))
    assert sightings(freespace, scene, 1.0) == []
