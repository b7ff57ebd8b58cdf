"""Every postcondition, probed just inside and just outside each of its tolerances on real states.

The states come from real runs through the attempt pipeline (:func:`roboasm.runner.attempt.evaluate`):
the pulley block's bundled example scripts in plan order, and the truck's first ten subtasks as the
built-in planner writes them (for a part that is not round about its insertion axis). Each case
restores the state right after one subtask, perturbs the trusted state (a part's pose relative to
its host, a robot's joints, a detection) by half or one and a half of a tolerance, and calls
:func:`verify_subtask` with the state before that subtask.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pytest
from numpy.typing import NDArray

from roboasm.api.types import LogEntry
from roboasm.pipeline.context import build_facts
from roboasm.planner.decompose import decompose, numbered
from roboasm.planner.scripts import script_for
from roboasm.runner.attempt import evaluate
from roboasm.types import Behavior, Pose, Subtask
from roboasm.verify.postconditions import (
    ANGLE_TOL_DEG,
    DETECT_TOL,
    POSITION_TOL,
    seat_failure,
    verify_subtask,
)
from roboasm.workcell import motion
from roboasm.workcell.layout import load_layout
from roboasm.workcell.sim import Simulation
from roboasm.workcell.state import Attachment, CellState, Detected

from .conftest import TRUCK
from .pulley_run import Run, pulley_run, run_scripts

HOME_TOL = 1e-3
"""Home: the largest joint error (rad) that counts as home."""
INSIDE, OUTSIDE = 0.5, 1.5
"""How much of a tolerance a case perturbs by: one that must pass, one that must fail."""

Mat = NDArray[np.float64]


@pytest.fixture(scope="module")
def pulley() -> Run:
    """The pulley block assembled by its bundled example scripts (s01 ... s33)."""
    return pulley_run()


@pytest.fixture(scope="module")
def truck() -> Run:
    """The truck's first ten subtasks by the built-in planner: up to Base inserted on the Kingpin."""
    layout = load_layout(TRUCK)
    facts = build_facts(layout)
    plan = numbered(decompose(facts))[:10]
    run = run_scripts(TRUCK, [(Subtask.model_validate(d), script_for(facts, d, [])) for d in plan])
    assert run.subtasks["s10"].behavior == Behavior.INSERT
    return run


# --- perturbing the trusted state ---------------------------------------------------------------
def _set_pose(sim: Simulation, part: str, world: Mat) -> None:
    """Hang ``part`` at the world pose ``world`` off the same parent; what hangs off it follows."""
    state = sim.cell.state
    att = state.parts[part]
    parent = sim.cell.part_pose(part) @ np.linalg.inv(att.pose.matrix())
    pose = Pose.from_matrix(np.linalg.inv(parent) @ world, frame=att.pose.frame)
    parts = state.parts | {part: att.model_copy(update={"pose": pose})}
    sim.cell.apply(state.model_copy(update={"parts": parts}))


def _shift(sim: Simulation, part: str, offset: Mat) -> None:
    """Move ``part`` by ``offset`` (world, m)."""
    pose = sim.cell.part_pose(part)
    pose[:3, 3] += offset
    _set_pose(sim, part, pose)


