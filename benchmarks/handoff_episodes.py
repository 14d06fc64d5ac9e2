"""The hand-off experiment: `handoff`, seeds 1-10 (default), 600 simulated seconds each.
Prints every count per seed and the share of the piles announced while Joh saw Flo that
were vacuumed (goal, issue 5: >= 80 %), the same share of those lying at least the
vacuum's clearance (0.3 m) from walls and furniture (ground truth: the others Joh cannot
vacuum), and the litter collected. A pile is vacuumed when Joh took 80 % of the
particles Flo's scoop left there while the pile was its target (`robots.joh.PileLedger`).
For the seen piles that were not vacuumed it also counts, from ground truth, why not:
swept away (10 s after the announcement fewer than half of the pile's particles lie
within 0.25 m of it or were taken by Joh: Flo's brush took the rest again), empty (the scoop left none),
announced in the last 15 s, by furniture (within 0.15 m of it: the vacuum needs 0.3 m),
or other. Not a test.

    OPENBLAS_NUM_THREADS=1 python benchmarks/handoff_episodes.py [--seeds 1-10] [--duration 600]
        [--camera-hz HZ] [--scenario FILE]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from experiments.episode import Episode, EpisodeConfig  # noqa: E402
from experiments.scenarios import resolve_scenario, with_robot_config  # noqa: E402

KEYS = ("piles_announced", "announced_while_seen", "received_while_seen", "piles_located",
        "piles_vacuumed", "seen_pile_particles", "seen_pile_particles_taken",
        "empty_piles_while_seen", "seen_reachable", "vacuumed_reachable", "vacuumed_particles",
        "bumps", "flo_seen_fraction")
WHY = ("swept_away", "empty", "late", "by_furniture", "other")


class SweptAway:
    """An episode observer: 10 s after each announcement, how many of the pile's
    particles still lie within 0.25 m of it (ground truth, for the figures only)."""

    def __init__(self) -> None:
        self.left: dict[int, int] = {}

    def __call__(self, episode: Episode) -> None:
        ledger, world = episode.joh.ledger, episode.world
        for i, p in enumerate(ledger.piles):
            if i in self.left or world.time_s < p["t"] + 10.0:
                continue
            pos, ids = world.litter_positions(), world.litter_ids()
            near = set(ids[np.hypot(pos[:, 0] - p["point"][0],
                                    pos[:, 1] - p["point"][1]) <= 0.25].tolist())
            taken = set(p["taken"])            # Joh's vacuum took these: not swept
            self.left[i] = sum(1 for q in p["ids"] if q in near or q in taken)


def why_not(p: dict, left: int | None, world, duration: float) -> str:
    """Why a seen pile was not vacuumed (ground truth)."""
    if not p["ids"]:
        return "empty"
    if p["t"] > duration - 15.0:
        return "late"
    if left is not None and left < 0.5 * len(p["ids"]):
        return "swept_away"
    if world.scenario.furniture and \
            float(world.room.distance_to_furniture(np.array([p["point"]]))[0]) < 0.15:
        return "by_furniture"              # within 0.15 m of a piece's edge, not its centre
    return "other"


def seeds(text: str) -> list[int]:
    a, _, b = text.partition("-")
    return list(range(int(a), int(b or a) + 1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1-10")
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--camera-hz", type=float, default=None,
                    help="Joh's camera rate (default: the scenario's, 10 Hz)")
    ap.add_argument("--scenario", default="handoff",
                    help="a scenario file in handoff's form (e.g. with another radio: key)")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    scenario = resolve_scenario(args.scenario)
    if args.camera_hz is not None:
        scenario = with_robot_config(scenario, "joh", camera_hz=args.camera_hz)
    rows, totals = [], {k: 0.0 for k in (*KEYS, "collected", "initial")}
    missed = {k: 0 for k in WHY}
    for seed in seeds(args.seeds):
        episode = Episode(scenario, EpisodeConfig(seed=seed))
        swept = SweptAway()
        episode.observers.append(swept)
        s = episode.run(args.duration)
        joh = s["robots"]["joh"]
        # ground truth, for the figures only: the seen piles whose true place is at least
        # the vacuum's clearance from walls and furniture (others it cannot reach)
        ledger, world = episode.joh.ledger, episode.world
        clear = episode.joh.body.vacuum.clearance
        done = ledger.vacuumed()
        reach = [p["seen"] and world.distance_to_obstacles(p["point"]) >= clear
                 for p in ledger.piles]
        joh = {**joh, "seen_reachable": sum(reach),
               "vacuumed_reachable": sum(d for d, r in zip(done, reach, strict=True) if r)}
        why = {k: 0 for k in WHY}
        for i, (p, d) in enumerate(zip(ledger.piles, done, strict=True)):
            if p["seen"] and not d:
                why[why_not(p, swept.left.get(i), world, args.duration)] += 1
        for k in WHY:
            missed[k] += why[k]
        row = {"seed": seed, **{k: joh[k] for k in KEYS}, "seen_not_vacuumed": why,
               "litter": s["litter"], "real_time_factor": s["real_time_factor"]}
        rows.append(row)
        for k in KEYS:
            totals[k] += joh[k]
        totals["collected"] += s["litter"]["collected"]
        totals["initial"] += s["litter"]["initial"]
        if not args.json:
            print(json.dumps(row), flush=True)
    seen = totals["announced_while_seen"]
    share = totals["piles_vacuumed"] / seen if seen else None
    reach = totals["seen_reachable"]
    result = {"seeds": args.seeds, "duration_s": args.duration, "scenario": args.scenario,
              "totals": {k: round(v, 4) for k, v in totals.items()},
              "seen_not_vacuumed": missed,
              "vacuumed_share_of_seen": None if share is None else round(share, 4),
              "vacuumed_share_of_reachable": round(totals["vacuumed_reachable"] / reach, 4)
              if reach else None}
    print(json.dumps(result if not args.json else {"rows": rows, **result}))


if __name__ == "__main__":
    main()
