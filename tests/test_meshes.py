"""Visual meshes and convex collision pieces from real OCP shapes, real CoACD and real trimesh."""

from __future__ import annotations

import hashlib
import json
import logging
import math
import shutil
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest
import trimesh
from OCP.BRep import BRep_Builder
from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon
from OCP.BRepGProp import BRepGProp
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox, BRepPrimAPI_MakeCylinder, BRepPrimAPI_MakePrism
from OCP.gp import gp_Pnt, gp_Trsf, gp_Vec
from OCP.GProp import GProp_GProps
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS_Compound

from roboasm.design.meshes import MAX_CONVEX_HULLS, MeshFiles, export_meshes
from roboasm.design.pieces import CUT_VERSION, cut_pieces, features
from roboasm.design.step_writer import box, cut, cylinder, fuse
from roboasm.errors import CadError

MANIFEST = Path("collision/manifest.json")


def make_box() -> Any:
    """A 20 x 10 x 5 mm box with a corner at the origin."""
    return BRepPrimAPI_MakeBox(20.0, 10.0, 5.0).Shape()


def make_ring() -> Any:
    """A 608-bearing-like ring: OD 22, ID 8, width 7 mm, axis z from z=0."""
    outer = BRepPrimAPI_MakeCylinder(11.0, 7.0).Shape()
    return BRepAlgoAPI_Cut(outer, BRepPrimAPI_MakeCylinder(4.0, 7.0).Shape()).Shape()


def make_nut() -> Any:
    """An M6-like hex nut: 11 mm across flats, 6.5 mm high, 6.8 mm bore, axis z from z=0."""
    polygon = BRepBuilderAPI_MakePolygon()
    for k in range(6):
        a = math.pi / 3 * k
        polygon.Add(gp_Pnt(6.35 * math.cos(a), 6.35 * math.sin(a), 0.0))
    polygon.Close()
    face = BRepBuilderAPI_MakeFace(polygon.Wire()).Face()
    prism = BRepPrimAPI_MakePrism(face, gp_Vec(0.0, 0.0, 6.5)).Shape()
    return BRepAlgoAPI_Cut(prism, BRepPrimAPI_MakeCylinder(3.4, 6.5).Shape()).Shape()


def ocp_volume_m3(shape: Any) -> float:
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    return float(props.Mass()) * 1e-9


def load(folder: Path, rel: str) -> trimesh.Trimesh:
    return trimesh.load(folder / rel, force="mesh")


def inside_convex(mesh: trimesh.Trimesh, point: Any, tol: float = 1e-9) -> bool:
    """Point-in-convex-mesh by the face plane equations (outward normals)."""
    offsets = np.einsum("ij,ij->i", mesh.face_normals, np.asarray(point) - mesh.triangles[:, 0])
    return bool(np.all(offsets <= tol))


def is_convex(mesh: trimesh.Trimesh, tol: float = 1e-9) -> bool:
    """Closed, outward wound, and every vertex behind every face plane."""
    relative = mesh.vertices[None, :, :] - mesh.triangles[:, None, 0, :]
    offsets = np.einsum("fj,fvj->fv", mesh.face_normals, relative)
    return bool(mesh.is_watertight and mesh.volume > 0 and np.all(offsets <= tol))


def mtimes(folder: Path) -> dict[str, int]:
    return {str(p.relative_to(folder)): p.stat().st_mtime_ns for p in folder.rglob("*.stl")}


SHAPES = {"box": make_box, "ring": make_ring, "nut": make_nut}


@pytest.fixture(scope="module")
def shapes() -> dict[str, Any]:
    return {key: make() for key, make in SHAPES.items()}


@pytest.fixture(scope="module")
def exported(
    tmp_path_factory: pytest.TempPathFactory, shapes: dict[str, Any]
) -> tuple[Path, dict[str, MeshFiles]]:
    folder = tmp_path_factory.mktemp("design")
    return folder, export_meshes(shapes, folder, seed=0)


@pytest.fixture
def copy(exported: tuple[Path, dict[str, MeshFiles]], tmp_path: Path) -> Path:
    """A private copy of the exported design folder, file times preserved."""
    return Path(shutil.copytree(exported[0], tmp_path / "design"))


