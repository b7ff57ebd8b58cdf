"""The built-in planner's decomposition and script rules on facts changed one at a time."""

from __future__ import annotations

import re

import pytest

from roboasm.facts import CellFacts, PartFact
from roboasm.pipeline.context import build_facts
from roboasm.planner.decompose import choose_tool, decompose
from roboasm.planner.scripts import TIP_CLEARANCE, script_for
from roboasm.types import Behavior
from roboasm.workcell.layout import Layout

_RACK_Y = 0.62  # the default rack's row of slots (m)


def _sideways(facts: CellFacts, slot_x: float) -> tuple[CellFacts, PartFact]:
    """The facts with the last part going in along +x (from the left robot's side), its tool hung at
    ``slot_x`` on the rack row, and no tool mounted."""
    part = facts.parts[-1].model_copy(update={"insert_axis": (1.0, 0.0, 0.0)})
    tool = choose_tool(facts, part)
    hung = tool.model_copy(update={"rack_position": (slot_x, _RACK_Y, 0.42)})
    tools = [hung if t == tool else t for t in facts.tools]
    robots = [r.model_copy(update={"mounted": None}) for r in facts.robots]
    parts = [*facts.parts[:-1], part]
    return facts.model_copy(update={"parts": parts, "tools": tools, "robots": robots}), part


def _picker(facts: CellFacts, part: PartFact) -> str:
    step = next(s for s in decompose(facts) if s.behavior == Behavior.PICK and s.part == part.id)
    assert step.robot is not None
    return step.robot


@pytest.mark.parametrize(("slot_x", "robot"), [(0.0, "robot_left"), (1.0, "robot_right")])
def test_a_sideways_part_is_fetched_from_its_side_unless_its_tool_hangs_out_of_that_sides_reach(
    layout: Layout, slot_x: float, robot: str
) -> None:
    """A slot in the middle of the rack: the robot on the side the part comes from. A slot by the
    other robot's end only: that robot, from the far side (the side's could not fetch the tool)."""
    facts, part = _sideways(build_facts(layout), slot_x)
    assert {r.name for r in facts.robots} == {"robot_left", "robot_right"}
    assert _picker(facts, part) == robot


def test_a_tool_backs_away_from_what_it_let_go_of_by_its_fingers_length(layout: Layout) -> None:
    """Each part's Release backs its tool off by that tool's fingers and a centimetre: the tips stand
    clear of the part, and no farther in a straight line."""
    facts = build_facts(layout)
    retreats = {}
    for part in facts.parts:
        script = script_for(facts, {"behavior": "Release", "robot": "robot_left", "part": part.id}, [])
        found = re.search(r"^CLEARANCE = ([0-9.]+)", script, re.MULTILINE)
        assert found is not None, script
        retreats[part.id] = float(found.group(1))
        assert retreats[part.id] == pytest.approx(choose_tool(facts, part).finger_length + TIP_CLEARANCE)
    assert len(set(retreats.values())) > 1  # the truck's parts are held by tools of different fingers
