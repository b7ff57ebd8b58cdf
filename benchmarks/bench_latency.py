"""How much of a run against a slow model is the model: the truck with a fixed model latency (prints figures).

A stdlib server on 127.0.0.1 (``tests/fake_llm_server.py``) speaks OpenAI's chat format and answers
every request with the built-in planner's reply after ``--latency`` seconds (1 s by default); the
truck is run through the real OpenAI SDK with ``--parallel 1`` and ``--parallel 8`` (or
``--parallel ...``). Printed per setting: wall time, model calls, the latency-bound time (calls x
latency for one in flight) and how far over it the run is, and the speed-up over the first setting.

Run: ``.venv/bin/python benchmarks/bench_latency.py [--latency 1.0] [--parallel 1 8]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.fake_llm_server import FakeLLM  # noqa: E402

TRUCK = ROOT / "examples" / "skateboard_truck"


def _slow_planner(latency: float) -> Any:
    """A model on the wire: the built-in planner's answer to exactly what was sent, ``latency`` s late."""
    from roboasm.llm.base import Message
    from roboasm.planner import BuiltinPlanner

    def answer(pairs: list[tuple[str, str]]) -> dict[str, Any]:
        messages = [Message(role=role, content=text) for role, text in pairs]  # type: ignore[arg-type]
        return {"text": BuiltinPlanner().complete(messages).text, "sleep": latency}

    return answer


def _run(parallel: int, latency: float, out: Path) -> tuple[float, int, bool]:
    from roboasm.pipeline.budget import RunOptions
    from roboasm.pipeline.jobs import start_run

    with FakeLLM([_slow_planner(latency)] * 1000) as server:
        t0 = time.perf_counter()
        outcome = start_run(
            TRUCK,
            "Assemble the skateboard truck",
            f"openai-compatible:fake@{server.url}",
            out,
            RunOptions(pictures=False, parallel=parallel),
        )
        return time.perf_counter() - t0, len(server.log), outcome.ok


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--latency", type=float, default=1.0)
    parser.add_argument("--parallel", type=int, nargs="+", default=[1, 8])
    args = parser.parse_args()
    os.environ.setdefault("OPENAI_API_KEY", "benchmark")
    print(f"{'parallel':>8} {'wall s':>7} {'calls':>6} {'bound s':>8} {'over':>6} {'speed-up':>8}  verified")
    first = None
    with tempfile.TemporaryDirectory() as tmp:
        for parallel in args.parallel:
            wall, calls, ok = _run(parallel, args.latency, Path(tmp) / f"p{parallel}")
            bound = calls * args.latency
            first = first or wall
            over = f"{(wall / bound - 1) * 100:+.0f}%"
            print(
                f"{parallel:>8} {wall:>7.1f} {calls:>6} {bound:>8.1f} {over:>6} {first / wall:>7.1f}x  {ok}"
            )


if __name__ == "__main__":
    sys.exit(main())
