"""Litter: placement, damping to rest, determinism, collection and the accounting."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from tests.world.helpers import LAB, SMALL, Pusher, room, world_of
from world import ScenarioError, World, load_scenario


@pytest.fixture(scope="module")
def lab() -> World:
    return world_of(load_scenario(LAB), seed=3)


def test_lab_litter_is_placed_clear_of_everything(lab):
    s = lab.scenario
    pos = lab.initial_positions
    r = s.litter.radius
    assert pos.shape == (400, 2)
    assert cKDTree(pos).query_pairs(2 * r).__len__() == 0  # no two particles overlap
    assert lab.distance_to_obstacles(pos).min() >= r  # clear of walls and furniture
    for _, robot in s.robots.items():
        x, y, _ = robot.pose
        assert np.hypot(pos[:, 0] - x, pos[:, 1] - y).min() >= robot.radius + r
    # The near-wall share is exact: 60 % within the 0.3 m band, the rest beyond it.
    assert len(lab.near_wall_ids(0.3)) == 240


@pytest.mark.parametrize("distribution", ["uniform", "clusters"])
def test_other_distributions_fill_the_count(distribution):
    w = world_of(room(litter={"count": 150, "distribution": distribution, "clusters": 3}))
    pos = w.initial_positions
    assert pos.shape == (150, 2)
    assert len(cKDTree(pos).query_pairs(0.024)) == 0
    if distribution == "clusters":
        assert len(w.piles()) >= 1  # heaps in open floor are piles from the start


def test_litter_that_cannot_be_placed_is_a_scenario_error():
    crowded = room(litter={"count": 3000, "distribution": "clusters", "clusters": 1,
                           "cluster_spread": 0.02})
    with pytest.raises(ScenarioError, match=r"^test: litter.count: could not place 3000"):
        world_of(crowded)


def test_same_seed_same_litter_after_many_ticks():
    runs = []
    for _ in range(2):
        w = world_of(load_scenario(SMALL), seed=11)
        pusher = Pusher(w, (1.0, 0.6))
        for tick in range(600):
            pusher.command = (0.3 * math.cos(tick / 50), 0.3 * math.sin(tick / 70))
            w.step()
        runs.append(w.litter_positions().copy())
    assert np.array_equal(runs[0], runs[1])
    other = world_of(load_scenario(SMALL), seed=12)
    assert not np.array_equal(other.initial_positions, world_of(load_scenario(SMALL), 11)
                              .initial_positions)


def test_seed_offset_changes_the_layout():
    a = world_of(room(litter={"count": 30}), seed=1).initial_positions
    b = world_of(room(litter={"count": 30, "seed_offset": 1}), seed=1).initial_positions
    assert not np.array_equal(a, b)


def test_damping_brings_a_kicked_particle_to_rest_in_the_computed_time():
    w = world_of(room(litter={"positions": [[3.0, 2.5]]}))
    p = w.scenario.physics
    v0 = 1.0
    body = w.litter.bodies[0]
    body.velocity = (v0, 0.0)
    # Velocity decays as v0 * d**t; pymunk calls a body idle once its kinetic energy is
    # below m * v_idle**2, i.e. speed below sqrt(2) * v_idle, and puts it to sleep after
    # sleep_time_threshold of idling. Allow five ticks of bookkeeping (measured: four):
    # Chipmunk checks the speed of the previous step, twenty float 0.01 s idle steps sum
    # to just under 0.2 s, and sleeping components are processed once per step.
    t_idle = math.log(math.sqrt(2) * p.idle_speed_threshold / v0) / math.log(p.litter_damping)
    bound = t_idle + p.sleep_time_threshold + 5 * p.tick_s
    ticks = 0
    while not body.is_sleeping:
        w.step()
        ticks += 1
        assert ticks * p.tick_s <= bound
    assert ticks * p.tick_s >= t_idle  # not before it slowed down
    assert bound < 1.0  # "well under a second"
    # Chipmunk moves a body before damping its velocity, so it slid v0 * tick * sum(q**k)
    # for k >= 0, q = d**tick: v0 * tick / (1 - q) = 0.114 m (about v0 / ln(1/d)).
    q = p.litter_damping ** p.tick_s
    slide = v0 * p.tick_s / (1 - q)
    assert w.litter_positions()[0, 0] - 3.0 == pytest.approx(slide, rel=0.02)


def test_litter_positions_are_read_only_and_follow_collection():
    w = world_of(room(litter={"count": 10, "distribution": "uniform"}))
    ids, pos = w.litter_ids(), w.litter_positions()
    assert ids.tolist() == list(range(10))
    assert np.array_equal(pos, w.initial_positions)
    with pytest.raises(ValueError):
        pos[0, 0] = 1.0
    removed = w.collect([3, 7, 7])
    assert removed.tolist() == [3, 7]
    assert w.collect([3]).tolist() == []
    w.step()
    assert w.litter_ids().tolist() == [0, 1, 2, 4, 5, 6, 8, 9]
    assert np.allclose(w.litter_positions(), w.initial_positions[w.litter_ids()])
    assert w.accounting()["collected"] == 2
    with pytest.raises(KeyError):
        w.collect([10])


def test_collect_inside_a_collision_callback():
    """Joh's vacuum may remove litter from a pymunk callback; pymunk defers the removal."""
    from world.physics import CT_LITTER, CT_ROBOT

    w = world_of(room(litter={"positions": [[3.0, 2.5], [3.05, 2.5], [1.0, 1.0]]}))
    pusher = Pusher(w, (2.5, 2.5))

    def begin(arbiter, space, data):
        _, litter_shape = arbiter.shapes
        w.collect([w.litter_id(litter_shape)])

    w.space.on_collision(CT_ROBOT, CT_LITTER, begin=begin)
    for _ in range(200):
        pusher.command = (0.5, 0.0)
        w.step()
    assert w.litter_ids().tolist() == [2]
    assert w.accounting() == {"initial": 3, "collected": 2, "in_piles": 0, "on_floor": 1,
                              "lost": 0}


