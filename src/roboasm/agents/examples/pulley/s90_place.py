"""Set the block down on the vise straight from the tray, through a via-point above the vise.

Subtask: {"id": "s90", "behavior": "Place", "description": "Set the block down on the vise at its clamp pose, coming straight from the tray", "robot": "robot_right", "part": "part_01", "target": "vise"}
After: s03

This Place runs right after the Pick, with no Move before it: the block is still above its tray
slot. It travels at a safe height to a via-point straight above its clamp pose, then comes down in
one straight line until it stands on the vise. The gripper keeps holding it for the Release step.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_right"
PART = "part_01"  # the block, the base part
VIA_HEIGHT = 0.15
"""Height of the via-point above the clamp pose (m): clear of the vise jaws and the other robot."""


def lifted(pose: Pose, height: float) -> Pose:
    """``pose`` raised by ``height`` along the world z axis, same orientation."""
    x, y, z = pose.position
    return Pose(position=(x, y, z + height), quaternion=pose.quaternion)


def main(workcell: Workcell) -> None:
    """Carry the held block over the vise and lower it onto its clamp pose."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} to place it")
    # The base part's mate frame is its clamp pose on the vise ("vise" is the vise's top face).
    seat = workcell.frame(f"mate:{PART}").compose(workcell.grasp_pose(PART, gripper.name))
    robot.move_to(lifted(seat, VIA_HEIGHT))
    robot.move_linear(seat)
