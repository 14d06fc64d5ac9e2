"""The hand-off integration: Joh active only when the scenario says so; radio keys."""

from __future__ import annotations

import pytest

from experiments.episode import Episode, EpisodeConfig
from experiments.scenarios import resolve_scenario, with_robot_config
from robots.joh import Joh
from world import ScenarioError, load_scenario_text, scenario_from_dict, scenario_to_dict

ROOM = "size: [4.0, 3.0]\nrobots:\n  joh: {pose: [2.0, 1.5, 0.0]%s}\n"


def test_scenario_keys_validated_and_round_trip() -> None:
    s = load_scenario_text(ROOM % ", active: true" + "radio: {latency_s: 0.2, loss: 0.1}\n")
    assert s.robots.joh.active and s.radio.latency_s == 0.2 and s.radio.loss == 0.1
    assert scenario_from_dict(scenario_to_dict(s)) == s
    assert not load_scenario_text(ROOM % "").robots.joh.active
    with pytest.raises(ScenarioError, match="robots.joh.active"):
        load_scenario_text(ROOM % ", active: 1")
    with pytest.raises(ScenarioError, match="radio.loss"):
        load_scenario_text(ROOM % "" + "radio: {loss: 2}\n")


def test_lab_and_small_keep_joh_parked() -> None:
    for name in ("lab", "small"):
        episode = Episode(resolve_scenario(name), EpisodeConfig(seed=1))
        assert not isinstance(episode.joh, Joh) and episode.radio is None


def test_handoff_runs_joh_deterministically() -> None:
    def run() -> dict:
        episode = Episode(resolve_scenario("handoff"), EpisodeConfig(seed=3))
        assert isinstance(episode.joh, Joh) and episode.flo.radio is episode.radio
        s = episode.run(3.0)
        return {k: v for k, v in s["robots"]["joh"].items()}

    a, b = run(), run()
    assert a == b
    for key in ("piles_announced", "announced_while_seen", "piles_located", "piles_vacuumed",
                "behaviour_switches", "active_time_s", "collisions", "distance_m"):
        assert key in a
    assert a["frames"] == 30 and a["camera_hz"] == 10      # 3 s at 10 Hz
    # Flo starts in Joh's view and stays there: 30 of the 30 frames
    assert a["flo_seen_fraction"] == 1.0
    assert a["piles_announced"] == a["piles_located"] == a["bumps"] == 0


def test_robot_config_key_reaches_the_robots() -> None:
    text = ROOM % ", active: true, config: {near_pile_m: 0.8}" \
        + "  flo: {pose: [1.0, 1.0, 0.0], config: {dump_clear: true, sweep_period_s: 30}}\n"
    s = load_scenario_text(text)
    assert s.robots.flo.config == {"dump_clear": True, "sweep_period_s": 30.0}
    assert scenario_from_dict(scenario_to_dict(s)) == s
    episode = Episode(s, EpisodeConfig(seed=1))
    assert episode.flo.config.dump_clear is True and episode.flo.config.sweep_period_s == 30.0
    assert episode.joh.config.near_pile_m == 0.8
    with pytest.raises(ScenarioError, match="robots.joh.config.near_pile_m"):
        load_scenario_text(ROOM % ", config: {near_pile_m: fast}")
    with pytest.raises(ValueError, match="unknown Flo setting 'dump_far'"):
        Episode(load_scenario_text(ROOM % "" + "  flo: {pose: [1.0, 1.0, 0.0], "
                                   "config: {dump_far: 1}}\n"), EpisodeConfig(seed=1))


def test_handoff_flo_dumps_clear_and_announces_only_loads() -> None:
    flo = resolve_scenario("handoff").robots.flo
    assert flo.config == {"dump_clear": True, "announce_empty": False}
    assert resolve_scenario("lab").robots.flo.config == {}


def test_a_benchmark_sets_joh_camera_rate_and_keeps_the_rest() -> None:
    """`with_robot_config`, as `benchmarks/handoff_*.py --camera-hz 5` use it: Joh takes a
    frame every 20 ticks (10 in the 2 s run: ticks 0, 20, ..., 180), Flo's settings stay."""
    base = resolve_scenario("handoff")
    slow = with_robot_config(base, "joh", camera_hz=5.0)
    assert slow.robots.joh.config == {**base.robots.joh.config, "camera_hz": 5.0}
    assert slow.robots.flo == base.robots.flo and base.robots.joh.config.get("camera_hz") is None
    episode = Episode(slow, EpisodeConfig(seed=1))
    assert episode.joh.frame_every == 20
    assert episode.run(2.0)["robots"]["joh"]["frames"] == 10
    with pytest.raises(ValueError, match="no robot 'joh'"):
        with_robot_config(load_scenario_text("size: [4.0, 3.0]\n"), "joh", camera_hz=5.0)


def test_piles_announced_counts_the_announcements_not_the_dumps() -> None:
    """An empty dump is not announced (`announce_empty` off by default), so the summary's
    piles_announced is Flo's count of announcements, not its count of dumps."""
    episode = Episode(resolve_scenario("handoff"), EpisodeConfig(seed=3))
    episode.run(1.0)
    flo = episode.flo
    flo.state.dumps.append({"load": 0})
    flo.state.pile_odometry = (1.8, 1.6)
    flo.announce_dump_done()
    s = episode.summary()
    assert len(flo.state.dumps) == 1 and flo.state.announced == 0
    assert s["robots"]["joh"]["piles_announced"] == 0
    flo.state.dumps.append({"load": 6})
    flo.state.pile_odometry = (1.8, 1.6)
    flo.announce_dump_done()
    assert episode.summary()["robots"]["joh"]["piles_announced"] == 1 == flo.state.announced


def test_joh_summary_reports_its_parameters_and_learned_correlations() -> None:
    """As Flo's does: a researcher sees which of the designed chain's links the run kept."""
    episode = Episode(resolve_scenario("handoff"), EpisodeConfig(seed=2, params={"joh": {"gamma": 55.0}}))
    joh = episode.run(4.0)["robots"]["joh"]
    assert joh["network_params"] == {"pi": 20.0, "theta": 15.0, "phi": 20.0, "gamma": 55.0,
                                     "delta": 50.0}
    assert joh["correlations"]["Vacuum"] == {"Clean": 0.9}          # fixed: never learned
    net = episode.joh.network
    assert joh["correlations"] == {m: {c: round(v, 4) for c, v in net.correlations_of(m).items()
                                       if v != 0.0} for m in net.modules}
    assert set(joh["correlations"]) == set(net.modules)
