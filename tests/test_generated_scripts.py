"""The built-in planner's scripts are code a robot programmer would accept.

Every subtask of both bundled designs' plans is rendered as the planner writes it first and as it
redoes it after failures (a collision with the other robot, once and twice; a collision with the
table, once and twice; a camera that could not see the part), together with a Detect of every picked
part and the Picks of an assorted cell. Each script must pass ``ruff check`` (the project's rules,
unused imports and variables among them) and ``ruff format --check``, and carry only what it uses:
no helper, constant or import it never refers to, and no bare number (every number is a named
constant with a comment saying what it is).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from roboasm.facts import CellFacts
from roboasm.failures import Failure
from roboasm.pipeline.context import build_facts
from roboasm.planner.decompose import decompose, numbered
from roboasm.planner.scripts import script_for
from roboasm.workcell.layout import load_layout

from .conftest import ROOT, TRUCK

PULLEY = ROOT / "examples" / "pulley_block"
PLAIN_NUMBERS = frozenset({0, 1, 2})
"""Numbers that may stand in code as themselves: zeros, an index, a half."""


def _subtasks(facts: CellFacts) -> list[dict[str, Any]]:
    """The built-in plan's subtasks, and a Detect of every part it picks (no plan has one of its own)."""
    plan: list[dict[str, Any]] = list(numbered(decompose(facts)))
    looks = [
        {"id": f"{s['id']}d", "behavior": "Detect", "robot": s["robot"], "part": s["part"]}
        | {"description": f"{s['robot']} looks at {s['part']}"}
        for s in plan
        if s["behavior"] == "Pick"
    ]
    return plan + looks


def _failures(robot: str | None) -> dict[str, list[Failure]]:
    """The earlier attempts' failures the planner redoes a script after, by name."""
    bodies = {"body_a": "robot_left/link4", "body_b": "robot_right/link5", "kind": "robot-robot"}
    crash = Failure("run", "CollisionError", "collision (robot-robot)", fields={**bodies, "robot": robot})
    table = {"body_a": f"{robot}/link4", "body_b": "table", "kind": "robot-table", "robot": robot}
    bump = Failure("run", "CollisionError", "collision (robot-table)", fields=table)
    unseen = Failure("run", "DetectionError", "the part is not in view")
    return {
        "first": [],
        "robot-collision": [crash],
        "robot-collision-twice": [crash, crash],
        "table-collision": [bump],
        "table-collision-twice": [bump, bump],
        "not-seen": [unseen],
        "not-seen-then-robot-collision": [unseen, crash],
    }


def _scripts(design: Path) -> dict[str, str]:
    """Every distinct script the built-in planner writes for ``design``, by the first case naming it."""
    layout = load_layout(design)
    facts = build_facts(layout)
    assorted = facts.model_copy(update={"mode": "assorted"})
    cases: dict[str, str] = {}
    for subtask in _subtasks(facts):
        name = f"{subtask['id']}_{str(subtask['behavior']).lower()}"
        for why, failures in _failures(subtask.get("robot")).items():
            cases[f"{name}__{why}"] = script_for(facts, subtask, failures)
        cases[f"{name}__assorted"] = script_for(assorted, subtask, [])
    distinct: dict[str, str] = {}
    for case, source in cases.items():
        distinct.setdefault(source, case)
    return {case: source for source, case in distinct.items()}


def _unused(tree: ast.Module) -> list[str]:
    """Module-level names (imports, constants, helpers; not ``main``) the script never refers to."""
    defined: list[tuple[str, int]] = []
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.ClassDef):
            defined.append((node.name, node.lineno))
        elif isinstance(node, ast.Assign | ast.AnnAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            defined += [(t.id, node.lineno) for t in targets if isinstance(t, ast.Name)]
        elif isinstance(node, ast.Import | ast.ImportFrom):
            defined += [((a.asname or a.name).partition(".")[0], node.lineno) for a in node.names]
    read = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}
    return [f"line {line}: {name} is never used" for name, line in defined if name not in read | {"main"}]


