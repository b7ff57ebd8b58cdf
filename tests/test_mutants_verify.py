"""Tests that kill mutants of the verifier that survived ``benchmarks/bench_mutation.py``.

Each test names the mutants it kills. The log rules of :mod:`roboasm.verify.happened` are judged on
hand-made motion logs (what a command's effects say), with the pulley block's layout for the names;
no simulation runs.
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import pytest

from roboasm.api.types import LogEntry
from roboasm.types import Behavior, Subtask
from roboasm.verify.happened import what_happened
from roboasm.workcell.layout import load_layout

from .conftest import ROOT

PULLEY = ROOT / "examples" / "pulley_block"


@pytest.fixture(scope="module")
def sim() -> Any:
    """Stands in for a simulation: the log rules read only the layout (for the parts' names)."""
    return SimpleNamespace(layout=load_layout(PULLEY))


def _task(behavior: Behavior, robot: str | None = "robot_right", part: str | None = "part_03") -> Subtask:
    return Subtask(id="s01", behavior=behavior, description="test", robot=robot, part=part)


def _entry(index: int, command: str, robot: str | None = "robot_right", **effects: str) -> LogEntry:
    return LogEntry(index=index, robot=robot, command=command, result="ok", effects=effects)


def test_a_dropped_part_is_reported_with_its_fall_as_a_number(sim: Any) -> None:
    """Kills ``if 'fell_mm' in entry.effects`` forced False in ``_failure``: the fall is a field."""
    log = [_entry(7, "release", released="part_03", rest="dropped", fell_mm="12.5")]
    failure = what_happened(_task(Behavior.RELEASE), sim, log)
    assert failure is not None and failure.kind == "PartDropped"
    assert failure.fields == {
        "part": "part_03",
        "robot": "robot_right",
        "command": "release",
        "log_index": 7,
        "fell_mm": 12.5,
    }
    assert "Pulley (part_03) fell 12.5 mm when robot_right let go of it" in failure.message


def test_letting_go_of_another_part_says_let_go_not_grasped(sim: Any) -> None:
    """Kills ``if effect == 'grasped'`` forced True in ``_touch`` (every handling called a grasp)."""
    log = [_entry(3, "release", released="part_04", rest="placed")]
    failure = what_happened(_task(Behavior.RELEASE), sim, log)
    assert failure is not None and failure.kind == "OtherPartTouched"
    assert "robot_right let go of Washer (part_04) during this Release" in failure.message
    assert "fell_mm" not in failure.fields


def test_a_part_let_go_by_another_robot_names_that_robot(sim: Any) -> None:
    log = [_entry(4, "release", robot="robot_left", released="part_03", rest="mated")]
    failure = what_happened(_task(Behavior.RELEASE), sim, log)
    assert failure is not None and failure.kind == "OtherRobotHandled"
    assert failure.message == "s01: robot_left let go of Pulley (part_03), but this subtask is robot_right's"
    assert failure.fields["robot"] == "robot_left"


def test_a_release_where_the_part_rests_passes(sim: Any) -> None:
    for rest in ("mated", "placed"):
        log = [_entry(5, "release", released="part_03", rest=rest)]
        assert what_happened(_task(Behavior.RELEASE), sim, log) is None


def test_a_pick_that_grasps_its_own_part_passes_and_a_failed_command_counts_for_nothing(sim: Any) -> None:
    grasp = _entry(2, "grasp", grasped="part_03")
    failed = LogEntry(
        index=3, robot="robot_left", command="grasp", result="error", effects={"grasped": "part_04"}
    )
    assert what_happened(_task(Behavior.PICK), sim, [grasp, failed]) is None
