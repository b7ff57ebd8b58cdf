"""Fusion 360 Gallery exports with a ``.step`` file per body: the B-rep makes them a STEP assembly.

The exports are written by :func:`roboasm.design.fusion_writer.write_fusion` in the dataset's real
structure (occurrence-only physical properties, cm, one ``<uuid>.step`` per body in centimetres),
from STEP designs made by the generators, so each has its STEP twin to be compared with.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from roboasm.design import generators
from roboasm.design.extract import extract_design
from roboasm.design.fusion_writer import write_fusion
from roboasm.design.model import Assembly
from roboasm.design.step_reader import read_step
from roboasm.pipeline.budget import RunOptions
from roboasm.pipeline.init import init_design
from roboasm.pipeline.jobs import start_run

from .test_cli import run


def _export(tmp_path: Path, make: Callable[..., Any] = generators.write_dowel_plate) -> tuple[Path, Path]:
    made = make(tmp_path / "design.step", seed=1)
    return made.path, write_fusion(read_step(made.path), tmp_path / "export")


def _facts(a: Assembly) -> dict[str, Any]:
    """What the cell and the plan are made from, by part id."""
    return {
        "parts": [(p.id, p.name, p.mass, p.pose.position, p.pose.quaternion, p.bbox) for p in a.parts],
        "contacts": sorted((c.a, c.b, c.kind) for c in a.contacts),
        "holes": sorted((h.part, h.diameter, h.origin, h.filled_by) for h in a.holes),
        "joints": sorted((j.a, j.b, j.kind, j.axis) for j in a.joints),
        "sequence": [(s.part, s.host, s.relation, s.direction) for s in a.sequence],
        "base": a.base_part,
    }


@pytest.mark.parametrize(
    "make", [generators.write_dowel_plate, generators.write_bracket_screws, generators.write_shaft_wheels]
)
def test_a_fusion_export_with_body_step_files_extracts_as_its_step_twin(
    tmp_path: Path, make: Callable[..., Any]
) -> None:
    """Masses, poses, contacts, holes, fits and the derived sequence come from the bodies' B-rep
    placed by the occurrence transforms, exactly as from the STEP file it was written from."""
    step, export = _export(tmp_path, make)
    fusion, twin = extract_design(export).assembly, extract_design(step).assembly
    assert fusion.source.format == "fusion360-gallery"
    assert _facts(fusion) == _facts(twin)
    assert fusion.contacts and fusion.holes and fusion.sequence_derived
    assert not [w for w in fusion.warnings if "estimated" in w or "no contacts" in w], fusion.warnings


def test_a_body_without_its_step_file_leaves_every_part_to_the_json_and_says_which(
    tmp_path: Path,
) -> None:
    """Geometry compares all parts with each other, so one body without a .step file means no
    part's B-rep is used; the warning names the body, and the masses still come from the
    occurrences' physical properties."""
    step, export = _export(tmp_path)
    bodies = json.loads(export.read_text())["bodies"]
    gone = sorted(bodies)[0]
    (export.parent / bodies[gone]["step"]).unlink()
    fusion, twin = extract_design(export).assembly, extract_design(step).assembly
    assert any(gone in w and "neither a .step file nor a closed .obj" in w for w in fusion.warnings)
    assert fusion.contacts == [] and fusion.sequence == []
    assert [p.mass for p in fusion.parts] == pytest.approx([p.mass for p in twin.parts], rel=1e-6)


def test_bodies_with_only_their_obj_meshes_get_solids_made_from_them(tmp_path: Path) -> None:
    """The dataset's fallback: a body without a .step file but with a closed .obj mesh (cm) gets
    a solid made from the mesh, with its cylinders fitted, so fits and the sequence still come
    from geometry."""
    made = generators.write_dowel_plate(tmp_path / "design.step", seed=1)
    export = write_fusion(read_step(made.path), tmp_path / "export", files=("obj",))
    fusion, twin = extract_design(export).assembly, extract_design(made.path).assembly
    facts, expected = _facts(fusion), _facts(twin)
    for key in ("contacts", "sequence", "base"):
        assert facts[key] == expected[key], key
    assert [j[:3] for j in facts["joints"]] == [j[:3] for j in expected["joints"]]
    assert [p.mass for p in fusion.parts] == pytest.approx([p.mass for p in twin.parts], rel=0.01)  # chords


def test_contacts_the_file_lists_are_checked_against_the_brep(tmp_path: Path) -> None:
    """A contact the JSON lists between parts the B-rep shows apart is named in a warning; the
    contacts are the geometry's."""
    step, export = _export(tmp_path)
    data = json.loads(export.read_text())
    occurrences = {o["name"]: k for k, o in data["occurrences"].items()}
    apart = [name for name in occurrences if "Pin" in name]  # the two dowels stand 80 mm apart
    fake = [
        {
            "entity_one": {
                "body": next(iter(data["occurrences"][occurrences[n]]["bodies"])),
                "occurrence": occurrences[n],
            }
        }
        for n in apart
    ]
    data["contacts"] = [{"entity_one": fake[0]["entity_one"], "entity_two": fake[1]["entity_one"]}]
    export.write_text(json.dumps(data))
    fusion, twin = extract_design(export).assembly, extract_design(step).assembly
    assert sorted((c.a, c.b) for c in fusion.contacts) == sorted((c.a, c.b) for c in twin.contacts)
    listed = [w for w in fusion.warnings if "contacts the file lists" in w]
    assert len(listed) == 1 and all(name in listed[0] for name in apart), fusion.warnings


def test_an_unreadable_body_step_file_is_one_line_naming_it(tmp_path: Path, capsys) -> None:
    """A body file that is not STEP is a one-line error naming the file, and exit code 2."""
    _, export = _export(tmp_path)
    body = sorted(json.loads(export.read_text())["bodies"])[0]
    (export.parent / f"{body}.step").write_text("not a step file")
    code, out, err = run(capsys, "extract", str(export), "-o", "-")
    assert code == 2 and out == "" and err.count("\n") == 1
    assert f"{body}.step" in err and "not a readable STEP file" in err


def test_init_and_run_on_a_fusion_export_assemble_it_like_a_step_file(tmp_path: Path) -> None:
    """``roboasm init assembly.json`` keeps the export (JSON and body files) in ``fusion/`` beside
    the extracted ``assembly.json``, and the built-in planner assembles the design verified."""
    _, export = _export(tmp_path)
    report = init_design(export, tmp_path / "design")
    folder = report.folder
    assert report.ready and report.derived_sequence, report.problems
    kept = sorted(p.name for p in (folder / "fusion").iterdir())
    bodies = json.loads(export.read_text())["bodies"]
    assert kept == sorted(["assembly.json", *(f"{b}.step" for b in bodies)])
    assert json.loads((folder / "assembly.json").read_text())["source"]["format"] == "fusion360-gallery"
    outcome = start_run(folder, "Assemble it", "builtin", tmp_path / "run", RunOptions(pictures=False))
    assert outcome.ok and all(s.status == "verified" for s in outcome.record.steps)
