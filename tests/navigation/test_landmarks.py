"""Odometry error bounds and the straight-wall (manhattan) heading correction, by hand."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from navigation.landmarks import LandmarkCorrector
from navigation.wall_lines import WallLineMap


def _corrector(encoder_std: float = 0.02, **kw) -> LandmarkCorrector:
    navigator = SimpleNamespace(layout=SimpleNamespace(sensing=()), current="At:L0")
    return LandmarkCorrector(navigator, (), encoder_std=encoder_std, wheel_base=0.3, **kw)


def test_heading_bound_is_a_random_walk_of_the_wheel_noise():
    c = _corrector(heading_var_per_m=0.0)
    c.sd_theta, c.sd_xy = 0.0, 0.0
    for _ in range(100):                  # 1 m straight in 1 cm ticks
        c.advance(0.01, 0.0)
    # per tick: var += 0.02^2 (0.01^2 + 0.01^2) / 0.3^2 = 8.889e-8; 100 ticks: 8.889e-6
    assert c.sd_theta == pytest.approx(math.sqrt(100 * 0.02**2 * 2e-4 / 0.09))
    # a turn on the spot: wheels -+0.15 * dtheta; 1 rad: var 0.02^2 * 2 * 0.15^2 / 0.09
    c.sd_theta = 0.0
    c.advance(0.0, 1.0)
    assert c.sd_theta == pytest.approx(math.sqrt(0.02**2 * 2 * 0.15**2 / 0.09))


def test_one_increment_carries_the_heading_bound_into_the_position_across_the_travel():
    c = _corrector(heading_var_per_m=math.radians(1.0) ** 2)
    c.sd_theta, c.sd_xy = math.radians(2.0), 0.0
    c.advance(0.5, 0.0, heading=0.0)                 # 0.5 m along +x
    var = math.radians(2.0) ** 2 + 0.02**2 * 0.5 / 0.09 + math.radians(1.0) ** 2 * 0.5
    assert c.sd_theta == pytest.approx(math.sqrt(var))
    p = c.cov
    # across the travel (y): the old heading's variance times 0.5^2; along it (x): the
    # wheels' noise, 0.02^2 (0.5^2 + 0.5^2) / 4; y and heading correlated by 0.5 var
    assert p[1, 1] == pytest.approx(0.25 * math.radians(2.0) ** 2)
    assert p[0, 0] == pytest.approx(0.02**2 * 0.5 / 4)
    assert p[1, 2] == pytest.approx(0.5 * math.radians(2.0) ** 2)
    assert p[0, 1] == p[0, 2] == 0.0
    # the same increment heading +y: the roles of x and y swap
    d = _corrector(heading_var_per_m=math.radians(1.0) ** 2)
    d.sd_theta, d.sd_xy = math.radians(2.0), 0.0
    d.advance(0.5, 0.0, heading=0.5 * math.pi)
    assert d.cov[0, 0] == pytest.approx(p[1, 1]) and d.cov[1, 1] == pytest.approx(p[0, 0])
    assert d.cov[0, 2] == pytest.approx(-p[1, 2])


def test_the_propagated_covariance_matches_monte_carlo_odometry():
    """Odometry integrated over a path (straight, turning, on the spot) by 4000 noisy
    encoder pairs, each wheel's travel off by 2 % of itself per tick as the drive draws
    it, from a heading already 1 degree uncertain: the sample covariance of where
    odometry ends against the corrector's."""
    rng = np.random.default_rng(7)
    n, e, base = 4000, 0.02, 0.3
    ticks = [(0.01, 0.0)] * 150 + [(0.008, 0.02)] * 100 + [(0.0, 0.05)] * 30 \
        + [(0.01, 0.0)] * 150
    c = _corrector(heading_var_per_m=0.0)
    c.sd_axes, c.sd_theta = [0.0, 0.0], math.radians(1.0)
    pose = np.zeros((n, 3))
    pose[:, 2] = rng.normal(0.0, math.radians(1.0), n)
    true_heading = 0.0
    for ds, dth in ticks:
        left, right = ds - 0.5 * base * dth, ds + 0.5 * base * dth
        nl = left * (1 + e * rng.standard_normal(n))
        nr = right * (1 + e * rng.standard_normal(n))
        ds_o, dth_o = 0.5 * (nl + nr), (nr - nl) / base
        pose[:, 0] += ds_o * np.cos(pose[:, 2])
        pose[:, 1] += ds_o * np.sin(pose[:, 2])
        pose[:, 2] += dth_o
        true_heading += dth
        c.advance(ds, dth, heading=true_heading)
    sample = np.cov(pose.T)
    p = c.cov
    sd = np.sqrt(np.diag(p))
    assert np.sqrt(np.diag(sample)) == pytest.approx(sd, rel=0.06)
    # correlations within 0.05
    assert sample / np.outer(np.sqrt(np.diag(sample)), np.sqrt(np.diag(sample))) \
        == pytest.approx(p / np.outer(sd, sd), abs=0.05)


