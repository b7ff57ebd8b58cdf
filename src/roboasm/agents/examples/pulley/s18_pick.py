"""Pick the flat washer from its kit-tray slot.

Subtask: {"id": "s18", "behavior": "Pick", "description": "Pick the flat washer from its kit-tray slot", "robot": "robot_right", "part": "part_04", "tool": "parallel_gripper", "target": "slot:part_04"}

The parallel gripper is still mounted from the pulley. A washer is only 2.5 mm thick: its grasp
pose puts the finger tips at its mid-height, just above the tray, so the final approach must be a
straight vertical line. The washer is found by its name; the plan's part id would do as well.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_right"
TOOL = "parallel_gripper"
CLEARANCE = 0.1
"""How far above the grasp pose the TCP comes in and leaves (m)."""


def lifted(pose: Pose, height: float) -> Pose:
    """``pose`` raised by ``height`` along the world z axis, same orientation."""
    x, y, z = pose.position
    return Pose(position=(x, y, z + height), quaternion=pose.quaternion)


def main(workcell: Workcell) -> None:
    """Grasp the washer in its slot and lift it out."""
    washer = next(p for p in workcell.parts() if p.name == "Washer")
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.name != TOOL:
        raise RuntimeError(f"{ROBOT} must carry {TOOL} to pick the washer")
    gripper.open(max(washer.size[0], washer.size[1]) + 0.012)
    grasp = workcell.frame(f"slot:{washer.id}").compose(workcell.grasp_pose(washer.id, TOOL))
    robot.move_to(lifted(grasp, CLEARANCE))
    robot.move_linear(grasp)
    gripper.grasp(washer.id)
    robot.move_linear(lifted(grasp, CLEARANCE))
