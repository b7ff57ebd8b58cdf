"""``roboasm experiment NAME``: one of the paper's experiments, run and saved, as a library call."""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

from roboasm.errors import InputError
from roboasm.llm.base import Provider

__all__ = ["EXPERIMENTS", "run_experiment"]

EXPERIMENTS = ("gripper-selection", "debugging", "assembly")


class _Result(Protocol):
    def lines(self) -> list[str]: ...
    def save(self, folder: Path) -> list[Path]: ...


def run_experiment(
    name: str, design: Path, llm: str | None, out: Path, *, trials: int = 5, mode: str = "language"
) -> list[str]:
    """Run experiment ``name`` on ``design`` with the ``--llm`` provider; the lines to print."""
    from roboasm.llm.config import resolve_spec
    from roboasm.llm.registry import make_provider
    from roboasm.planner import NOTICE

    spec, settings, source = resolve_spec(llm, design)
    provider = make_provider(spec, settings)
    result = _run(name, design, provider, trials, mode)
    paths = result.save(out)
    who = NOTICE if spec.kind == "builtin" else str(spec)
    return [f"provider: {who} (from {source})", *result.lines(), *(f"wrote {p}" for p in paths)]


def _run(name: str, design: Path, chosen: Provider, trials: int, mode: str) -> _Result:
    if name == "gripper-selection":
        from roboasm.experiments.gripper_selection import run_gripper_selection

        return run_gripper_selection(design, chosen, trials, mode=mode)
    if name == "debugging":
        from roboasm.experiments.debugging import run_debugging

        return run_debugging(design, chosen)
    if name == "assembly":
        from roboasm.experiments.assembly import run_assembly_experiment

        return run_assembly_experiment(design, chosen)
    raise InputError(f"unknown experiment {name!r}", "roboasm experiment", f"valid: {', '.join(EXPERIMENTS)}")
