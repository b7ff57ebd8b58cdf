"""Carry the block to its approach pose above the vise.

Subtask: {"id": "s04", "behavior": "Move", "description": "Carry the block to its approach pose above the vise", "robot": "robot_right", "part": "part_01", "target": "approach:part_01"}

Move the held part, not the TCP: the TCP goes to the target frame composed with the grasp pose, so
the block's own frame ends exactly on ``approach:<block>``. For the base part that frame stands
straight above its clamp pose on the vise, clear of the jaws, so one joint move gets there.
"""  # noqa: E501

from roboasm.api import Workcell

ROBOT = "robot_right"
PART = "part_01"  # the block
TARGET = f"approach:{PART}"


def main(workcell: Workcell) -> None:
    """Bring the held block to its approach frame."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} before carrying it")
    robot.move_to(workcell.frame(TARGET).compose(workcell.grasp_pose(PART, gripper.name)))
