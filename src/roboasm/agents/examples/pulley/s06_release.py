"""Let go of the block, back away and go home.

Subtask: {"id": "s06", "behavior": "Release", "description": "Let go of the block, back away and go home", "robot": "robot_right", "part": "part_01"}

Releasing opens the fingers; the block stays standing on the vise. Backing away along the tool's own
axis (its z axis points into the part) pulls the open fingers straight off it before the joint move
home, so nothing is dragged sideways.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_right"
PART = "part_01"  # the block
BACK_OFF = 0.1
"""How far the TCP retreats along its own axis after letting go (m)."""


def main(workcell: Workcell) -> None:
    """Release the block, retreat along the tool axis, go home."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None:
        raise RuntimeError(f"{ROBOT} has no tool, so it holds nothing to release")
    gripper.release()
    robot.move_linear(robot.tcp_pose().compose(Pose(position=(0.0, 0.0, -BACK_OFF))))
    robot.home()