def _turn(sim: Simulation, part: str, axis: Mat, degrees: float) -> None:
    """Turn ``part`` about its own origin by ``degrees`` about the world direction ``axis``."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    a = math.radians(degrees)
    rotation = np.eye(3) + math.sin(a) * cross + (1 - math.cos(a)) * cross @ cross
    pose = sim.cell.part_pose(part)
    pose[:3, :3] = rotation @ pose[:3, :3]
    _set_pose(sim, part, pose)


def _across(axis: Mat) -> Mat:
    """A unit vector square to ``axis``."""
    least = np.eye(3)[int(np.argmin(np.abs(axis)))]
    side = np.cross(axis, least)
    return np.asarray(side / np.linalg.norm(side), dtype=float)


def _insertion_axis(sim: Simulation, subtask: Subtask) -> Mat:
    """The world direction ``subtask.part`` goes in along, on its host as the host sits now."""
    assert subtask.part is not None and subtask.host is not None
    return sim.handler.mate(subtask.part, subtask.host).axis


def _verdict(  # noqa: PLR0917 - the five facts of one judgement, and the log
    subtask: Subtask,
    before: CellState,
    sim: Simulation,
    log: Sequence[LogEntry],
    kind: str | None,
    message: str,
) -> None:
    """``verify_subtask`` passes (``kind`` None) or fails with ``kind`` and ``message`` in its text."""
    failure = verify_subtask(subtask, before, sim, log)
    if kind is None:
        assert failure is None, failure.feedback() if failure else ""
        return
    assert failure is not None, f"expected {kind}: {message}"
    assert failure.kind == kind
    assert message in failure.message


# --- Insert, Fasten: the part seated on its host ------------------------------------------------
WHERE = {
    "insert": ("pulley", "s11", "InsertNotDone", "Shaft (part_02)", "Block (part_01)"),
    "fasten": ("pulley", "s30", "FastenNotDone", "Nut (part_06)", "Shaft (part_02)"),
    "insert-square-part": ("truck", "s10", "InsertNotDone", "Base (part_01)", "Kingpin (part_02)"),
}
"""Run, subtask, failure kind, part and host of each seated-part check."""
CHANGES = {
    "short": (POSITION_TOL, "{part} is 1.5 mm short of its design pose on {host}, 0.0 mm off its axis"),
    "past": (POSITION_TOL, "{part} is 1.5 mm past its design pose on {host}, 0.0 mm off its axis"),
    "lateral": (POSITION_TOL, "its design pose on {host}, 1.5 mm off its axis, turned 0.0 degrees"),
    "tilted": (ANGLE_TOL_DEG, "its design pose on {host}, 0.0 mm off its axis, turned 1.5 degrees"),
    "turned": (ANGLE_TOL_DEG, "its design pose on {host}, 0.0 mm off its axis, turned 1.5 degrees"),
}
"""Tolerance and failure message (at 1.5 tolerances) of each perturbation."""


@pytest.mark.parametrize("factor", [INSIDE, OUTSIDE], ids=["inside", "outside"])
@pytest.mark.parametrize(
    ("where", "change"),
    [(w, c) for w in WHERE for c in CHANGES if c != "turned" or w == "insert-square-part"],
)
def test_a_seated_part_within_its_tolerances_passes_and_beyond_them_fails(
    request: pytest.FixtureRequest, where: str, change: str, factor: float
) -> None:
    """Short of or past its seat along the axis, off the axis, tilted, turned about the axis (square part)."""
    run_name, step, kind, part, host = WHERE[where]
    tolerance, message = CHANGES[change]
    run: Run = request.getfixturevalue(run_name)
    subtask, before = run.at(step)
    sim, amount = run.sim, factor * tolerance
    assert subtask.part is not None
    axis = _insertion_axis(sim, subtask)
    if change in ("short", "past", "lateral"):
        direction = {"short": -axis, "past": axis, "lateral": _across(axis)}[change]
        _shift(sim, subtask.part, amount * direction)
    else:
        _turn(sim, subtask.part, _across(axis) if change == "tilted" else axis, amount)
    expected = None if factor == INSIDE else kind
    _verdict(subtask, before, sim, run.logs[step], expected, message.format(part=part, host=host))


def test_a_round_part_turned_about_its_axis_still_passes(pulley: Run) -> None:
    subtask, before = pulley.at("s11")
    _turn(pulley.sim, "part_02", _insertion_axis(pulley.sim, subtask), 10 * ANGLE_TOL_DEG)
    _verdict(subtask, before, pulley.sim, pulley.logs["s11"], None, "")


def test_a_hex_nut_is_round_enough_to_turn_about_its_axis(pulley: Run) -> None:
    """Across flats and across corners differ by 15 % (within the symmetry ratio): turned about its
    bolt a nut still sits as designed, as a wrench leaves it."""
    subtask, before = pulley.at("s30")
    _turn(pulley.sim, "part_06", _insertion_axis(pulley.sim, subtask), 20 * ANGLE_TOL_DEG)
    _verdict(subtask, before, pulley.sim, pulley.logs["s30"], None, "")


def test_a_square_part_turned_far_reports_its_whole_angle(truck: Run) -> None:
    """Past 90 degrees the angle is still measured, not cut short."""
    subtask, before = truck.at("s10")
    _turn(truck.sim, "part_01", _insertion_axis(truck.sim, subtask), 120.0)
    _verdict(subtask, before, truck.sim, truck.logs["s10"], "InsertNotDone", "turned 120.0 degrees")


def test_a_step_without_a_direction_is_judged_along_minus_z(pulley: Run) -> None:
    """A hand-written sequence may give no direction: a part then goes in straight down."""
    subtask, before = pulley.at("s11")
    handler = pulley.sim.handler
    step = handler.step["part_02"]
    assert step.direction == (0.0, 0.0, -1.0)
    handler.step["part_02"] = step.model_copy(update={"direction": None})
    try:
        _shift(pulley.sim, "part_02", 1.5 * POSITION_TOL * np.array([0.0, 0.0, 1.0]))
        _verdict(
            subtask,
            before,
            pulley.sim,
            pulley.logs["s11"],
            "InsertNotDone",
            "1.5 mm short of its design pose on Block (part_01), 0.0 mm off its axis",
        )
    finally:
        handler.step["part_02"] = step


def _on_its_host(sim: Simulation, part: str, shift: Mat) -> Subtask:
    """Mate ``part`` to its design host at its design pose moved by ``shift`` (assembly frame, m)."""
    a = sim.layout.assembly
    host = sim.handler.step[part].host
    assert host is not None
    design = a.part(part).pose.matrix()
    design[:3, 3] += shift
    rel = np.linalg.inv(a.part(host).pose.matrix()) @ design
    state = sim.cell.state
    sim.cell.apply(state.model_copy(update={"parts": state.parts | {part: Attachment.mated(host, rel)}}))
    return Subtask(
        id="s01", behavior=Behavior.INSERT, description="test", robot="robot_left", part=part, host=host
    )


def test_a_part_going_in_sideways_is_judged_along_its_own_direction(sim: Simulation) -> None:
    """The truck's axle goes into the hanger along -y: 1.5 mm back along y is short, not off its axis."""
    axle = next(p.id for p in sim.layout.assembly.parts if p.part_class == "axle")
    direction = np.asarray(sim.handler.step[axle].direction)
    assert abs(direction[2]) < 1e-9
    failure = seat_failure(_on_its_host(sim, axle, -1.5 * POSITION_TOL * direction), sim)
    assert failure is not None and failure.fields == {"short_mm": 1.5, "lateral_mm": 0.0, "angle_deg": 0.0}


