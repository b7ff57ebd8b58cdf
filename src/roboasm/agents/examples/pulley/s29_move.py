"""Carry the nut to its approach pose above the shaft's threaded end.

Subtask: {"id": "s29", "behavior": "Move", "description": "Carry the nut to its approach pose above the shaft's threaded end", "robot": "robot_left", "part": "part_06", "target": "approach:part_06"}

As for every part: the TCP target is the approach frame composed with the grasp pose. The final
stretch runs along the insertion axis (from the mate frame out to the approach frame), so the nut
arrives coaxial with the thread.
"""  # noqa: E501

import numpy as np

from roboasm.api import Pose, Workcell

ROBOT = "robot_left"
PART = "part_06"  # the nut
LEAD = 0.05
"""How much farther back along the insertion axis the straight final approach starts (m)."""


def main(workcell: Workcell) -> None:
    """Bring the held nut onto the thread's axis, then to its approach frame."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} before carrying it")
    approach = workcell.frame(f"approach:{PART}")
    mate = workcell.frame(f"mate:{PART}")
    out = np.subtract(approach.position, mate.position)
    out = out / np.linalg.norm(out)
    tcp = approach.compose(workcell.grasp_pose(PART, gripper.name))
    x, y, z = (float(v) for v in np.add(tcp.position, LEAD * out))
    robot.move_to(Pose(position=(x, y, z), quaternion=tcp.quaternion))
    robot.move_linear(tcp)
