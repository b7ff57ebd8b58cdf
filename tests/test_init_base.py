"""``roboasm init --base``, and a sequence.yaml given before init: the engineer's base part wins."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from roboasm.design.generators import write_dowel_plate
from roboasm.design.step_reader import read_step
from roboasm.errors import RoboasmError
from roboasm.pipeline.init import init_design

from .test_cli import run


def _design(tmp_path: Path) -> tuple[Path, list[str]]:
    step = write_dowel_plate(tmp_path / "plate.step", seed=0).path
    return step, [p.path for p in read_step(step).parts]


def _base(folder: Path) -> str:
    return str(tomllib.loads((folder / "design.toml").read_text())["base_part"])


def test_init_chooses_the_base_plate_and_base_makes_another_part_the_base(tmp_path: Path) -> None:
    """Left to itself init fixes the heavy base plate; ``--base`` (a CAD name here) fixes the top
    plate instead, in whichever orientation of it init finds feasible."""
    step, paths = _design(tmp_path)
    chosen = init_design(step, tmp_path / "own")
    assert chosen.ready and _base(chosen.folder) == paths[0]
    top = paths[-1]
    given = init_design(step, tmp_path / "given", base=top.rsplit("/", 1)[1])
    assert _base(given.folder) == top
    assert any("base part and orientation: part_04" in line for line in given.lines()), given.lines()


def test_an_unknown_base_is_one_line_naming_the_valid_parts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    step, _ = _design(tmp_path)
    code, _, err = run(capsys, "init", str(step), "--out", str(tmp_path / "d"), "--base", "Flange-9")
    assert code == 2 and err.count("\n") == 1
    assert "--base" in err and "Flange-9" in err and "part_01" in err


def test_a_sequence_given_before_init_names_the_base_and_a_contradicting_base_is_an_error(
    tmp_path: Path,
) -> None:
    """A sequence.yaml in the --out folder starts with the base part, so init fixes that part;
    ``--base`` naming another one is one clear error."""
    step, paths = _design(tmp_path)
    folder = tmp_path / "seq"
    folder.mkdir()
    top, pins, plate = paths[-1], paths[1:-1], paths[0]
    steps = [
        f"  - part: {top}",
        *(f"  - {{part: {p}, into: {top}}}" for p in pins),
        f"  - {{part: {plate}, onto: {top}}}",
    ]
    (folder / "sequence.yaml").write_text("steps:\n" + "\n".join(steps) + "\n")
    report = init_design(step, folder)
    assert _base(report.folder) == top
    again = tmp_path / "both"
    again.mkdir()
    (again / "sequence.yaml").write_text((folder / "sequence.yaml").read_text())
    with pytest.raises(RoboasmError, match=r"--base .* but sequence.yaml starts with part_\d+"):
        init_design(step, again, base=plate)
