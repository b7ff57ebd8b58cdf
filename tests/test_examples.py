"""The few-shot examples: a sound plan for the pulley block, and every script passes in the cell.

The main-line scripts run in plan order through the whole attempt pipeline (static checks, isolated
run, postconditions) on one simulation of ``examples/pulley_block``; each extra example runs from
the state after the step it names. The examples must not leak the truck, which they are shown for.
"""

from __future__ import annotations

import ast
import json
import re
import shutil
import subprocess
import sys
import tomllib
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import pytest

from roboasm.agents.examples import (
    DEMONSTRATION_TASK,
    SCRIPT_IMPORTS,
    Example,
    ExampleError,
    demonstration,
    load_examples,
    read_examples,
)
from roboasm.design.extract import extract_design
from roboasm.runner.attempt import Verdict, evaluate
from roboasm.types import Behavior
from roboasm.verify.plan import verify_plan
from roboasm.workcell.layout import Layout, load_layout
from roboasm.workcell.sim import Simulation
from roboasm.workcell.state import CellState

from .conftest import ROOT

PULLEY = ROOT / "examples" / "pulley_block"
PACKAGED = ROOT / "src" / "roboasm" / "agents" / "examples" / "pulley"
EXAMPLES = load_examples()
MAIN_LINE = [e for e in EXAMPLES if e.main_line]
EXTRAS = [e for e in EXAMPLES if not e.main_line]
TRUCK_TERMS = (
    "kingpin",
    "hanger",
    "axle",
    "baseplate",
    "wheel",
    "bearing",
    "truck",
    "skateboard",
    "all_purpose",
    "all-purpose",
    "ratcheting_gripper",
)


@dataclass
class MainLine:
    """The main line run once: each step's verdict and the cell state after it."""

    sim: Simulation
    verdicts: dict[str, Verdict]
    states: dict[str, CellState]


def _reply(example: Example) -> str:
    return f"Here is the script.\n\n```python\n{example.source}```\n"


@pytest.fixture(scope="module")
def pulley_layout() -> Layout:
    return load_layout(PULLEY)


@pytest.fixture(scope="module")
def main_line(pulley_layout: Layout) -> MainLine:
    """Run every main-line script in plan order on one simulation; stop at the first failure."""
    sim = Simulation(pulley_layout)
    run = MainLine(sim, {}, {})
    for example in MAIN_LINE:
        verdict = evaluate(_reply(example), example.subtask, sim)
        run.verdicts[example.subtask.id] = verdict
        if not verdict.passed:
            break
        run.states[example.subtask.id] = sim.snapshot()
    return run


def test_the_demonstration_is_the_pulley_blocks_task() -> None:
    task, plan = demonstration()
    design = tomllib.loads((PULLEY / "design.toml").read_text())
    assert task == DEMONSTRATION_TASK == design["task"]
    assert [s.id for s in plan] == [f"s{k:02d}" for k in range(1, len(plan) + 1)]
    assert [e.subtask for e in MAIN_LINE] == plan


def test_the_plan_is_sound_for_the_pulley_block(pulley_layout: Layout) -> None:
    _, plan = demonstration()
    assert verify_plan(plan, pulley_layout.assembly, pulley_layout.config) == []
    order = [s.part for s in pulley_layout.assembly.sequence]
    first_use = list(dict.fromkeys(s.part for s in plan if s.part is not None))
    assert first_use == order, "parts are handled in assembly-sequence order, base part first"
    robots = [s.robot for s in plan[-2:] if s.behavior == Behavior.HOME]
    assert sorted(r for r in robots if r) == sorted(r.name for r in pulley_layout.config.robots)


def test_every_behavior_has_at_least_two_examples() -> None:
    counts = Counter(e.subtask.behavior for e in EXAMPLES)
    assert all(counts[b] >= 2 for b in Behavior), counts
    assert all(len(load_examples(b)) == counts[b] for b in Behavior)


def test_examples_never_mention_the_truck() -> None:
    texts = {e.name: f"{e.title}\n{e.source}" for e in EXAMPLES}
    texts["plan.json"] = (PACKAGED / "plan.json").read_text()
    for name, text in texts.items():
        found = [t for t in TRUCK_TERMS if t in text.lower()]
        assert not found, f"{name} mentions {found}"
        assert "Base" not in re.findall(r"\b[A-Z][a-z]+\b", text), f"{name} mentions the truck's Base"


