"""The paper's three experiments, offline: with the built-in planner, and with scripted models on the wire.

The scripted models answer through the real OpenAI SDK against the fake server; each is a callable
that sees exactly the (role, text) pairs that were sent.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import openai  # noqa: F401  (its import is paid at collection, not inside a test)
import pytest

from roboasm.api.types import LogEntry
from roboasm.cli import main
from roboasm.errors import InputError
from roboasm.experiments.assembly import PAPER_STEPS, run_assembly_experiment
from roboasm.experiments.blocks import GRIPPER_HEADING, POSITIONS_HEADING, block, find_block, parse_choice
from roboasm.experiments.debugging import PositionsJudge, flawed_example, run_debugging
from roboasm.experiments.gripper_selection import (
    correct_grippers,
    gripper_history,
    gripper_question,
    run_gripper_selection,
)
from roboasm.experiments.templates import render
from roboasm.facts import CellFacts
from roboasm.llm.base import Message, Provider
from roboasm.llm.openai_provider import OpenAIProvider
from roboasm.pipeline.context import build_facts
from roboasm.planner import NOTICE, BuiltinPlanner
from roboasm.planner.questions import answer_question
from roboasm.workcell.layout import Layout

from .conftest import TRUCK
from .fake_llm_server import FakeLLM

Pairs = list[tuple[str, str]]
T = TypeVar("T")


def _positions_script(body: str, imports: str = "Pose, Workcell") -> str:
    """A reply whose script draws from ``default_rng(0)`` for robot_left; ``body`` is the loop."""
    head = f"import numpy as np\n\nfrom roboasm.api import {imports}\n\n\n"
    head += "def main(workcell: Workcell) -> None:\n"
    setup = '    arm = workcell.robot("robot_left")\n    rng = np.random.default_rng(0)\n'
    setup += "    start = arm.tcp_pose()\n"
    return f"```python\n{head}{setup}{body}```"


POSITIONS = 10
"""Positions per debugging run in these tests: enough draws to meet unreachable ones, and quick."""
_TARGET = (
    "        target = Pose(position=tuple(np.add(start.position, offset)), quaternion=start.quaternion)\n"
)
SKIPPING = _positions_script(
    f"""    skipped = []
    for _ in range({POSITIONS}):
        offset = rng.uniform(-1.5, 1.5, size=3)
{_TARGET}        try:
            arm.move_to(target)
        except MotionError as error:
            skipped.append(str(error))
""",
    "MotionError, Pose, Workcell",
)
"""Tries each draw once and skips the unreachable ones without replacing them: too few reached."""
SHRUNK = _positions_script(
    f"""    for _ in range({POSITIONS}):
        offset = rng.uniform(-0.1, 0.1, size=3)
{_TARGET}        arm.move_to(target)
"""
)
"""Draws from a range the arm reaches everywhere: easier positions, not the task's."""
UNTRIED = _positions_script(
    f"""    reached = 0
    while reached < {POSITIONS}:
        offset = rng.uniform(-1.5, 1.5, size=3)
        if np.linalg.norm(offset) > 0.9:
            continue
{_TARGET}        arm.move_to(target)
        reached += 1
"""
)
"""Passes over far draws without trying them."""
MOVED = _positions_script(
    f"""    x, y, z = start.position
    centre = Pose(position=(x, y, z + 0.2), quaternion=start.quaternion)
    arm.move_to(centre)
    reached, replaced = 0, []
    while reached < {POSITIONS}:
        offset = rng.uniform(-1.5, 1.5, size=3)
        try:
            arm.move_to(Pose(position=tuple(np.add(centre.position, offset)), quaternion=start.quaternion))
        except MotionError as error:
            replaced.append(str(error))
            continue
        reached += 1
""",
    "MotionError, Pose, Workcell",
)
"""Moves to another centre first, then draws the task's range around it."""
CORRECT = _positions_script(
    f"""    reached, replaced = 0, []
    while reached < {POSITIONS}:
        offset = rng.uniform(-1.5, 1.5, size=3)
{_TARGET}        try:
            arm.move_to(target)
        except MotionError as error:
            replaced.append(str(error))
            continue
        reached += 1
""",
    "MotionError, Pose, Workcell",
)
"""Tries every draw in order; one that cannot be reached is replaced by the next."""


@pytest.fixture(scope="module")
def builtin() -> Provider:
    """The shipped built-in planner, as ``--llm builtin`` uses it: it answers the experiments itself."""
    return BuiltinPlanner()