def test_a_part_placed_on_no_host_is_not_judged_as_seated(sim: Simulation) -> None:
    """Only the base part is placed without a host: any other part's Place must name the host."""
    hanger = next(p.id for p in sim.layout.assembly.parts if p.part_class == "hanger")
    place = Subtask(id="s01", behavior=Behavior.PLACE, description="test", robot="robot_left", part=hanger)
    failure = seat_failure(place, sim)
    assert failure is not None and failure.message == "s01: the subtask names no host"


def test_a_part_seated_by_an_earlier_subtask_fails_its_insert(pulley: Run) -> None:
    """The shaft reached its seat before this Insert: this subtask did not insert it."""
    subtask, _ = pulley.at("s11")
    _verdict(
        subtask,
        pulley.after["s11"],
        pulley.sim,
        [],
        "InsertNotDone",
        "Shaft (part_02) is at its seat but was not inserted by insert() in this subtask",
    )


def test_a_nut_run_down_by_an_earlier_subtask_fails_its_fasten(pulley: Run) -> None:
    """The nut reached its seat before this Fasten (say, during the Move): this subtask did not fasten it."""
    subtask, _ = pulley.at("s30")
    _verdict(
        subtask,
        pulley.after["s30"],
        pulley.sim,
        [],
        "FastenNotDone",
        "Nut (part_06) is at its seat but was not run down its thread by fasten() in this subtask",
    )


