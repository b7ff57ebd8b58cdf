"""Offline end-to-end time of ``roboasm run`` with the built-in planner, per design (prints figures).

Designs: the two bundled ones, then generated ones made into design folders by ``roboasm init``
(init time printed separately: it is dominated by the convex decomposition). Pictures off.

Run: ``.venv/bin/python benchmarks/bench_pipeline.py [--parallel N]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _run(design: Path, out: Path, parallel: int) -> tuple[float, int, bool]:
    from roboasm.pipeline.budget import RunOptions
    from roboasm.pipeline.jobs import start_run

    t0 = time.perf_counter()
    outcome = start_run(design, "Assemble it", "builtin", out, RunOptions(pictures=False, parallel=parallel))
    return time.perf_counter() - t0, len(outcome.record.plan), outcome.ok


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--parallel", type=int, default=1)
    args = parser.parse_args()
    from roboasm.design.generators import GENERATORS
    from roboasm.pipeline.init import init_design

    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        designs = [("skateboard_truck", ROOT / "examples/skateboard_truck", 0.0)]
        designs.append(("pulley_block", ROOT / "examples/pulley_block", 0.0))
        for kind in ("dowel_plate", "bracket_screws"):
            t0 = time.perf_counter()
            made = GENERATORS[kind](work / f"{kind}.step", 1)
            folder = init_design(made.path, work / kind).folder
            designs.append((kind, folder, time.perf_counter() - t0))
        print(f"{'design':<18} {'init s':>7} {'run s':>7} {'subtasks':>8} {'s/subtask':>9}  verified")
        for name, folder, init_s in designs:
            seconds, steps, ok = _run(folder, work / f"run-{name}", args.parallel)
            print(f"{name:<18} {init_s:>7.1f} {seconds:>7.1f} {steps:>8d} {seconds / steps:>9.3f}  {ok}")


if __name__ == "__main__":
    sys.exit(main())
