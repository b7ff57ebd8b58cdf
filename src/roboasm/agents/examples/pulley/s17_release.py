"""Let go of the pulley, back away and go home.

Subtask: {"id": "s17", "behavior": "Release", "description": "Let go of the pulley, back away and go home", "robot": "robot_right", "part": "part_03"}

Open fingers stand wider than the pulley, so a straight retreat along the tool axis lifts them off
without touching it. The retreat comes in two straight moves: a short one takes the fingers off the
pulley, a longer one takes the whole tool above the shaft's end, and only then the joint move home.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_right"
CLEAR_FINGERS = 0.03
"""First retreat along the tool axis: the fingers are off the part (m)."""
CLEAR_SHAFT = 0.08
"""Second retreat: the whole tool is above the shaft's end (m)."""


def retreat(pose: Pose, distance: float) -> Pose:
    """``pose`` moved ``distance`` back along its own z axis (the tool axis)."""
    return pose.compose(Pose(position=(0.0, 0.0, -distance)))


def main(workcell: Workcell) -> None:
    """Release the pulley, retreat in two straight moves, go home."""
    robot = workcell.robot(ROBOT)
    if robot.gripper is None:
        raise RuntimeError(f"{ROBOT} has no tool, so it holds nothing to release")
    robot.gripper.release()
    robot.move_linear(retreat(robot.tcp_pose(), CLEAR_FINGERS))
    robot.move_linear(retreat(robot.tcp_pose(), CLEAR_SHAFT))
    robot.home()