def test_a_heading_fix_moves_the_position_the_heading_error_has_carried():
    """After 2 m straight along +x with the heading 2 degrees uncertain, a wall says the
    heading is off by 1 degree: the Kalman update turns the heading back by w * 1 degree
    and, through the y-heading covariance, moves y by the 2 m lever arm times that."""
    c = _corrector(frame_votes=1, frame_from=1, heading_var_per_m=0.0, encoder_std=0.0)
    c.frame = 0.0
    c.sd_axes, c.sd_theta = [0.0, 0.0], math.radians(2.0)
    for _ in range(200):
        c.advance(0.01, 0.0, heading=0.0)
    v = math.radians(2.0) ** 2
    # (the corrector floors encoder_std at 1e-4: a relative 1e-5 of difference)
    assert c.cov[1, 1] == pytest.approx(4.0 * v, rel=1e-5)
    assert c.cov[1, 2] == pytest.approx(2.0 * v, rel=1e-5)
    step = c._fuse_manhattan(math.radians(1.0), 0.0)
    w = v / (v + c.wall_var)
    assert step[2] == pytest.approx(-w * math.radians(1.0), rel=1e-5)
    assert step[1] == pytest.approx(2.0 * step[2], rel=1e-5)   # y moves by 2 m x dtheta
    assert step[0] == pytest.approx(0.0, abs=1e-12)
    assert c.sd_theta == pytest.approx(math.sqrt(v * (1 - w)), rel=1e-5)


def test_the_frame_is_the_walls_most_runs_agree_on_and_corrects_heading():
    c = _corrector(frame_votes=3, frame_from=2)
    deg = math.radians
    # straight runs along walls at 10.0, 100.5 and 9.5 degrees (mod 90: 10, 10.5, 9.5),
    # and a table edge at 27 degrees in between, which does not agree with them
    for direction in (10.0, 27.0, 100.5):
        assert c._fuse_manhattan(deg(direction), 0.0) is None
        assert c.frame is None
    assert c._fuse_manhattan(deg(9.5), 0.0) is None
    # three agree; the frame is the mean of the earliest two (10.0 and 10.5)
    assert c.frame == pytest.approx(deg(10.25))
    # a wall at 192 degrees now: 1.75 degrees off the frame (mod 90), within the gate
    c.sd_theta = deg(1.5)
    w = deg(1.5) ** 2 / (deg(1.5) ** 2 + deg(1.5) ** 2)       # 0.5
    step = c._fuse_manhattan(deg(190.0), deg(2.0))
    assert step[2] == pytest.approx(-w * deg(1.75))
    assert c.sd_theta == pytest.approx(deg(1.5) * math.sqrt(0.5))
    # 20 degrees off (the table): left alone
    assert c._fuse_manhattan(deg(30.0), 0.0) is None


def test_a_wall_line_is_matched_by_direction_offset_and_extent():
    lines = WallLineMap(gate_m=0.4, margin_m=0.5)
    wall = lines.add(0, 2.0, along=1.0, var=0.01)
    lines.extend(wall, 3.0)                                   # seen from 1 m to 3 m along
    table = lines.add(0, 2.3, along=2.0, var=0.01)            # a face 0.3 m in front of it
    assert lines.match(0, 2.1, along=2.5) is wall              # the nearer offset
    assert lines.match(0, 2.2, along=2.5) is table
    assert lines.match(0, 2.1, along=3.4) is wall              # within the 0.5 m margin
    assert lines.match(0, 2.0, along=3.6) is None              # beyond it
    assert lines.match(2, 2.0, along=2.0) is None              # the other face's direction
    assert lines.match(0, 1.55, along=2.0) is None             # 0.45 m off: outside the gate


