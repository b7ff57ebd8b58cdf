"""The corpus of generated assemblies: every kind writes a STEP that reads back with the parts it
names, and for a sample the extractor finds every designed contact and fit (init + run of the whole
corpus is ``benchmarks/bench_designs.py``'s job)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from roboasm.design.corpus import CORPUS, NEW_KINDS
from roboasm.design.corpus_hardware import METRIC, socket_head_screw
from roboasm.design.corpus_nested import SUBASSEMBLIES
from roboasm.design.extract import extract_design, read_cad
from roboasm.design.generators import GENERATORS, GeneratedDesign
from roboasm.design.geometry import shape_props
from roboasm.design.model import ContactKind, JointKind
from roboasm.design.raw import RawAssembly

SEEDS = (0, 1)
CASES = [(kind, seed) for kind in NEW_KINDS for seed in SEEDS]
IDS = [f"{kind}-{seed}" for kind, seed in CASES]
EXTRACTED = ["toy_car", "fixture_plate", "drive_module"]


@pytest.fixture(scope="module")
def written(
    tmp_path_factory: pytest.TempPathFactory,
) -> dict[tuple[str, int], tuple[GeneratedDesign, RawAssembly]]:
    """Every new kind at seeds 0 and 1, written and read back once."""
    out = {}
    for kind, seed in CASES:
        design = NEW_KINDS[kind](tmp_path_factory.mktemp(f"{kind}-{seed}") / f"{kind}.step", seed)
        out[kind, seed] = design, read_cad(design.path)
    return out


def test_the_corpus_holds_the_old_kinds_and_at_least_ten_new_ones() -> None:
    assert set(GENERATORS) < set(CORPUS)
    assert len(set(CORPUS) - set(GENERATORS)) >= 10
    assert {"toy_car", "fixture_plate"} <= set(NEW_KINDS)


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_the_step_reads_back_with_the_designed_parts(written, case) -> None:  # type: ignore[no-untyped-def]
    design, raw = written[case]
    assert design.path.read_bytes().startswith(b"ISO-10303-21")
    assert len(raw.parts) == design.part_count >= 7
    assert tuple(p.name for p in raw.parts) == design.parts
    assert len(set(design.parts)) == design.part_count


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_every_part_is_placed_off_the_file_origin(written, case) -> None:  # type: ignore[no-untyped-def]
    _, raw = written[case]
    assert all(not np.allclose(p.placement, np.eye(4)) for p in raw.parts)


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_the_expectations_name_the_designs_parts(written, case) -> None:  # type: ignore[no-untyped-def]
    """One base, every other part on a host, fits between parts, unit insertion directions."""
    design, _ = written[case]
    parts = set(design.parts)
    assert design.base in parts and design.base not in design.hosts
    assert set(design.hosts) == parts - {design.base}
    assert set(design.hosts.values()) <= parts
    assert all(a in parts and b in parts and a != b for a, b in design.fits)
    assert all(math.isclose(float(np.linalg.norm(d)), 1.0) for d in design.directions.values())


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_parts_are_sized_for_the_cell(written, case) -> None:  # type: ignore[no-untyped-def]
    """Parts 2-100 mm across (the rack's grippers), the base's footprint under 200 mm."""
    design, raw = written[case]
    for p in raw.parts:
        g = shape_props(p.shape)
        size = sorted(float(v) * 1e3 for v in g.bbox_max - g.bbox_min)
        assert size[1] >= 2.0 - 1e-6, p.name
        assert size[2] <= (200.0 if p.name == design.base else 100.0), p.name


def test_each_seed_gives_its_own_design_and_a_seed_gives_it_again(written, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    for kind in NEW_KINDS:
        (a, _), (b, _) = written[kind, 0], written[kind, 1]
        assert a.parts != b.parts, kind
        again = NEW_KINDS[kind](tmp_path / f"{kind}.step", 0)
        assert (again.parts, again.hosts, again.fits, again.directions) == (
            a.parts,
            a.hosts,
            a.fits,
            a.directions,
        )


def test_the_toy_car_is_the_issues_car(written) -> None:  # type: ignore[no-untyped-def]
    """14 parts named as in issue 15; the cabin has more volume than the chassis it sits on."""
    design, raw = written["toy_car", 0]
    expected = [
        "CH-2210-Chassis-ABS-v3",
        "DP-4x12-98381A471-Dowel-1",
        "DP-4x12-98381A471-Dowel-2",
        "CB-Cabin-PLA-Rev-C",
        "AX-6mm-SS303-Rod-L84-1",
        "AX-6mm-SS303-Rod-L84-2",
    ]
    expected += [f"{n}-{k}" for k in range(1, 5) for n in ("WHL-32x12-TPE-Shore85A", "CAP-6mm-PushOn-Nylon")]
    assert list(design.parts) == expected
    assert design.base == "CH-2210-Chassis-ABS-v3"
    props = {p.name: shape_props(p.shape) for p in raw.parts}
    chassis, cabin = props["CH-2210-Chassis-ABS-v3"], props["CB-Cabin-PLA-Rev-C"]
    assert cabin.volume > chassis.volume

    def footprint(g):  # type: ignore[no-untyped-def]
        x, y, _ = g.bbox_max - g.bbox_min
        return x * y

    assert footprint(chassis) > max(footprint(g) for n, g in props.items() if n != design.base)


def test_the_fixture_plate_has_socket_head_cap_screws(written) -> None:  # type: ignore[no-untyped-def]
    design, raw = written["fixture_plate", 0]
    assert design.part_count == 8
    screws = [p for p in raw.parts if p.product == "SHCS-M5x16-91290A228"]
    assert [p.name for p in screws] == ["SHCS-M5x16-91290A228-1", "SHCS-M5x16-91290A228-2"]
    assert {design.hosts[p.name] for p in screws} == {design.base}


def test_a_socket_head_has_its_hex_socket_cut() -> None:
    """ISO 4762 M5: the head's volume less a hex prism of 4 mm across flats, 2.5 mm deep."""
    m = METRIC["M5"]
    dk, k, s, t = m.shcs
    solid = math.pi * (dk / 2) ** 2 * k + math.pi * (m.d / 2) ** 2 * 16
    socket = math.sqrt(3) / 2 * s**2 * t
    got = shape_props(socket_head_screw(m, 16.0)).volume * 1e9
    assert got == pytest.approx(solid - socket, rel=1e-6)


@pytest.fixture(scope="module")
def extracted(written):  # type: ignore[no-untyped-def]
    """A sample of kinds, extracted: contacts, fits, sub-assemblies."""
    return {kind: extract_design(written[kind, 0][0].path).assembly for kind in EXTRACTED}


@pytest.mark.slow
@pytest.mark.parametrize("kind", EXTRACTED)
def test_extraction_finds_every_designed_contact_and_fit(written, extracted, kind) -> None:  # type: ignore[no-untyped-def]
    design, _ = written[kind, 0]
    assembly = extracted[kind]
    names = {p.id: p.name for p in assembly.parts}
    assert assembly.warnings == []
    assert all(c.kind is ContactKind.TOUCHING for c in assembly.contacts)
    touching = {frozenset((names[c.a], names[c.b])) for c in assembly.contacts}
    missing = [(part, host) for part, host in design.hosts.items() if frozenset((part, host)) not in touching]
    assert missing == []
    joints = {(names[j.a], names[j.b]) for j in assembly.joints if j.kind is JointKind.CYLINDRICAL}
    assert joints == design.fits


@pytest.mark.slow
def test_the_drive_module_keeps_its_nested_sub_assemblies(written, extracted) -> None:  # type: ignore[no-untyped-def]
    _, raw = written["drive_module", 0]
    by_name = {n.name: n for n in raw.nodes}
    assert set(by_name) == set(SUBASSEMBLIES)
    for name, parent in SUBASSEMBLIES.items():
        assert (by_name[name].parent is None) == (parent is None)
        if parent is not None:
            assert by_name[name].parent == by_name[parent].path
    assembly = extracted["drive_module"]
    subs = {s.id: s for s in assembly.subassemblies}
    part_parent = {p.name: subs[p.parent].name for p in assembly.parts if p.parent}
    assert part_parent["PUL-GT2-20T-8mm-Bore-AL"] == "SA-Pulley-Hub-Assy"
    assert part_parent["BRG-608ZZ"] == "SA-Pillow-Block-Assy"
    assert "SHCS-M5x16-ISO4762-12.9-1" not in part_parent