def test_accounting_invariant_while_a_robot_pushes_litter_around():
    w = world_of(load_scenario(LAB), seed=5)
    rng = np.random.default_rng(0)
    pusher = Pusher(w, (5.0, 5.0))
    start = w.litter_positions().copy()
    heading = 0.0
    for tick in range(3000):
        if tick % 100 == 0:
            heading = rng.uniform(-math.pi, math.pi)
        pusher.command = (0.4 * math.cos(heading), 0.4 * math.sin(heading))
        w.step()
        if tick % 100 == 99:
            a = w.accounting()
            assert a["initial"] == a["collected"] + a["in_piles"] + a["on_floor"] + a["lost"]
            assert a["lost"] == 0 and a["initial"] == 400
            if tick == 1499:
                w.collect(range(0, 400, 7))
    assert w.accounting()["collected"] == len(range(0, 400, 7))
    moved = np.hypot(*(w.initial_positions - start).T)
    assert moved.shape == (400,)
    assert np.count_nonzero(np.hypot(*(w.litter_positions()
                                       - start[w.litter_ids()]).T) > 0.05) > 10


def test_no_particle_ever_leaves_the_room_under_a_long_shove_into_a_wall():
    # A heap of 30 particles under a 5 kg robot driven into the south wall for 10 s, then
    # into the corner for 10 s, then away.
    pts = [[1.0 + 0.03 * i, 0.05 + 0.03 * j] for i in range(10) for j in range(3)]
    w = world_of(room(litter={"positions": pts}))
    r = w.scenario.litter.radius
    pusher = Pusher(w, (1.15, 0.6))
    deepest = np.inf
    for tick in range(2500):
        pusher.command = (0.0, -0.5) if tick < 1000 else (-0.3, -0.5) if tick < 2000 \
            else (0.3, 0.5) if tick < 2200 else (0.0, 0.0)
        w.step()
        pos = w.litter_positions()
        deepest = min(deepest, w.distance_to_walls(pos).min())
        assert w.accounting()["lost"] == 0, f"a particle escaped at tick {tick}"
    # Pressed under the robot a particle may sink about a radius into the wall face, far
    # from the 0.25 m of no return; released, every one is back on the floor.
    assert deepest > -2 * r
    assert w.inside_room(w.litter_positions()).all()
    assert w.distance_to_walls(w.litter_positions()).min() > 0.9 * r


@pytest.mark.parametrize("self_collisions", [True, False])
def test_litter_self_collisions_knob(self_collisions):
    w = world_of(room(litter={"positions": [[2.0, 2.5], [2.1, 2.5]]},
                      physics={"litter_self_collisions": self_collisions}))
    w.litter.bodies[0].velocity = (2.0, 0.0)  # slides ~0.23 m: through the other, or not
    for _ in range(100):
        w.step()
    x0, x1 = w.litter_positions()[:, 0]
    if self_collisions:
        assert x1 > 2.11 and x1 - x0 > 0.023  # it hit the second one and pushed it on
    else:
        assert x0 > 2.2 and x1 == 2.1  # it slid straight through


def test_a_scenario_without_litter_reads_no_positions():
    import dataclasses

    import numpy as np

    from experiments.scenarios import resolve_scenario
    from world import World
    sc = resolve_scenario("small")
    sc = dataclasses.replace(sc, litter=dataclasses.replace(sc.litter, count=0))
    world = World(sc, np.random.default_rng(0))
    world.step()
    assert world.litter_positions().shape == (0, 2)
