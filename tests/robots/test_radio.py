"""The radio channel: latency and loss with a seed (robots.radio)."""

from __future__ import annotations

import numpy as np
import pytest

from robots.radio import Radio, RadioParams


def test_messages_arrive_after_the_latency_in_order() -> None:
    radio = Radio(RadioParams(latency_s=0.25, loss=0.0), np.random.default_rng(0))
    assert radio.send(1.0, "flo", "dump_start")
    assert radio.send(1.0, "flo", "dump_done", dx=0.5, dy=-0.1)
    assert radio.receive(1.2) == []
    got = radio.receive(1.25)
    assert [m.kind for m in got] == ["dump_start", "dump_done"]
    assert got[1].payload == {"dx": 0.5, "dy": -0.1}
    assert got[1].sent_s == 1.0 and got[1].deliver_s == pytest.approx(1.25)
    assert radio.receive(5.0) == [] and radio.in_flight == 0


def test_loss_rate_with_a_seed() -> None:
    radio = Radio(RadioParams(latency_s=0.0, loss=0.2), np.random.default_rng(7))
    delivered = sum(radio.send(0.01 * i, "flo", "x") for i in range(10_000))
    assert radio.lost + delivered == 10_000 == radio.sent
    assert radio.lost / radio.sent == pytest.approx(0.2, abs=0.012)   # 3 sigma = 0.012
    assert len(radio.receive(1e9)) == delivered
    assert radio.sent_kinds == {"x": 10_000}
    again = Radio(RadioParams(latency_s=0.0, loss=0.2), np.random.default_rng(7))
    assert sum(again.send(0.0, "flo", "x") for _ in range(10_000)) == delivered


def test_bad_params_are_refused() -> None:
    with pytest.raises(ValueError):
        RadioParams(latency_s=-1.0)
    with pytest.raises(ValueError):
        RadioParams(loss=1.5)


def test_lost_messages_are_kept_only_for_whoever_reads_them() -> None:
    """With `keep_lost`, each lost message comes out of `lost_by` once its delivery time
    has passed, oldest first, with its payload and ground truth; without, none is kept."""
    radio = Radio(RadioParams(0.5, 1.0), np.random.default_rng(0))
    radio.send(1.0, "flo", "x", n=1)
    assert radio.lost_by(10.0) == []
    radio.keep_lost = True
    radio.send(2.0, "flo", "x", truth={"ids": [7]}, n=2)
    radio.send(3.0, "flo", "x", n=3)
    assert radio.lost_by(2.4) == []
    (first,) = radio.lost_by(2.5)
    assert first.payload == {"n": 2} and first.truth == {"ids": [7]} and first.sent_s == 2.0
    assert [m.payload["n"] for m in radio.lost_by(9.0)] == [3]
    assert radio.lost_by(9.0) == [] and radio.receive(9.0) == [] and radio.lost == 3