def test_a_second_run_along_a_wall_line_fuses_its_offset_with_odometry():
    c = _corrector(frame_votes=3, frame_from=2)
    c.frame = 0.0
    c.sd_axes = [0.1, 0.1]
    # a wall along +x with the wall on the left at d = 0.3: its left normal is +y, so its
    # offset is y + d = 1.0 + 0.3; the first run stores it with the bound across it
    assert c._fuse_wall_line(2.0, 1.0, 0.0, 0.3, 0.0) is None
    (line,) = c.lines.lines
    assert (line.k, line.offset, line.var) == (0, pytest.approx(1.3), pytest.approx(0.01))
    assert c._fuse_wall_line(2.5, 1.0, 0.0, 0.3, 0.0) is None  # the same run: no fusion
    # later, a new run along it, odometry now 0.2 m off across the wall (y = 1.2)
    c._line_run = None
    c.sd_axes = [0.3, 0.3]
    w = 0.09 / (0.09 + 0.01)                                   # 0.9 of the gap to odometry
    dx, dy, _ = c._fuse_wall_line(3.0, 1.2, 0.0, 0.3, 0.0)
    assert (dx, dy) == (pytest.approx(0.0), pytest.approx(-w * 0.2))
    assert line.offset == pytest.approx(1.3 + (1 - w) * 0.2)     # the line moves 0.02 m
    assert line.var == pytest.approx(0.01 * w)
    assert c.sd_axes == [pytest.approx(0.3), pytest.approx(0.3 * math.sqrt(1 - w))]
    assert (line.start, line.end) == (2.0, 3.0)
    # a wall along +y (k = 1, wall on the left toward -x) corrects x, the other axis
    assert c._fuse_wall_line(5.0, 0.0, 0.5 * math.pi, 0.3, 0.0) is None
    assert c.lines.lines[1].k == 1 and c.lines.lines[1].offset == pytest.approx(-5.0 + 0.3)


def test_only_a_long_enough_steady_straight_run_is_read():
    c = _corrector(run_min_m=0.405)                             # no ties in 1 cm steps
    deg = math.radians
    reads = []
    for i in range(100):                                        # 1 m at 1 cm a tick
        c.advance(0.01, 0.0)
        turning = deg(2.0) if i >= 50 else 0.0                  # from 0.51 m: a new wall
        reads.append(c._straight_run(True, deg(10.0) + turning, deg(1.0)))
    # the run began at 0.01 m: readable from 0.42 m (i = 41); the new wall restarted it at
    # 0.51 m: readable again from 0.92 m (i = 91)
    assert reads.index(True) == 41
    assert not any(reads[50:91]) and all(reads[91:])
    assert not c._straight_run(True, deg(10.0), deg(7.0))      # not parallel: run over
    assert c._run is None


def test_a_pole_seen_again_pulls_odometry_toward_where_it_was_first_seen():
    """LandmarkCorrector.sighting, by hand: the first sighting stores the point (with
    odometry's variance, the heading's turn of the range and the sighting's own), a
    later one (at least sighting_every_s on) moves odometry by var_odo / (var_odo +
    var_point + (range x heading bound)^2 + var_sighting) of the gap."""
    c = _corrector(sighting_every_s=1.0)
    c.sd_axes, c.sd_theta = [0.1, 0.1], 0.0
    # seen 1 m ahead from (1, 2) heading +y: the point is (1, 3); stored with 0.01 + 0.0025
    assert c.sighting("PoleSeen", 0.0, (1.0, 2.0, 0.5 * math.pi), (1.0, 0.0), 0.05) is None
    (point,) = c.points.points
    assert (point.x, point.y, point.var) == (pytest.approx(1.0), pytest.approx(3.0),
                                             pytest.approx(0.0125))
    # odometry has drifted: it now says (0.9, 2.2) heading 0 and sees the pole 0.5 m
    # ahead and 0.7 m left, at (1.4, 2.9): 0.4 m off the stored point in x, 0.1 in y
    c.sd_axes, c.sd_theta = [0.3, 0.3], 0.02
    assert c.sighting("PoleSeen", 0.5, (0.9, 2.2, 0.0), (0.5, 0.7), 0.05) is None   # too soon
    shift = c.sighting("PoleSeen", 1.5, (0.9, 2.2, 0.0), (0.5, 0.7), 0.05)
    w = 0.09 / (0.09 + 0.0125 + (0.5**2 + 0.7**2) * 0.02**2 + 0.05 ** 2)
    assert shift == (pytest.approx(w * -0.4), pytest.approx(w * 0.1), 0.0)
    assert c.sd_axes == [pytest.approx(0.3 * math.sqrt(1 - w))] * 2
    assert point.fusions == 1 and len(c.corrections) == 1
    # another landmark kind, or a point beyond the gate, is a new point
    assert c.sighting("Other", 3.0, (0.9, 2.2, 0.0), (0.5, 0.7), 0.05) is None
    assert c.sighting("PoleSeen", 4.0, (5.0, 5.0, 0.0), (1.0, 0.0), 0.05) is None
    assert [p.name for p in c.points.points] == ["PoleSeen", "Other", "PoleSeen"]


