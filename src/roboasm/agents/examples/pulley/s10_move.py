"""Carry the shaft to its approach pose above the block's bore.

Subtask: {"id": "s10", "behavior": "Move", "description": "Carry the shaft to its approach pose above the block's bore", "robot": "robot_left", "part": "part_02", "target": "approach:part_02"}

``approach:<part>`` is the part's mate pose backed off along its insertion axis until the part is
clear of its host, so a straight insert starts there. To arrive on that line, the TCP first goes by
a joint move to a point a little farther back along the same axis, then slides in a straight line
onto the approach pose. The back-off direction is the one from the mate frame to the approach frame.
"""  # noqa: E501

import numpy as np

from roboasm.api import Pose, Workcell

ROBOT = "robot_left"
PART = "part_02"  # the shaft
LEAD = 0.05
"""How much farther back along the insertion axis the straight final approach starts (m)."""


def main(workcell: Workcell) -> None:
    """Bring the held shaft onto the line of its bore, then to its approach frame."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} before carrying it")
    approach = workcell.frame(f"approach:{PART}")
    tcp = approach.compose(workcell.grasp_pose(PART, gripper.name))
    away = np.subtract(approach.position, workcell.frame(f"mate:{PART}").position)
    away = away / np.linalg.norm(away)  # unit vector pointing back out of the bore
    x, y, z = (float(v) for v in np.add(tcp.position, LEAD * away))
    robot.move_to(Pose(position=(x, y, z), quaternion=tcp.quaternion))
    robot.move_linear(tcp)
