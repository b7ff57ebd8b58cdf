"""``roboasm init`` then ``roboasm run`` on every generated assembly of the corpus (prints a table).

For each kind of :data:`roboasm.design.corpus.CORPUS` (or ``--kinds``) and each seed (``--seeds``,
default 0 1 2): the STEP file is written in a temporary folder, ``init_design`` makes a design
folder of it, and where init reports it ready, ``start_run`` assembles it with the built-in planner
(offline, pictures off, no call limit). One row per design: kind, seed, parts, whether init was
ready, whether the run verified, seconds, and for a failure the stage (init or run) and one line
saying why (init's first unholdable part or problem, or the run's stop reason). A RoboasmError is
a failure row; any other exception is printed as a row, then raised. The last line is
``designs verified: A of B``.

Run: ``.venv/bin/python benchmarks/bench_designs.py [--seeds 0 1 2] [--kinds toy_car hinge]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from roboasm.design.corpus import CORPUS

if TYPE_CHECKING:
    from roboasm.pipeline.init import InitReport

_REASON_CHARS = 160  # a reason is cut to one readable line


@dataclass(frozen=True)
class Row:
    """One design's result."""

    kind: str
    seed: int
    parts: int
    init_ok: bool
    verified: bool
    seconds: float
    stage: str = ""
    reason: str = ""

    def line(self) -> str:
        """The printed row."""
        head = (
            f"{self.kind:<15} {self.seed:>4} {self.parts:>5} {_yes(self.init_ok):>7} "
            f"{_yes(self.verified):>8} {self.seconds:>6.1f}"
        )
        if self.verified:
            return head
        reason = " ".join(self.reason.split())[:_REASON_CHARS]
        return f"{head}  {self.stage}: {reason}"


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"


HEADER = f"{'kind':<15} {'seed':>4} {'parts':>5} {'init ok':>7} {'verified':>8} {'s':>6}  failure"


def one(kind: str, seed: int, work: Path) -> Row:
    """Write, init and run one design; a RoboasmError becomes a failure row."""
    from roboasm.errors import RoboasmError
    from roboasm.pipeline.budget import RunOptions
    from roboasm.pipeline.init import init_design
    from roboasm.pipeline.jobs import start_run

    t0 = time.perf_counter()
    stage, parts, init_ok = "init", 0, False
    try:
        design = CORPUS[kind](work / f"{kind}_{seed}.step", seed)
        parts = design.part_count
        report = init_design(design.path, work / f"{kind}_{seed}")
        if not report.ready:
            return Row(kind, seed, parts, False, False, time.perf_counter() - t0, stage, _init_reason(report))
        stage, init_ok = "run", True
        options = RunOptions(pictures=False, max_calls=None)
        outcome = start_run(report.folder, "Assemble it", "builtin", work / f"run_{kind}_{seed}", options)
    except RoboasmError as err:
        return Row(kind, seed, parts, init_ok, False, time.perf_counter() - t0, stage, _error(err))
    except Exception as err:
        row = Row(kind, seed, parts, init_ok, False, time.perf_counter() - t0, stage, _error(err))
        print(row.line(), flush=True)
        raise
    seconds = time.perf_counter() - t0
    if outcome.ok:
        return Row(kind, seed, parts, True, True, seconds)
    record = outcome.record
    reason = record.stop_reason or (outcome.problems[0] if outcome.problems else f"status {record.status}")
    return Row(kind, seed, parts, True, False, seconds, "run", reason)


def _init_reason(report: InitReport) -> str:
    """Init's first part that no gripper can hold (the cause: its targets go unchecked for it), else
    its first problem."""
    if not report.unholdable:
        return report.problems[0]
    part, why = next(iter(report.unholdable.items()))
    return f"no gripper can hold {part}: {why}"


def _error(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return f"{type(err).__name__}: {text[0] if text else ''}"


def main(argv: list[str] | None = None) -> int:
    """Run the corpus and print the table; exit code 0 (a benchmark reports, it does not judge)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--kinds", nargs="+", choices=sorted(CORPUS), default=list(CORPUS))
    args = parser.parse_args(argv)
    print(HEADER, flush=True)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for kind in args.kinds:
            for seed in args.seeds:
                rows.append(one(kind, seed, Path(tmp)))
                print(rows[-1].line(), flush=True)
    print(f"designs verified: {sum(r.verified for r in rows)} of {len(rows)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
