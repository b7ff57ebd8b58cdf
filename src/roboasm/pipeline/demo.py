"""The offline demo behind ``roboasm demo``: extract the assembly information and picture the cell."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from roboasm.design.extract import extract_design
from roboasm.design.model import Assembly

__all__ = ["DemoSummary", "run_demo"]


@dataclass(frozen=True)
class DemoSummary:
    """The demo's result: the assembly, where it was written, and the cell picture if any."""

    assembly: Assembly
    assembly_path: Path
    picture: Path | None = None

    def table(self) -> Any:
        """A rich renderable: parts, and the assembly sequence."""
        from rich.console import Group
        from rich.table import Table

        a = self.assembly
        parts = Table(
            title=f"{a.name}: {len(a.parts)} parts, {len(a.contacts)} contacts, {len(a.joints)} joints"
        )
        for col in ("id", "description", "CAD name", "class", "mass g"):
            parts.add_column(col, justify="right" if col == "mass g" else "left")
        for p in a.parts:
            parts.add_row(p.id, p.description or "-", p.name, p.part_class, f"{p.mass * 1e3:.1f}")
        seq = Table(title="assembly sequence" + (" (derived by disassembly)" if a.sequence_derived else ""))
        for col in ("step", "part", "relation", "host", "direction"):
            seq.add_column(col)
        names = {p.id: p.description or p.name for p in a.parts}
        for s in a.sequence:
            direction = (
                "-" if s.direction is None else "(" + ", ".join(f"{v:+.0f}" for v in s.direction) + ")"
            )
            seq.add_row(
                str(s.index),
                f"{s.part} {names[s.part]}",
                s.relation,
                f"{s.host} {names[s.host]}" if s.host else "-",
                direction,
            )
        return Group(parts, seq)


def run_demo(design: Path, out: Path) -> DemoSummary:
    """The main job, offline: today, extract the assembly information and picture the workcell."""
    result = extract_design(design)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "assembly.json"
    path.write_text(result.assembly.to_json(), encoding="utf-8")
    picture = None
    if (design / "workcell.toml").is_file() and (design / "assembly.json").is_file():
        from roboasm.workcell.picture import render_design

        picture = out / "cell.png"
        render_design(design, picture, "overview", None, "960x720")
    return DemoSummary(result.assembly, path, picture)
