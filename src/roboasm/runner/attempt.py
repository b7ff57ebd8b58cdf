"""One attempt, end to end: reply -> script -> static checks -> isolated run -> verification.

The verdict is the parent's: a script passes only if it ran to the end in the isolated child and
the subtask's postconditions hold on the parent's state. On any failure the cell is restored to
where it was, so the next attempt starts from the same state.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from roboasm.failures import Failure
from roboasm.runner.checks import static_check
from roboasm.runner.extract import extract_script, save_attempt
from roboasm.runner.host import Limits, RunResult, run_isolated
from roboasm.types import Subtask
from roboasm.verify.postconditions import verify_subtask
from roboasm.workcell.sim import Simulation

__all__ = ["Verdict", "evaluate", "run_failure"]


@dataclass(frozen=True)
class Verdict:
    """Whether the attempt passed, the stage it reached, why not, and what the run did."""

    passed: bool
    stage: str
    failure: Failure | None = None
    run: RunResult | None = None
    script: Path | None = None
    warnings: list[str] = field(default_factory=list)

    def feedback(self) -> str:
        """What the model is told (empty if it passed)."""
        return "" if self.failure is None else self.failure.feedback()


def run_failure(result: RunResult, source: str) -> Failure:
    """The failure of a run that did not return: what it raised (with the error's fields), or the limit."""
    if result.stage == "raised":
        kind = result.error_type or "Error"
        return Failure.at("run", kind, result.message, source, result.line, fields=result.fields)
    stage = "timeout" if result.stage == "timeout" else "limit" if result.stage == "limit" else "run"
    return Failure(stage, result.stage.capitalize(), result.message)  # type: ignore[arg-type]


def evaluate(
    reply: str,
    subtask: Subtask,
    sim: Simulation,
    *,
    folder: Path | None = None,
    attempt: int = 1,
    limits: Limits | None = None,
) -> Verdict:
    """Judge one reply for ``subtask`` against ``sim`` (whose state it may advance on success)."""
    extracted = extract_script(reply)
    if extracted.source is None:
        return Verdict(False, "extract", extracted.failure)
    source = extracted.source
    path = save_attempt(folder, subtask.id, attempt, source) if folder is not None else None
    report = static_check(source)
    warnings = [f"line {f.line}: {f.message}" for f in report.findings if f.severity == "warning"]
    if not report.ok:
        return Verdict(False, "static", report.failure(source), script=path, warnings=warnings)
    before, mark = sim.snapshot(), len(sim.log)
    result = run_isolated(source, sim.workcell, limits)
    if result.stage != "returned":
        sim.restore(before)
        crashed = run_failure(result, source)
        return Verdict(False, crashed.stage, crashed, result, path, warnings)
    unmet = verify_subtask(subtask, before, sim, sim.log[mark:])
    if unmet is not None:
        sim.restore(before)
        return Verdict(False, "verify", unmet, result, path, warnings)
    return Verdict(True, "passed", None, result, path, warnings)
