"""Run a benchmark script alternately from another commit and from this tree, round by
round, and print each run's result lines side by side. Prints figures; not a test.

On a shared machine figures taken minutes apart differ by up to a quarter, so a speed
change is measured against the code before it in alternated pairs: this is that
procedure. The other commit is checked out into a temporary git worktree (removed at
the end); its copy of the script runs there, with the same interpreter and arguments
(the scripts put their own tree first on `sys.path`; scripts that start Dask workers
are not compared this way, since the workers import the installed tree).

    OPENBLAS_NUM_THREADS=1 python benchmarks/alternate.py REF SCRIPT [--rounds 3]
        [--grep TEXT] [-- SCRIPT ARGS...]

e.g. `benchmarks/alternate.py a21357e handoff_speed.py --rounds 5` or
`benchmarks/alternate.py HEAD~3 vision_speed.py --grep total`.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run_script(tree: Path, script: str, args: list[str], grep: str | None) -> list[str]:
    """The script's output lines from `tree` (those containing `grep`, if given)."""
    out = subprocess.run([sys.executable, str(tree / "benchmarks" / script), *args],
                         cwd=tree, capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(f"alternate: {script} failed in {tree}:\n{out.stderr.strip()}")
    lines = [line.strip() for line in out.stdout.splitlines() if line.strip()]
    return [line for line in lines if grep is None or grep in line] or lines[-1:]


def main() -> None:
    argv = sys.argv[1:]
    extra: list[str] = []
    if "--" in argv:
        at = argv.index("--")
        argv, extra = argv[:at], argv[at + 1:]
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ref", help="the commit to compare with (anything git accepts)")
    ap.add_argument("script", help="a script in benchmarks/, e.g. handoff_speed.py")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--grep", default=None, help="print only output lines with this text")
    args = ap.parse_args(argv)
    if not (ROOT / "benchmarks" / args.script).is_file():
        raise SystemExit(f"alternate: no benchmarks/{args.script}")
    with tempfile.TemporaryDirectory(prefix="abba-ref-") as tmp:
        other = Path(tmp) / "tree"
        made = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q",
                               str(other), args.ref], capture_output=True, text=True)
        if made.returncode:
            raise SystemExit(f"alternate: cannot check out {args.ref!r}: "
                             f"{made.stderr.strip()}")
        try:
            if not (other / "benchmarks" / args.script).is_file():
                raise SystemExit(f"alternate: {args.ref} has no benchmarks/{args.script}")
            for k in range(1, args.rounds + 1):
                # which goes first alternates too, so a trend in the load falls on both
                order = [(args.ref, other), ("this tree", ROOT)]
                for name, tree in order if k % 2 else order[::-1]:
                    for line in run_script(tree, args.script, extra, args.grep):
                        print(f"round {k} {name:>10}: {line}", flush=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                            str(other)], capture_output=True)


if __name__ == "__main__":
    main()