def test_a_nut_pushed_with_insert_stops_where_its_thread_starts(pulley: Run) -> None:
    """The script pushes the nut from its approach pose with insert() and never runs fasten()."""
    pulley.sim.restore(pulley.after["s29"])
    push = (
        "from roboasm.api import Workcell\n\n\ndef main(workcell: Workcell) -> None:\n"
        "    workcell.robot('robot_left').insert('part_02')\n"
    )
    verdict = evaluate(f"```python\n{push}```\n", pulley.subtasks["s30"], pulley.sim)
    assert verdict.failure is not None and verdict.failure.kind == "FastenNotDone", verdict.feedback()
    assert "Nut (part_06) is 20.0 mm short of its design pose on Shaft (part_02)" in verdict.failure.message


# --- Place of the base part: its clamp pose in the fixture --------------------------------------
@pytest.mark.parametrize("factor", [INSIDE, OUTSIDE], ids=["inside", "outside"])
@pytest.mark.parametrize(
    ("change", "tolerance", "message"),
    [
        ("offset", POSITION_TOL, "Block (part_01) is 1.5 mm and 0.0 degrees from its place in the fixture"),
        ("turned", ANGLE_TOL_DEG, "Block (part_01) is 0.0 mm and 1.5 degrees from its place in the fixture"),
    ],
    ids=["offset", "turned"],
)
def test_the_base_part_near_its_clamp_pose_passes_and_away_from_it_fails(
    pulley: Run, change: str, tolerance: float, message: str, factor: float
) -> None:
    subtask, before = pulley.at("s05")
    amount = factor * tolerance
    if change == "offset":
        _shift(pulley.sim, "part_01", np.array([amount, 0.0, 0.0]))
    else:
        _turn(pulley.sim, "part_01", np.array([0.0, 0.0, 1.0]), amount)
    _verdict(
        subtask, before, pulley.sim, pulley.logs["s05"], None if factor == INSIDE else "PlaceNotDone", message
    )


# --- Detect, Move, Home: numbers against their tolerances ---------------------------------------
@pytest.mark.parametrize(
    ("factor", "kind"), [(INSIDE, None), (OUTSIDE, "DetectNotDone")], ids=["inside", "outside"]
)
def test_a_detection_near_the_part_passes_and_far_from_it_fails(
    pulley: Run, factor: float, kind: str | None
) -> None:
    subtask, before = pulley.at("s02")
    sim, seen = pulley.sim, pulley.sim.cell.state.detections["part_01"]
    truth = sim.cell.part_pose("part_01")[:3, 3]
    off = Pose(
        position=tuple(truth + np.array([factor * DETECT_TOL, 0.0, 0.0])), quaternion=seen.pose.quaternion
    )
    detections = sim.cell.state.detections | {"part_01": Detected(pose=off, camera=seen.camera)}
    sim.cell.apply(sim.cell.state.model_copy(update={"detections": detections}))
    _verdict(subtask, before, sim, pulley.logs["s02"], kind, "the detection of Block (part_01) is 7.5 mm off")


@pytest.mark.parametrize(
    ("factor", "kind"), [(INSIDE, None), (OUTSIDE, "MoveNotDone")], ids=["inside", "outside"]
)
def test_a_carried_part_near_the_target_passes_and_far_from_it_fails(
    pulley: Run, factor: float, kind: str | None
) -> None:
    """The block slipped in the fingers on its way to its approach pose."""
    subtask, before = pulley.at("s04")
    _shift(pulley.sim, "part_01", np.array([0.0, factor * POSITION_TOL, 0.0]))
    _verdict(
        subtask,
        before,
        pulley.sim,
        pulley.logs["s04"],
        kind,
        "Block (part_01) is 1.5 mm from approach:part_01",
    )


