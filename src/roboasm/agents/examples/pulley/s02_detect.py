"""Find the block in its kit-tray slot with robot_right's wrist camera.

Subtask: {"id": "s02", "behavior": "Detect", "description": "Find the block in its kit-tray slot with robot_right's wrist camera", "robot": "robot_right", "part": "part_01"}

The wrist camera sits on the flange 7 cm beside the tool and looks along the tool axis. Holding the
TCP pointing straight down a quarter of a metre above the slot puts the part well inside the view
and clear of the fingers. The workcell records the detection; the script also compares it with the
slot, so a part missing from the kit stops the run here, not at the grasp.
"""  # noqa: E501

import math

from roboasm.api import Pose, Workcell

ROBOT = "robot_right"
CAMERA = "robot_right_wrist"
PART = "part_01"  # the block
VIEW_HEIGHT = 0.25
"""Height of the TCP above the part's frame while the camera looks (m)."""
TCP_DOWN = (0.0, 1.0, 0.0, 0.0)
"""Quaternion (w, x, y, z) of a half turn about x: the tool axis points straight down."""
MAX_OFFSET = 0.005
"""A detection farther than this from the slot means the part is not where the kit says (m)."""


def main(workcell: Workcell) -> None:
    """Look down at the block's slot and detect the block."""
    robot = workcell.robot(ROBOT)
    slot = workcell.frame(f"slot:{PART}")
    x, y, z = slot.position
    robot.move_to(Pose(position=(x, y, z + VIEW_HEIGHT), quaternion=TCP_DOWN))
    seen = workcell.camera(CAMERA).detect(PART)
    offset = math.dist(seen.pose.position, slot.position)
    if offset > MAX_OFFSET:
        raise RuntimeError(f"{PART} was seen {offset * 1e3:.1f} mm from its slot; check the kit tray")
