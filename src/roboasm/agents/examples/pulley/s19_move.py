"""Carry the washer to its approach pose above the shaft.

Subtask: {"id": "s19", "behavior": "Move", "description": "Carry the washer to its approach pose above the shaft", "robot": "robot_right", "part": "part_04", "target": "approach:part_04"}

The approach frame of a part that goes on from above stands straight above its mate pose, so the
TCP goes first to a point above it and then straight down onto it; the washer arrives on the
shaft's axis, level.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_right"
PART = "part_04"  # the washer
ABOVE = 0.05
"""Height above the approach pose where the straight descent starts (m)."""


def main(workcell: Workcell) -> None:
    """Bring the held washer above the shaft, then down to its approach frame."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} before carrying it")
    tcp = workcell.frame(f"approach:{PART}").compose(workcell.grasp_pose(PART, gripper.name))
    x, y, z = tcp.position
    robot.move_to(Pose(position=(x, y, z + ABOVE), quaternion=tcp.quaternion))
    robot.move_linear(tcp)