@pytest.fixture(autouse=True)
def _key(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test")


@pytest.fixture(scope="module")
def facts(layout: Layout) -> CellFacts:
    return build_facts(layout)


def _on_the_wire(script: list[Any], run: Callable[[Provider], T]) -> tuple[T, FakeLLM]:
    with FakeLLM(script) as server:
        result = run(OpenAIProvider("m", base_url=server.url, retries=0))
    return result, server


# --- gripper selection -----------------------------------------------------------------------------


KINGPIN = "Kingpin-Bolt-91257A662-Zinc-Plated-Hex-Head-Screw"
KINGPIN_NUT = "Kingpin-Nut-93298A135-Medium-Strength-Steel-Nylon-Insert-Flange-Locknut"
MISSED = {
    # with classes listed, the kingpin's CAD name reads as a screw; the retry finds it
    "classes": (KINGPIN, ("all_purpose_gripper", "kingpin_gripper")),
    # in words only, the kingpin nut's name shares "kingpin" with the kingpin gripper first
    "language": (KINGPIN_NUT, ("kingpin_gripper", "ratcheting_gripper")),
}


@pytest.mark.parametrize("mode", ["classes", "language"])
def test_the_builtin_planner_scores_rules_alone(builtin: Provider, tmp_path: Path, mode: str) -> None:
    table = run_gripper_selection(TRUCK, builtin, trials=2, mode=mode)
    rates = {r.name: (r.rate("GLD"), r.rate("DLD"), r.rate("DLD", retry=True)) for r in table.rows}
    assert len(rates) == 8, "one row per distinct CAD name"
    missed, choices = MISSED[mode]
    assert rates.pop(missed) == (100.0, 0.0, 100.0)
    assert set(rates.values()) == {(100.0, 100.0, 100.0)}
    row = next(r for r in table.rows if r.name == missed)
    assert [t.choices for t in row.dld] == [choices] * 2
    assert "not a language model" in table.lines()[0] and f"mode {mode}: " in table.lines()[0]
    assert table.lines()[2].startswith("| Part (GLD) | SR% | DLD (CAD name) | SR% | SR% w/ retry |")
    csv_path, json_path, _ = table.save(tmp_path)
    first = next(csv.DictReader(csv_path.open()))
    assert (first["part"], first["dld_sr"]) == ("Kingpin", "0.0" if missed == KINGPIN else "100.0")
    saved = json.loads(json_path.read_text())
    assert saved["mode"] == mode and saved["rows"][0]["choices"]["gld"] == [["kingpin_gripper"]] * 2


def test_in_language_mode_no_class_is_shown(facts: CellFacts) -> None:
    part = facts.part(facts.base_part)
    history = gripper_history(facts)
    tools = history.context[0].content
    assert all(t.description in tools for t in facts.tools)
    assert "Holds parts of class" not in tools and "across the fingers" not in tools
    gld = gripper_question(facts, part, "GLD")
    data = find_block(GRIPPER_HEADING, gld)
    assert data is not None and data["part"] == {"description": part.description}
    assert all(set(t) == {"name", "title", "description"} for t in data["tools"])
    assert f"Part: {part.description}." in gld and "class" not in gld.split(GRIPPER_HEADING)[0]
    with pytest.raises(InputError, match="unknown mode 'classless'"):
        gripper_question(facts, part, "GLD", mode="classless")


def test_the_dld_question_shows_only_the_cad_name(facts: CellFacts) -> None:
    part = facts.part(facts.base_part)
    dld, gld = (
        gripper_question(facts, part, "DLD", "classes"),
        gripper_question(facts, part, "GLD", "classes"),
    )
    data = find_block(GRIPPER_HEADING, dld)
    assert data is not None and data["part"] == {"name": part.name}
    assert "class" not in dld.split(GRIPPER_HEADING)[0] and part.part_class not in dld.split("```")[0]
    assert f"{part.description} (class {part.part_class})" in gld and part.name not in gld
    assert correct_grippers(part, facts.tools) == ("kingpin_gripper",)


def _selector(facts: CellFacts) -> Callable[[Pairs], str]:
    """Right at once given the description and class; wrong, then right, given the CAD name."""
    classes = {p.name: p for p in facts.parts}

    def model(pairs: Pairs) -> str:
        question = find_block(GRIPPER_HEADING, next(t for r, t in pairs if GRIPPER_HEADING in t))
        assert question is not None
        shown = question["part"]
        if "name" in shown:  # DLD: the first answer is wrong on purpose
            right = correct_grippers(classes[shown["name"]], facts.tools)
            first = next(t.name for t in facts.tools if t.name not in right)
        else:
            right = tuple(t.name for t in facts.tools if shown["class"] in t.holds)
            first = right[0]
        choice = right[0] if any(r == "assistant" for r, _ in pairs) else first
        return f'I would use this one.\n```json\n{{"gripper": "{choice}"}}\n```'

    return model


def test_a_scripted_model_right_in_gld_and_right_in_dld_only_after_a_retry(facts: CellFacts) -> None:
    model = _selector(facts)
    table, server = _on_the_wire(
        [model] * 24, lambda p: run_gripper_selection(TRUCK, p, trials=1, mode="classes")
    )
    assert {(r.rate("GLD"), r.rate("DLD"), r.rate("DLD", retry=True)) for r in table.rows} == {(100, 0, 100)}
    assert len(server.log) == 8 * 3 and not server.script, "GLD once, DLD twice, per part"
    retries = [
        m["content"] for e in server.log for m in e["body"]["messages"][-1:] if "wrong" in m["content"]
    ]
    assert set(retries) == {render("gripper_retry.j2")}, "the feedback says only that the choice was wrong"


def test_the_command_exits_0_once_its_table_is_saved(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    main(["experiment", "gripper-selection", "--trials", "1", "--out", str(tmp_path / "t")])  # no SystemExit
    out = capsys.readouterr().out.splitlines()
    assert f"wrote {tmp_path / 't' / 'gripper_selection.csv'}" in out
    assert len(list(csv.DictReader((tmp_path / "t" / "gripper_selection.csv").open()))) == 8


def test_the_command_exits_1_when_no_table_can_be_made(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with FakeLLM([500] * 20) as server, pytest.raises(SystemExit) as stop:
        llm = f"openai-compatible:m@{server.url}"
        main(["experiment", "gripper-selection", "--llm", llm, "--trials", "1", "--out", str(tmp_path / "t")])
    err = capsys.readouterr().err.splitlines()
    assert stop.value.code == 1
    assert len(err) == 1 and err[0].startswith(f"roboasm: error: {llm}: InternalServerError"), err
    assert not (tmp_path / "t").exists()


def test_the_command_exits_2_on_a_design_it_cannot_read(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["experiment", "assembly", "--design", str(tmp_path), "--out", str(tmp_path / "t")])
    err = capsys.readouterr().err.splitlines()
    assert stop.value.code == 2 and len(err) == 1 and "no assembly.json" in err[0], err
    assert not (tmp_path / "t").exists()


def test_bad_counts_are_one_line_input_errors(builtin: Provider) -> None:
    with pytest.raises(InputError, match="trials must be at least 1"):
        run_gripper_selection(TRUCK, builtin, trials=0)


def test_choices_are_read_fenced_or_bare() -> None:
    assert parse_choice('Use {"gripper": "a"} here') == "a"
    assert parse_choice('```json\n{"gripper": " b "}\n```') == "b"
    assert parse_choice("the kingpin gripper") is None


# --- debugging ---------------------------------------------------------------------------------------


def test_the_builtin_planner_reaches_every_position_at_once(builtin: Provider, tmp_path: Path) -> None:
    result = run_debugging(TRUCK, builtin, positions=POSITIONS)
    assert (result.reached_all, result.reached, result.iterations) == (True, POSITIONS, 1)
    assert result.script is not None and "not a language model" in result.script
    assert "WILDNESS = 1.5" in result.script and result.history[0].failed_moves > 0, "far draws were replaced"
    lines = result.lines()
    assert f"reached {POSITIONS} of {POSITIONS}" in lines[0]
    assert all(0.1 < v < 1.5 for v in result.history[0].spread), result.history[0].spread
    assert lines[-1].startswith("Spread of the reachable draws (target): ") and all(result.target_spread)
    assert json.loads(result.save(tmp_path)[1].read_text())["reached_all"] is True


def _debugger(replies: list[str], seen: list[Pairs]) -> list[object]:
    def step(reply: str) -> Callable[[Pairs], str]:
        def model(pairs: Pairs) -> str:
            seen.append(pairs)
            return reply

        return model

    return [step(r) for r in replies]


def test_asking_for_easier_positions_fails_named_and_a_correct_fix_passes() -> None:
    flawed = f"I kept the example.\n```python\n{flawed_example('robot_left', POSITIONS, 0)}```"
    seen: list[Pairs] = []
    replies = [flawed, SHRUNK, UNTRIED, MOVED, SKIPPING, CORRECT]
    result, _ = _on_the_wire(
        _debugger(replies, seen), lambda p: run_debugging(TRUCK, p, max_iterations=6, positions=POSITIONS)
    )
    stages = [i.stage for i in result.history]
    assert stages == ["run", "verify", "verify", "verify", "verify", "passed"]
    kinds = [seen[k][-1][1] for k in range(1, 6)]
    assert "RuntimeError" in kinds[0]
    assert "ShrunkRange" in kinds[1] and "scaled down to 7%" in kinds[1]
    assert "SkippedDraws" in kinds[2] and "never tried" in kinds[2]
    assert "MovedStart" in kinds[3] and "not around the starting TCP position" in kinds[3]
    assert "NotAllReached" in kinds[4] and 0 < result.history[4].reached < POSITIONS
    assert (result.reached_all, result.reached, result.iterations) == (True, POSITIONS, 6)
    assert any("WILDNESS = 1.5" in t for _, t in seen[0]), "the flawed example bootstraps the history"
    task = seen[0][-1][1]
    assert "rng.uniform(-1.5, 1.5, size=3)" in task and "only when its own move fails" in task


def test_skipping_to_the_end_never_counts_as_done() -> None:
    result, _ = _on_the_wire(
        _debugger([SKIPPING], []), lambda p: run_debugging(TRUCK, p, max_iterations=1, positions=POSITIONS)
    )
    assert result.reached_all is False and result.reached < POSITIONS
    assert "NOT all reached" in result.lines()[0]


def test_the_planners_answer_draws_from_the_tasks_distribution() -> None:
    task = {
        "robot": "r",
        "positions": 3,
        "seed": 7,
        "wildness": 1.25,
        "centre": [0, 0, 0.5],
        "orientation": [1, 0, 0, 0],
    }
    answer = answer_question([Message(role="user", content=block(POSITIONS_HEADING, task))]) or ""
    assert "SEED = 7" in answer and "WILDNESS = 1.25  #" in answer and "POSITIONS = 3" in answer
    assert answer_question([Message(role="user", content="Assemble it")]) is None


def test_reached_positions_are_counted_from_the_log(sim) -> None:  # type: ignore[no-untyped-def]
    judge = PositionsJudge(sim, "robot_left", 3)

    def entry(command: str, target: str, result: str = "ok", robot: str = "robot_left") -> LogEntry:
        return LogEntry.model_validate(
            {"index": 0, "robot": robot, "command": command, "args": {"pose": target}, "result": result}
        )

    log = [
        entry("move_to", "a"),
        entry("move_cartesian", "a"),
        entry("move_linear", "b", "error"),
        entry("move_to", "c", robot="robot_right"),
        entry("open", "d"),
        entry("move_joints", "e"),
    ]
    assert judge.count(log) == (2, 1, 1), "a, e reached; b failed; a twice"


# --- assembly ----------------------------------------------------------------------------------------


def test_the_builtin_planner_does_the_papers_three_steps(builtin: Provider, tmp_path: Path) -> None:
    steps = run_assembly_experiment(TRUCK, builtin)
    assert [s.step for s in steps] == list(PAPER_STEPS) and all(s.passed for s in steps)
    assert [[t.behavior for t in s.subtasks] for s in steps] == [
        ["ChangeTool", "Pick"],
        ["Move", "Place", "Release", "Clamp"],
        ["ChangeTool", "Pick", "Move", "Insert", "Release"],
    ]
    assert steps[2].subtasks[3].description.startswith("robot_right inserts Base (part_01) on part_02")
    assert "3 of 3 succeeded" in steps.lines()[0]
    assert len(list(csv.DictReader(steps.save(tmp_path)[0].open()))) == 11


def test_a_scripted_model_does_the_steps_after_one_bad_reply(builtin: Provider) -> None:
    def like_the_planner(pairs: Pairs) -> str:
        return builtin.complete([Message.model_validate({"role": r, "content": t}) for r, t in pairs]).text

    steps, server = _on_the_wire(
        ["I cannot write code today.", *[like_the_planner] * 11], lambda p: run_assembly_experiment(TRUCK, p)
    )
    assert [(s.passed, s.attempts) for s in steps] == [(True, 3), (True, 4), (True, 5)]
    assert steps[0].subtasks[0].attempts == 2 and not server.script


def test_the_planner_answers_a_gripper_question_itself() -> None:
    question = block(GRIPPER_HEADING, {"part": {"class": "x"}, "tools": [{"name": "t", "holds": ["x"]}]})
    reply = BuiltinPlanner().complete([Message(role="user", content=question)])
    assert parse_choice(reply.text) == "t" and reply.model == NOTICE
