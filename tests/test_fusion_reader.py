"""Tests for the Fusion 360 Gallery assembly reader (fixtures written by us in the dataset format).

Expected numbers are worked out by hand from the fixture JSON (cm) and written here in metres, so
a reader that skipped the unit conversion, composed transforms in the wrong order, read the
transform as rows instead of columns, or left body data in the body frame would fail.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from roboasm.design.fusion_reader import read_fusion
from roboasm.design.raw import RawAssembly, RawPart
from roboasm.errors import CadError

FIXTURES = Path(__file__).parent / "fixtures" / "fusion"
VALID = FIXTURES / "valid_assembly.json"
ARM = "/root/Arm Assembly:1"
LINK1, LINK2 = f"{ARM}/Link:1", f"{ARM}/Link:2"
RIM, TYRE, BRACKET, BASE = (
    "/root/Wheel:1/Rim",
    "/root/Wheel:1/Tyre",
    "/root/Bracket:1",
    "/root/Base Plate",
)

# Rotation of Arm Assembly:1 in the root: 90 deg about Z (x_axis (0,1,0), y_axis (-1,0,0)).
RZ90 = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
# Link:2 in the root = Rz90 @ Rx90: columns (0,1,0), (0,0,1), (1,0,0).
RZX = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def _pose(rotation: np.ndarray, translation: tuple[float, float, float]) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, :3], matrix[:3, 3] = rotation, translation
    return matrix


@pytest.fixture(scope="module")
def valid() -> RawAssembly:
    return read_fusion(VALID)


def _part(assembly: RawAssembly, path: str) -> RawPart:
    return next(p for p in assembly.parts if p.path == path)


def _write(tmp_path: Path, edit: Callable[[dict[str, Any]], None]) -> Path:
    """The valid fixture edited by ``edit``, written to ``tmp_path``."""
    data = copy.deepcopy(json.loads(VALID.read_text(encoding="utf-8")))
    edit(data)
    path = tmp_path / "assembly.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def _error(path: Path) -> str:
    with pytest.raises(CadError) as info:
        read_fusion(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: ")
    return message


# --- valid assembly: hierarchy ------------------------------------------------------------


def test_top_level_fields(valid: RawAssembly) -> None:
    assert valid.name == "Test Rover"
    assert valid.file == str(VALID)
    assert valid.format == "fusion360-gallery"
    assert valid.length_unit == "cm"


def test_parts_names_products_paths_parents(valid: RawAssembly) -> None:
    got = [(p.path, p.name, p.product, p.parent) for p in valid.parts]
    assert got == [
        (BASE, "Base Plate", "Base Plate", None),
        (LINK1, "Link:1", "Link", ARM),
        (LINK2, "Link:2", "Link", ARM),
        (RIM, "Wheel:1 (Rim)", "Wheel (Rim)", None),
        (TYRE, "Wheel:1 (Tyre)", "Wheel (Tyre)", None),
        (BRACKET, "Bracket:1", "Bracket", None),
    ]
    assert all(p.shape is None for p in valid.parts)


def test_hidden_body_is_not_a_part(valid: RawAssembly) -> None:
    assert not any("Construction" in p.path for p in valid.parts)


def test_sub_assembly_node(valid: RawAssembly) -> None:
    assert [(n.name, n.path, n.parent) for n in valid.nodes] == [("Arm Assembly:1", ARM, None)]
    np.testing.assert_allclose(valid.nodes[0].placement, _pose(RZ90, (0.10, 0.0, 0.05)), atol=1e-12)


def test_placements_cm_to_m_and_parent_then_child(valid: RawAssembly) -> None:
    expected = {
        BASE: np.eye(4),
        LINK1: _pose(RZ90, (0.10, 0.02, 0.05)),  # Rz90 @ (0.02, 0, 0) + (0.10, 0, 0.05)
        LINK2: _pose(RZX, (0.10, 0.0, 0.08)),  # Rz90 @ (0, 0, 0.03) + (0.10, 0, 0.05)
        RIM: _pose(np.eye(3), (0.0, 0.20, 0.0)),
        TYRE: _pose(np.eye(3), (0.0, 0.20, 0.0)),
        BRACKET: _pose(np.eye(3), (-0.05, 0.0, 0.0)),
    }
    for path, matrix in expected.items():
        placement = _part(valid, path).placement
        assert placement.shape == (4, 4) and placement.dtype == np.float64
        np.testing.assert_allclose(placement, matrix, atol=1e-12, err_msg=path)


# --- valid assembly: geometry -------------------------------------------------------------


def test_geometry_from_physical_properties_in_root_frame(valid: RawAssembly) -> None:
    # Link body: volume 8 cm^3, centre of mass (1, 0, 0) cm and box (-1,-1,-1)..(3,1,1) cm in
    # the body frame; each occurrence moves them differently.
    expected = {
        LINK1: ((0.10, 0.03, 0.05), (0.09, 0.01, 0.04), (0.11, 0.05, 0.06)),
        LINK2: ((0.10, 0.01, 0.08), (0.09, -0.01, 0.07), (0.11, 0.03, 0.09)),
        BASE: ((0.0, 0.0, -0.01), (-0.10, -0.10, -0.02), (0.10, 0.10, 0.0)),
        TYRE: ((0.0, 0.20, 0.005), (-0.05, 0.15, 0.0), (0.05, 0.25, 0.01)),
    }
    for path, (com, lo, hi) in expected.items():
        geometry = _part(valid, path).geometry
        assert geometry is not None
        np.testing.assert_allclose(geometry.center_of_mass, com, atol=1e-12, err_msg=path)
        np.testing.assert_allclose(geometry.bbox_min, lo, atol=1e-12, err_msg=path)
        np.testing.assert_allclose(geometry.bbox_max, hi, atol=1e-12, err_msg=path)
    volumes = {LINK1: 8e-6, LINK2: 8e-6, BASE: 1e-4, RIM: 2e-5, TYRE: 1e-5}
    for path, volume in volumes.items():
        geometry = _part(valid, path).geometry
        assert geometry is not None and geometry.volume == pytest.approx(volume, rel=1e-12)


def test_material_and_density_kg_per_m3(valid: RawAssembly) -> None:
    got = {p.path: (p.material, p.density) for p in valid.parts}
    assert got[LINK1][0] == "Steel" and got[LINK1][1] == pytest.approx(7850.0)
    assert got[BASE][0] == "Aluminum 6061" and got[BASE][1] == pytest.approx(2700.0)
    assert got[TYRE][0] == "Rubber" and got[TYRE][1] == pytest.approx(1100.0)
    assert got[BRACKET] == (None, None)


def test_geometry_from_obj_mesh_beside_json(valid: RawAssembly) -> None:
    # body-bracket-0000.obj: closed 2 cm cube, x in [0, 2], y, z in [-1, 1]; no JSON properties.
    geometry = _part(valid, BRACKET).geometry
    assert geometry is not None
    assert geometry.volume == pytest.approx(8e-6, rel=1e-9)
    np.testing.assert_allclose(geometry.center_of_mass, (-0.04, 0.0, 0.0), atol=1e-12)
    np.testing.assert_allclose(geometry.bbox_min, (-0.05, -0.01, -0.01), atol=1e-12)
    np.testing.assert_allclose(geometry.bbox_max, (-0.03, 0.01, 0.01), atol=1e-12)
    assert not any(BRACKET in w for w in valid.warnings)


def test_no_mesh_and_no_properties_gives_degenerate_box_and_warning(tmp_path: Path) -> None:
    # Same assembly copied away from the .obj file: the bracket has no geometry left.
    assembly = read_fusion(_write(tmp_path, lambda data: None))
    geometry = _part(assembly, BRACKET).geometry
    assert geometry is not None and geometry.volume == 0.0
    for value in (geometry.center_of_mass, geometry.bbox_min, geometry.bbox_max):
        np.testing.assert_allclose(value, (-0.05, 0.0, 0.0), atol=1e-12)
    assert any(w.startswith(f"{BRACKET}: no volume, centre of mass, bbox") for w in assembly.warnings)


# --- valid assembly: joints and contacts --------------------------------------------------


def test_joints_kind_parts_axis_origin(valid: RawAssembly) -> None:
    joints = {j.name: j for j in valid.joints}
    assert list(joints) == ["Rev1", "Cyl1", "Rigid1", "AsBuilt1"]
    expected = {
        # Revolute about ZAxisJointDirection = primary_axis_vector (0, 2, 0), normalised.
        "Rev1": ("revolute", LINK1, LINK2, (0.0, 1.0, 0.0), (0.10, 0.02, 0.08)),
        # XAxisJointDirection = secondary_axis_vector; side one names the Tyre body.
        "Cyl1": ("cylindrical", TYRE, BRACKET, (0.0, 0.0, 1.0), (0.0, 0.20, 0.0)),
        # Side two has no occurrence: the root body named by its entity.
        "Rigid1": ("rigid", LINK1, BASE, None, (0.10, 0.0, 0.05)),
        # As-built: joint_geometry is on side one; side two falls back to the first visible body.
        "AsBuilt1": ("slider", BRACKET, RIM, (1.0, 0.0, 0.0), (-0.05, 0.0, 0.0)),
    }
    for name, (kind, a, b, axis, origin) in expected.items():
        joint = joints[name]
        assert (joint.kind, joint.a, joint.b) == (kind, a, b), name
        if axis is None:
            assert joint.axis is None
        else:
            assert joint.axis is not None
            np.testing.assert_allclose(joint.axis, axis, atol=1e-12, err_msg=name)
        assert joint.origin is not None
        np.testing.assert_allclose(joint.origin, origin, atol=1e-12, err_msg=name)


def test_contacts_mapped_to_part_paths_one_per_pair(valid: RawAssembly) -> None:
    assert valid.contacts is not None
    got = [(c.a, c.b) for c in valid.contacts]
    assert got == [(LINK1, LINK2), (BASE, BRACKET)]
    first, second = valid.contacts
    assert first.location is not None and second.location is not None
    np.testing.assert_allclose(first.location, (0.10, 0.03, 0.05), atol=1e-12)
    np.testing.assert_allclose(second.location, (-0.05, 0.0, -0.01), atol=1e-12)
    assert any(w.startswith("contacts[3]: skipped") for w in valid.warnings)  # hidden body


# --- drift --------------------------------------------------------------------------------


def test_drifted_file_reads_with_defaults() -> None:
    assembly = read_fusion(FIXTURES / "drifted_assembly.json")
    got = [(p.path, p.name, p.product, p.parent) for p in assembly.parts]
    assert got == [
        ("/root/Plate:1", "Plate:1", "Plate", None),  # root found by component name "root"
        ("/root/1", "X-99", "X-99", None),  # numeric occurrence name, "number" not "part_number"
        ("/root/Plate", "Plate", "Plate", None),  # no occurrence name, no transform
    ]
    placements = [p.placement for p in assembly.parts]
    np.testing.assert_allclose(placements[0], _pose(np.eye(3), (0.0, 0.0, 0.10)), atol=1e-12)
    np.testing.assert_allclose(placements[1], _pose(np.eye(3), (0.01, 0.02, 0.03)), atol=1e-12)
    np.testing.assert_allclose(placements[2], np.eye(4), atol=1e-12)
    assert assembly.name == "drifted_assembly"
    assert assembly.contacts is None  # no "contacts" key: unknown, not "none"
    assert assembly.joints == [] and assembly.nodes == []
    blob = assembly.parts[1].geometry
    assert blob is not None and blob.volume == 0.0
    np.testing.assert_allclose(blob.bbox_min, (0.01, 0.02, 0.03), atol=1e-12)
    np.testing.assert_allclose(blob.bbox_max, (0.01, 0.02, 0.03), atol=1e-12)
    plate = assembly.parts[0].geometry
    assert plate is not None and plate.volume == pytest.approx(5e-6)
    assert any(w.startswith("/root/1: no volume") for w in assembly.warnings)


def test_missing_tree_places_occurrences_flat_with_warning(tmp_path: Path) -> None:
    def edit(data: dict[str, Any]) -> None:
        del data["tree"]
        data["occurrences"] = {"occ-bracket-0001": data["occurrences"]["occ-bracket-0001"]}
        data.pop("joints"), data.pop("as_built_joints"), data.pop("contacts")

    assembly = read_fusion(_write(tmp_path, edit))
    assert [p.path for p in assembly.parts] == [BASE, BRACKET]
    assert any("no 'tree'" in w for w in assembly.warnings)


def test_hidden_occurrence_and_its_joints_skipped(tmp_path: Path) -> None:
    def edit(data: dict[str, Any]) -> None:
        data["occurrences"]["occ-arm-0001"]["is_visible"] = False

    assembly = read_fusion(_write(tmp_path, edit))
    assert not any(p.path.startswith(ARM) for p in assembly.parts) and assembly.nodes == []
    assert [j.name for j in assembly.joints] == ["Cyl1", "AsBuilt1"]
    assert any("3 occurrence(s) hidden" in w for w in assembly.warnings)


def test_same_sibling_names_get_unique_paths(tmp_path: Path) -> None:
    def edit(data: dict[str, Any]) -> None:
        data["occurrences"]["occ-link-0002"]["name"] = "Link:1"

    assembly = read_fusion(_write(tmp_path, edit))
    paths = [p.path for p in assembly.parts]
    assert LINK1 in paths and f"{LINK1}#2" in paths and len(set(paths)) == len(paths)


def test_units_key_scales_lengths() -> None:
    assembly = read_fusion(FIXTURES / "mm_units.json")
    assert assembly.length_unit == "mm"
    geometry = assembly.parts[0].geometry
    assert geometry is not None and geometry.volume == pytest.approx(1e-9)
    assert assembly.parts[0].density == pytest.approx(0.00785 * 1e9)


# --- errors -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        (
            "broken_component.json",
            "occurrences.occ-1.component refers to unknown component "
            "'comp-missing' (valid: comp-part, comp-root)",
        ),
        (
            "broken_joint.json",
            "joints.joint-1.occurrence_two refers to unknown occurrence 'occ-gone' (valid: occ-1, occ-2)",
        ),
        (
            "unknown_unit.json",
            "properties.units 'furlong' is not a known length unit (valid: cm, in, m, mm)",
        ),
        ("malformed.json", "malformed JSON at line 47, column 34"),
        ("empty_assembly.json", "assembly has no parts"),
        ("not_assembly.json", "not a Fusion 360 Gallery assembly JSON"),
        ("does_not_exist.json", "file not found"),
    ],
)
def test_bad_fixture_files(name: str, expected: str) -> None:
    assert expected in _error(FIXTURES / name)


def _set(path: tuple[str | int, ...], value: Any) -> Callable[[dict[str, Any]], None]:
    def edit(data: dict[str, Any]) -> None:
        holder: Any = data
        for key in path[:-1]:
            holder = holder[key]
        holder[path[-1]] = value

    return edit


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (_set(("occurrences",), []), "occurrences must be an object, not an array"),
        (
            _set(("occurrences", "occ-wheel-0001", "transform"), "abc"),
            "occurrences.occ-wheel-0001.transform must be an object, not a string",
        ),
        (
            _set(("occurrences", "occ-wheel-0001", "transform", "origin", "y"), None),
            "occurrences.occ-wheel-0001.transform.origin.y must be a number, not null",
        ),
        (
            _set(("bodies", "body-link-0000", "physical_properties", "volume"), "big"),
            "bodies.body-link-0000.physical_properties.volume must be a number, not a string",
        ),
        (
            _set(("bodies", "body-base-0000", "bounding_box", "min_point"), [1, 2]),
            "bodies.body-base-0000.bounding_box.min_point must be a point or vector",
        ),
        (
            _set(("tree", "root", "occ-missing"), {}),
            "tree.root refers to unknown occurrence 'occ-missing'",
        ),
        (
            _set(("components", "comp-arm-0000", "bodies"), ["body-nope"]),
            "occurrences.occ-arm-0001.bodies refers to unknown body 'body-nope'",
        ),
        (
            _set(("occurrences", "occ-link-0001", "bodies"), {"body-nope": {"is_visible": True}}),
            "occurrences.occ-link-0001.bodies refers to unknown body 'body-nope'",
        ),
        (
            _set(("components", "comp-arm-0000", "bodies"), [7]),
            "occurrences.occ-arm-0001.bodies must be an array or object of uuids",
        ),
        (
            _set(("joints", "joint-rev-0001", "joint_motion", "joint_type"), "WobblyJointType"),
            "joints.joint-rev-0001.joint_motion.joint_type 'WobblyJointType' is not a known joint "
            "type (valid: ball, cylindrical, pin_slot, planar, revolute, rigid, slider)",
        ),
        (
            _set(
                ("joints", "joint-rev-0001", "geometry_or_origin_one", "primary_axis_vector"),
                {"x": 0, "y": 0, "z": 0},
            ),
            "joints.joint-rev-0001.geometry_or_origin_one.primary_axis_vector is a zero vector",
        ),
        (
            _set(("as_built_joints", "abj-slide-0001", "occurrence_one"), "occ-x"),
            "as_built_joints.abj-slide-0001.occurrence_one refers to unknown occurrence 'occ-x'",
        ),
        (
            _set(("contacts", 0, "entity_two", "body"), "body-x"),
            "contacts[0].entity_two.body refers to unknown body 'body-x'",
        ),
        (
            _set(("contacts", 2, "entity_two", "occurrence"), "occ-x"),
            "contacts[2].entity_two.occurrence refers to unknown occurrence 'occ-x'",
        ),
        (_set(("contacts",), {"a": 1}), "contacts must be an array, not an object"),
        (_set(("units",), "parsec"), "units 'parsec' is not a known length unit"),
        (_set(("root", "component"), "comp-gone"), "root.component refers to unknown component"),
    ],
)
def test_structurally_wrong_values_are_cad_errors(
    tmp_path: Path, edit: Callable[[dict[str, Any]], None], expected: str
) -> None:
    assert expected in _error(_write(tmp_path, edit))


def test_top_level_array_is_not_an_assembly(tmp_path: Path) -> None:
    path = tmp_path / "list.json"
    path.write_text("[1, 2, 3]", encoding="utf-8")
    assert "not a Fusion 360 Gallery assembly JSON" in _error(path)


def test_occurrence_properties_stand_in_for_a_body_that_has_none(tmp_path: Path, valid: RawAssembly) -> None:
    """Real exports (the Gallery's belt clamp) carry ``physical_properties`` on each occurrence
    only: volume cm^3, centre of mass in the root frame, density kg/cm^3, mass kg. With the link
    body's own removed, both links read as before from their occurrences' (each placed its own
    way), with no "estimated" warning; with the density gone too, it follows from mass / volume."""

    def bare(data: dict[str, Any]) -> None:
        del data["bodies"]["body-link-0000"]["physical_properties"]

    def massed(data: dict[str, Any]) -> None:
        bare(data)
        for occ in ("occ-link-0001", "occ-link-0002"):
            del data["occurrences"][occ]["physical_properties"]["density"]

    for edit in (bare, massed):
        read = read_fusion(_write(tmp_path, edit))
        for path in (LINK1, LINK2):
            got, want = _part(read, path), _part(valid, path)
            assert got.geometry is not None and want.geometry is not None
            np.testing.assert_allclose(got.geometry.center_of_mass, want.geometry.center_of_mass, atol=1e-12)
            assert got.geometry.volume == pytest.approx(want.geometry.volume, rel=1e-12)
            assert got.density == pytest.approx(7850.0)
        assert not any("Link" in w and "estimated" in w for w in read.warnings), read.warnings


def test_a_joint_side_with_neither_occurrence_nor_entity_is_its_parent_components_body(
    tmp_path: Path,
) -> None:
    """Real files may give a joint to the root component only ``occurrence_one`` and, for side two,
    no entity at all: the side is then the root component's body (``parent_component``), where it
    was skipped as "not between two visible parts"."""

    def no_entity(data: dict[str, Any]) -> None:
        del data["joints"]["joint-rigid-0001"]["geometry_or_origin_two"]["entity_one"]

    read = read_fusion(_write(tmp_path, no_entity))
    rigid = next(j for j in read.joints if j.name == "Rigid1")
    assert (rigid.a, rigid.b) == (LINK1, BASE)
    assert not any("Rigid1" in w for w in read.warnings), read.warnings
