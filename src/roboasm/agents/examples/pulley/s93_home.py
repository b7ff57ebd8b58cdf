"""Lift robot_right clear of the kit tray, then send it home.

Subtask: {"id": "s93", "behavior": "Home", "description": "Lift robot_right straight up clear of the kit tray, then send it home", "robot": "robot_right"}
After: s02

A joint move home from low over the tray could swing the tool through the parts in it. If the TCP
is below a safe height, the robot first rises straight up, keeping its orientation; then the
joint move home starts from above everything.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_right"
SAFE_HEIGHT = 0.35
"""World height of the TCP above which a joint move home clears the tray and its parts (m)."""


def main(workcell: Workcell) -> None:
    """Rise to a safe height if needed, then go home."""
    robot = workcell.robot(ROBOT)
    here = robot.tcp_pose()
    x, y, z = here.position
    if z < SAFE_HEIGHT:
        robot.move_linear(Pose(position=(x, y, SAFE_HEIGHT), quaternion=here.quaternion))
    robot.home()
