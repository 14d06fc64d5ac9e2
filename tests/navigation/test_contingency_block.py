"""The contingency experiment's box: how far it may reach on each side of A-D while the
detour stays open (hand-computed), and where the box lands in the world."""

from __future__ import annotations

import math

import numpy as np
import pytest

from experiments.navigation import _block_span
from experiments.navigation_run import NavRun


def test_each_side_reaches_until_the_detour_is_too_close():
    a, d = np.array([0.0, 0.0]), np.array([2.0, 0.0])
    detour = [a, np.array([1.0, 1.0]), d]
    # left of A->D the end (1, e) nears the segment on y = x: |1 - e| / sqrt 2 >= 0.3
    # holds up to e = 0.576, so 0.5 on the 0.1 grid; the right side meets nothing
    assert _block_span(a, d, detour) == (0.5, 2.4)
    assert _block_span(a, d, detour, reach=1.0) == (0.5, 1.0)
    assert _block_span(a, d, detour, clearance=0.1) == (0.8, 2.4)    # 1 - 0.1 sqrt 2 = 0.86
    # the same detour mirrored below A-D
    mirrored = [a, np.array([1.0, -1.0]), d]
    assert _block_span(a, d, mirrored) == (2.4, 0.5)
    # seen from D the left and right swap
    assert _block_span(d, a, detour[::-1]) == (2.4, 0.5)


def test_the_box_reaches_its_span_on_each_side():
    run = NavRun("small", 1, people=False)
    a, b = (1.0, 1.0), (1.0 + 2.0 * math.cos(0.3), 1.0 + 2.0 * math.sin(0.3))
    shape = run.add_block(a, b, span=(0.5, 1.5), thickness=0.1)
    corners = np.array([shape.body.local_to_world(v) for v in shape.get_vertices()])
    mid = np.array([(a[0] + b[0]) / 2, (a[1] + b[1]) / 2])
    along = np.array([math.cos(0.3), math.sin(0.3)])
    left = np.array([-along[1], along[0]])
    offsets = (corners - mid) @ left
    assert offsets.max() == pytest.approx(0.5)
    assert offsets.min() == pytest.approx(-1.5)
    assert np.abs((corners - mid) @ along).max() == pytest.approx(0.05)