def test_a_landmark_at_a_node_fuses_odometry_and_the_node_by_their_variances():
    """_fuse_position by hand: odometry (var 0.09 along x, 0.04 along y, heading known)
    at (1.0, 2.0), the node learnt at (1.2, 1.9) with var 0.01, the location FD 0.8
    sure. Per axis odometry moves 0.8 * v_o / (v_o + 0.01) of the gap, the node 0.8 *
    0.01 / (v_o + 0.01) of it back; odometry's variance becomes v_o (1 - 2 C K + C^2 K),
    K = v_o / (v_o + 0.01) (Joseph form, gain scaled by C)."""
    moved = {}
    som = SimpleNamespace(nodes=np.array([[1.2, 1.9, 1.0, 0.0]]),
                          move_node=lambda k, v: moved.update({k: v.copy()}))
    navigator = SimpleNamespace(layout=SimpleNamespace(sensing=()), current="At:L0",
                                current_node=0, current_confidence=0.8, som=som)
    c = LandmarkCorrector(navigator, (), encoder_std=0.02, wheel_base=0.3)
    c.node_var_xy = np.array([0.01])
    c.sd_axes, c.sd_theta = [0.3, 0.2], 0.0
    step = c._fuse_position("Corner", 1.0, 2.0)
    kx, ky = 0.09 / 0.10, 0.04 / 0.05
    assert step == pytest.approx([0.8 * kx * 0.2, 0.8 * ky * -0.1, 0.0])
    assert moved[0][:2] == pytest.approx([1.2 - 0.8 * 0.1 * 0.2, 1.9 + 0.8 * 0.2 * 0.1])
    assert c.cov[0, 0] == pytest.approx(0.09 * (1 - 2 * 0.8 * kx + 0.64 * kx))
    assert c.cov[1, 1] == pytest.approx(0.04 * (1 - 2 * 0.8 * ky + 0.64 * ky))
    assert c.node_var_xy[0] == pytest.approx(0.01 * (1 - 0.5 * 0.8 * (0.1 + 0.2)))
    # a node known no better than odometry (within min_ratio) corrects nothing
    c.node_var_xy = np.array([0.03])
    assert c._fuse_position("Corner", 1.0, 2.0) is None


def test_a_pole_seen_with_the_heading_off_turns_the_heading_back():
    """With `sighting_heading`: odometry's position exact, its heading 1 degree short
    (sd 2 degrees): the pole
    stored at (2, 0) is seen at R(-1 deg) (2, 0). The sighting's heading column is
    j = (2 sin d, 2 cos d), so the update turns the heading by
    var_h j'(var_h j j' + r I)^-1 gap = var_h 4 sin d / (4 var_h + r) and leaves the
    position alone."""
    c = _corrector(sighting_every_s=0.0, sighting_heading=True)
    c.sd_axes, c.sd_theta = [0.0, 0.0], math.radians(2.0)
    c.points.add("PoleSeen", 2.0, 0.0, 0.0)
    d = math.radians(1.0)
    step = c.sighting("PoleSeen", 1.0, (0.0, 0.0, 0.0), (2 * math.cos(d), -2 * math.sin(d)),
                      0.01)
    v, r = math.radians(2.0) ** 2, 0.01 ** 2
    assert step == pytest.approx((0.0, 0.0, v * 4 * math.sin(d) / (4 * v + r)), abs=1e-12)
    assert 0.9 * d < step[2] < d


