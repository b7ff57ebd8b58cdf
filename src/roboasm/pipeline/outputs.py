"""What a run leaves in its folder besides the store: one module per verified subtask, the program
that runs them in order, the plan, the report (with pictures) -- all rebuilt from the store."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from roboasm.agents.plans import plan_json
from roboasm.planner import NOTICE
from roboasm.records import RunRecord
from roboasm.workcell.layout import Layout

__all__ = ["Outputs", "module_name", "write_outputs", "write_program"]


@dataclass(frozen=True)
class Outputs:
    """Paths written (report None when it could not be made) and what was left out, and why."""

    scripts: list[Path]
    program: Path
    plan: Path
    report: Path | None
    notes: list[str]


def module_name(step: str, behavior: str) -> str:
    """``s05_release``: the module a verified subtask's script is saved as."""
    return f"{step}_{behavior.lower()}"


def write_program(record: RunRecord, folder: Path) -> tuple[list[Path], Path]:
    """``scripts/<step>_<behavior>.py`` per verified subtask, and ``program.py`` running them in order."""
    scripts = folder / "scripts"
    scripts.mkdir(parents=True, exist_ok=True)
    for old in scripts.glob("s*.py"):
        old.unlink()
    (scripts / "__init__.py").write_text(
        '"""The verified subtask scripts of this run."""\n', encoding="utf-8"
    )
    paths, names = [], []
    for step in record.verified():
        name = module_name(step.subtask.id, step.subtask.behavior.value)
        path = scripts / f"{name}.py"
        path.write_text(step.script or "", encoding="utf-8")
        paths.append(path)
        names.append(name)
    program = folder / "program.py"
    program.write_text(_program(record, names), encoding="utf-8")
    return paths, program


def _program(record: RunRecord, names: list[str]) -> str:
    who = NOTICE if record.llm == "builtin" else record.llm
    imports = "\n".join(f"from scripts import {n}" for n in names)
    steps = "\n".join(f"    {n}," for n in names)
    return (
        f'"""The verified program for {record.design}: {record.task}.\n\n'
        f"Written by {who}, every subtask verified in simulation by roboasm. Replay it with\n"
        f"`roboasm replay {record.run_id}`; export it for the real cell with `roboasm export`.\n"
        '"""\n\n'
        f"{imports}\n\nSTEPS = [\n{steps}\n]\n\n\n"
        "def main(workcell):  # type: ignore[no-untyped-def]\n"
        '    """Run every verified subtask\'s script in plan order."""\n'
        "    for step in STEPS:\n"
        "        step.main(workcell)\n"
    )


def write_outputs(record: RunRecord, layout: Layout, folder: Path, *, pictures: bool = True) -> Outputs:
    """Every output of ``record`` in ``folder``; pictures and the report off the validation path."""
    scripts, program = write_program(record, folder)
    plan = folder / "plan.json"
    plan.write_text(plan_json(record.plan) + "\n", encoding="utf-8")
    report, notes = _report(record, layout, folder, pictures)
    return Outputs(scripts, program, plan, report, notes)


def _report(record: RunRecord, layout: Layout, folder: Path, pictures: bool) -> tuple[Path | None, list[str]]:
    from roboasm.export.pictures import PictureError, render_steps
    from roboasm.export.report import write_report

    notes: list[str] = []
    images, why = None, "" if pictures else "turned off (--no-pictures)"
    extra = _cycle_times(record, layout)
    if pictures:
        try:
            images = render_steps(record, layout, folder / "pictures")
        except PictureError as exc:
            why = str(exc)
            notes.append(f"no pictures: {exc}")
        extra.append(("3D view", _view(record, layout, folder)))
    paths = write_report(record, folder, images, pictures_error=why, extra=extra)
    return paths.html, notes


def _view(record: RunRecord, layout: Layout, folder: Path) -> str:
    """Write the run's 3D view beside the report; how the report names it."""
    from roboasm.export.view import write_view

    page = write_view(record, layout, folder / "view")
    return f"{page.relative_to(folder).as_posix()} (open it in a browser; `roboasm view --serve` serves it)"


def _cycle_times(record: RunRecord, layout: Layout) -> list[tuple[str, str]]:
    """The estimated cycle time per robot of the URScript export (verified runs only)."""
    if record.status != "verified":
        return []
    from roboasm.export.urscript import export_urscript

    export = export_urscript(record, layout)
    return [
        (f"Estimated cycle time, {r}", f"{s:.1f} s (URScript export)")
        for r, s in export.cycle_seconds.items()
    ]
