"""``roboasm init`` on STEP assemblies the project has never seen, then ``roboasm run`` with the built-in
planner: a verified run without any hand edit, and a readable reachability report."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml

from roboasm.cli import main
from roboasm.design.generators import GENERATORS, GeneratedDesign
from roboasm.design.synthetic import write_synthetic
from roboasm.pipeline.budget import RunOptions
from roboasm.pipeline.init import init_design
from roboasm.pipeline.jobs import start_run
from roboasm.workcell.config import load_workcell_config

from .conftest import ROOT


def test_the_users_cell_holds_what_its_fingers_fit(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """With the truck's cell (no small gripper, no plate gripper, so no gripper names pins or plates
    among its classes) the grippers whose fingers fit hold the pins and plates: a class is a hint."""
    design = GENERATORS["dowel_plate"](tmp_path / "plate.step", 2)
    truck_cell = ROOT / "examples" / "skateboard_truck" / "workcell.toml"
    main(["init", str(design.path), "--out", str(tmp_path / "plate"), "--workcell", str(truck_cell)])
    err = capsys.readouterr().err
    assert "next: roboasm run" in err and "no gripper can hold" not in err
    cell = (tmp_path / "plate" / "workcell.toml").read_text()
    assert "kingpin_gripper" in cell and "small_gripper" not in cell
    config = load_workcell_config(tmp_path / "plate" / "workcell.toml")
    classes = {g.name: g.holds.classes for g in config.grippers}
    descriptions = yaml.safe_load((tmp_path / "plate" / "descriptions.yaml").read_text())
    assert sorted(entry["class"] for entry in descriptions.values()) == ["pin", "pin", "plate", "plate"]
    parts = {p["id"] for p in json.loads((tmp_path / "plate" / "assembly.json").read_text())["parts"]}
    assert {g.part for g in config.grasps} == parts  # every part, pins and plates too, has a grasp
    assert not any({"pin", "plate"} & set(c) for c in classes.values())  # by geometry, not by class


@pytest.mark.parametrize(
    ("kind", "seed"),
    [
        ("dowel_plate", 1),
        ("bracket_screws", 0),
        ("bracket_screws", 1),
        ("shaft_wheels", 0),
        ("shaft_wheels", 2),
    ],
)
def test_init_then_run_assembles_a_new_design(kind: str, seed: int, tmp_path: Path) -> None:
    write: Callable[[Path, int], GeneratedDesign] = GENERATORS[kind]
    design = write(tmp_path / f"{kind}.step", seed)
    report = init_design(design.path, tmp_path / kind)
    folder = report.folder
    assert report.parts == design.part_count and not report.unholdable and not report.problems, report.lines()
    descriptions = yaml.safe_load((folder / "descriptions.yaml").read_text())
    assert all(entry["guess"] for entry in descriptions.values())
    reach = json.loads((folder / "reachability.json").read_text())
    slots = {r["part"]: any(x["ok"] for x in r["robots"]) for r in reach["rows"] if r["kind"] == "slot"}
    assert len(slots) == design.part_count and all(slots.values()) and reach["problems"] == []
    assert all(any(x["ok"] for x in r["robots"]) for r in reach["rows"])
    last = (folder / "reachability.txt").read_text().splitlines()[-1]
    assert last.startswith("every target is reached by at least one robot"), last
    if kind == "shaft_wheels":  # the wheels pass just above the block's foot: it stands on a riser
        assert 'clamp = "chuck"' in (folder / "workcell.toml").read_text()
        assert "riser = [" in (folder / "workcell.toml").read_text()
    outcome = start_run(
        folder, f"Assemble the {kind}", "builtin", tmp_path / "run", RunOptions(pictures=False)
    )
    assert outcome.ok, outcome.record.stop_reason


def test_the_cli_prints_the_next_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    design = GENERATORS["dowel_plate"](tmp_path / "plate.step", 0)
    main(["init", str(design.path), "--out", str(tmp_path / "plate")])
    err = capsys.readouterr().err
    assert "reachability:" in err and "descriptions guessed from CAD names or shapes" in err
    assert f"next: roboasm run {tmp_path / 'plate'}" in err


def test_a_single_solid_is_not_an_assembly(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import numpy as np

    from roboasm.design.step_writer import StepAssemblyWriter, box

    writer = StepAssemblyWriter("lonely")
    writer.instance(
        writer.root, writer.product("Only-Block", box((0, 0, 0), (20, 20, 20))), np.eye(4), "Only-Block"
    )
    writer.write(tmp_path / "one.step")
    with pytest.raises(SystemExit) as stop:
        main(["init", str(tmp_path / "one.step"), "--out", str(tmp_path / "one")])
    assert stop.value.code == 2
    assert "holds 1 solid and no assembly" in capsys.readouterr().err


def test_an_existing_design_folder_is_not_overwritten(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as stop:
        main(
            [
                "init",
                str(ROOT / "examples/pulley_block/pulley_block.step"),
                "--out",
                str(ROOT / "examples/pulley_block"),
            ]
        )
    assert stop.value.code == 2 and "already holds a design" in capsys.readouterr().err


@pytest.mark.slow
def test_random_names_are_guessed_by_shape_and_assembled(tmp_path: Path) -> None:
    """A synthetic plate with pins and bolt-washer-nut sets whose CAD names say nothing at all."""
    design = write_synthetic(tmp_path / "syn.step", 10, seed=2)
    report = init_design(design.path, tmp_path / "syn")
    assert report.parts == 10 and not report.unholdable and not report.problems, report.lines()
    descriptions = yaml.safe_load((report.folder / "descriptions.yaml").read_text())
    by_kind = {kind: descriptions[f"{design.names[kind]}-1"]["class"] for kind in ("bolt", "washer", "nut")}
    assert by_kind == {"bolt": "bolt", "washer": "washer", "nut": "nut"}
    outcome = start_run(report.folder, "Assemble it", "builtin", tmp_path / "run", RunOptions(pictures=False))
    assert outcome.ok, outcome.record.stop_reason
    behaviors = [s.behavior for s in outcome.record.plan]
    # 2 nuts run down; 2 bolts, 2 washers and 3 pins inserted; the plate placed in the vise
    assert (behaviors.count("Fasten"), behaviors.count("Insert"), behaviors.count("Place")) == (2, 7, 1)


def test_bolts_from_below_make_the_search_choose_another_set_up(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    design = write_synthetic(tmp_path / "below.step", 4, seed=3, bolts_from_below=True)
    folder = tmp_path / "below"
    main(["init", str(design.path), "--out", str(folder)])
    lines = capsys.readouterr().err.splitlines()
    chosen = next(line for line in lines if "base part and orientation:" in line)
    assert chosen.endswith(": feasible")
    tried = [line for line in lines if line.strip().startswith("tried:")]
    assert tried and all("goes in from below" in line for line in tried)  # the plate as drawn first
    assert lines[-1].startswith("next: roboasm run")
    assembly = json.loads((folder / "assembly.json").read_text())
    assert not [s for s in assembly["sequence"] if s.get("host") and s["direction"][2] > 0.5]
    assert "reachability.txt" in {p.name for p in folder.iterdir()}
    assert (folder / "reachability.txt").read_text().splitlines()[0] == chosen.strip()