def test_scripts_import_only_the_api_math_and_numpy() -> None:
    for example in EXAMPLES:
        tree = ast.parse(example.source)
        modules = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        modules |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        assert modules <= SCRIPT_IMPORTS, (example.name, modules)
        assert "try" not in {type(n).__name__.lower() for n in ast.walk(tree)}, example.name


def test_the_loader_never_imports_the_workcell() -> None:
    banned = "('roboasm.workcell', 'mujoco')"
    code = (
        "import sys, roboasm.agents.examples as e; e.load_examples(); "
        f"print([m for m in sys.modules if m.startswith({banned})])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def _broken(tmp_path: Path, name: str, edit: tuple[str, str]) -> Path:
    folder = tmp_path / "pulley"
    shutil.copytree(PACKAGED, folder, ignore=shutil.ignore_patterns("__pycache__"))
    path = folder / name
    text = path.read_text()
    assert edit[0] in text
    path.write_text(text.replace(edit[0], edit[1], 1))
    return path


@pytest.mark.parametrize(
    ("name", "edit", "message"),
    [
        ("s03_pick.py", ('"""Pick the block', '"""Pick\nthe block'), "must be one line"),
        ("s03_pick.py", ('"behavior": "Pick"', '"behavior": "Grab"'), "is not a subtask"),
        (
            "s03_pick.py",
            ('"target": "slot:part_01"', '"target": "slot:part_02"'),
            "differs from plan step s03",
        ),
        ("s03_pick.py", ("import Pose, Workcell", "import Pose, Workcell\nimport os"), "imports os"),
        ("s91_clamp.py", ("After: s06", "After: s99"), "names no step"),
        ("s91_clamp.py", ("After: s06\n", ""), "s91 is not a step of plan.json"),
        ("plan.json", ('"id": "s02"', '"id": "s2"'), "step 2 is not a subtask"),
    ],
)
def test_a_malformed_example_names_its_file(
    tmp_path: Path, name: str, edit: tuple[str, str], message: str
) -> None:
    path = _broken(tmp_path, name, edit)
    with pytest.raises(ExampleError, match=re.escape(message)) as err:
        read_examples(path.parent)
    assert str(err.value).startswith(f"{path}: "), err.value


def test_a_plan_step_without_its_script_is_an_error(tmp_path: Path) -> None:
    path = _broken(tmp_path, "plan.json", ("", ""))
    (path.parent / "s33_home.py").unlink()
    with pytest.raises(ExampleError, match="plan steps without a script: s33") as err:
        read_examples(path.parent)
    assert str(err.value).startswith(f"{path}: "), err.value


def test_regenerating_the_pulley_block_gives_the_committed_assembly_information(tmp_path: Path) -> None:
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_pulley", PULLEY / "make_pulley.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    folder = tmp_path / "pulley_block"
    folder.mkdir()
    for name in ("design.toml", "descriptions.yaml"):
        shutil.copy(PULLEY / name, folder / name)
    module.build(folder / "pulley_block.step")
    fresh = json.loads(extract_design(folder).assembly.to_json())
    committed = json.loads((PULLEY / "assembly.json").read_text())
    for data in (fresh, committed):
        for part in data["parts"]:
            part.pop("collision")
    assert fresh == committed


def test_every_main_line_script_passes_in_plan_order(main_line: MainLine) -> None:
    assert len(main_line.verdicts) == len(MAIN_LINE) == len(demonstration()[1]), "one verdict per subtask"
    for example in MAIN_LINE:
        verdict = main_line.verdicts.get(example.subtask.id)
        assert verdict is not None, f"{example.name} did not run: an earlier step failed"
        assert verdict.passed, f"{example.name}: {verdict.feedback()}"
        assert verdict.warnings == [], (example.name, verdict.warnings)
    state = main_line.sim.cell.state
    assert state.vise_clamped == "part_01"
    assert len(state.parts) == len(main_line.sim.layout.assembly.parts)
    assert all(a.reason in ("mated", "clamped") for a in state.parts.values()), state.parts


@pytest.mark.parametrize("example", EXTRAS, ids=[e.name for e in EXTRAS])
def test_each_extra_example_passes_after_its_step(main_line: MainLine, example: Example) -> None:
    assert example.after in main_line.states, f"main-line step {example.after} did not pass"
    sim = main_line.sim
    end = sim.snapshot()
    sim.restore(main_line.states[example.after])
    try:
        verdict = evaluate(_reply(example), example.subtask, sim)
    finally:
        sim.restore(end)
    assert verdict.passed, f"{example.name}: {verdict.feedback()}"
    assert verdict.warnings == [], (example.name, verdict.warnings)
