"""The hand-off experiment: `handoff`, seeds 1-10 (default), 600 simulated seconds each.
Prints every count per seed and the share of the piles announced while Joh saw Flo that
were vacuumed (goal, issue 5: >= 80 %), the same share of those lying at least the
vacuum's clearance (0.3 m) from walls and furniture (ground truth: the others Joh cannot
vacuum), and the litter collected. Not a test.

    OPENBLAS_NUM_THREADS=1 python benchmarks/handoff_episodes.py [--seeds 1-10] [--duration 600]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import cv2

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from experiments.episode import Episode, EpisodeConfig  # noqa: E402
from experiments.scenarios import resolve_scenario  # noqa: E402

KEYS = ("piles_announced", "announced_while_seen", "piles_located", "piles_vacuumed",
        "empty_piles_while_seen", "seen_reachable", "vacuumed_reachable", "vacuumed_particles",
        "bumps", "flo_seen_fraction")


def seeds(text: str) -> list[int]:
    a, _, b = text.partition("-")
    return list(range(int(a), int(b or a) + 1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1-10")
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    rows, totals = [], {k: 0.0 for k in (*KEYS, "collected", "initial")}
    for seed in seeds(args.seeds):
        episode = Episode(resolve_scenario("handoff"), EpisodeConfig(seed=seed))
        s = episode.run(args.duration)
        joh = s["robots"]["joh"]
        # ground truth, for the figures only: the seen piles whose true place is at least
        # the vacuum's clearance from walls and furniture (others it cannot reach)
        ledger, world = episode.joh.ledger, episode.world
        clear = episode.joh.body.vacuum.clearance
        done = ledger.vacuumed(world)
        reach = [p["seen"] and world.distance_to_obstacles(p["point"]) >= clear
                 for p in ledger.piles]
        joh = {**joh, "seen_reachable": sum(reach),
               "vacuumed_reachable": sum(d for d, r in zip(done, reach, strict=True) if r)}
        row = {"seed": seed, **{k: joh[k] for k in KEYS}, "litter": s["litter"],
               "real_time_factor": s["real_time_factor"]}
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
    result = {"seeds": args.seeds, "duration_s": args.duration,
              "totals": {k: round(v, 4) for k, v in totals.items()},
              "vacuumed_share_of_seen": None if share is None else round(share, 4),
              "vacuumed_share_of_reachable": round(totals["vacuumed_reachable"] / reach, 4)
              if reach else None}
    print(json.dumps(result if not args.json else {"rows": rows, **result}))


if __name__ == "__main__":
    main()