def test_returns_design_relative_paths(exported: tuple[Path, dict[str, MeshFiles]]) -> None:
    folder, files = exported
    assert files["box"] == MeshFiles("meshes/box.stl", ["collision/box_00.stl"])
    assert files["ring"].collision[0] == "collision/ring_00.stl"
    for entry in files.values():
        assert all((folder / rel).is_file() for rel in [entry.mesh, *entry.collision])


@pytest.mark.parametrize("key", sorted(SHAPES))
def test_visual_mesh_volume_within_one_percent(
    exported: tuple[Path, dict[str, MeshFiles]], shapes: dict[str, Any], key: str
) -> None:
    folder, files = exported
    mesh = load(folder, files[key].mesh)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert mesh.volume == pytest.approx(ocp_volume_m3(shapes[key]), rel=0.01)


def test_files_are_in_metres_in_the_product_frame(
    exported: tuple[Path, dict[str, MeshFiles]],
) -> None:
    folder, files = exported
    box = load(folder, files["box"].mesh)
    np.testing.assert_allclose(box.bounds, [[0, 0, 0], [0.02, 0.01, 0.005]], atol=1e-9)
    ring = load(folder, files["ring"].mesh)
    np.testing.assert_allclose(ring.bounds, [[-0.011, -0.011, 0], [0.011, 0.011, 0.007]], atol=1e-4)
    pieces = [load(folder, rel) for rel in files["ring"].collision]
    np.testing.assert_allclose(trimesh.util.concatenate(pieces).bounds, ring.bounds, atol=5e-4)


def test_convex_box_is_its_own_single_hull(exported: tuple[Path, dict[str, MeshFiles]]) -> None:
    folder, files = exported
    (piece,) = [load(folder, rel) for rel in files["box"].collision]
    assert is_convex(piece)
    assert piece.volume == pytest.approx(1e-6, rel=1e-6)


@pytest.mark.parametrize(("key", "bore_radius_m"), [("ring", 0.004), ("nut", 0.0034)])
def test_holed_parts_split_into_convex_pieces_that_leave_the_bore_open(
    exported: tuple[Path, dict[str, MeshFiles]], key: str, bore_radius_m: float
) -> None:
    folder, files = exported
    pieces = [load(folder, rel) for rel in files[key].collision]
    assert 3 <= len(pieces) <= MAX_CONVEX_HULLS
    assert all(is_convex(p) for p in pieces)
    for z in (0.001, 0.0032, 0.005):
        assert not any(inside_convex(p, (0.0, 0.0, z)) for p in pieces)
    wall = (bore_radius_m + 0.001, 0.0, 0.0032)  # a point in the material is covered
    assert any(inside_convex(p, wall) for p in pieces)


def test_pieces_load_into_mujoco(exported: tuple[Path, dict[str, MeshFiles]]) -> None:
    folder, files = exported
    spec = mujoco.MjSpec()
    rels = [rel for entry in files.values() for rel in entry.collision]
    for i, rel in enumerate(rels):
        spec.add_mesh(name=f"m{i}", file=str(folder / rel))
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"m{i}")
    model = spec.compile()
    assert model.nmesh == len(rels)
    assert float(np.abs(model.mesh_vert).max()) < 0.02  # metres, not millimetres


def test_manifest_records_hash_parameters_and_outputs(
    exported: tuple[Path, dict[str, MeshFiles]],
) -> None:
    folder, files = exported
    parts = json.loads((folder / MANIFEST).read_text())["parts"]
    assert sorted(parts) == sorted(SHAPES)
    for key, entry in parts.items():
        digest = hashlib.sha256((folder / files[key].mesh).read_bytes()).hexdigest()
        assert entry["mesh_sha256"] == digest
        assert entry["collision"] == files[key].collision
        assert entry["params"]["seed"] == 0 and entry["params"]["threshold"] == 0.05
    assert parts["box"]["convex"] and not parts["ring"]["convex"]


def test_second_call_skips_decomposition_and_rewrites_nothing(
    exported: tuple[Path, dict[str, MeshFiles]],
    copy: Path,
    shapes: dict[str, Any],
    caplog: pytest.LogCaptureFixture,
) -> None:
    before = mtimes(copy)
    manifest = (copy / MANIFEST).stat().st_mtime_ns
    with caplog.at_level(logging.DEBUG, logger="roboasm.design.meshes"):
        files = export_meshes(shapes, copy, seed=0)
    assert mtimes(copy) == before and (copy / MANIFEST).stat().st_mtime_ns == manifest
    skipped = [r.getMessage() for r in caplog.records if "skipped" in r.getMessage()]
    assert len(skipped) == len(SHAPES)
    assert all(f.reused for f in files.values())
    assert not any(f.reused for f in exported[1].values())
    assert {k: (f.mesh, f.collision) for k, f in files.items()} == {
        k: (f.mesh, f.collision) for k, f in exported[1].items()
    }


