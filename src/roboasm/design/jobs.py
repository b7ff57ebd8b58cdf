"""The design jobs behind the CLI: extract to files, and the offline demo."""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from roboasm.design.extract import ExtractResult, extract_design
from roboasm.design.model import Assembly
from roboasm.errors import InputError

if TYPE_CHECKING:
    from roboasm.design.disassembly import Holdable

__all__ = ["ExtractReport", "extract_to_files", "write_meshes"]


@dataclass(frozen=True)
class ExtractReport:
    """What ``extract`` did, for the CLI to print."""

    assembly: Assembly
    output: str
    meshes_written: int = 0
    meshes_reused: int = 0
    notes: list[str] = field(default_factory=list)

    def lines(self) -> list[str]:
        """Human-readable lines (for stderr, so stdout can carry the JSON)."""
        a = self.assembly
        out = [
            f"{a.name}: {len(a.parts)} parts, {len(a.contacts)} contacts, {len(a.joints)} joints, "
            f"{len(a.sequence)} sequence steps{' (derived by disassembly)' if a.sequence_derived else ''}",
            f"wrote {self.output}",
        ]
        if self.meshes_written or self.meshes_reused:
            out.append(f"meshes: {self.meshes_written} computed, {self.meshes_reused} unchanged")
        return out + [f"warning: {w}" for w in a.warnings] + self.notes


def extract_to_files(
    design: Path,
    output: Path | None,
    meshes: bool | None,
    derive_sequence: bool = True,
    holdable: Holdable | None = None,
) -> ExtractReport:
    """Extract ``design``; write assembly.json (and meshes for a design folder); ``holdable`` as
    for :func:`~roboasm.design.extract.extract_design`."""
    result = extract_design(design, derive_sequence, holdable)
    want_meshes = (design / "design.toml").is_file() if meshes is None else meshes
    written = reused = 0
    assembly = result.assembly
    if want_meshes:
        assembly, written, reused = write_meshes(result)
    target = _output_path(design, output, result)
    text = assembly.to_json()
    if target is None:
        sys.stdout.write(text)
    else:
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text, encoding="utf-8")
    return ExtractReport(assembly, str(target or "<stdout>"), written, reused)


def _output_path(design: Path, output: Path | None, result: ExtractResult) -> Path | None:
    if output is not None:
        return None if str(output) == "-" else output
    if design.is_dir() and result.folder is not None:
        return result.folder.assembly
    return None


def write_meshes(result: ExtractResult) -> tuple[Assembly, int, int]:
    """Export meshes and convex pieces into the design folder; return the updated assembly."""
    if result.folder is None:
        raise InputError(
            "--meshes needs a design folder (a folder with design.toml)",
            hint="run on the folder, or use --no-meshes",
        )
    if not result.shapes:
        return result.assembly, 0, 0
    from roboasm.design.meshes import export_meshes

    files = export_meshes(result.shapes, result.folder.root, profile=result.folder.config().collision)
    parts = [_with_files(p, files) for p in result.assembly.parts]
    reused = sum(f.reused for f in files.values())
    return result.assembly.model_copy(update={"parts": parts}), len(files) - reused, reused


def _with_files(part: Any, files: dict[str, Any]) -> Any:
    key = Path(part.mesh).stem if part.mesh else None
    if key not in files:
        return part
    return part.model_copy(update={"mesh": files[key].mesh, "collision": list(files[key].collision)})
