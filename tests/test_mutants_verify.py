"""Tests that kill mutants of the verifier that survived ``benchmarks/bench_mutation.py``.

Each test names the mutants it kills. The log rules of :mod:`roboasm.verify.happened` are judged on
hand-made motion logs (what a command's effects say), with the pulley block's layout for the names;
the numbers of the postconditions' failures (their ``fields``, what the feedback's facts and the
run store carry) on the pulley block's real states, perturbed as in ``test_postconditions.py``.
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from roboasm.api.types import LogEntry
from roboasm.types import Behavior, Subtask
from roboasm.verify.happened import what_happened
from roboasm.verify.plan import verify_plan
from roboasm.verify.postconditions import POSITION_TOL, verify_subtask
from roboasm.workcell.layout import load_layout

from .conftest import ROOT
from .pulley_run import Run, pulley_run
from .test_plan import _sound_plan
from .test_postconditions import _across, _insertion_axis, _shift, _turn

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


# --- postconditions: the numbers of a failure are data (its fields), not only words -------------
@pytest.fixture(scope="module")
def pulley() -> Run:
    """The pulley block assembled by its bundled example scripts (s01 ... s33)."""
    return pulley_run()


OFF = 1.234 * POSITION_TOL
"""A perturbation beyond the position tolerance that no rounding but to 2 places reports as 1.23 mm."""


def _fields(pulley: Run, step: str, log: bool = True) -> dict[str, Any]:
    subtask, before = pulley.subtasks[step], pulley.before[step]
    failure = verify_subtask(subtask, before, pulley.sim, pulley.logs[step] if log else [])
    assert failure is not None, f"{step} was verified"
    return dict(failure.fields)


def test_a_base_part_off_its_clamp_pose_reports_the_offset_in_mm(pulley: Run) -> None:
    """Kills the mm scale of ``offset_mm`` (``offset * 1e3`` -> 0 or 1e4) in ``_at_clamp_pose``."""
    pulley.at("s05")
    _shift(pulley.sim, "part_01", np.array([OFF, 0.0, 0.0]))
    assert _fields(pulley, "s05") == {"offset_mm": 1.23}


@pytest.mark.parametrize(("change", "short_mm"), [("short", 1.5), ("past", -1.5)])
def test_a_part_off_its_seat_reports_short_lateral_and_angle_as_numbers(
    pulley: Run, change: str, short_mm: float
) -> None:
    """Kills the scale (1e3) and the rounding (2 places) of ``short_mm``, ``lateral_mm`` and
    ``angle_deg`` in ``seat_failure``: short is signed (past the seat is negative)."""
    subtask, _ = pulley.at("s11")
    axis = _insertion_axis(pulley.sim, subtask)
    _shift(pulley.sim, "part_02", 1.5 * POSITION_TOL * (-axis if change == "short" else axis))
    fields = _fields(pulley, "s11")
    assert fields == {
        "short_mm": pytest.approx(short_mm, abs=0.01),
        "lateral_mm": pytest.approx(0.0, abs=0.01),
        "angle_deg": pytest.approx(0.0, abs=0.01),
    }
    assert all(round(v, 2) == v for v in fields.values())


def test_a_part_off_its_axis_and_tilted_reports_both_to_two_places(pulley: Run) -> None:
    """Kills the rounding (2 places -> 20) of ``lateral_mm`` and ``angle_deg`` in ``seat_failure``,
    which the exact zeros above let live."""
    subtask, _ = pulley.at("s11")
    axis = _insertion_axis(pulley.sim, subtask)
    _shift(pulley.sim, "part_02", 1.234e-3 * _across(axis))
    _turn(pulley.sim, "part_02", _across(axis), 1.234)
    fields = _fields(pulley, "s11")
    assert (fields["lateral_mm"], fields["angle_deg"]) == (1.23, 1.23)


def test_a_carried_part_off_its_target_reports_the_distance_in_mm(pulley: Run) -> None:
    """Kills the mm scale of ``distance_mm`` in ``_move``."""
    pulley.at("s04")
    _shift(pulley.sim, "part_01", np.array([0.0, OFF, 0.0]))
    assert _fields(pulley, "s04") == {"distance_mm": 1.23}


def test_a_part_that_moved_during_its_release_reports_how_far(pulley: Run) -> None:
    """Kills the mm scale and the rounding of ``moved_mm`` in ``_released``; and ``if shift <= REST_GAP
    + POSITION_TOL`` forced True (a released part may settle REST_GAP, not slide 5 mm)."""
    pulley.at("s06")
    _shift(pulley.sim, "part_01", np.array([5.234e-3, 0.0, 0.0]))
    assert _fields(pulley, "s06") == {"moved_mm": 5.23}


def test_a_robot_off_home_reports_the_joint_error_in_rad(pulley: Run) -> None:
    """Kills the rounding (4 places) of ``joint_rad`` in ``_home``."""
    pulley.at("s32")
    q = list(pulley.sim.cell.state.joints["robot_left"])
    q[5] += 1.5e-3 + 1e-6
    joints = pulley.sim.cell.state.joints | {"robot_left": tuple(q)}
    pulley.sim.cell.apply(pulley.sim.cell.state.model_copy(update={"joints": joints}))
    assert _fields(pulley, "s32") == {"joint_rad": 0.0015}


def test_another_part_that_moved_reports_how_far(pulley: Run) -> None:
    """Kills the mm scale of ``moved_mm`` in ``_nothing_else_moved``."""
    pulley.at("s11")
    _shift(pulley.sim, "part_01", np.array([OFF, 0.0, 0.0]))
    assert _fields(pulley, "s11") == {"moved_mm": 1.23}


# --- postconditions: checks that another check usually hides ------------------------------------
def test_an_insert_judged_after_its_part_was_let_go_fails_on_the_end_state(pulley: Run) -> None:
    """Kills ``return None`` first in ``_still_held``: the shaft is seated but no longer held (the
    state after the Release s12), and the Insert's own log let go of nothing."""
    pulley.at("s12")
    failure = verify_subtask(pulley.subtasks["s11"], pulley.before["s11"], pulley.sim, pulley.logs["s11"])
    assert failure is not None and failure.kind == "InsertNotDone"
    assert "robot_left no longer holds Shaft (part_02) at the end of this Insert" in failure.message


