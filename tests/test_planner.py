"""The built-in planner: a verified plan and verified scripts for the truck and a renamed copy.

Its replies go through the same parsing, plan verification, isolated runner and postconditions as
a model's; no name of either design appears in its source.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from roboasm.agents.prompts import render
from roboasm.agents.tda import TaskDecompositionAgent
from roboasm.failures import Failure
from roboasm.llm.base import Message, ProviderError
from roboasm.pipeline.agents import plan_check
from roboasm.pipeline.context import build_facts
from roboasm.pipeline.plan import decompose_task, demonstration
from roboasm.pipeline.sequential import generate_scripts
from roboasm.planner import NOTICE, BuiltinPlanner
from roboasm.types import Behavior
from roboasm.workcell.layout import Layout, load_layout
from roboasm.workcell.sim import Simulation

from .conftest import ROOT, TRUCK
from .renamed import renamed_copy

PLANNER = ROOT / "src" / "roboasm" / "planner"
PULLEY = ROOT / "examples" / "pulley_block"


def _assemble(layout: Layout) -> tuple[Simulation, list[str]]:
    """Plan and script the whole design with the built-in planner; returns the sim and failures."""
    provider = BuiltinPlanner()
    result = decompose_task(layout, f"Assemble the {layout.assembly.name}", provider)
    assert result.plan is not None, result.problems
    sim = Simulation(layout)
    facts = build_facts(layout)
    done = generate_scripts(sim, facts, result.plan, provider, max_attempts=3)
    failures = [f"{r.subtask.id}: {r.judgements[-1].feedback}" for r in done if not r.passed]
    assert len(done) == len(result.plan) or failures
    return sim, failures


def _all_mated(sim: Simulation) -> list[str]:
    base = sim.layout.assembly.base_part
    return [p for p, a in sim.cell.state.parts.items() if p != base and a.reason != "mated"]


def test_source_names_no_design_part_or_tool(layout: Layout) -> None:
    text = "\n".join(p.read_text() for p in sorted(PLANNER.rglob("*")) if p.suffix in (".py", ".j2")).lower()
    names = {p.name for p in layout.assembly.parts} | {p.description or "" for p in layout.assembly.parts}
    names |= {g.name for g in layout.config.grippers} | {r.name for r in layout.config.robots}
    names |= {"kingpin", "axle", "wheel", "bearing", "hanger", "baseplate", "truck", "skateboard", "pulley"}
    generic = {"base"}  # the baseplate's description is "Base", also the plain word of "base part"
    assert sorted(n for n in names if n and n.lower() not in generic and n.lower() in text) == []


def test_truck_plan_is_verified_with_the_papers_granularity(layout: Layout) -> None:
    result = decompose_task(layout, "Assemble the skateboard truck", BuiltinPlanner())
    assert result.plan is not None and result.attempts == 1
    assert 40 <= len(result.plan) <= 60  # 11 parts: ChangeTool, Pick, Move, Insert/Fasten, Release each
    behaviors = {s.behavior for s in result.plan}
    assert {Behavior.PICK, Behavior.MOVE, Behavior.INSERT, Behavior.FASTEN, Behavior.CLAMP} <= behaviors
    assert plan_check(layout.assembly, layout.config)(result.plan) == []


def test_truck_is_assembled_by_verified_scripts(layout: Layout) -> None:
    sim, failures = _assemble(layout)
    assert failures == []
    assert _all_mated(sim) == []
    assert sim.cell.state.vise_clamped == layout.assembly.base_part


@pytest.mark.parametrize("design", [TRUCK, PULLEY], ids=["truck", "pulley"])
def test_a_design_with_random_names_is_assembled(tmp_path: Path, design: Path) -> None:
    mapping = renamed_copy(design, tmp_path / "renamed")
    layout = load_layout(tmp_path / "renamed")
    now = {g.name for g in layout.config.grippers} | {p.name for p in layout.assembly.parts}
    assert not set(mapping) & now
    sim, failures = _assemble(layout)
    assert failures == [] and _all_mated(sim) == []


def test_it_says_it_is_not_a_language_model(layout: Layout) -> None:
    facts = build_facts(layout)
    agent = TaskDecompositionAgent(BuiltinPlanner(), facts, demonstration())
    agent.decompose("Assemble the skateboard truck", plan_check(layout.assembly, layout.config))
    reply = agent.history.runtime[-1].content
    assert NOTICE in reply and "not a language model" in NOTICE
    assert json.loads(reply.split("```json\n")[1].split("\n```")[0])[0]["id"] == "s01"


def _after(first: list[Message], failure: Failure) -> str:
    """The built-in planner's next script after ``failure`` was fed back on its first one."""
    plain = BuiltinPlanner().complete(first).text
    feedback = render("sga_feedback.j2", attempt=1, failure=failure)
    return (
        BuiltinPlanner()
        .complete([*first, Message(role="assistant", content=plain), Message(role="user", content=feedback)])
        .text
    )


def test_feedback_changes_the_next_script_by_kind_and_fields_not_words(layout: Layout) -> None:
    facts = build_facts(layout)
    task = '## Subtask (JSON)\n```json\n{"id": "s01", "behavior": "Home", "robot": "robot_left", ' + (
        '"description": "home"}\n```'
    )
    first = [Message(role="user", content=facts.block()), Message(role="user", content=task)]
    plain = BuiltinPlanner().complete(first).text
    bodies = {"body_a": "robot_left/link4", "body_b": "robot_right/link5", "robot": "robot_left"}
    crash = Failure("run", "CollisionError", "collision (robot-robot) between two links", fields=bodies)
    again = _after(first, crash)
    assert "_clear_the_others(workcell)" not in plain and "_clear_the_others(workcell)" in again
    reworded = Failure("run", "CollisionError", "the arms met", fields=bodies)
    assert _after(first, reworded) == again
    words_only = Failure("run", "ValueError", "collision (robot-robot) between 'robot_right/link5'")
    assert "_clear_the_others(workcell)" not in _after(first, words_only)
    with_table = Failure(
        "run", "CollisionError", "", fields={**bodies, "body_b": "table", "kind": "robot-table"}
    )
    assert "_clear_the_others(workcell)" not in _after(first, with_table)
    no_way = Failure("run", "PlanningError", "", fields={**bodies, "body_b": "tool/x", "kind": "robot-tool"})
    assert "_clear_the_others(workcell)" in _after(first, no_way)


def test_a_prompt_without_facts_is_refused() -> None:
    with pytest.raises(ProviderError, match="no design facts"):
        BuiltinPlanner().complete([Message(role="user", content="Assemble something")])
