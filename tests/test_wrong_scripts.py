"""A corpus of semantically wrong scripts: each runs from the saved state its step starts in, and fails.

Every wrong script here is what a model might write: it runs (mostly) without error but leaves the
cell in a wrong state, or reaches the right state by a wrong action -- dropping instead of
inserting, pushing instead of fastening, touching another part and putting it back, naming the
wrong host. Each starts from the state before a real step of the pulley block's bundled run, and
the correct script of that same step passes from that same state.
"""

from __future__ import annotations

from collections import Counter

import pytest

from roboasm.runner.attempt import evaluate
from roboasm.types import Behavior

from .pulley_run import Run, pulley_run

HEADER = """import math

from roboasm.api import Pose, Workcell


def lifted(pose, height):
    x, y, z = pose.position
    return Pose(position=(x, y, z + height), quaternion=pose.quaternion)


def grasp_at(workcell, frame, part, tool):
    return workcell.frame(frame).compose(workcell.grasp_pose(part, tool))


def pick(workcell, name, part):
    robot = workcell.robot(name)
    tool = robot.gripper.name
    size = next(p.size for p in workcell.parts() if p.id == part)
    stroke = next(t.stroke for t in workcell.tools() if t.name == tool)
    robot.gripper.open(min(stroke, max(size[0], size[1]) + 0.012))
    at = grasp_at(workcell, f"slot:{part}", part, tool)
    robot.move_to(lifted(at, 0.1))
    robot.move_linear(at)
    robot.gripper.grasp(part)
    robot.move_linear(lifted(at, 0.1))
    return at


def put_back(workcell, name, at):
    robot = workcell.robot(name)
    robot.move_linear(at)
    robot.gripper.release()
    robot.move_linear(lifted(at, 0.1))


def main(workcell: Workcell) -> None:
    right, left = workcell.robot("robot_right"), workcell.robot("robot_left")
"""

