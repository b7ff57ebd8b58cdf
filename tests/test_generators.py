"""The realistic-assembly generators: each STEP extracts to the parts, fits and sequence designed."""

from __future__ import annotations

from pathlib import Path

import pytest

from roboasm.design.extract import extract_design
from roboasm.design.generators import GENERATORS, GeneratedDesign
from roboasm.design.model import Assembly, ContactKind, JointKind

# Two seeds per kind, chosen to differ: 2 vs 4 dowel pins, M6 vs M5 screws, collars vs nuts.
CASES = [("dowel_plate", 0), ("dowel_plate", 3), ("bracket_screws", 0), ("bracket_screws", 1)]
CASES += [("shaft_wheels", 0), ("shaft_wheels", 1)]
IDS = [f"{kind}-{seed}" for kind, seed in CASES]


@pytest.fixture(scope="module")
def extracted(
    tmp_path_factory: pytest.TempPathFactory,
) -> dict[tuple[str, int], tuple[GeneratedDesign, Assembly]]:
    """Every case written and extracted once."""
    out = {}
    for kind, seed in CASES:
        path = tmp_path_factory.mktemp(f"{kind}-{seed}") / f"{kind}.step"
        design = GENERATORS[kind](path, seed)
        out[kind, seed] = design, extract_design(path).assembly
    return out


def _names(assembly: Assembly) -> dict[str, str]:
    return {p.id: p.name for p in assembly.parts}


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_the_step_holds_the_named_parts(extracted, case) -> None:  # type: ignore[no-untyped-def]
    design, assembly = extracted[case]
    assert design.path.read_bytes().startswith(b"ISO-10303-21")
    assert len(assembly.parts) == design.part_count
    assert tuple(p.name for p in assembly.parts) == design.parts
    assert _names(assembly)[assembly.base_part] == design.base


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_parts_touch_without_interpenetrating(extracted, case) -> None:  # type: ignore[no-untyped-def]
    _, assembly = extracted[case]
    assert assembly.warnings == []
    assert assembly.contacts
    assert all(c.kind is ContactKind.TOUCHING for c in assembly.contacts)


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_every_designed_fit_is_a_cylindrical_joint(extracted, case) -> None:  # type: ignore[no-untyped-def]
    design, assembly = extracted[case]
    names = _names(assembly)
    joints = [j for j in assembly.joints if j.kind is JointKind.CYLINDRICAL]
    assert {(names[j.a], names[j.b]) for j in joints} == design.fits
    assert all(j.clearance is not None and j.clearance <= 0.5e-3 for j in joints)


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_the_derived_sequence_puts_each_part_on_its_host(extracted, case) -> None:  # type: ignore[no-untyped-def]
    design, assembly = extracted[case]
    names = _names(assembly)
    seq = assembly.sequence
    assert assembly.sequence_derived
    assert names[seq[0].part] == design.base and seq[0].host is None
    assert sorted(names[s.part] for s in seq) == sorted(design.parts)
    assert {names[s.part]: names[s.host] for s in seq[1:] if s.host} == dict(design.hosts)
    got = {names[s.part]: s.direction for s in seq[1:]}
    assert {n: got[n] for n in design.directions} == dict(design.directions)


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_parts_are_small_enough_to_handle(extracted, case) -> None:  # type: ignore[no-untyped-def]
    """No part over 200 mm, pins, screws and shafts at least 5 mm across, washers 1 mm thick."""
    design, assembly = extracted[case]
    pins = {pin for pin, _ in design.fits}
    for p in assembly.parts:
        assert max(p.bbox.size) <= 0.2, p.name
        assert min(p.bbox.size) >= (4.999e-3 if p.name in pins else 0.9e-3), p.name


def test_the_seed_varies_the_design(extracted) -> None:  # type: ignore[no-untyped-def]
    for kind in GENERATORS:
        a, b = (design for (k, _), (design, _) in extracted.items() if k == kind)
        assert a.parts != b.parts, kind


@pytest.mark.parametrize("kind", sorted(GENERATORS))
def test_a_seed_always_gives_the_same_assembly(extracted, kind, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """Same seed, same assembly JSON (the STEP bytes differ in the header's time stamp)."""
    seed = next(s for k, s in CASES if k == kind)
    first, assembly = extracted[kind, seed]
    again = GENERATORS[kind](tmp_path / first.path.name, seed)
    assert again.parts == first.parts and again.hosts == first.hosts and again.fits == first.fits
    assert extract_design(again.path).assembly.to_json() == assembly.to_json()
