"""A sighting matches the nearest stored point, a wall line's extent only grows, a noisy
whisker reading stays within the whisker, and the navigator's sample store keeps a
uniform sample of everything once full."""

from __future__ import annotations

import numpy as np

from abba import Network
from abba.spec import NetworkSpec, Params
from navigation.navigator import Navigator, NavigatorConfig
from navigation.seen_points import SeenPointMap
from navigation.state import StateLayout
from navigation.wall_lines import WallLineMap
from robots.pose import Pose
from robots.whiskers import WhiskerArray, flo_whiskers
from tests.robots.helpers import add_wall, make_space


def test_a_sighting_matches_the_nearest_point_within_the_gate():
    points = SeenPointMap(gate_m=0.6)
    near = points.add("PoleSeen", 0.5, 0.0, 0.01)
    points.add("PoleSeen", 0.0, 0.0, 0.01)                 # added later, also in the gate
    assert points.match("PoleSeen", 0.45, 0.0) is near


def test_a_wall_lines_extent_only_grows():
    lines = WallLineMap()
    wall = lines.add(0, 2.0, along=1.0, var=0.01)
    lines.extend(wall, 3.0)
    lines.extend(wall, 2.0)                                 # seen again in the middle
    assert (wall.start, wall.end) == (1.0, 3.0)
    lines.extend(wall, 0.5)
    assert (wall.start, wall.end) == (0.5, 3.0)


def test_a_noisy_reading_near_the_tip_is_clipped_to_the_whisker():
    space = make_space()
    add_wall(space, (-5.0, 1.0), (5.0, 1.0), radius=0.0)
    pose = Pose(0.0, 1.0 - 0.18 - 0.245, 0.0)              # the wall 0.245 m along a 0.25 m whisker
    arr = WhiskerArray(flo_whiskers(), 7, noise_std=0.01, rng=np.random.default_rng(2))
    d, f = [], []
    for _ in range(500):
        arr.read(space, pose)
        d.append(arr.distances[0])
        f.append(arr.deflections[0])
    assert max(d) == 0.25 and min(f) == 0.0                # clipped (about 30 % of draws)
    assert all(0.0 <= x <= 0.25 for x in d)


def test_a_full_sample_store_is_a_uniform_sample_of_the_whole_track():
    """Reservoir sampling: with room for 200 of 1000 samples along x in [0, 10), about a
    fifth of the store lies in each 2 m of the track (not only the first 2 m)."""
    net = Network(NetworkSpec(params=Params(), conditions=()))
    nav = Navigator(net, StateLayout(), np.random.default_rng(1),
                    NavigatorConfig(sample_spacing_m=0.0, max_samples=200,
                                    replay_every=10**9))
    nav.learning = True
    for x in np.arange(1000) * 0.01:
        nav.observe(x, 0.0, 0.0, (), None)
    xs = nav.samples[:, 0]
    assert nav.sample_count == 1000 and len(xs) == 200
    counts = np.histogram(xs, bins=5, range=(0.0, 10.0))[0]
    assert counts.min() >= 20                               # binomial(200, 0.2): mean 40, sd 5.7