def test_same_inputs_and_seed_give_identical_files(
    exported: tuple[Path, dict[str, MeshFiles]], tmp_path: Path
) -> None:
    folder, files = exported
    again = export_meshes({"box": make_box(), "ring": make_ring()}, tmp_path, seed=0)
    assert again == {key: files[key] for key in ("box", "ring")}
    for entry in again.values():
        for rel in [entry.mesh, *entry.collision]:
            assert (tmp_path / rel).read_bytes() == (folder / rel).read_bytes(), rel


def test_existing_triangulation_on_the_input_does_not_change_the_mesh(copy: Path) -> None:
    ring = make_ring()
    BRepMesh_IncrementalMesh(ring, 1.0, False, 1.0, False)  # a coarse mesh left on the shape
    before = (copy / "meshes/ring.stl").read_bytes()
    export_meshes({"ring": ring}, copy)  # an equal hash: cached, so this is fast
    assert (copy / "meshes/ring.stl").read_bytes() == before


def test_new_parameters_recompute_and_dropped_keys_are_removed(copy: Path) -> None:
    files = export_meshes({"box": make_box()}, copy, seed=1)
    parts = json.loads((copy / MANIFEST).read_text())["parts"]
    assert list(parts) == ["box"] and parts["box"]["params"]["seed"] == 1
    remaining = sorted(str(p.relative_to(copy)) for p in copy.rglob("*.stl"))
    assert remaining == sorted([files["box"].mesh, *files["box"].collision])


def test_missing_piece_or_broken_manifest_is_rebuilt(copy: Path) -> None:
    (copy / "collision/box_00.stl").unlink()
    export_meshes({"box": make_box()}, copy)
    assert (copy / "collision/box_00.stl").is_file()
    (copy / MANIFEST).write_text("{not json")
    assert export_meshes({"box": make_box()}, copy)["box"].collision == ["collision/box_00.stl"]


@pytest.mark.parametrize("key", ["moved", "plaque_décalée"])
def test_shape_location_is_applied(tmp_path: Path, key: str) -> None:
    trsf = gp_Trsf()
    trsf.SetTranslation(gp_Vec(10.0, 0.0, 0.0))
    moved = make_box().Moved(TopLoc_Location(trsf))
    files = export_meshes({key: moved}, tmp_path)
    assert files[key].collision == [f"collision/{key}_00.stl"]
    bounds = load(tmp_path, files[key].mesh).bounds
    np.testing.assert_allclose(bounds, [[0.01, 0, 0], [0.03, 0.01, 0.005]], atol=1e-9)


def test_shape_without_faces_is_a_cad_error(tmp_path: Path) -> None:
    empty = TopoDS_Compound()
    BRep_Builder().MakeCompound(empty)
    with pytest.raises(CadError, match="no faces"):
        export_meshes({"empty": empty}, tmp_path)


@pytest.mark.parametrize("key", ["../evil", "a/b", "", ".hidden"])
def test_unsafe_keys_are_refused(tmp_path: Path, key: str) -> None:
    with pytest.raises(ValueError, match="safe file stem"):
        export_meshes({key: make_box()}, tmp_path)


# --- the fast profile: cut along the part's features --------------------------------------


def make_block() -> Any:
    """The shaft-support block of the shaft_wheels generator: a foot with two mounting holes (r 4.5,
    along z at y = +-27.5), a body with a through bore (r 5.025 along x at z = 35)."""
    foot = box((-25, -35, 0), (25, 35, 12))
    body = fuse(foot, box((-25, -20, 0), (25, 20, 53)))
    bore = cylinder(5.025, 50, (-25, 0, 35), (1, 0, 0))
    return cut(body, bore, *(cylinder(4.5, 12, (0, s * 27.5, 0)) for s in (-1, 1)))