def test_a_nut_seated_by_insert_is_not_fastened(pulley: Run) -> None:
    """Kills ``and`` -> ``or`` in ``_seated_by``: the nut at its seat, but the log says insert() seated it."""
    pulley.at("s30")
    log = [_entry(0, "insert", robot="robot_left", seated="part_06", by="insert")]
    failure = verify_subtask(pulley.subtasks["s30"], pulley.before["s30"], pulley.sim, log)
    assert failure is not None and failure.kind == "FastenNotDone"
    assert "Nut (part_06) is at its seat but was not run down its thread by fasten()" in failure.message


def test_a_tool_change_that_names_no_tool_fails_even_with_no_tool_mounted(pulley: Run) -> None:
    """Kills the ``_required(subtask, "robot", "tool")`` guard of ``_tool`` forced off: with no tool
    named and none mounted, ``mounted == subtask.tool`` would hold."""
    pulley.sim.restore(pulley.before["s01"])
    subtask = pulley.subtasks["s01"].model_copy(update={"tool": None})
    failure = verify_subtask(subtask, pulley.before["s01"], pulley.sim, [])
    assert failure is not None and failure.kind == "ChangeToolNotDone"
    assert failure.message == "s01: the subtask names no tool"


def test_a_home_that_names_no_robot_fails(pulley: Run) -> None:
    """Kills the ``_required(subtask, "robot")`` guard of ``_home`` forced off (it would look up the
    home joints of no robot)."""
    pulley.at("s32")
    subtask = pulley.subtasks["s32"].model_copy(update={"robot": None})
    failure = verify_subtask(subtask, pulley.before["s32"], pulley.sim, [])
    assert failure is not None and failure.kind == "HomeNotDone"
    assert failure.message == "s32: the subtask names no robot"


# --- plan verification --------------------------------------------------------------------------
def test_a_duplicate_step_id_is_reported_with_its_step(layout) -> None:  # type: ignore[no-untyped-def]
    """Kills ``if step.id in seen`` forced False in ``_ids``, and ``if step is not None`` forced False
    in ``_problem`` (a plan problem names its step first)."""
    plan = _sound_plan(layout)
    plan[1] = plan[1].model_copy(update={"id": plan[0].id})
    problems = verify_plan(plan, layout.assembly, layout.config)
    assert [f.message for f in problems] == [f"s01 ({plan[1].behavior.value}): duplicate step id s01"]


def test_a_pick_with_no_tool_is_told_to_add_a_change_tool(layout) -> None:  # type: ignore[no-untyped-def]
    """Kills ``if tool is None`` forced False in ``_tools`` (it would look up the gripper None)."""
    plan = _sound_plan(layout)
    bare = [r.name for r in layout.config.robots if r.name not in layout.config.mounted]
    k = next(i for i, s in enumerate(plan) if s.behavior == Behavior.PICK and s.robot in bare)
    robot = plan[k].robot
    plan[k] = plan[k].model_copy(update={"tool": None})
    plan = [s for i, s in enumerate(plan) if i >= k or s.behavior != Behavior.CHANGE_TOOL or s.robot != robot]
    messages = [f.message for f in verify_plan(plan, layout.assembly, layout.config)]
    pick = next(s for s in plan if s.behavior == Behavior.PICK and s.robot == robot)
    assert f"{pick.id} (Pick): {robot} has no tool to pick {pick.part} with (add a ChangeTool)" in messages
