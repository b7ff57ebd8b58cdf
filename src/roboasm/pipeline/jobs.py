"""The pipeline's commands as library functions: run, resume, runs, report, replay.

Each returns a small result with the lines the CLI prints; the CLI only parses and prints.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

from roboasm.errors import InputError
from roboasm.pipeline.budget import Budget, MeteredProvider, RunOptions
from roboasm.pipeline.outputs import Outputs, write_outputs
from roboasm.pipeline.run import Pipeline, Progress
from roboasm.pipeline.store import DB_NAME, RunStore
from roboasm.planner import NOTICE
from roboasm.records import RunRecord
from roboasm.workcell.layout import Layout, load_layout

__all__ = [
    "ReplayOutcome",
    "RunOutcome",
    "export_run",
    "list_runs",
    "replay_run",
    "report_run",
    "resume_run",
    "run_folder",
    "start_run",
]


@dataclass(frozen=True)
class RunOutcome:
    """A finished (or stopped) run: the record, its folder, its outputs, the final assembly check."""

    record: RunRecord
    folder: Path
    outputs: Outputs
    problems: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """Every subtask verified and the final assembly as designed."""
        return self.record.status == "verified" and not self.problems

    def lines(self) -> list[str]:
        """The final summary."""
        r = self.record
        who = NOTICE if r.llm == "builtin" else r.llm
        t = r.totals()
        head = [
            f"run {r.run_id}: {r.status}" + (f" ({r.stop_reason})" if r.stop_reason else ""),
            f"provider: {who}",
            f"subtasks verified: {len(r.verified())} of {len(r.plan)}",
            f"model calls: {t['model_calls']:.0f}, tokens: {t['input_tokens']:.0f} in / "
            f"{t['output_tokens']:.0f} out, estimated cost: ${t['cost_usd']:.4f}",
        ]
        check = (
            ["final assembly: as designed"]
            if not self.problems
            else [f"final assembly: {p}" for p in self.problems]
        )
        tail = [f"report: {self.outputs.report}"] if self.outputs.report else []
        return head + (check if r.status == "verified" else []) + self.outputs.notes + tail


def run_folder(run: str | Path, root: Path = Path("runs")) -> Path:
    """A run folder from a path or a run id under ``root``."""
    path = Path(run)
    if (path / DB_NAME).is_file():
        return path
    if (root / str(run) / DB_NAME).is_file():
        return root / str(run)
    raise InputError(f"no run {str(run)!r}", str(run), f"a run folder holding {DB_NAME}; see roboasm runs")


def start_run(
    design: Path,
    task: str,
    llm: str | None,
    out: Path | None,
    options: RunOptions,
    *,
    record: Path | None = None,
    progress: Progress | None = None,
) -> RunOutcome:
    """``roboasm run``: a new run of ``task`` on the design folder ``design``."""
    from roboasm.llm.config import resolve_spec
    from roboasm.pipeline.plan import task_text

    task = task_text(task)

    layout = load_layout(design)
    spec, _, source = resolve_spec(llm, design)
    folder = out or Path("runs") / f"{datetime.now(UTC).strftime('%Y%m%d-%H%M%S')}-{layout.assembly.name}"
    meta = {
        "run_id": folder.name,
        "design": str(design),
        "task": task,
        "llm": str(spec),
        "options": options.model_dump() | {"llm_source": source, "record": str(record) if record else None},
    }
    store = RunStore.create(folder, meta)
    if progress is not None:
        progress(f"provider: {NOTICE if spec.kind == 'builtin' else spec} (from {source})")
    return _go(store, layout, options, spec_text=str(spec), record=record, progress=progress)


def resume_run(
    run: str | Path,
    *,
    replace: Mapping[str, Path] | None = None,
    llm: str | None = None,
    limits: Mapping[str, object] | None = None,
    progress: Progress | None = None,
) -> RunOutcome:
    """``roboasm resume``: continue a stopped or killed run; ``replace`` puts hand-edited scripts in place.

    The run's stored options apply again (limits count this invocation only); ``limits`` overrides some.
    """
    folder = run_folder(run)
    store = RunStore.open(folder)
    stored = store.load()
    kept = {k: v for k, v in stored.options.items() if k in RunOptions.model_fields}
    options = RunOptions.model_validate(kept | dict(limits or {}))
    layout = load_layout(Path(stored.design))
    scripts = {step: _read(path) for step, path in (replace or {}).items()}
    return _go(store, layout, options, spec_text=llm or stored.llm, progress=progress, replace=scripts)


def _read(path: Path) -> str:
    if not path.is_file():
        raise InputError("script not found", str(path), "--replace STEP=FILE with an existing .py file")
    return path.read_text(encoding="utf-8")


def _go(
    store: RunStore,
    layout: Layout,
    options: RunOptions,
    *,
    spec_text: str,
    record: Path | None = None,
    progress: Progress | None = None,
    replace: Mapping[str, str] | None = None,
) -> RunOutcome:
    from roboasm.llm.config import resolve_spec
    from roboasm.llm.registry import make_provider
    from roboasm.pipeline.agents import design_aliases

    spec, settings, _ = resolve_spec(spec_text, layout.folder)
    budget = Budget(options)  # limits apply to each invocation: a resumed run gets them afresh
    provider = MeteredProvider(make_provider(spec, settings, record=record), budget)
    pipeline = Pipeline(
        store, layout, provider, options, aliases=design_aliases(layout.folder), progress=progress
    )
    for step, script in (replace or {}).items():
        pipeline.replace(step, script)
    final = pipeline.run()
    problems = _final_check(final, layout) if final.status == "verified" else []
    outputs = write_outputs(final, layout, store.folder, pictures=options.pictures)
    store.close()
    return RunOutcome(final, store.folder, outputs, problems)


def _final_check(record: RunRecord, layout: Layout) -> list[str]:
    from roboasm.verify.assembly import assembly_problems
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

    last = record.steps[-1].state_after if record.steps else None
    if last is None:
        return ["no final state stored"]
    return assembly_problems(Simulation(layout, CellState.model_validate(last)))


def list_runs(root: Path) -> list[str]:
    """One line per run under ``root``: id, status, verified/total, design, task."""
    lines = []
    for db in sorted(root.glob(f"*/{DB_NAME}")):
        store = RunStore.open(db.parent)
        r = store.load()
        store.close()
        lines.append(
            f"{r.run_id}  {r.status:<8}  {len(r.verified())}/{len(r.plan)}  {r.design}  {json.dumps(r.task)}"
        )
    return lines or [f"no runs under {root}"]


@dataclass(frozen=True)
class ReplayOutcome:
    """A stored run's verified scripts run again in a fresh simulation, each verified again."""

    steps: list[tuple[str, str]]
    problems: list[str]

    @property
    def ok(self) -> bool:
        """Every script passed again and the final assembly is as designed."""
        return all(stage == "passed" for _, stage in self.steps) and not self.problems

    def lines(self) -> list[str]:
        """One line per step, then the final check."""
        out = [f"{step}: {stage}" for step, stage in self.steps]
        return out + (
            ["final assembly: as designed"]
            if not self.problems
            else [f"final assembly: {p}" for p in self.problems]
        )