def test_an_increment_that_turns_moves_along_the_heading_it_started_from():
    """0.5 m while turning 0.2 rad, ending at heading 0.2: the travel was along heading 0,
    so the heading's variance goes into y only; the wheels (0.47 and 0.53 m) correlate
    the travel with the turn, q_st = e^2 (r^2 - l^2) / (2 B), which lands in x-heading."""
    c = _corrector(heading_var_per_m=0.0)
    c.sd_axes, c.sd_theta = [0.0, 0.0], math.radians(2.0)
    c.advance(0.5, 0.2, heading=0.2)
    e2, v = 0.02**2, math.radians(2.0) ** 2
    left, right = 0.5 - 0.15 * 0.2, 0.5 + 0.15 * 0.2
    p = c.cov
    assert p[0, 0] == pytest.approx(0.25 * e2 * (left**2 + right**2))
    assert p[0, 2] == pytest.approx(0.5 * e2 * (right**2 - left**2) / 0.3)
    assert p[1, 1] == pytest.approx(0.25 * v)
    assert p[1, 2] == pytest.approx(0.5 * v)
    assert p[2, 2] == pytest.approx(v + e2 * (left**2 + right**2) / 0.09)
    assert p[0, 1] == pytest.approx(0.0, abs=1e-15)


def test_the_wall_distance_noise_is_the_measurements_not_odometrys():
    """A wall-line fusion with the wall estimate's distance 0.05 m uncertain: odometry
    moves by v_o / (v_o + line var + 0.05^2) of the gap, the line by its var / (v_o +
    line var + 0.05^2), and the line's variance becomes line var (v_o + 0.05^2) / total."""
    c = _corrector(frame_votes=3, frame_from=2)
    c.frame = 0.0
    c.sd_axes = [0.1, 0.1]
    assert c._fuse_wall_line(2.0, 1.0, 0.0, 0.3, 0.0) is None      # stored, var 0.01
    (line,) = c.lines.lines
    c._line_run = None
    c.sd_axes = [0.3, 0.3]
    dx, dy, _ = c._fuse_wall_line(2.4, 1.2, 0.0, 0.3, 0.05)
    total = 0.09 + 0.01 + 0.05**2
    assert (dx, dy) == (pytest.approx(0.0), pytest.approx(-0.09 / total * 0.2))
    assert line.offset == pytest.approx(1.3 + 0.01 / total * 0.2)
    assert line.var == pytest.approx(0.01 * (0.09 + 0.05**2) / total)


def _node_navigator(node: list[float], confidence: float = 1.0) -> SimpleNamespace:
    """A stand-in navigator at one node whose sensing is (wall_seen, wall_alpha)."""
    return SimpleNamespace(
        layout=SimpleNamespace(sensing=("wall_seen", "wall_alpha")), current="At:L0",
        current_node=0, current_confidence=confidence,
        som=SimpleNamespace(nodes=np.array([node]), size=1, move_node=lambda k, v: None),
        network=SimpleNamespace(params=SimpleNamespace(confidence_threshold=0.5)))


def test_a_straight_wall_at_a_node_turns_the_heading_toward_the_nodes():
    """_fuse_heading: the node learnt heading +x with the wall parallel on the left; now
    odometry says 2 degrees with the wall at -0.5 degrees relative: the wall runs 1.5
    degrees off, and the heading turns back by C v_o / (v_o + v_n) of that."""
    nav = _node_navigator([0.0, 0.0, 1.0, 0.0, 1.0, 0.0], confidence=0.8)
    c = LandmarkCorrector(nav, (), encoder_std=0.02, wheel_base=0.3, manhattan=False)
    c.node_var_theta = np.array([math.radians(0.5) ** 2])
    c.sd_theta = math.radians(2.0)
    step = c._fuse_heading(math.radians(2.0), math.radians(-0.5))
    v_o, v_n = math.radians(2.0) ** 2, math.radians(0.5) ** 2
    assert step[2] == pytest.approx(-0.8 * v_o / (v_o + v_n) * math.radians(1.5))
    assert step[0] == step[1] == 0.0
    # a node learnt no better than odometry is not used
    c.node_var_theta = np.array([math.radians(1.9) ** 2])
    assert c._fuse_heading(math.radians(2.0), math.radians(-0.5)) is None


