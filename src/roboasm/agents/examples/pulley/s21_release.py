"""Let go of the washer, back away and go home.

Subtask: {"id": "s21", "behavior": "Release", "description": "Let go of the washer, back away and go home", "robot": "robot_right", "part": "part_04"}

The washer sits on the pulley; open fingers are clear of it. Retreat along the tool axis, then home.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_right"
BACK_OFF = 0.1
"""How far the TCP retreats along its own axis after letting go (m)."""


def main(workcell: Workcell) -> None:
    """Release the washer, retreat along the tool axis, go home."""
    robot = workcell.robot(ROBOT)
    if robot.gripper is None:
        raise RuntimeError(f"{ROBOT} has no tool, so it holds nothing to release")
    robot.gripper.release()
    robot.move_linear(robot.tcp_pose().compose(Pose(position=(0.0, 0.0, -BACK_OFF))))
    robot.home()
