"""Issue 5's vision figures, as `abba experiment vision --json` prints them (seed 1; a
few seconds): free-space accuracy >= 95 % at lighting 1.0, 0.7 and 0.5, litter recall
>= 90 % with <= 5 % false positives, Flo within 5 cm and 5 degrees at 1.5 m with two
templates occluded; and few cells on Flo called free."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_vision_experiment_prints_the_issue_figures_and_meets_them():
    proc = subprocess.run([sys.executable, "-m", "experiments.cli", "experiment", "vision",
                           "--seed", "1", "--json"], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    figures = json.loads(proc.stdout)
    assert set(figures["free_space_accuracy"]) == {"1.0", "0.7", "0.5"}
    assert min(figures["free_space_accuracy"].values()) >= 0.95
    assert figures["litter_recall"] >= 0.90 and figures["litter_false_positive_rate"] <= 0.05
    assert figures["litter_piles_in_view"] >= 100
    assert figures["flo_position_error_m"] <= 0.05
    assert figures["flo_heading_error_deg"] <= 5.0
    assert figures["free_space_flo_missed"] < 0.15        # 0.30 before the block test
