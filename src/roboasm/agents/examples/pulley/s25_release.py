"""Let go of the lock washer, back away and go home.

Subtask: {"id": "s25", "behavior": "Release", "description": "Let go of the lock washer, back away and go home", "robot": "robot_right", "part": "part_05"}

Release, check the lock washer stayed on the shaft (the gripper holds nothing), retreat along the
tool axis and go home.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_right"
PART = "part_05"  # the lock washer
BACK_OFF = 0.1
"""How far the TCP retreats along its own axis after letting go (m)."""


def main(workcell: Workcell) -> None:
    """Release the lock washer, retreat along the tool axis, go home."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None:
        raise RuntimeError(f"{ROBOT} has no tool, so it holds nothing to release")
    gripper.release()
    if gripper.holding == PART:
        raise RuntimeError(f"{gripper.name} still holds {PART}")
    robot.move_linear(robot.tcp_pose().compose(Pose(position=(0.0, 0.0, -BACK_OFF))))
    robot.home()
