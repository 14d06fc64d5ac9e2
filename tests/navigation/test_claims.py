"""The navigation claims that hold, as slow tests (`pytest -m slow tests/navigation`):
one seed each of `abba experiment shortcut` and `abba experiment rendezvous`."""

from __future__ import annotations

import pytest

from experiments import navigation

pytestmark = pytest.mark.slow


def test_shortcut_follow_link_is_preferred_to_the_forward_chain():
    figures = navigation.shortcut(1, None)
    assert figures["trials"] == 5
    assert figures["took_shortcut"] >= 4          # measured: 4 of 5 (seed 1)
    assert all(t["forward_hops"] >= 2 for t in figures["detail"])


def test_rendezvous_both_robots_end_within_half_a_metre_of_the_label():
    figures = navigation.rendezvous(1, None)
    assert figures["reached"] == {"flo": True, "joh": True}
    assert max(figures["final_distance_m"].values()) <= 0.5
    assert figures["apart_before_m"] > 2.0          # they had drifted apart first
