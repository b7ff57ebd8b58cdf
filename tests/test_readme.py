"""The README stays true: every roboasm command it shows runs as shown."""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from roboasm.design.extract import extract_design
from roboasm.design.folder import SequenceFile

from .conftest import ROOT, TRUCK

README = (ROOT / "README.md").read_text()


def _blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", README, flags=re.S)


SESSION = "# one session"
"""A ``sh`` block starting with this line runs as one script, in order, in one folder."""
SESSIONS = [b for b in _blocks("sh") if b.startswith(SESSION)]
COMMANDS = [line.split("#")[0].strip() for b in _blocks("sh") if b not in SESSIONS for line in b.splitlines()]
COMMANDS = [c for c in COMMANDS if c.startswith(".venv/bin/roboasm")]


EXPECTED = {
    'run examples/skateboard_truck --task "Assemble the skateboard truck"': "final assembly: as designed",
    "extract examples/skateboard_truck/skateboard_truck.step -o a.json": (
        r"skateboard_truck: 11 parts, 16 contacts, 12 joints, 11 sequence steps \(derived by disassembly\)"
    ),
    "extract tests/fixtures/fusion/valid_assembly.json -o - > fusion.json": (
        "Test Rover: 6 parts, 2 contacts, 4 joints, 0 sequence steps"
    ),
    "schema -o assembly.schema.json": r"wrote assembly\.schema\.json",
    "render examples/skateboard_truck -o cell.png": r"wrote cell\.png",
    "render examples/skateboard_truck -o wrist.png --camera robot_left_wrist --size 480x360": (
        r"wrote wrist\.png"
    ),
    "demo examples/skateboard_truck": r"wrote runs/demo/cell\.png",
    'plan examples/skateboard_truck --task "Assemble the skateboard truck" -o plan.json': (
        r"verified plan: 51 subtasks \(.*\) after 1 attempt\(s\)"
    ),
    "init examples/pulley_block/pulley_block.step --out my_pulley": (
        'next: roboasm run my_pulley --task "Assemble the pulley block"'
    ),
    "experiment gripper-selection --trials 2 --out gripper_table": (
        r"\| Kingpin \| 100 \| Kingpin-Bolt-91257A662-Zinc-Plated-Hex-Head-Screw \| 100 \| 100 \|"
    ),
    "experiment debugging --out debugging": (
        r"Debugging on skateboard_truck by .*: robot_left reached 100 of 100 positions after 1 iteration "
        r"\(all reached\)"
    ),
    "experiment assembly --out assembly": r"Assembly steps on skateboard_truck by .*: 3 of 3 succeeded",
    # the session, one line per command
    'run examples/pulley_block --task "Assemble the pulley block" --out runs/pulley --parallel 2': (
        "run pulley: verified"
    ),
    "runs": r'pulley\s+verified\s+31/31\s+examples/pulley_block\s+"Assemble the pulley block"',
    "replay runs/pulley": "s31: passed",
    "report runs/pulley --no-pictures": r"runs/pulley/report\.html",
    "resume runs/pulley --replace s05=runs/pulley/scripts/s05_release.py": (
        "s05: the given script replaces the verified one; validating it and every later step"
    ),
    "export runs/pulley --format urscript --out runs/pulley/urscript": (
        r"runs/pulley/urscript/robot_left\.script"
    ),
}
"""README command (after ``.venv/bin/roboasm``) -> a line it must print (a regular expression, whole line)."""


def _roboasm_lines(text: str) -> list[str]:
    return [line.split("#")[0].strip() for line in text.splitlines() if line.startswith(".venv/bin/roboasm ")]


def _key(command: str) -> str:
    return command.removeprefix(".venv/bin/roboasm").strip()


def _assert_printed(command: str, output: str) -> None:
    pattern = EXPECTED.get(_key(command))
    assert pattern is not None, f"no expected line for the README command {command!r}: add one to EXPECTED"
    lines = [line.rstrip() for line in output.splitlines()]
    assert any(re.fullmatch(pattern, line) for line in lines), f"{command!r} did not print {pattern!r}"


def test_every_expected_line_is_for_a_readme_command() -> None:
    shown = {_key(c) for c in COMMANDS} | {_key(c) for s in SESSIONS for c in _roboasm_lines(s)}
    assert set(EXPECTED) == shown


def test_the_readme_shows_the_two_setup_commands() -> None:
    lines = [line.split("#")[0].strip() for b in _blocks("sh") for line in b.splitlines()]
    assert "make demo" in lines and "make test" in lines
    ci = (ROOT / ".ci" / "run").read_text()
    assert "make test" in ci


@pytest.mark.slow
@pytest.mark.parametrize("command", COMMANDS)
def test_readme_command_runs(tmp_path: Path, command: str) -> None:
    for name in ("examples", "tests"):
        (tmp_path / name).symlink_to(ROOT / name)
    roboasm = f"{shlex.quote(sys.executable)} -m roboasm.cli"
    shell = command.replace(".venv/bin/roboasm", roboasm, 1)
    proc = subprocess.run(shell, shell=True, cwd=tmp_path, capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    _assert_printed(command, proc.stdout + "\n" + proc.stderr)


@pytest.mark.slow
@pytest.mark.parametrize("session", SESSIONS)
def test_readme_session_runs(tmp_path: Path, session: str) -> None:
    for name in ("examples", "tests"):
        (tmp_path / name).symlink_to(ROOT / name)
    roboasm = f"{shlex.quote(sys.executable)} -m roboasm.cli"
    script = "set -e\n" + session.replace(".venv/bin/roboasm", roboasm)
    proc = subprocess.run(["bash", "-c", script], cwd=tmp_path, capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr
    for command in _roboasm_lines(session):
        _assert_printed(command, proc.stdout + "\n" + proc.stderr)


def test_the_readme_sequence_example_is_valid_for_the_truck(tmp_path: Path) -> None:
    (example,) = [b for b in _blocks("yaml") if b.startswith("steps:")]
    SequenceFile.model_validate(yaml.safe_load(example))
    folder = tmp_path / "truck"
    folder.mkdir()
    for name in ("design.toml", "descriptions.yaml", "skateboard_truck.step"):
        shutil.copy(TRUCK / name, folder / name)
    (folder / "sequence.yaml").write_text(example)
    assert len(extract_design(folder).assembly.sequence) == 3
