"""The navigation claims that hold, as slow tests (`pytest -m slow tests/navigation`):
one seed each of `abba experiment planning`, `shortcut`, `rendezvous`, `contingency` and
`odometry`."""

from __future__ import annotations

import pytest

from experiments import navigation

pytestmark = pytest.mark.slow


def test_shortcut_follow_link_is_preferred_to_the_forward_chain():
    figures = navigation.shortcut(1, None)
    assert figures["trials"] == 5
    assert figures["took_shortcut"] >= 4          # measured: 5 of 5 (seed 1)
    assert all(t["forward_hops"] >= 2 for t in figures["detail"])


def test_rendezvous_both_robots_end_within_half_a_metre_of_the_label():
    figures = navigation.rendezvous(1, None)
    assert figures["reached"] == {"flo": True, "joh": True}
    assert max(figures["final_distance_m"].values()) <= 0.5
    assert figures["apart_before_m"] > 2.0          # they had drifted apart first


def test_contingency_detours_after_failures_and_truly_passes_the_box():
    figures = navigation.contingency(3, None)
    assert figures["reached"] and figures["took_detour"]
    assert figures["failures_before_detour"] == 2     # measured (seed 3)
    assert figures["direct_removed"]                  # two failures took its correlation
    assert figures["true_past_block_m"] > 0.2         # on D's side of the box (1.4 m)
    assert len(figures["detour"]) >= 3


def test_planning_reaches_its_goals_by_routes_near_the_shortest():
    figures = navigation.planning(1, None)
    assert figures["goals"] == 20
    assert figures["reached"] >= 19                   # measured: 20 (seed 1)
    assert figures["near_shortest"] >= 0.9 * figures["routes_compared"]   # measured: 20 of 20


def test_odometry_with_landmark_correction_stays_within_a_third_of_a_metre():
    figures = navigation.odometry(3, None)
    assert figures["max_error_with_landmarks_m"] <= 0.3       # measured: 0.191 (seed 3)
    assert figures["max_error_without_m"] >= 0.5              # measured: 0.585
    assert figures["final_error_with_m"] <= 0.1               # measured: 0.054
    assert figures["corrections"] >= 100                      # measured: 178
    # the corrector's covariance fits its error: NEES near 2 (position) and 1 (heading)
    assert 0.5 <= figures["position_nees_mean"] <= 5.0        # measured: 2.76
    assert 0.2 <= figures["heading_nees_mean"] <= 2.0         # measured: 0.64


def test_rendezvous_joh_docks_on_where_flo_appears_when_its_odometry_drifted():
    """Seed 3: Joh's odometry drifts 0.75 m on a 240 s route, so its odometry dock ends
    0.87 m from its spot and Flo is beyond the tracker's reach from there; closing in on
    Flo, Joh sees it and moves its point by the shift in where Flo appears."""
    figures = navigation.rendezvous(3, None)
    assert not figures["flo_docked"]          # Flo's dock never ends here: Joh looks after 20 s
    assert 0.6 < figures["joh_dock_shift_m"] < 0.9          # measured: 0.739
    assert max(figures["final_distance_m"].values()) <= 0.5  # measured: 0.112 / 0.138
