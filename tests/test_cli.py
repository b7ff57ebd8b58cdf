"""The CLI: extract writes valid JSON; every bad input is one line on stderr and exit code 2."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from roboasm.cli import main
from roboasm.design.model import load_assembly

from .conftest import ROOT, TRUCK

STEP = TRUCK / "skateboard_truck.step"


def run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    try:
        main(list(args))
        code = 0
    except SystemExit as exc:
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def test_extract_step_writes_valid_assembly_json(tmp_path: Path, capsys) -> None:
    out = tmp_path / "a.json"
    code, _, err = run(capsys, "extract", str(STEP), "-o", str(out))
    assert code == 0, err
    assembly = load_assembly(out)
    assert len(assembly.parts) == 11 and all(p.mass > 0 for p in assembly.parts)
    assert "11 parts, 16 contacts" in err
    assert assembly.parts[0].description == "Base"  # sidecars beside the STEP file are used


def test_extract_to_stdout_keeps_stdout_pure_json(capsys) -> None:
    code, out, err = run(capsys, "extract", str(STEP), "-o", "-", "--no-derive-sequence")
    assert code == 0, err
    data = json.loads(out)
    assert data["schema_version"] == "1.0" and data["sequence"] == []


def test_schema_is_json_schema_of_the_model(capsys) -> None:
    code, out, _ = run(capsys, "schema")
    schema = json.loads(out)
    assert code == 0
    assert schema["title"] == "Assembly"
    assert {"Part", "Contact", "Joint", "SequenceStep", "Pose"} <= set(schema["$defs"])
    assert "parts" in schema["required"]


def _empty_step(tmp: Path) -> Path:
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    from OCP.gp import gp_Pln

    from roboasm.design.step_writer import StepAssemblyWriter

    w = StepAssemblyWriter("Sheets")
    face = BRepBuilderAPI_MakeFace(gp_Pln(), 0, 10, 0, 10).Face()
    w.instance(w.root, w.product("Sheet", face), __import__("numpy").eye(4))
    path = tmp / "sheets.step"
    w.write(path)
    return path


def _bad_inputs(tmp: Path) -> dict[str, tuple[list[str], str]]:
    (tmp / "notes.txt").write_text("hello, I am not CAD\n")
    (tmp / "broken.json").write_text('{"tree": {"root": {}}, "occurrences": [}')
    (tmp / "fake.step").write_text("ISO-10303-21;\nthis is not really step\n")
    (tmp / "nodesign").mkdir()
    bad_toml = tmp / "badtoml"
    bad_toml.mkdir()
    (bad_toml / "design.toml").write_text('name = "x"\ncad = "x.step"\ncolour = "red"\n')
    bad_material = tmp / "badmaterial"
    bad_material.mkdir()
    for name in ("design.toml", "skateboard_truck.step"):
        shutil.copy(TRUCK / name, bad_material / name)
    (bad_material / "descriptions.yaml").write_text(
        "Hardcore-Bearing: {description: Bearing, material: unobtainium}\n"
    )
    return {
        "missing file": (
            ["extract", str(tmp / "nope.step"), "-o", "-"],
            "nope.step: file not found",
        ),
        "neither STEP nor JSON": (
            ["extract", str(tmp / "notes.txt"), "-o", "-"],
            "neither a STEP file nor",
        ),
        "fake STEP": (["extract", str(tmp / "fake.step"), "-o", "-"], "fake.step"),
        "empty assembly": (["extract", str(_empty_step(tmp)), "-o", "-"], "assembly has no parts"),
        "malformed JSON": (["extract", str(tmp / "broken.json"), "-o", "-"], "malformed JSON"),
        "folder without design.toml": (["extract", str(tmp / "nodesign")], "no design.toml"),
        "bad design.toml key": (["extract", str(bad_toml)], "key colour"),
        "unknown material": (
            ["extract", str(bad_material), "--no-meshes", "-o", "-"],
            "unknown material 'unobtainium'",
        ),
        "blank task to run": (
            ["run", str(ROOT / "examples" / "pulley_block"), "--task", "  ", "--out", str(tmp / "r")],
            "--task: the task is empty",
        ),
        "empty task to plan": (
            ["plan", str(ROOT / "examples" / "pulley_block"), "--task", "", "-o", str(tmp / "p.json")],
            "--task: the task is empty",
        ),
    }


def test_every_bad_input_is_one_line_and_exit_code_2(tmp_path: Path, capsys) -> None:
    for label, (args, message) in _bad_inputs(tmp_path).items():
        code, out, err = run(capsys, *args)
        assert code == 2, label
        assert message in err, (label, err)
        assert err.count("\n") == 1 and err.startswith("roboasm: error: "), (label, err)
        assert "Traceback" not in err and out == "", label


def test_a_real_process_shows_no_traceback(tmp_path: Path) -> None:
    (tmp_path / "x.txt").write_text("nope")
    proc = subprocess.run(
        [sys.executable, "-m", "roboasm.cli", "extract", str(tmp_path / "x.txt")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert proc.stderr.startswith("roboasm: error:") and "Traceback" not in proc.stderr


def test_unknown_option_is_a_usage_error(capsys) -> None:
    code, _, err = run(capsys, "extract", "--colour", "red")
    assert code == 2 and "No such option" in err


def test_cli_start_up_imports_no_heavy_library() -> None:
    heavy = "('OCP', 'mujoco', 'openai', 'anthropic', 'trimesh', 'numpy', 'pydantic')"
    code = f"import sys, roboasm.cli; print(sorted(m for m in {heavy} if m in sys.modules))"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert proc.stdout.strip() == "[]"
