"""The derived sequence is a real disassembly, checked here by an independent sweep."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from roboasm.design.extract import extract_design
from roboasm.design.geometry import boxes_overlap, common_volume, place, shape_bbox
from roboasm.design.step_writer import StepAssemblyWriter, cut, cylinder, fuse, transform
from roboasm.errors import ConfigError

from .conftest import TRUCK


def _placed_shapes(result):  # type: ignore[no-untyped-def]
    from roboasm.design.extract import read_cad

    raw = read_cad(TRUCK / "skateboard_truck.step")
    to_asm = np.linalg.inv(raw.parts[0].placement)
    out = {}
    for k, p in enumerate(raw.parts):
        m = to_asm @ p.placement
        m[:3, 3] *= 1e3
        out[result.assembly.parts[k].id] = place(p.shape, m)
    return out


def _blocked(shapes, part, others, direction, step_mm=1.0) -> str | None:  # type: ignore[no-untyped-def]
    """Sweep ``part`` against the removal direction; return the first part it runs into."""
    lo, hi = shape_bbox(shapes[part])
    d = -np.asarray(direction)
    travel = 400.0
    for other in others:
        box = shape_bbox(shapes[other])
        for t in np.arange(step_mm, travel, step_mm):
            moved = (lo + d * t, hi + d * t)
            if not boxes_overlap(moved, box):
                continue
            m = np.eye(4)
            m[:3, 3] = d * t
            if common_volume(place(shapes[part], m), shapes[other]) > 1e-2:
                return other
    return None


def _check(sequence, shapes) -> list[str]:  # type: ignore[no-untyped-def]
    problems = []
    placed: list[str] = [sequence[0].part]
    for step in sequence[1:]:
        if step.host not in placed:
            problems.append(f"{step.part}: host {step.host} not placed before it")
        hit = _blocked(shapes, step.part, placed, step.direction)
        if hit is not None:
            problems.append(f"{step.part} runs into {hit}")
        placed.append(step.part)
    return problems


@pytest.mark.slow
def test_derived_truck_sequence_is_a_valid_disassembly(truck_result) -> None:
    truck = truck_result.assembly
    assert truck.sequence_derived
    assert truck.sequence[0].part == truck.base_part
    assert sorted(s.part for s in truck.sequence) == sorted(p.id for p in truck.parts)
    shapes = _placed_shapes(truck_result)
    assert _check(truck.sequence, shapes) == []


@pytest.mark.slow
def test_each_step_names_the_parts_in_its_insertion_path(truck_result) -> None:
    """``precedes`` is what the independent sweep finds: every part that, once in place, the
    part would run into on its way in (and so must come after it)."""
    shapes = _placed_shapes(truck_result)
    steps = truck_result.assembly.sequence
    for step in steps[1:]:
        others = [s.part for s in steps if s.part != step.part]
        in_path = {q for q in others if _blocked(shapes, step.part, [q], step.direction) == q}
        assert set(step.precedes) == in_path, step.part
    assert any(s.precedes for s in steps), "the truck has parts in each other's way"


@pytest.mark.slow
def test_the_independent_check_rejects_a_wrong_order(truck_result) -> None:
    """Putting a bearing in before its wheel must be caught (the wheel cannot pass the bearing)."""
    seq = list(truck_result.assembly.sequence)
    names = {p.id: p.description for p in truck_result.assembly.parts}
    wheel = next(k for k, s in enumerate(seq) if names[s.part] == "Wheel")
    bearing = next(k for k, s in enumerate(seq) if names[s.part] == "Bearing" and s.host == seq[wheel].part)
    seq[wheel], seq[bearing] = seq[bearing], seq[wheel]
    seq[wheel] = seq[wheel].model_copy(update={"host": seq[bearing - 1].host if bearing else None})
    assert any("runs into" in p for p in _check(seq, _placed_shapes(truck_result)))


def test_truck_sequence_reads_like_an_assembly(truck) -> None:
    desc = {p.id: p.description for p in truck.parts}
    steps = [(desc[s.part], s.relation, desc.get(s.host or "")) for s in truck.sequence]
    assert steps[0] == ("Kingpin", "base", None)
    assert steps[1] == ("Base", "onto", "Kingpin")
    assert ("Hanger", "onto", "Kingpin") in steps
    assert ("Axle", "into", "Hanger") in steps
    assert steps.count(("Bearing", "into", "Wheel")) == 2
    order = [d for d, _, _ in steps]
    assert order.index("Hanger") < order.index("Axle") < order.index("Wheel")


def _write(tmp: Path, name: str, build) -> Path:  # type: ignore[no-untyped-def]
    w = StepAssemblyWriter(name)
    build(w)
    path = tmp / f"{name}.step"
    w.write(path)
    return path


def test_a_captured_ring_cannot_be_disassembled_and_says_so(tmp_path: Path) -> None:
    """A ring on a dumbbell (one solid): no part can translate free, so no sequence is made."""

    def build(w: StepAssemblyWriter) -> None:
        bell = fuse(cylinder(3, 40), cylinder(8, 4, (0, 0, -4)), cylinder(8, 4, (0, 0, 40)))
        ring = cut(cylinder(10, 5, (0, 0, 17)), cylinder(3, 5, (0, 0, 17)))
        w.instance(w.root, w.product("Dumbbell", bell), transform((1, 2, 3)))
        w.instance(w.root, w.product("Ring", ring), transform((1, 2, 3)))

    result = extract_design(_write(tmp_path, "captured", build))
    assert result.assembly.sequence == []
    assert not result.assembly.sequence_derived
    assert any("stuck parts" in w and "Ring" in w for w in result.assembly.warnings)


def test_a_peg_leaves_its_block_along_the_only_free_direction(tmp_path: Path) -> None:
    """A peg in a blind hole can only come out upwards: the insertion direction is down."""

    def build(w: StepAssemblyWriter) -> None:
        from roboasm.design.step_writer import box

        block = cut(box((-20, -20, 0), (20, 20, 20)), cylinder(5.1, 15, (0, 0, 5)))
        w.instance(w.root, w.product("Block", block), transform((0, 0, 0)))
        w.instance(w.root, w.product("Peg", cylinder(5, 30)), transform((0, 0, 5)))

    a = extract_design(_write(tmp_path, "peg", build)).assembly
    peg = next(p.id for p in a.parts if p.name == "Peg")
    step = next(s for s in a.sequence if s.part == peg)
    assert step.direction == pytest.approx((0, 0, -1))
    assert step.relation == "into"


def _folder_with(tmp: Path, sequence_yaml: str) -> Path:
    folder = tmp / "truck"
    folder.mkdir()
    for name in ("design.toml", "descriptions.yaml", "skateboard_truck.step"):
        shutil.copy(TRUCK / name, folder / name)
    (folder / "sequence.yaml").write_text(sequence_yaml)
    return folder


def test_a_given_sequence_is_used_and_not_marked_derived(tmp_path: Path) -> None:
    yaml_text = """steps:
  - part: Aera-Baseplate-Pneumatic-Fixture-v26
  - part: Kingpin-Bolt-91257A662-Zinc-Plated-Hex-Head-Screw
    into: Aera-Baseplate-Pneumatic-Fixture-v26
    direction: [0, 0, 2]
  - {part: "Powell-Peralta-90a-art-bones-wheel[2]", onto: part_04}
"""
    a = extract_design(_folder_with(tmp_path, yaml_text), derive_sequence=True).assembly
    assert not a.sequence_derived
    assert [s.part for s in a.sequence] == ["part_01", "part_02", "part_08"]
    assert a.sequence[1].direction == (0.0, 0.0, 1.0) and a.sequence[1].relation == "into"
    assert a.sequence[2].host == "part_04"


@pytest.mark.parametrize(
    ("yaml_text", "message"),
    [
        ("steps:\n  - part: Hardcore-Bearing\n", "ambiguous"),
        ("steps:\n  - part: Flux-Capacitor\n", "unknown part 'Flux-Capacitor'"),
        ("steps:\n  - part: part_01\n  - part: part_01\n", "appears twice"),
        ("steps:\n  - {part: part_01, direction: [0, 0, 0]}\n", "zero vector"),
        ("steps:\n  - {part: part_01, sideways: part_02}\n", "key steps.0.sideways"),
        ("steps: [\n", "malformed YAML"),
    ],
)
def test_bad_sequence_files_fail_with_one_line(tmp_path: Path, yaml_text: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message) as info:
        extract_design(_folder_with(tmp_path, yaml_text))
    assert "sequence.yaml" in str(info.value) and "\n" not in str(info.value)
