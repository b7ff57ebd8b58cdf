"""The SGA is told where each robot stands when its subtask starts, from the plan's earlier steps."""

from __future__ import annotations

from roboasm.agents.prompts import render
from roboasm.agents.situation import situation
from roboasm.pipeline.context import build_facts
from roboasm.planner.decompose import decompose
from roboasm.types import Behavior
from roboasm.workcell.layout import load_layout

from .conftest import TRUCK


def test_tools_parts_and_last_subtasks_follow_the_plan() -> None:
    facts = build_facts(load_layout(TRUCK))
    plan = decompose(facts)
    start = {r.robot: r for r in situation(facts, [])}
    assert {r: (s.tool, s.holding, s.last) for r, s in start.items()} == {
        r.name: (r.mounted, None, None) for r in facts.robots
    }
    pick = next(k for k, s in enumerate(plan) if s.behavior is Behavior.PICK)
    release = next(k for k, s in enumerate(plan) if s.behavior is Behavior.RELEASE and k > pick)
    change = max(k for k, s in enumerate(plan[:pick]) if s.behavior is Behavior.CHANGE_TOOL)
    robot = plan[pick].robot
    assert robot == plan[change].robot == plan[release].robot
    held = {r.robot: r for r in situation(facts, plan[: pick + 1])}[robot]
    part = facts.part(str(plan[pick].part))
    assert (held.tool, held.holding, held.last) == (
        plan[change].tool,
        f"{part.description} ({part.id})",
        plan[pick],
    )
    after = {r.robot: r for r in situation(facts, plan[: release + 1])}[robot]
    assert (after.holding, after.last) == (None, plan[release])


def test_a_part_pushed_home_is_let_go_by_its_insert() -> None:
    """A part pushed home has no Release: after its Insert the robot holds nothing; another part's
    Insert keeps it held."""
    facts = build_facts(load_layout(TRUCK))
    plan = decompose(facts)
    insert = next(k for k, s in enumerate(plan) if s.behavior is Behavior.INSERT)
    step = plan[insert]
    held = {r.robot: r for r in situation(facts, plan[: insert + 1])}[str(step.robot)]
    assert held.holding is not None and str(step.part) in held.holding
    parts = [p.model_copy(update={"push": 0.01}) if p.id == step.part else p for p in facts.parts]
    pushed = facts.model_copy(update={"parts": parts})
    after = {r.robot: r for r in situation(pushed, plan[: insert + 1])}[str(step.robot)]
    assert after.holding is None and after.last == step


def test_the_task_prompt_says_it() -> None:
    facts = build_facts(load_layout(TRUCK))
    plan = decompose(facts)
    k = next(k for k, s in enumerate(plan) if s.behavior is Behavior.MOVE)
    text = render(
        "sga_task.j2",
        subtask_json=plan[k].model_dump_json(exclude_none=True),
        description=plan[k].description,
        situation=situation(facts, plan[:k]),
    )
    pick = plan[k - 1]
    part = facts.part(str(pick.part))
    assert (
        f"- {pick.robot}: has {pick.tool} mounted, holds {part.description} ({part.id}); "
        f"its last subtask was {pick.id} (Pick: {pick.description}), and it is where that left it." in text
    )
    idle = [r.name for r in facts.robots if all(s.robot != r.name for s in plan[:k])]
    assert idle, "the other robot has not moved before the first Move"
    for name in idle:
        assert f"- {name}: " in text and "it has not moved since the start (at its home pose)." in text
