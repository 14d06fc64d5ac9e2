"""The lab claim (slow: `pytest -m slow`): 10 simulated minutes of `lab`, seeds 1-5.
Flo follows the walls and dumps piles; the median share of near-wall litter swept at
least 0.5 m from every wall is >= 40 %; no particle is lost; no stall reaches 30 s."""

from __future__ import annotations

import statistics

import pytest

from experiments.episode import Episode, EpisodeConfig
from experiments.scenarios import resolve_scenario


@pytest.mark.slow
def test_lab_ten_minutes_seeds_1_to_5():
    summaries = [Episode(resolve_scenario("lab"), EpisodeConfig(seed=seed)).run(600.0)
                 for seed in range(1, 6)]
    flo = [s["robots"]["flo"] for s in summaries]
    assert statistics.median(f["swept_from_walls"] / f["near_wall_initial"] for f in flo) >= 0.40
    assert all(s["litter"]["lost"] == 0 for s in summaries)
    assert max(f["longest_stall_s"] for f in flo) < 30.0
    assert all(f["piles"] >= 1 and f["active_time_s"]["Follow"] > 120 for f in flo)