TCP_MOVE = Subtask(
    id="s95",
    behavior=Behavior.MOVE,
    description="Bring robot_right's empty block gripper over the shaft, pointing down",
    robot="robot_right",
    target="approach:part_03",
)
TCP_MOVE_SCRIPT = """from roboasm.api import Pose, Workcell


def main(workcell: Workcell) -> None:
    down = Pose(quaternion=(0.0, 1.0, 0.0, 0.0))
    workcell.robot("robot_right").move_to(workcell.frame("approach:part_03").compose(down))
"""


@pytest.fixture(scope="module")
def tcp_moved(pulley: Run) -> tuple[CellState, CellState, list[LogEntry]]:
    """After the shaft went in (s12), robot_right's empty TCP moved to ``approach:part_03``: before,
    after, and the move's log."""
    pulley.sim.restore(pulley.after["s12"])
    mark = len(pulley.sim.log)
    verdict = evaluate(f"```python\n{TCP_MOVE_SCRIPT}```\n", TCP_MOVE, pulley.sim)
    assert verdict.passed, verdict.feedback()
    return pulley.after["s12"], pulley.sim.snapshot(), pulley.sim.log[mark:]


@pytest.mark.parametrize(
    ("factor", "kind"), [(INSIDE, None), (OUTSIDE, "MoveNotDone")], ids=["inside", "outside"]
)
def test_a_tcp_near_the_target_passes_and_far_from_it_fails(
    pulley: Run, tcp_moved: tuple[CellState, CellState, list[LogEntry]], factor: float, kind: str | None
) -> None:
    """robot_right's joints put its TCP just beside the target (its next IK solution)."""
    before, after, log = tcp_moved
    sim, robot = pulley.sim, "robot_right"
    sim.restore(after)
    target = sim.frame("approach:part_03").matrix()
    target[:3, 3] += [0.0, 0.0, factor * POSITION_TOL]
    here = sim.cell.state.joints[robot]
    q = motion.candidates(sim.arms[robot], target, sim.flange_to_tcp(robot), here)[0]
    joints = sim.cell.state.joints | {robot: tuple(float(v) for v in q)}
    sim.cell.apply(sim.cell.state.model_copy(update={"joints": joints}))
    _verdict(TCP_MOVE, before, sim, log, kind, f"the TCP of {robot} is 1.5 mm from approach:part_03")


@pytest.mark.parametrize(
    ("factor", "kind"), [(INSIDE, None), (OUTSIDE, "HomeNotDone")], ids=["inside", "outside"]
)
def test_a_robot_near_its_home_joints_passes_and_far_from_them_fails(
    pulley: Run, factor: float, kind: str | None
) -> None:
    subtask, before = pulley.at("s32")
    sim, robot = pulley.sim, "robot_left"
    q = list(sim.cell.state.joints[robot])
    q[5] += factor * HOME_TOL
    joints = sim.cell.state.joints | {robot: tuple(q)}
    sim.cell.apply(sim.cell.state.model_copy(update={"joints": joints}))
    _verdict(
        subtask, before, sim, pulley.logs["s32"], kind, "robot_left is 0.002 rad from its home joints"
    )  # 1.5e-3, 3 places


# --- nothing else moved -------------------------------------------------------------------------
@pytest.mark.parametrize("factor", [INSIDE, OUTSIDE], ids=["inside", "outside"])
@pytest.mark.parametrize(
    ("step", "other", "message"),
    [
        ("s06", "part_03", "Pulley (part_03) moved 1.5 mm, but this subtask handles Block (part_01)"),
        ("s11", "part_01", "Block (part_01) moved 1.5 mm, but this subtask handles Shaft (part_02)"),
    ],
    ids=["pulley-in-the-tray-at-a-release", "host-in-the-vise-at-an-insert"],
)
def test_another_part_that_barely_moved_passes_and_one_that_moved_fails(
    pulley: Run, step: str, other: str, message: str, factor: float
) -> None:
    """A part the subtask does not handle is knocked sideways (what hangs off it goes along)."""
    subtask, before = pulley.at(step)
    _shift(pulley.sim, other, np.array([factor * POSITION_TOL, 0.0, 0.0]))
    kind = {"s06": "ReleaseNotDone", "s11": "InsertNotDone"}[step]
    _verdict(subtask, before, pulley.sim, pulley.logs[step], None if factor == INSIDE else kind, message)


