"""Parts given as triangle meshes: solids sewn from the triangles, cylinders fitted to the facets."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import trimesh

from roboasm.design import generators
from roboasm.design.extract import _Builder
from roboasm.design.geometry import cylindrical_faces, shape_props
from roboasm.design.mesh_solids import mesh_cylinders, solid_from_mesh
from roboasm.design.meshes import triangulate
from roboasm.design.step_reader import read_step


def _arrays(mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64)


def test_a_tessellated_pin_is_one_outward_cylinder_and_a_tube_has_its_bore_inward() -> None:
    pin = mesh_cylinders(*_arrays(trimesh.creation.cylinder(radius=3.0, height=20.0, sections=24)))
    assert len(pin) == 1 and pin[0].outward and pin[0].radius == pytest.approx(3.0, rel=1e-6)
    assert abs(pin[0].axis[2]) == pytest.approx(1.0) and pin[0].span[1] - pin[0].span[0] == pytest.approx(
        20.0
    )
    tube = trimesh.creation.annulus(r_min=2.0, r_max=5.0, height=8.0, sections=32)
    found = sorted(mesh_cylinders(*_arrays(tube)), key=lambda c: c.radius)
    assert [(round(c.radius, 6), c.outward) for c in found] == [(2.0, False), (5.0, True)]


def test_a_hex_prism_is_not_a_cylinder_though_its_corners_lie_on_a_circle() -> None:
    """A nut's six flats and a bolt head's are prisms, not coarse cylinders."""
    assert mesh_cylinders(*_arrays(trimesh.creation.cylinder(radius=5.0, height=4.0, sections=6))) == []


def test_a_solid_sewn_from_a_closed_mesh_has_its_volume_and_merged_faces() -> None:
    box = trimesh.creation.box(extents=(40.0, 30.0, 10.0))
    solid = solid_from_mesh(*_arrays(box))
    assert shape_props(solid).volume == pytest.approx(40 * 30 * 10 * 1e-9, rel=1e-9)
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer

    faces, explorer = 0, TopExp_Explorer(solid, TopAbs_FACE)
    while explorer.More():
        faces, _ = faces + 1, explorer.Next()
    assert faces == 6  # twelve triangles, six faces


@pytest.mark.parametrize("make", [generators.write_dowel_plate, generators.write_shaft_wheels])
def test_a_design_as_meshes_extracts_as_its_brep(tmp_path: Path, make) -> None:  # type: ignore[no-untyped-def]
    """Each part's triangulation, made a solid with fitted cylinders, gives the contacts, fits,
    holes and derived sequence the B-rep gives."""
    raw = read_step(make(tmp_path / "d.step", seed=1).path)
    meshed = []
    for p in raw.parts:
        mesh = triangulate(p.shape, p.product)
        cylinders = mesh_cylinders(mesh.vertices, mesh.faces)
        assert {(round(c.radius, 3), c.outward) for c in cylinders} <= {
            (round(c.radius, 3), c.outward) for c in cylindrical_faces(p.shape)
        }
        meshed.append(replace(p, shape=solid_from_mesh(mesh.vertices, mesh.faces), cylinders=cylinders))
    a = _Builder(replace(raw, parts=meshed), None, None, True).build().assembly
    b = _Builder(raw, None, None, True).build().assembly
    assert sorted((c.a, c.b) for c in a.contacts) == sorted((c.a, c.b) for c in b.contacts)
    assert sorted((j.a, j.b, j.kind) for j in a.joints) == sorted((j.a, j.b, j.kind) for j in b.joints)
    assert sorted((h.part, str(h.filled_by)) for h in a.holes) == sorted(
        (h.part, str(h.filled_by)) for h in b.holes
    )
    assert [(s.part, s.host, s.direction) for s in a.sequence] == [
        (s.part, s.host, s.direction) for s in b.sequence
    ]
    assert a.joints and a.sequence_derived
