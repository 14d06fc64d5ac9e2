"""The sweep's summaries on a hand-made table: sample std, min and max, first-appearance
order, ranking for :max and :min, points without a value last, and `top`."""

from __future__ import annotations

import math

import pyarrow as pa
import pytest

from experiments import sweep as sw

ROWS = [(1, "x", 3.0), (2, "x", None), (3, "x", 1.0), (1, "x", 5.0), (2, "x", None),
        (3, "x", 2.0), (3, "x", 6.0), (1, "y", 4.0)]
TABLE = pa.table({"a": [r[0] for r in ROWS], "b": [r[1] for r in ROWS],
                  "m": pa.array([r[2] for r in ROWS], pa.float64())})
AXES = (sw.Axis("a", (1, 2, 3)), sw.Axis("b", ("x", "y")))
MAX = sw.Metric("m", "m", "max", "m")
MIN = sw.Metric("m:min", "m", "min", "m")


def test_aggregate_by_hand():
    rows = sw.aggregate(TABLE, ["a"], MAX)
    assert [r["a"] for r in rows] == [1, 2, 3]                 # order of first appearance
    one, two, three = rows
    # a = 1: 3, 5, 4 -> mean 4, sample std sqrt((1 + 1 + 0) / 2) = 1
    assert (one["mean"], one["std"], one["min"], one["max"], one["n"], one["episodes"]) == \
        (pytest.approx(4.0), pytest.approx(1.0), 3.0, 5.0, 3, 3)
    assert (two["mean"], two["n"], two["episodes"]) == (None, 0, 2)
    # a = 3: 1, 2, 6 -> mean 3, sample std sqrt((4 + 1 + 9) / 2) = sqrt 7
    assert three["std"] == pytest.approx(math.sqrt(7.0))
    assert (three["min"], three["max"]) == (1.0, 6.0)


def test_best_points_rank_by_the_metrics_goal_with_no_value_last():
    best = [(p["a"], p["b"]) for p in sw.best_points(TABLE, AXES, MAX)]
    assert best == [(1, "x"), (1, "y"), (3, "x"), (2, "x")]   # ties keep grid order
    worst_first = [(p["a"], p["b"]) for p in sw.best_points(TABLE, AXES, MIN)]
    assert worst_first == [(3, "x"), (1, "x"), (1, "y"), (2, "x")]
    assert [(p["a"], p["b"]) for p in sw.best_points(TABLE, AXES, MAX, top=2)] == \
        [(1, "x"), (1, "y")]


def test_per_value_gives_each_axis_its_values_in_order():
    by = sw.per_value(TABLE, AXES, MAX)
    assert [r["a"] for r in by["a"]] == [1, 2, 3]
    assert [(r["b"], r["episodes"]) for r in by["b"]] == [("x", 7), ("y", 1)]
    assert by["b"][0]["mean"] == pytest.approx((3 + 1 + 5 + 2 + 6) / 5)