WRONG = [
    # --- Pick (s14: robot_right, parallel gripper, the pulley part_03) ---
    ("s14", "pick(workcell, 'robot_right', 'part_04')", "verify", "OtherPartTouched", "grasped Washer"),
    (
        "s14",
        "at = pick(workcell, 'robot_right', 'part_04')\n    put_back(workcell, 'robot_right', at)\n"
        "    pick(workcell, 'robot_right', 'part_03')",
        "verify",
        "OtherPartTouched",
        "even if it is put back",
    ),
    (
        "s14",
        "pick(workcell, 'robot_right', 'part_03')\n    right.gripper.release()",
        "verify",
        "PartDropped",
        "Pulley (part_03) fell",
    ),
    # --- Move (s15: robot_right carries the pulley to approach:part_03) ---
    (
        "s15",
        "right.move_to(lifted(grasp_at(workcell, 'approach:part_03', 'part_03', 'parallel_gripper'), 0.03))",
        "verify",
        "MoveNotDone",
        "Pulley (part_03) is 30.0 mm from approach:part_03",
    ),
    (
        "s15",
        "right.move_to(grasp_at(workcell, 'approach:part_03', 'part_03', 'parallel_gripper'))\n"
        "    right.gripper.release()",
        "verify",
        "PartDropped",
        "Pulley (part_03) fell",
    ),
    ("s15", "left.home()", "verify", "MoveNotDone", "mm from approach:part_03"),
    # --- Insert (s16: the pulley onto the shaft part_02, from its approach pose) ---
    ("s16", "right.gripper.release()", "verify", "PartDropped", "Pulley (part_03) fell"),
    ("s16", "right.insert('part_01')", "run", "HostError", "it goes into part_02"),
    ("s16", "right.insert('part_02', distance=0.005)", "verify", "InsertNotDone", "short of its design pose"),
    (
        "s16",
        "right.insert('part_02')\n    right.gripper.release()",
        "verify",
        "LetGoEarly",
        "let go only in its Release subtask",
    ),
    # --- Fasten (s30: the nut onto the shaft's thread, from its approach pose) ---
    ("s30", "left.insert('part_02')", "verify", "FastenNotDone", "20.0 mm short of its design pose"),
    (
        "s30",
        "travel = math.dist(workcell.frame('approach:part_06').position, "
        "workcell.frame('mate:part_06').position)\n"
        "    left.insert('part_02', distance=travel - 0.01)",
        "verify",
        "FastenNotDone",
        "20.0 mm short of its design pose",
    ),
    (
        "s30",
        "travel = math.dist(workcell.frame('approach:part_06').position, "
        "workcell.frame('mate:part_06').position)\n"
        "    left.insert('part_02', distance=travel - 0.01)\n    left.fasten()\n    left.gripper.release()",
        "verify",
        "LetGoEarly",
        "let go of Nut (part_06) during this Fasten",
    ),
    ("s30", "left.insert('part_01')", "run", "HostError", "it goes into part_02"),
    # --- Place (s05: the block, held at its approach pose, into the vise) ---
    (
        "s05",
        "right.move_linear(grasp_at(workcell, 'mate:part_01', 'part_01', 'block_gripper'))\n"
        "    right.gripper.release()",
        "verify",
        "LetGoEarly",
        "let go of Block (part_01) during this Place",
    ),
    (
        "s05",
        "right.move_linear(lifted(grasp_at(workcell, 'mate:part_01', 'part_01', 'block_gripper'), 0.005))",
        "verify",
        "PlaceNotDone",
        "5.0 mm and 0.0 degrees from its place in the fixture",
    ),
    ("s05", "right.gripper.release()", "verify", "PartDropped", "Block (part_01) fell"),
    # --- Release (s06: the block at the vise; s17: the pulley on the shaft) ---
    ("s06", "right.tcp_pose()", "verify", "ReleaseNotDone", "robot_right still holds Block (part_01)"),
    (
        "s06",
        "right.move_linear(lifted(right.tcp_pose(), 0.05))\n    right.gripper.release()",
        "verify",
        "PartDropped",
        "Block (part_01) fell",
    ),
    (
        "s17",
        "right.gripper.release()\n    right.move_linear(lifted(right.tcp_pose(), 0.1))\n"
        "    pick(workcell, 'robot_right', 'part_04')",
        "verify",
        "OtherPartTouched",
        "grasped Washer",
    ),
    # --- Detect (s02: robot_right looks at the block in its slot) ---
    ("s02", "right.home()", "verify", "DetectNotDone", "Block (part_01) was not detected by this script"),
    (
        "s02",
        "slot = workcell.frame('slot:part_01')\n    x, y, z = slot.position\n"
        "    right.move_to(Pose(position=(x, y, z + 0.25), quaternion=(0.0, 1.0, 0.0, 0.0)))\n"
        "    workcell.camera('robot_right_wrist').detect('part_01')\n"
        "    pick(workcell, 'robot_right', 'part_01')",
        "verify",
        "UnexpectedGrasp",
        "only a Pick grasps a part",
    ),
    (
        "s02",
        "slot = workcell.frame('slot:part_01')\n    x, y, z = slot.position\n"
        "    right.move_to(Pose(position=(x, y, z + 0.25), quaternion=(0.0, 1.0, 0.0, 0.0)))\n"
        "    workcell.camera('robot_right_wrist').detect('part_01')\n"
        "    pick(workcell, 'robot_left', 'part_03')",
        "verify",
        "OtherPartTouched",
        "robot_left grasped Pulley (part_03) during this Detect",
    ),
    # --- ChangeTool (s13: robot_right, block gripper -> parallel gripper) ---
    ("s13", "right.return_tool()", "verify", "ChangeToolNotDone", "robot_right has no tool mounted"),
    (
        "s13",
        "right.return_tool()\n    right.pick_tool('nut_runner')",
        "verify",
        "ChangeToolNotDone",
        "has nut_runner mounted, not parallel_gripper",
    ),
    (
        "s13",
        "right.return_tool()\n    right.pick_tool('parallel_gripper')\n"
        "    pick(workcell, 'robot_right', 'part_04')",
        "verify",
        "OtherPartTouched",
        "grasped Washer (part_04) during this ChangeTool, but this ChangeTool handles no part",
    ),
    # --- Clamp (s07: the vise clamps the block) ---
    ("s07", "workcell.parts()", "verify", "ClampNotDone", "the vise holds nothing, not Block (part_01)"),
    ("s07", "workcell.vise.clamp()\n    workcell.vise.release()", "verify", "ClampNotDone", "holds nothing"),
    (
        "s07",
        "workcell.vise.clamp()\n    pick(workcell, 'robot_left', 'part_03')",
        "verify",
        "OtherPartTouched",
        "robot_left grasped Pulley (part_03) during this Clamp",
    ),
    # --- Home (s33: robot_right goes home) ---
    (
        "s33",
        "right.move_joints([q + 0.2 for q in right.joints()])",
        "verify",
        "HomeNotDone",
        "robot_right is 0.200 rad from its home joints",
    ),
    (
        "s33",
        "right.home()\n    right.move_joints([q + 0.01 for q in right.joints()])",
        "verify",
        "HomeNotDone",
        "robot_right is 0.010 rad from its home joints",
    ),
    (
        "s33",
        "right.home()\n    right.move_linear(lifted(right.tcp_pose(), 0.05))",
        "verify",
        "HomeNotDone",
        "rad from its home joints",
    ),
]
"""Step, the body of ``main`` after the header, the stage it fails at, the failure kind, a part of
its message."""


@pytest.fixture(scope="module")
def pulley() -> Run:
    return pulley_run()


@pytest.mark.parametrize(
    ("step", "body", "stage", "kind", "message"),
    WRONG,
    ids=[f"{step}-{kind}-{k}" for k, (step, _, _, kind, _) in enumerate(WRONG)],
)
def test_a_wrong_script_fails_from_the_state_its_step_starts_in(  # noqa: PLR0917 - one case's fields
    pulley: Run, step: str, body: str, stage: str, kind: str, message: str
) -> None:
    pulley.sim.restore(pulley.before[step])
    source = HEADER + "    " + body + "\n"
    verdict = evaluate(f"```python\n{source}```\n", pulley.subtasks[step], pulley.sim)
    assert verdict.failure is not None, f"{step}: a wrong script was verified"
    assert (verdict.stage, verdict.failure.kind) == (stage, kind), verdict.feedback()
    assert message in verdict.failure.message, verdict.feedback()
    assert pulley.sim.snapshot().to_json() == pulley.before[step].to_json(), "a failed attempt restores"


@pytest.mark.parametrize("step", sorted({case[0] for case in WRONG}))
def test_the_correct_script_of_the_same_step_passes_from_the_same_state(pulley: Run, step: str) -> None:
    pulley.sim.restore(pulley.before[step])
    verdict = evaluate(f"```python\n{pulley.sources[step]}```\n", pulley.subtasks[step], pulley.sim)
    assert verdict.passed, verdict.feedback()


def test_the_corpus_has_three_wrong_scripts_per_behavior(pulley: Run) -> None:
    counts = Counter(pulley.subtasks[step].behavior for step, *_ in WRONG)
    assert set(counts) == set(Behavior) and min(counts.values()) >= 3, counts
