"""A correct script for each behavior passes through ``roboasm exec`` (isolated run + verification)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from roboasm.runner.exec import exec_script
from roboasm.workcell.sim import Simulation

from .conftest import TRUCK
from .programs import truck_reference as ref

HEADER = """from roboasm.api import Pose, Workcell


def part(workcell, name, host=None):
    return next(p.id for p in workcell.parts() if p.name == name and (host is None or p.host == host))


def at(frame, rel):
    return Pose.from_matrix(frame.matrix() @ rel.matrix())


def up(pose, dz):
    x, y, z = pose.position
    return Pose(position=(x, y, z + dz), quaternion=pose.quaternion)


DOWN = Pose(quaternion=(0.0, 1.0, 0.0, 0.0))
"""

SCRIPTS = {
    "ChangeTool": "    workcell.robot('robot_right').pick_tool('ratcheting_gripper')",
    "Home": "    workcell.robot('robot_right').home()",
    "Move": (
        "    kp = part(workcell, 'Kingpin')\n"
        "    workcell.robot('robot_right').move_to(at(workcell.frame('approach:' + kp), DOWN))"
    ),
    "Detect": (
        "    base = part(workcell, 'Base')\n"
        "    slot = workcell.frame('slot:' + base)\n"
        "    x, y, _ = slot.position\n"
        "    workcell.robot('robot_left').move_to(Pose(position=(x, y, 0.37), quaternion=(0, 1, 0, 0)))\n"
        "    workcell.camera('robot_left_wrist').detect(base)"
    ),
    "Pick": (
        "    robot = workcell.robot('robot_left')\n"
        "    hanger = part(workcell, 'Hanger')\n"
        "    rel = workcell.grasp_pose(hanger, 'all_purpose_gripper')\n"
        "    grasp = at(workcell.frame('slot:' + hanger), rel)\n"
        "    robot.move_to(up(grasp, 0.1))\n    robot.move_linear(grasp)\n    robot.gripper.grasp(hanger)\n"
        "    robot.move_linear(up(grasp, 0.1))"
    ),
    "Release": (
        "    robot = workcell.robot('robot_left')\n"
        "    robot.gripper.release()\n    robot.move_linear(up(robot.tcp_pose(), 0.1))"
    ),
    "Place": (
        "    robot = workcell.robot('robot_left')\n"
        "    kp = part(workcell, 'Kingpin')\n"
        "    place = at(workcell.frame('mate:' + kp), workcell.grasp_pose(kp, 'kingpin_gripper'))\n"
        "    robot.move_to(up(place, 0.1))\n    robot.move_linear(place)"
    ),
    "Clamp": "    workcell.vise.clamp()",
    "Insert": (
        "    robot = workcell.robot('robot_right')\n"
        "    kp, plate = part(workcell, 'Kingpin'), part(workcell, 'Base')\n"
        "    seat = at(workcell.frame('mate:' + plate), workcell.grasp_pose(plate, 'baseplate_gripper'))\n"
        "    robot.move_to(up(seat, 0.14))\n    robot.move_linear(up(seat, 0.09))\n    robot.insert(kp)"
    ),
    "Fasten": (
        "    robot = workcell.robot('robot_right')\n"
        "    kp = part(workcell, 'Kingpin')\n"
        "    nut = part(workcell, 'Nut', host=kp)\n"
        "    seat = at(workcell.frame('mate:' + nut), workcell.grasp_pose(nut, 'ratcheting_gripper'))\n"
        "    robot.move_to(up(seat, 0.08))\n    robot.move_linear(up(seat, 0.03))\n"
        "    robot.insert(kp, distance=0.015)\n"
        "    robot.fasten()"
    ),
}


def _ids(sim: Simulation) -> dict[str, str]:
    return {p.name: p.id for p in reversed(sim.workcell.parts())} | {
        "KingpinNut": ref._ids(sim.workcell)["Nut"][-1]
    }


def _state(sim: Simulation, behavior: str) -> Simulation:
    """Bring ``sim`` to where the behavior's script starts."""
    wc, ids = sim.workcell, _ids(sim)
    if behavior == "Home":
        wc.robot("robot_right").move_joints([q + 0.2 for q in wc.robot("robot_right").joints()])
    if behavior in ("Place", "Release", "Clamp", "Insert", "Fasten"):
        ref.pick(wc, "robot_left", "kingpin_gripper", ids["Kingpin"])
    if behavior in ("Release", "Clamp", "Insert", "Fasten"):
        place = ref._compose(
            wc.frame(f"mate:{ids['Kingpin']}"), wc.grasp_pose(ids["Kingpin"], "kingpin_gripper")
        )
        left = wc.robot("robot_left")
        left.move_to(ref._shift(place, [0, 0, 0.1]))  # type: ignore[arg-type]
        left.move_linear(place)
        assert left.gripper is not None
    if behavior in ("Clamp", "Insert", "Fasten"):
        left.gripper.release()
        left.move_linear(ref._shift(place, [0, 0, 0.1]))  # type: ignore[arg-type]
        left.home()
    if behavior in ("Insert", "Fasten"):
        wc.vise.clamp()
        ref.pick(wc, "robot_right", "baseplate_gripper", ids["Base"])
    if behavior == "Fasten":
        ref.mount(
            wc, "robot_right", ids["Base"], wc.grasp_pose(ids["Base"], "baseplate_gripper"), backoff=0.09
        )
        ref.mount(
            wc,
            "robot_left",
            ids["Hanger"],
            ref.pick(wc, "robot_left", "all_purpose_gripper", ids["Hanger"]),
            backoff=0.06,
        )
        ref.pick(wc, "robot_right", "ratcheting_gripper", ids["KingpinNut"])
    return sim


def _subtask(behavior: str, ids: dict[str, str]) -> dict[str, str]:
    fields = {
        "ChangeTool": {"robot": "robot_right", "tool": "ratcheting_gripper"},
        "Home": {"robot": "robot_right"},
        "Move": {"robot": "robot_right", "target": f"approach:{ids['Kingpin']}"},
        "Detect": {"robot": "robot_left", "part": ids["Base"]},
        "Pick": {"robot": "robot_left", "part": ids["Hanger"]},
        "Release": {"robot": "robot_left", "part": ids["Kingpin"]},
        "Place": {"robot": "robot_left", "part": ids["Kingpin"], "target": "vise"},
        "Clamp": {"part": ids["Kingpin"]},
        "Insert": {"robot": "robot_right", "part": ids["Base"], "host": ids["Kingpin"]},
        "Fasten": {"robot": "robot_right", "part": ids["KingpinNut"], "host": ids["Kingpin"]},
    }[behavior]
    return {"id": "s01", "behavior": behavior, "description": f"a {behavior} step"} | fields


@pytest.mark.slow
@pytest.mark.parametrize("behavior", sorted(SCRIPTS))
def test_a_correct_script_for_each_behavior_passes(sim: Simulation, tmp_path: Path, behavior: str) -> None:
    ids = _ids(sim)
    state = tmp_path / "start.json"
    state.write_text(_state(sim, behavior).snapshot().to_json())
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps([_subtask(behavior, ids)]))
    script = tmp_path / "script.py"
    script.write_text(HEADER + "\n\ndef main(workcell: Workcell) -> None:\n" + SCRIPTS[behavior] + "\n")
    report = exec_script(script, TRUCK, plan=plan, step="s01", state=state, out=tmp_path / "out")
    assert report.passed, report.error
