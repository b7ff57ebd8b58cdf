"""Set the block down on the vise at its clamp pose.

Subtask: {"id": "s05", "behavior": "Place", "description": "Set the block down on the vise at its clamp pose", "robot": "robot_right", "part": "part_01", "target": "vise"}

The ``vise`` target is where the base part goes: ``mate:<part>`` of the base part is its clamp pose
on the vise top. From the approach frame straight above it, a linear move lowers the block until it
stands on the vise. The gripper keeps holding it; the Release step lets go.
"""  # noqa: E501

from roboasm.api import Workcell

ROBOT = "robot_right"
PART = "part_01"  # the block, the base part


def main(workcell: Workcell) -> None:
    """Lower the held block onto its clamp pose."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} to place it")
    seat = workcell.frame(f"mate:{PART}").compose(workcell.grasp_pose(PART, gripper.name))
    robot.move_linear(seat)
