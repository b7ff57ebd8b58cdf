"""Whole attempts: correct scripts pass; semantically wrong ones fail at the right stage."""

from __future__ import annotations

from pathlib import Path

import pytest

from roboasm.runner.attempt import evaluate, run_failure
from roboasm.runner.host import run_isolated
from roboasm.types import Behavior, Subtask
from roboasm.workcell.sim import Simulation

PICK_HANGER = """```python
from roboasm.api import Pose, Workcell


def main(workcell: Workcell) -> None:
    robot = workcell.robot("robot_left")
    hanger = next(p.id for p in workcell.parts() if p.name == "Hanger")
    slot = workcell.frame(f"slot:{hanger}").matrix()
    at = Pose.from_matrix(slot @ workcell.grasp_pose(hanger, "all_purpose_gripper").matrix())
    above = Pose(position=(at.position[0], at.position[1], at.position[2] + 0.1), quaternion=at.quaternion)
    robot.move_to(above)
    robot.move_linear(at)
    robot.gripper.grasp(TARGET)
    robot.move_linear(above)
    AFTER
```"""


def _reply(target: str, after: str) -> str:
    return PICK_HANGER.replace("TARGET", target).replace("AFTER", after)


def _pick(sim: Simulation) -> Subtask:
    hanger = next(p.id for p in sim.workcell.parts() if p.name == "Hanger")
    return Subtask(
        id="s02", behavior=Behavior.PICK, description="Pick the hanger", robot="robot_left", part=hanger
    )


def test_a_correct_pick_passes_and_its_attempt_is_saved(layout, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    sim = Simulation(layout)
    verdict = evaluate(_reply("hanger", "pass"), _pick(sim), sim, folder=tmp_path)
    assert verdict.passed and verdict.stage == "passed", verdict.feedback()
    assert verdict.script is not None and verdict.script.name == "s02_attempt1.py"


@pytest.mark.parametrize(
    ("target", "after", "stage", "text"),
    [
        # picking the wrong part: the script runs, verification says what is held
        (
            'next(p.id for p in workcell.parts() if p.name == "Axle")',
            "pass",
            "run",
            "not between the open fingers",
        ),
        # releasing the part in mid-air afterwards: it is dropped (and the robot holds nothing)
        ("hanger", "robot.gripper.release()", "verify", "PartDropped: s02: Hanger (part_03) fell 100.0 mm"),
        # swallowing the error of a bad grasp: rejected before it runs
        (
            "hanger",
            "\n    try:\n        robot.home()\n    except Exception:\n        pass",
            "static",
            "discards the error",
        ),
        # asking for a part that does not exist: the API error comes back from the child
        ('"part_99"', "pass", "run", "part 'part_99' not found"),
    ],
)
def test_wrong_scripts_fail_at_the_right_stage(
    layout, target: str, after: str, stage: str, text: str
) -> None:  # type: ignore[no-untyped-def]
    sim = Simulation(layout)
    before = sim.snapshot().to_json()
    verdict = evaluate(_reply(target, after), _pick(sim), sim)
    assert not verdict.passed and verdict.stage == stage, verdict.feedback()
    assert text in verdict.feedback()
    assert sim.snapshot().to_json() == before, "a failed attempt leaves the cell as it was"


def test_no_code_in_the_reply(layout) -> None:  # type: ignore[no-untyped-def]
    sim = Simulation(layout)
    verdict = evaluate("I would pick the hanger.", _pick(sim), sim)
    assert verdict.stage == "extract" and verdict.feedback().startswith("[extract] NoCode")


def test_a_raised_workcell_error_crosses_the_sandbox_with_its_fields(layout) -> None:  # type: ignore[no-untyped-def]
    sim = Simulation(layout)
    far = "Pose(position=(5.0, 0.0, 0.5), quaternion=(0.0, 1.0, 0.0, 0.0))"
    verdict = evaluate(
        _reply("hanger", "pass").replace("robot.move_to(above)", f"robot.move_to({far})"), _pick(sim), sim
    )
    failure = verdict.failure
    assert failure is not None and failure.kind == "UnreachableError", verdict.feedback()
    assert failure.fields["robot"] == "robot_left" and failure.fields["distance"] > 4.0
    assert failure.fields["target"]["position"] == [5.0, 0.0, 0.5]
    assert "distance = " in verdict.feedback()


def test_an_error_the_script_makes_up_carries_no_fields(layout) -> None:  # type: ignore[no-untyped-def]
    sim = Simulation(layout)
    made_up = (
        "from roboasm.api.errors import CollisionError\n    raise CollisionError("
        "'robot_left/link4', 'robot_right/link5', 'robot-robot', 0.01, 0.5)\n"
    )
    reply = _reply("hanger", "pass").replace(
        "    robot.move_to(above)", f"    {made_up}    robot.move_to(above)"
    )
    verdict = evaluate(reply, _pick(sim), sim)
    failure = verdict.failure
    assert failure is not None and failure.kind == "CollisionError" and failure.stage == "run"
    assert failure.fields == {}, "only errors the parent raised carry fields"


def test_a_child_that_ends_without_reporting_says_its_last_words(layout) -> None:  # type: ignore[no-untyped-def]
    source = (
        "import os\nimport sys\n\n\ndef main(workcell):\n"
        "    sys.stderr.write('first\\nlast words\\n')\n    sys.stderr.flush()\n    os._exit(3)\n"
    )
    result = run_isolated(source, Simulation(layout).workcell)  # past the static checks, as a hostile one
    failure = run_failure(result, source)
    assert (failure.stage, failure.kind) == ("run", "Crashed")
    assert failure.message == "the script's process ended without reporting (exit code 3): last words"
