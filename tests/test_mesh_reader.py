"""Mesh-only assemblies: per-part meshes and a poses file (ours, or ASAP's config.json).

The meshes are written by :func:`roboasm.design.mesh_writer.write_meshes` from STEP designs the
generators make, so each has its STEP twin to be compared with.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import trimesh
import yaml

from roboasm.design import generators
from roboasm.design.extract import extract_design
from roboasm.design.mesh_writer import write_meshes
from roboasm.design.model import Assembly
from roboasm.design.step_reader import read_step
from roboasm.pipeline.budget import RunOptions
from roboasm.pipeline.init import init_design
from roboasm.pipeline.jobs import start_run

from .test_cli import run


def _meshes(
    tmp_path: Path, make: Callable[..., Any] = generators.write_dowel_plate, **kw: Any
) -> tuple[Path, Path]:
    step = make(tmp_path / "design.step", seed=1).path
    return step, write_meshes(read_step(step), tmp_path / "parts", **kw)


def _relations(a: Assembly) -> dict[str, Any]:
    return {
        "contacts": sorted((c.a, c.b) for c in a.contacts),
        "joints": sorted((j.a, j.b, j.kind, j.axis) for j in a.joints),
        "holes": sorted((h.part, str(h.filled_by)) for h in a.holes),
        "sequence": [(s.part, s.host, s.relation, s.direction) for s in a.sequence],
        "base": a.base_part,
    }


@pytest.mark.parametrize(
    ("make", "suffix"),
    [
        (generators.write_dowel_plate, ".stl"),
        (generators.write_shaft_wheels, ".ply"),
        (generators.write_bracket_screws, ".glb"),
    ],
)
def test_a_mesh_assembly_extracts_the_relations_of_its_step_twin(
    tmp_path: Path, make: Callable[..., Any], suffix: str
) -> None:
    """Contacts from the meshes within 0.1 mm, pins in holes as cylindrical joints from fitted
    cylinders, holes and the sequence by disassembly: as from the B-rep; masses from the closed
    meshes within what tessellation loses."""
    step, poses = _meshes(tmp_path, make, suffix=suffix)
    meshes, twin = extract_design(poses.parent).assembly, extract_design(step).assembly
    assert meshes.source.format == "mesh" and meshes.source.length_unit_in_file == "mm"
    assert _relations(meshes) == _relations(twin)
    assert meshes.joints and meshes.sequence_derived and not meshes.warnings, meshes.warnings
    for m, t in zip(meshes.parts, twin.parts, strict=True):
        assert m.name == t.name and m.pose.position == pytest.approx(t.pose.position, abs=1e-9)
        assert m.mass == pytest.approx(t.mass, rel=0.02)  # chords cut inside round faces


def test_an_asap_config_places_each_obj_by_its_final_state_and_infers_the_unit(tmp_path: Path) -> None:
    """ASAP's layout: ``<k>.obj`` per part, ``final_state`` [x, y, z, rx, ry, rz] with fixed-axis
    angles, no unit: the unit is inferred from the assembly's size and named in a warning."""
    step, config = _meshes(tmp_path, layout="asap")
    meshes, twin = extract_design(config).assembly, extract_design(step).assembly
    assert sorted(p.name for p in meshes.parts) == [str(k) for k in range(len(twin.parts))]
    assert any("no 'units'; taken as mm" in w for w in meshes.warnings), meshes.warnings
    by_name = {p.name: p for p in meshes.parts}
    for k, t in enumerate(twin.parts):
        assert by_name[str(k)].pose.position == pytest.approx(t.pose.position, abs=1e-9)
        assert by_name[str(k)].pose.quaternion == pytest.approx(t.pose.quaternion, abs=1e-9) or (
            by_name[str(k)].pose.quaternion == pytest.approx(tuple(-q for q in t.pose.quaternion), abs=1e-9)
        )
    assert len(meshes.contacts) == len(twin.contacts) and meshes.sequence


def test_a_declared_unit_scales_meshes_and_positions(tmp_path: Path) -> None:
    """The same design written in cm and declared so reads as the mm one."""
    _, poses = _meshes(tmp_path)
    mm = extract_design(poses.parent).assembly
    data = yaml.safe_load(poses.read_text())
    cm = tmp_path / "cm"
    cm.mkdir()
    for part in data["parts"]:
        mesh = trimesh.load(poses.parent / part["mesh"], force="mesh")
        mesh.apply_scale(0.1)
        mesh.export(cm / part["mesh"])
        part["position"] = [v / 10 for v in part["position"]]
    (cm / "poses.yaml").write_text(yaml.safe_dump(data | {"units": "cm"}))
    a = extract_design(cm).assembly
    for cm_part, mm_part in zip(a.parts, mm.parts, strict=True):
        assert cm_part.pose.position == pytest.approx(mm_part.pose.position, abs=1e-9)
    assert _relations(a)["contacts"] == _relations(mm)["contacts"]


def test_an_open_mesh_is_a_warning_and_no_part_gets_a_solid(tmp_path: Path) -> None:
    _, poses = _meshes(tmp_path)
    first = yaml.safe_load(poses.read_text())["parts"][0]["mesh"]
    mesh = trimesh.load(poses.parent / first, force="mesh")
    trimesh.Trimesh(mesh.vertices, mesh.faces[:-4]).export(poses.parent / first)
    a = extract_design(poses.parent).assembly
    assert any(first in w and "not closed" in w for w in a.warnings), a.warnings
    assert a.contacts == [] and a.sequence == []


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d["parts"][0].update(mesh="gone.stl"), "mesh 'gone.stl' not found"),
        (lambda d: d.update(units="furlong"), "units 'furlong' is not a known length unit"),
        (lambda d: d["parts"][0].update(position=[1, 2]), "parts[0].position: must be a list of 3 numbers"),
        (lambda d: d.update(parts=[]), "no parts"),
    ],
)
def test_a_bad_poses_file_is_one_line_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], edit: Callable[[dict[str, Any]], None], message: str
) -> None:
    _, poses = _meshes(tmp_path)
    data = yaml.safe_load(poses.read_text())
    edit(data)
    poses.write_text(yaml.safe_dump(data))
    code, out, err = run(capsys, "extract", str(poses.parent), "-o", "-")
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert message in err and "poses.yaml" in err


def test_init_and_run_on_a_mesh_folder_assemble_it(tmp_path: Path) -> None:
    """``roboasm init FOLDER`` keeps the meshes and poses file in ``parts/``, and the built-in
    planner assembles the design verified, pins inserted along their fitted axes."""
    _, poses = _meshes(tmp_path)
    report = init_design(poses.parent, tmp_path / "design")
    folder = report.folder
    assert report.ready and report.derived_sequence, report.problems
    kept = sorted(p.name for p in (folder / "parts").iterdir())
    assert kept == sorted(p.name for p in poses.parent.iterdir())
    assert json.loads((folder / "assembly.json").read_text())["source"]["format"] == "mesh"
    outcome = start_run(folder, "Assemble it", "builtin", tmp_path / "run", RunOptions(pictures=False))
    assert outcome.ok and all(s.status == "verified" for s in outcome.record.steps)
    assert [s.subtask.behavior for s in outcome.record.steps].count("Insert") >= 2