def replay_run(run: str | Path) -> ReplayOutcome:
    """``roboasm replay``: the verified program, step by step, isolated and verified, from the start."""
    from roboasm.runner.attempt import evaluate
    from roboasm.verify.assembly import assembly_problems
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

    store = RunStore.open(run_folder(run))
    record = store.load()
    store.close()
    layout = load_layout(Path(record.design))
    sim = Simulation(layout, CellState.model_validate(record.initial_state) if record.initial_state else None)
    steps = []
    for step in record.verified():
        verdict = evaluate(f"```python\n{step.script}```", step.subtask, sim)
        steps.append(
            (step.subtask.id, verdict.stage if verdict.passed else f"{verdict.stage}: {verdict.feedback()}")
        )
        if not verdict.passed:
            return ReplayOutcome(steps, [f"stopped at {step.subtask.id}"])
    return ReplayOutcome(steps, assembly_problems(sim))


def report_run(run: str | Path, *, pictures: bool = True) -> Outputs:
    """``roboasm report``: rebuild the scripts, program, plan, pictures and report of a stored run."""
    folder = run_folder(run)
    store = RunStore.open(folder)
    record = store.load()
    store.close()
    return write_outputs(record, load_layout(Path(record.design)), folder, pictures=pictures)


def view_run(run: str | Path, out: Path | None = None, *, attempts: bool = False) -> Path:
    """``roboasm view``: write the run's 3D view (``index.html``) into ``out`` (default RUN/view);
    with ``attempts``, the failed attempts too."""
    from roboasm.export.view import write_view

    folder = run_folder(run)
    store = RunStore.open(folder)
    record = store.load()
    store.close()
    return write_view(record, load_layout(Path(record.design)), out or folder / "view", attempts=attempts)


def export_run(run: str | Path, fmt: str, out: Path | None = None) -> list[str]:
    """``roboasm export``: the verified run as programs for the real cell (``urscript``)."""
    from roboasm.export.urscript import export_urscript

    if fmt != "urscript":
        raise InputError(f"unknown export format {fmt!r}", "--format", "valid formats: urscript")
    folder = run_folder(run)
    store = RunStore.open(folder)
    record = store.load()
    store.close()
    if record.status != "verified":
        raise InputError(f"run {record.run_id} is {record.status}", str(folder), "export a verified run")
    export = export_urscript(record, load_layout(Path(record.design)))
    paths = export.write(out or folder / "urscript")
    cycle = [
        f"estimated cycle time {robot}: {seconds:.1f} s" for robot, seconds in export.cycle_seconds.items()
    ]
    return [*(str(p) for p in paths), *cycle]
