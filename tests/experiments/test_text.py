"""Counts in the plain summary and the plots' titles read as English."""

import pytest

from experiments.plots import lab_title
from experiments.text import counted


@pytest.mark.parametrize(("n", "expected"), [(0, "0 piles"), (1, "1 pile"), (2, "2 piles"),
                                             (11, "11 piles")])
def test_counted_is_singular_only_for_one(n, expected):
    assert counted(n, "pile") == expected


def test_lab_title_names_one_pile_in_the_singular():
    summary = {"scenario": "lab", "seed": 4, "sim_time_s": 59.6,
               "robots": {"flo": {"swept_from_walls": 7, "near_wall_initial": 40, "piles": 1}}}
    assert lab_title(summary) == "lab, seed 4, 60 s: 7/40 swept from the walls, 1 pile"


def test_lab_title_without_flo_counts_nothing():
    summary = {"scenario": "small", "seed": 1, "sim_time_s": 10.0, "robots": {}}
    assert lab_title(summary) == "small, seed 1, 10 s: 0/0 swept from the walls, 0 piles"
