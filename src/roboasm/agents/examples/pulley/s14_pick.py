"""Pick the pulley from its kit-tray slot with the parallel gripper.

Subtask: {"id": "s14", "behavior": "Pick", "description": "Pick the pulley from its kit-tray slot with the parallel gripper", "robot": "robot_right", "part": "part_03", "tool": "parallel_gripper", "target": "slot:part_03"}

The pulley lies flat in the tray; its grasp pose closes the fingers across its rim at mid-height.
The finger opening is the pulley's width plus a margin, capped at the tool's stroke.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_right"
PART = "part_03"  # the pulley
TOOL = "parallel_gripper"
CLEARANCE = 0.1
"""How far above the grasp pose the TCP comes in and leaves (m)."""


def lifted(pose: Pose, height: float) -> Pose:
    """``pose`` raised by ``height`` along the world z axis, same orientation."""
    x, y, z = pose.position
    return Pose(position=(x, y, z + height), quaternion=pose.quaternion)


def main(workcell: Workcell) -> None:
    """Grasp the pulley in its slot and lift it out."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.name != TOOL:
        raise RuntimeError(f"{ROBOT} must carry {TOOL} to pick {PART}")
    pulley = next(p for p in workcell.parts() if p.id == PART)
    stroke = next(t.stroke for t in workcell.tools() if t.name == TOOL)
    gripper.open(min(stroke, max(pulley.size[0], pulley.size[1]) + 0.012))
    grasp = workcell.frame(f"slot:{PART}").compose(workcell.grasp_pose(PART, TOOL))
    robot.move_to(lifted(grasp, CLEARANCE))
    robot.move_linear(grasp)
    gripper.grasp(PART)
    robot.move_linear(lifted(grasp, CLEARANCE))