def make_bracket() -> Any:
    """An L bracket (flange along x, leg up z, 4 mm thick) with holes along z and along x."""
    body = fuse(box((0, -20, 0), (40, 20, 4)), box((0, -20, 0), (4, 20, 40)))
    flange = [cylinder(3.3, 4, (22, s * 10, 0)) for s in (-1, 1)]
    leg = [cylinder(3.3, 4, (0, s * 10, 22), (1, 0, 0)) for s in (-1, 1)]
    return cut(body, *flange, *leg)


# (start, direction, length, radius) of each hole, mm, in the part's frame
FAST_HOLES: dict[str, list[tuple[tuple[float, float, float], tuple[float, float, float], float, float]]] = {
    "block": [((-25, 0, 35), (1, 0, 0), 50, 5.025)]
    + [((0, s * 27.5, 0), (0, 0, 1), 12, 4.5) for s in (-1, 1)],
    "bracket": [((22, s * 10, 0), (0, 0, 1), 4, 3.3) for s in (-1, 1)]
    + [((0, s * 10, 22), (1, 0, 0), 4, 3.3) for s in (-1, 1)],
    "ring": [((0, 0, 0), (0, 0, 1), 7, 4.0)],
    "nut": [((0, 0, 0), (0, 0, 1), 6.5, 3.4)],
}
FAST_SHAPES = {
    "block": make_block,
    "bracket": make_bracket,
    "ring": make_ring,
    "nut": make_nut,
    "box": make_box,
}
# pieces' total volume over the part's: the pieces around a bore fill the chords of their arcs
FAST_VOLUME_RATIO = {"block": 1.01, "bracket": 1.02, "ring": 1.03, "nut": 1.07, "box": 1.0 + 1e-6}


@pytest.fixture(scope="module")
def fast(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, MeshFiles]]:
    folder = tmp_path_factory.mktemp("fast")
    return folder, export_meshes({k: make() for k, make in FAST_SHAPES.items()}, folder, profile="fast")


