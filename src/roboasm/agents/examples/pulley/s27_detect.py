"""Find the nut in its kit-tray slot with robot_left's wrist camera.

Subtask: {"id": "s27", "behavior": "Detect", "description": "Find the nut in its kit-tray slot with robot_left's wrist camera", "robot": "robot_left", "part": "part_06"}

The camera is the one on this robot's wrist (its name starts with the robot's name). The TCP hovers
above the slot pointing down, turned about its axis the way the grasp pose will be, and the camera
looks. A detection is an estimate with noise; it is compared with the slot to confirm the kit.
"""  # noqa: E501

import math

from roboasm.api import Pose, Workcell

ROBOT = "robot_left"
PART = "part_06"  # the nut
VIEW_HEIGHT = 0.25
"""Height of the TCP above the part's frame while the camera looks (m)."""


def main(workcell: Workcell) -> None:
    """Look down at the nut's slot and detect the nut."""
    robot = workcell.robot(ROBOT)
    if robot.gripper is None:
        raise RuntimeError(f"{ROBOT} should carry the tool it will pick {PART} with")
    camera = next(c for c in workcell.cameras if c.startswith(ROBOT))
    grasp = workcell.frame(f"slot:{PART}").compose(workcell.grasp_pose(PART, robot.gripper.name))
    x, y, z = grasp.position
    robot.move_to(Pose(position=(x, y, z + VIEW_HEIGHT), quaternion=grasp.quaternion))
    seen = workcell.camera(camera).detect(PART)
    slot = workcell.frame(f"slot:{PART}")
    if math.dist(seen.pose.position, slot.position) > 0.005:
        raise RuntimeError(f"{PART} is not in its slot: seen at {seen.pose.position}")
