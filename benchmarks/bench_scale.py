"""How offline end-to-end time grows with the number of parts (prints figures; not a test).

For N = 10, 20, 50, 100 (or ``--sizes``): a seeded synthetic plate with pins and bolt-washer-nut
sets and random names (``roboasm.design.synthetic``) is made into a design folder by ``roboasm
init``, then ``roboasm run`` assembles it with the built-in planner (pictures off, no call
limit). Printed per N: init and run seconds, subtasks, and seconds per part, so the growth shows.

Run: ``.venv/bin/python benchmarks/bench_scale.py [--sizes 10 20 50 100] [--seed 0]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path


def _one(n: int, seed: int, work: Path) -> str:
    from roboasm.design.synthetic import write_synthetic
    from roboasm.pipeline.budget import RunOptions
    from roboasm.pipeline.init import init_design
    from roboasm.pipeline.jobs import start_run

    t0 = time.perf_counter()
    made = write_synthetic(work / f"scale{n}.step", n, seed=seed)
    report = init_design(made.path, work / f"scale{n}")
    t1 = time.perf_counter()
    outcome = start_run(
        report.folder, "Assemble it", "builtin", work / f"run{n}", RunOptions(pictures=False, max_calls=None)
    )
    t2 = time.perf_counter()
    steps = len(outcome.record.plan)
    per_part = (t2 - t0) / n
    return (
        f"{n:>5d} {t1 - t0:>8.1f} {t2 - t1:>8.1f} {steps:>8d} {per_part:>8.2f} "
        f"{(t1 - t0) / n:>8.2f} {(t2 - t1) / n:>8.2f}  {outcome.ok}"
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--sizes", type=int, nargs="+", default=[10, 20, 50, 100])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    heads = ("init s", "run s", "subtasks", "s/part", "init/p", "run/p")
    print(f"{'parts':>5} " + " ".join(f"{h:>8}" for h in heads) + "  verified")
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.sizes:
            print(_one(n, args.seed, Path(tmp)), flush=True)


if __name__ == "__main__":
    sys.exit(main())
