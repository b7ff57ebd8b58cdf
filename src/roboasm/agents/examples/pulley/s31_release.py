"""Let go of the nut, back away and go home.

Subtask: {"id": "s31", "behavior": "Release", "description": "Let go of the nut, back away and go home", "robot": "robot_left", "part": "part_06"}

The fastened nut stays on the shaft. The socket is lifted straight off it along the tool axis,
past the end of the shaft, before the joint move home.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_left"
BACK_OFF = 0.1
"""How far the TCP retreats along its own axis after letting go (m)."""


def main(workcell: Workcell) -> None:
    """Release the nut, retreat along the tool axis, go home."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None:
        raise RuntimeError(f"{ROBOT} has no tool, so it holds nothing to release")
    gripper.release()
    robot.move_linear(robot.tcp_pose().compose(Pose(position=(0.0, 0.0, -BACK_OFF))))
    robot.home()
