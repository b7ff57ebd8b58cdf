"""Part classes read off the B-rep where a CAD name says nothing: the parts of every generated design
and of both bundled designs, whose true kinds we know from their (ignored) names."""

from __future__ import annotations

from pathlib import Path

import pytest

from roboasm.design.extract import read_cad
from roboasm.design.generators import GENERATORS
from roboasm.design.shape_guess import guess_from_shape
from roboasm.design.synthetic import write_synthetic

from .conftest import ROOT


def _classes(path: Path) -> dict[str, str | None]:
    """Product name -> the class its shape suggests (None: no guess)."""
    found: dict[str, str | None] = {}
    for part in read_cad(path).parts:
        guess = guess_from_shape(part.shape)
        found[part.product] = guess.part_class if guess else None
    return found


def test_random_names_are_told_apart_by_shape(tmp_path: Path) -> None:
    design = write_synthetic(tmp_path / "s.step", 12, seed=3)
    classes = _classes(design.path)
    expected = {"plate": "plate", "bolt": "bolt", "washer": "washer", "nut": "nut", "pin": "pin"}
    assert {kind: classes[design.names[kind]] for kind in expected} == expected


@pytest.mark.parametrize(
    ("kind", "expected"),
    [
        ("dowel_plate", {"Base-Plate": "plate", "Dowel-Pin": "pin", "Top-Plate": "plate"}),
        ("bracket_screws", {"Base-Plate": "plate", "Angle-Bracket": "bracket", "Washer": "washer"}),
        ("shaft_wheels", {"Shaft-Support-Block": "block", "Drive-Shaft": "shaft", "Wheel": "wheel"}),
    ],
)
def test_generated_parts_get_their_kind(kind: str, expected: dict[str, str], tmp_path: Path) -> None:
    classes = _classes(GENERATORS[kind](tmp_path / f"{kind}.step", 0).path)
    for prefix, klass in expected.items():
        assert [c for name, c in classes.items() if name.startswith(prefix)] == [klass], (prefix, classes)


def test_bundled_parts_and_what_is_left_unguessed() -> None:
    truck = _classes(ROOT / "examples/skateboard_truck/skateboard_truck.step")
    pulley = _classes(ROOT / "examples/pulley_block/pulley_block.step")

    def of(word: str) -> str | None:
        (found,) = [c for name, c in {**truck, **pulley}.items() if word in name]
        return found

    assert of("bones-wheel") == of("V-Belt-Pulley") == "wheel"
    assert of("Hex-Nut") == of("Axle-Nut") == "nut" and of("Flat-Washer") == "washer"
    assert of("Drive-Shaft") == of("Axle-+4MM") == "shaft" and of("Kingpin-Bolt") == "bolt"
    # a cast baseplate and a hanger have bosses and fillets but are not turned parts: no guess
    assert of("Baseplate") is None and of("Hanger") is None