# --- a script that did nothing, or the wrong thing ----------------------------------------------
DID_NOTHING = [
    ("s01", "ChangeToolNotDone", "robot_right has no tool mounted, not block_gripper"),
    ("s02", "DetectNotDone", "Block (part_01) was not detected by this script"),
    ("s03", "PickNotDone", "robot_right holds nothing, not Block (part_01)"),
    ("s04", "MoveNotDone", "mm from approach:part_01"),
    ("s05", "PlaceNotDone", "degrees from its place in the fixture"),
    ("s06", "ReleaseNotDone", "robot_right still holds Block (part_01)"),
    ("s07", "ClampNotDone", "the vise holds nothing, not Block (part_01)"),
    ("s08", "ChangeToolNotDone", "robot_left has parallel_gripper mounted, not shaft_gripper"),
    ("s11", "InsertNotDone", "mm short of its design pose on Block (part_01)"),
    ("s30", "FastenNotDone", "mm short of its design pose on Shaft (part_02)"),
]
"""Subtask, failure kind and message when the cell is left as it was before the subtask.

Not Home: the Release before s32 already sent robot_left home.
"""


@pytest.mark.parametrize(
    ("step", "kind", "message"), DID_NOTHING, ids=[f"{step}-{kind}" for step, kind, _ in DID_NOTHING]
)
def test_a_script_that_did_nothing_fails(pulley: Run, step: str, kind: str, message: str) -> None:
    """The cell as it was before the subtask: the behavior's check notices."""
    pulley.sim.restore(pulley.before[step])
    _verdict(pulley.subtasks[step], pulley.before[step], pulley.sim, [], kind, message)


def test_a_detection_left_over_from_an_earlier_script_fails(pulley: Run) -> None:
    subtask, _ = pulley.at("s02")
    _verdict(
        subtask, pulley.after["s02"], pulley.sim, [], "DetectNotDone", "Block (part_01) was not detected"
    )


@pytest.mark.parametrize(
    ("step", "fields", "kind", "message"),
    [
        (
            "s01",
            {"tool": "parallel_gripper"},
            "ChangeToolNotDone",
            "has block_gripper mounted, not parallel_gripper",
        ),
        (
            "s03",
            {"part": "part_03"},
            "OtherPartTouched",
            "robot_right grasped Block (part_01) during this Pick, but this subtask handles Pulley (part_03)",
        ),
        (
            "s03",
            {"robot": "robot_left"},
            "OtherRobotHandled",
            "robot_right grasped Block (part_01), but this subtask is robot_left's",
        ),
    ],
    ids=["another-tool", "another-part", "another-robot"],
)
def test_a_subtask_naming_something_else_than_what_was_done_fails(
    pulley: Run, step: str, fields: dict[str, str], kind: str, message: str
) -> None:
    subtask, before = pulley.at(step)
    _verdict(subtask.model_copy(update=fields), before, pulley.sim, pulley.logs[step], kind, message)


def test_the_end_state_alone_names_what_is_held_instead(pulley: Run) -> None:
    """Without the log (nothing this subtask did), the Pick's end state still says what is held."""
    subtask, _ = pulley.at("s03")
    message = "robot_right holds Block (part_01), not Pulley (part_03)"
    _verdict(
        subtask.model_copy(update={"part": "part_03"}),
        pulley.after["s03"],
        pulley.sim,
        [],
        "PickNotDone",
        message,
    )
