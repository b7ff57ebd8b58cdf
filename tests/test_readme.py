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


def test_the_readme_sequence_example_is_valid_for_the_truck(tmp_path: Path) -> None:
    (example,) = [b for b in _blocks("yaml") if b.startswith("steps:")]
    SequenceFile.model_validate(yaml.safe_load(example))
    folder = tmp_path / "truck"
    folder.mkdir()
    for name in ("design.toml", "descriptions.yaml", "skateboard_truck.step"):
        shutil.copy(TRUCK / name, folder / name)
    (folder / "sequence.yaml").write_text(example)
    assert len(extract_design(folder).assembly.sequence) == 3
