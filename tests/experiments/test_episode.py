"""Episodes: determinism, litter accounting, the summary's contract."""

from __future__ import annotations

import json
import math

import pytest

from experiments.episode import Episode, EpisodeConfig
from experiments.scenarios import resolve_scenario

WALL_CLOCK = ("wall_time_s", "real_time_factor")


def run(seed: int, duration: float = 12.0, **params):
    episode = Episode(resolve_scenario("small"), EpisodeConfig(seed=seed, params=params))
    summary = episode.run(duration)
    return episode, {k: v for k, v in summary.items() if k not in WALL_CLOCK}


def test_same_scenario_params_and_seed_give_identical_summary_and_events():
    a, sa = run(7)
    b, sb = run(7)
    assert json.dumps(sa, sort_keys=True) == json.dumps(sb, sort_keys=True)
    assert a.trace.to_jsonl() == b.trace.to_jsonl()
    assert len(a.trace) > 2


def test_different_seeds_differ():
    a, sa = run(1)
    b, sb = run(2)
    assert a.trace.to_jsonl() != b.trace.to_jsonl() or sa != sb


def test_summary_holds_the_contract_keys_and_the_accounting_adds_up():
    episode, s = run(3)
    for key in ("scenario", "seed", "sim_time_s", "litter", "robots"):
        assert key in s
    lit = s["litter"]
    assert lit["initial"] == 60
    assert lit["initial"] == lit["collected"] + lit["in_piles"] + lit["on_floor"] + lit["lost"]
    assert lit["lost"] == 0
    flo = s["robots"]["flo"]
    for key in ("behaviour_switches", "active_time_s", "collisions", "distance_m",
                "near_wall_initial", "swept_from_walls", "piles"):
        assert key in flo
    # active time is counted in ticks of 10 ms while some CM is active
    assert sum(flo["active_time_s"].values()) <= s["sim_time_s"] + 1e-9
    assert s["sim_time_s"] == pytest.approx(12.0)
    assert flo["distance_m"] > 0.5           # Flo moved along the wall
    assert s["robots"]["joh"]["distance_m"] == 0.0


def test_active_time_is_ten_ms_for_every_behaviour_update_and_switches_match_the_trace():
    """Counted independently of the controller's books: each CM's behaviour `update`
    calls (one a tick while it is active, the tick it finishes on included) times 10 ms,
    and the `cm_active` events of the trace."""
    episode = Episode(resolve_scenario("small"), EpisodeConfig(seed=3))
    calls = dict.fromkeys(episode.flo.controller.behaviours, 0)
    for name, behaviour in episode.flo.controller.behaviours.items():
        def counted(robot, dt, inner=behaviour.update, name=name):
            calls[name] += 1
            return inner(robot, dt)
        behaviour.update = counted
    s = episode.run(30.0)["robots"]["flo"]
    assert sum(calls.values()) > 1000
    assert s["finished"]["ReverseTurn"]["success"] >= 1     # a finishing tick is in it
    assert s["active_time_s"] == {m: pytest.approx(0.01 * n) for m, n in calls.items()
                                  if n or m in s["active_time_s"]}
    switches = [e for e in episode.trace.events
                if e["source"] == "flo" and e["kind"] == "cm_active"]
    assert s["behaviour_switches"] == len(switches) >= 2


def test_network_parameters_reach_flo_and_change_the_run():
    episode, s = run(3, flo={"gamma": 20.0})
    assert episode.flo.network.params.gamma == 20.0
    assert s["robots"]["flo"]["network_params"]["gamma"] == 20.0


def test_flo_follows_the_wall_at_the_start():
    episode = Episode(resolve_scenario("small"), EpisodeConfig(seed=1))
    episode.run(5.0)
    # Flo starts 0.25 m from the west wall heading north and follows it
    x, y, theta = episode.flo.body.drive.true_pose
    assert episode.flo.controller.active_time_s["Follow"] > 4.0
    assert 0.15 < x < 0.40 and y > 1.5
    assert abs(math.remainder(theta - math.pi / 2, 2 * math.pi)) < 0.3


def test_flo_sweeps_and_dumps_a_pile_in_the_small_room():
    episode = Episode(resolve_scenario("small"), EpisodeConfig(seed=1))
    s = episode.run(90.0)["robots"]["flo"]
    # the Timer (40 s of following) expires once: one dump, which leaves one pile
    assert s["dumps"] == 1 and s["piles"] >= 1
    assert s["swept_from_walls"] >= 5
    assert s["landmarks"]["Corner"] >= 3          # the room's corners, felt by the whiskers
    assert s["finished"]["DumpLitter"]["success"] == 1
    dump = episode.trace.of_kind("dump")[0]
    assert dump["load"] >= 5                       # the brush carried litter to the dump