def hole_samples(start: Any, direction: Any, length: float, radius: float) -> np.ndarray:
    """Points (m) on a hole's axis and at 0.6 of its radius around it, along its length."""
    d = np.asarray(direction, dtype=float)
    u = np.cross(d, [1.0, 0.0, 0.0] if abs(d[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(d, u)
    points = []
    for t in np.linspace(0.02, 0.98, 9) * length:
        centre = np.asarray(start, dtype=float) + t * d
        points.append(centre)
        points += [
            centre + 0.6 * radius * (math.cos(a) * u + math.sin(a) * v) for a in np.arange(16) * math.pi / 8
        ]
    return np.array(points) * 1e-3


def winding_inside(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """Inside a closed mesh by the generalised winding number (no ray tests: rtree-free)."""
    a, b, c = (mesh.triangles[None, :, i, :] - points[:, None, :] for i in range(3))
    la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
    det = np.einsum("ptj,ptj->pt", a, np.cross(b, c))
    dots = la * lb * lc + np.einsum("ptj,ptj->pt", a, b) * lc
    dots += np.einsum("ptj,ptj->pt", a, c) * lb + np.einsum("ptj,ptj->pt", b, c) * la
    return np.arctan2(det, dots).sum(axis=1) / (2 * math.pi) > 0.5


@pytest.mark.parametrize("key", sorted(FAST_HOLES))
def test_fast_pieces_leave_every_hole_open(fast: tuple[Path, dict[str, MeshFiles]], key: str) -> None:
    folder, files = fast
    pieces = [load(folder, rel) for rel in files[key].collision]
    assert pieces and all(is_convex(p, tol=1e-7) for p in pieces)  # float32 STL: 0.1 um
    for hole in FAST_HOLES[key]:
        for point in hole_samples(*hole):
            assert not any(inside_convex(p, point) for p in pieces), (key, hole, point)


@pytest.mark.parametrize(("key", "bore_radius"), [("ring", 4.0), ("nut", 3.4)])
def test_fast_pieces_of_turned_parts_are_eighths_reaching_little_into_the_bore(
    fast: tuple[Path, dict[str, MeshFiles]], key: str, bore_radius: float
) -> None:
    folder, files = fast
    pieces = [load(folder, rel) for rel in files[key].collision]
    assert len(pieces) == 8
    turn = np.arange(32) * math.pi / 16 + 0.05
    for z in (0.5, 3.2, 6.0):
        ring = [(0.85 * bore_radius * math.cos(a), 0.85 * bore_radius * math.sin(a), z) for a in turn]
        assert not any(inside_convex(p, np.array(q) * 1e-3) for p in pieces for q in ring)


@pytest.mark.parametrize("key", sorted(FAST_SHAPES))
def test_fast_pieces_cover_the_part_and_little_else(
    fast: tuple[Path, dict[str, MeshFiles]], key: str
) -> None:
    folder, files = fast
    mesh = load(folder, files[key].mesh)
    pieces = [load(folder, rel) for rel in files[key].collision]
    assert 1 <= len(pieces) <= MAX_CONVEX_HULLS
    assert 1.0 - 1e-6 <= sum(p.volume for p in pieces) / mesh.volume <= FAST_VOLUME_RATIO[key]
    rng = np.random.default_rng(0)
    samples = mesh.bounds[0] + rng.random((600, 3)) * (mesh.bounds[1] - mesh.bounds[0])
    material = samples[winding_inside(mesh, samples)]
    assert len(material) > 50
    for point in material:
        assert any(inside_convex(p, point, tol=1e-7) for p in pieces), (key, point)


def test_fast_profile_is_byte_for_byte_deterministic(
    fast: tuple[Path, dict[str, MeshFiles]], tmp_path: Path
) -> None:
    folder, files = fast
    again = export_meshes({k: FAST_SHAPES[k]() for k in ("block", "nut")}, tmp_path, profile="fast")
    assert again == {k: files[k] for k in ("block", "nut")}
    for entry in again.values():
        for rel in [entry.mesh, *entry.collision]:
            assert (tmp_path / rel).read_bytes() == (folder / rel).read_bytes(), rel


def test_fast_manifest_records_the_cut_version_and_a_profile_change_recomputes(
    fast: tuple[Path, dict[str, MeshFiles]], tmp_path: Path
) -> None:
    folder = fast[0]
    parts = json.loads((folder / MANIFEST).read_text())["parts"]
    assert all(entry["params"]["cut"] == CUT_VERSION for entry in parts.values())
    assert parts["box"]["convex"] and not parts["block"]["convex"]
    target = Path(shutil.copytree(folder, tmp_path / "design"))
    again = export_meshes({"box": make_box()}, target, profile="fine")
    assert not again["box"].reused
    assert "cut" not in json.loads((target / MANIFEST).read_text())["parts"]["box"]["params"]


def test_fast_synthetic_plate_keeps_pin_holes_and_hex_pockets_open(tmp_path: Path) -> None:
    from roboasm.design.step_reader import read_step
    from roboasm.design.synthetic import write_synthetic

    write_synthetic(tmp_path / "s.step", 10, 0)
    plate = read_step(tmp_path / "s.step").parts[0]
    files = export_meshes({"plate": plate.shape}, tmp_path / "d", profile="fast")
    pieces = [load(tmp_path / "d", rel) for rel in files["plate"].collision]
    bounds = load(tmp_path / "d", files["plate"].mesh).bounds
    assert np.allclose(bounds * 1e3, [[0, 0, 0], [90, 60, 10]], atol=1e-3)  # 3 x 2 stations, 30 mm pitch
    for x, y in [(15 + 30 * i, 15 + 30 * j) for j in range(2) for i in range(3)][:5]:
        opening = np.array([[x, y, z] for z in (7.5, 8.5, 9.5)]) * 1e-3  # in a pin hole or a hex pocket
        assert not any(inside_convex(p, q) for p in pieces for q in opening), (x, y)
        assert any(inside_convex(p, np.array([x, y, 1.0]) * 1e-3) for p in pieces)  # floor below
    assert (
        1.0 - 1e-6 <= sum(p.volume for p in pieces) / load(tmp_path / "d", files["plate"].mesh).volume < 1.02
    )


def test_cap_merges_over_holes_and_an_oblique_bore_is_not_aligned(caplog: pytest.LogCaptureFixture) -> None:
    from roboasm.design.meshes import triangulate

    block = make_block()
    mesh = triangulate(block, "block")
    feats = features(block, mesh)
    assert feats.aligned and len(feats.voids) > 0
    with caplog.at_level(logging.WARNING, logger="roboasm.design.pieces"):
        assert len(cut_pieces(mesh, feats, 4, 4)) <= 4
    assert any("merging over holes" in r.getMessage() for r in caplog.records)
    tilted = cut(make_box(), cylinder(2.0, 30.0, (0, 5, 0), (1, 0, 1)))
    assert not features(tilted, triangulate(tilted, "tilted")).aligned
