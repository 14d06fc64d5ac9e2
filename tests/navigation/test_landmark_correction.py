"""LandmarkCorrector.update's rules at a landmark (rising edge only, a CM correlated
with both FDs, a confident location FD), the variance a new node inherits, and reversing
in the covariance and the odometer."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from navigation.landmarks import LandmarkCorrector


def _setup(correlations: dict[str, dict[str, float]], confidence: float = 0.8):
    """A stand-in navigator at one node (1.2, 1.9) learnt 0.05 m sure; odometry then
    says (1.0, 2.0) with sd 0.3."""
    net = SimpleNamespace(params=SimpleNamespace(confidence_threshold=0.5,
                                                 correlation_threshold=0.5),
                          modules=list(correlations),
                          correlations_of=lambda cm: correlations[cm])
    som = SimpleNamespace(nodes=np.array([[1.2, 1.9, 1.0, 0.0]]), size=1,
                          move_node=lambda k, v: None)
    nav = SimpleNamespace(layout=SimpleNamespace(sensing=()), network=net, som=som,
                          current="At:L0", current_confidence=confidence, current_node=0)
    c = LandmarkCorrector(nav, ("Corner",), encoder_std=0.02, wheel_base=0.3)
    c.sd_axes, c.sd_theta = [0.05, 0.05], 0.0
    assert c.update((1.0, 2.0, 0.0), {}, False, 0.0) is None    # the node adopts 0.05^2
    assert c.node_var_xy.tolist() == pytest.approx([0.0025])
    c.sd_axes = [0.3, 0.3]
    return c


SHARED = {"Forward@L0>L1": {"At:L0": 0.9, "Corner": 0.8}}
POSE = (1.0, 2.0, 0.0)


def _expected(confidence: float = 0.8) -> tuple[float, float, float]:
    k = 0.09 / (0.09 + 0.0025)
    return (1.0 + confidence * k * 0.2, 2.0 - confidence * k * 0.1, 0.0)


def test_a_landmark_corrects_on_its_rising_edge_only():
    c = _setup(SHARED)
    assert c.update(POSE, {"Corner": 1.0}, False, 0.0) == pytest.approx(_expected())
    c.sd_axes = [0.3, 0.3]                        # as if odometry had drifted again
    assert c.update(POSE, {"Corner": 0.9}, False, 0.0) is None     # still true: no edge
    assert c.update(POSE, {"Corner": 0.2}, False, 0.0) is None     # falls
    c.sd_axes = [0.3, 0.3]
    assert c.update(POSE, {"Corner": 1.0}, False, 0.0) is not None  # rises again
    assert len(c.corrections) == 2


def test_a_landmark_needs_one_cm_correlated_with_it_and_with_the_location():
    apart = {"Forward@L0>L1": {"At:L0": 0.9, "Corner": 0.1},
             "Forward@L2>L3": {"At:L2": 0.9, "Corner": 0.9}}
    c = _setup(apart)
    assert c.update(POSE, {"Corner": 1.0}, False, 0.0) is None
    assert c.corrections == []


def test_no_correction_while_the_location_fd_is_not_true():
    c = _setup(SHARED, confidence=0.45)
    assert c.update(POSE, {"Corner": 1.0}, False, 0.0) is None
    assert c.corrections == []


def test_a_new_node_inherits_odometrys_worst_position_variance():
    c = _setup(SHARED)
    c.sd_axes = [0.2, 0.1]
    c.navigator.som.size = 2
    c.update(POSE, {}, False, 0.0)
    assert c.node_var_xy.tolist() == pytest.approx([0.0025, 0.04])


def _corrector(**kw) -> LandmarkCorrector:
    navigator = SimpleNamespace(layout=SimpleNamespace(sensing=()), current="At:L0")
    return LandmarkCorrector(navigator, (), encoder_std=0.02, wheel_base=0.3, **kw)


def test_reversing_adds_heading_noise_per_metre_like_driving_forward():
    v = math.radians(1.0) ** 2
    fwd, back = _corrector(heading_var_per_m=v), _corrector(heading_var_per_m=v)
    for c in (fwd, back):
        c.sd_axes, c.sd_theta = [0.0, 0.0], 0.0
    fwd.advance(0.5, 0.0)
    back.advance(-0.5, 0.0, heading=0.0)
    expected = 0.02**2 * 2 * 0.25 / 0.09 + v * 0.5
    assert fwd.var_theta == pytest.approx(expected)
    assert back.var_theta == pytest.approx(expected)


def test_a_straight_run_is_read_after_0_4_m_reversing_too():
    c = _corrector(run_min_m=0.405)
    reads = []
    for _ in range(60):
        c.advance(-0.01, 0.0)
        reads.append(c._straight_run(True, math.radians(10.0), math.radians(1.0)))
    assert reads.index(True) == 41                   # as driving forward (test_landmarks)