def _numbers(tree: ast.Module, lines: list[str]) -> list[str]:
    """Bare numbers in code, and named numbers without a comment saying what they are."""
    found: list[str] = []
    named: set[int] = set()
    for node in tree.body:
        if isinstance(node, ast.Assign):
            numbers = _numbers_in(node.value)
            named |= {id(n) for n in numbers}
            if numbers and "  # " not in lines[node.lineno - 1]:
                found.append(f"line {node.lineno}: a named number without a comment")
    for number in _numbers_in(tree):
        if id(number) not in named and number.value not in PLAIN_NUMBERS:
            found.append(f"line {number.lineno}: bare number {number.value!r}")
    return found


def _numbers_in(node: ast.AST) -> list[ast.Constant]:
    return [
        n
        for n in ast.walk(node)
        if isinstance(n, ast.Constant) and isinstance(n.value, int | float) and not isinstance(n.value, bool)
    ]


def _layout(source: str) -> list[str]:
    """Runs of more than two blank lines, trailing whitespace, a missing final newline."""
    lines = source.split("\n")
    found = [
        f"line {k}: trailing whitespace" for k, line in enumerate(lines, start=1) if line != line.rstrip()
    ]
    found += [
        f"line {k}: more than two blank lines" for k in range(3, len(lines)) if not any(lines[k - 3 : k + 1])
    ]
    return found + (
        [] if source.endswith("\n") and not source.endswith("\n\n") else ["no single final newline"]
    )


def _findings(source: str) -> list[str]:
    """What a reviewer would send back about ``source`` beyond ruff's findings."""
    tree = ast.parse(source)
    return _unused(tree) + _numbers(tree, source.splitlines()) + _layout(source)


def _ruff(*args: str) -> subprocess.CompletedProcess[str]:
    config = str(ROOT / "pyproject.toml")
    command = [sys.executable, "-m", "ruff", args[0], "--config", config, "--no-cache", *args[1:]]
    return subprocess.run(command, capture_output=True, text=True, cwd=ROOT, check=False)


@pytest.mark.parametrize("design", [TRUCK, PULLEY], ids=["truck", "pulley"])
def test_every_generated_script_is_clean(tmp_path: Path, design: Path) -> None:
    scripts = _scripts(design)
    assert len(scripts) > 20
    paths = []
    for case, source in scripts.items():
        path = tmp_path / f"{case.replace('-', '_')}.py"
        path.write_text(source, encoding="utf-8")
        paths.append(str(path))
    checked = _ruff("check", "--extend-select", "F401,F841", "--output-format", "concise", *paths)
    assert checked.returncode == 0, checked.stdout + checked.stderr
    formatted = _ruff("format", "--check", "--diff", *paths)
    assert formatted.returncode == 0, formatted.stdout + formatted.stderr
    found = {case: f for case, source in scripts.items() if (f := _findings(source))}
    assert found == {}


def test_a_helper_written_but_never_called_is_caught() -> None:
    source = next(iter(_scripts(PULLEY).values()))
    assert _findings(source) == []
    head, main = source.split("\n\n\ndef main", 1)
    spare = 'def _spare(height: float) -> float:\n    """Never called."""\n    return height\n'
    found = _findings(f"{head}\n\n\n{spare}\n\ndef main{main}")
    assert [f.partition(": ")[2] for f in found] == ["_spare is never used"]
    found = _findings(f"{head}\nSPARE = 0.3\n\n\ndef main{main}")
    assert [f.partition(": ")[2] for f in found] == [
        "SPARE is never used",
        "a named number without a comment",
    ]
    found = _findings(source.replace("(ROBOT)", "(ROBOT, 0.3)", 1))
    assert [f.partition(": ")[2] for f in found] == ["bare number 0.3"]