def test_update_makes_each_correction_at_the_pose_the_previous_one_left():
    """A straight run along a known wall line, odometry 1 degree and 0.1 m off: the
    manhattan heading fix comes first, then the wall line is fused at the pose it left
    (differential: the same two private steps applied in order to a copy)."""
    import copy

    nav = _node_navigator([0.0, 0.0, 1.0, 0.0, 1.0, 0.0], confidence=0.9)
    c = LandmarkCorrector(nav, (), encoder_std=0.02, wheel_base=0.3, run_min_m=0.3,
                          heading_every_m=0.3)
    c.frame = 0.0
    c.lines.add(0, 1.3, along=0.0, var=1e-4)           # the wall y = 1.3, seen before
    c.sd_axes, c.sd_theta = [0.1, 0.1], math.radians(1.5)
    pose, direction = (0.0, 1.1, math.radians(1.0)), math.radians(1.0)
    # straight along the wall, seen parallel at 0.3 m: the run starts at the first tick
    # (0.01 m on the odometer) and is read once 0.3 m longer
    for i in range(31):
        c.advance(0.01, 0.0, heading=pose[2])
        pose = (pose[0] + 0.01, pose[1], pose[2])
        if i < 30:
            assert c.update(pose, {}, True, 0.0, 0.3, 0.0) is None
    reference = copy.deepcopy(c)
    got = c.update(pose, {}, True, 0.0, 0.3, 0.0)
    reference._straight_run(True, direction, 0.0)
    first = reference._fuse_manhattan(pose[2], 0.0)
    x, y, th = (pose[i] + first[i] for i in range(3))
    second = reference._fuse_wall_line(x, y, th, 0.3, 0.0)
    assert got == pytest.approx((x + second[0], y + second[1], th + second[2]))
    assert first[2] < 0 and second[1] < 0                 # turned back, moved toward y 1.0
    # the run's direction turned with the pose: the next tick continues the same run
    assert c._run[1] == pytest.approx(direction + first[2] + second[2])


def test_a_pole_seen_by_a_camera_ahead_of_the_centre_turns_the_heading_by_its_error():
    """With `sighting_heading`: Joh's camera is 0.1 m ahead of its centre. Position
    exact, heading 1 degree short, the pole (2, 0) seen at 0.5-1.9 m with a tiny
    sighting noise: the heading turns by
    the whole degree (the lever from the centre, not from the camera, is the one that
    turns the view) and the position stays."""
    d = math.radians(1.0)
    for pole_x in (0.6, 1.0, 2.0):
        c = _corrector(sighting_every_s=0.0, sighting_heading=True)
        c.sd_axes, c.sd_theta = [0.0, 0.0], math.radians(2.0)
        c.points.add("PoleSeen", pole_x, 0.0, 0.0)
        cam = np.array([0.1 * math.cos(d), 0.1 * math.sin(d)])        # truly
        rel = np.array([pole_x, 0.0]) - cam
        local = (math.cos(d) * rel[0] + math.sin(d) * rel[1],
                 -math.sin(d) * rel[0] + math.cos(d) * rel[1])
        step = c.sighting("PoleSeen", 1.0, (0.1, 0.0, 0.0), local, 1e-4, camera_ahead_m=0.1)
        assert step[2] == pytest.approx(d, rel=0.01)
        assert math.hypot(step[0], step[1]) < 1e-4


def test_the_position_bound_is_the_worst_direction_of_the_covariance():
    """3 m at 45 degrees with the heading 2 degrees uncertain: the position is uncertain
    across the travel only, sd 3 m x 2 degrees, which neither frame axis shows whole."""
    c = _corrector(heading_var_per_m=0.0, encoder_std=0.0)
    c.frame = 0.0
    c.sd_axes, c.sd_theta = [0.0, 0.0], math.radians(2.0)
    for _ in range(300):
        c.advance(0.01, 0.0, heading=0.25 * math.pi)
    assert c.sd_xy == pytest.approx(3.0 * math.radians(2.0), rel=1e-4)
    assert c.sd_axes == [pytest.approx(3.0 * math.radians(2.0) / math.sqrt(2), rel=1e-4)] * 2
    assert c.sd_position == pytest.approx(3.0 * math.radians(2.0), rel=1e-4)   # sqrt(trace)


def test_the_covariance_must_be_set_symmetric():
    c = _corrector()
    c.cov = np.diag([0.01, 0.02, 0.003])
    assert c.sd_axes == [pytest.approx(0.1), pytest.approx(math.sqrt(0.02))]
    with pytest.raises(ValueError, match="symmetric"):
        c.cov = np.array([[0.01, 0.001, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, 0.003]])
