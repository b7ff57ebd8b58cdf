"""Pick the block from its kit-tray slot with the block gripper.

Subtask: {"id": "s03", "behavior": "Pick", "description": "Pick the block from its kit-tray slot with the block gripper", "robot": "robot_right", "part": "part_01", "tool": "block_gripper", "target": "slot:part_01"}

The grasp pose says where the TCP goes relative to the part; composed with the slot frame it is the
TCP pose that holds the block in the tray. Open a little wider than the block, come down onto that
pose in a straight line from above, close on the block and lift it straight up, clear of the tray.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_right"
PART = "part_01"  # the block
TOOL = "block_gripper"
CLEARANCE = 0.1
"""How far above the grasp pose the TCP comes in and leaves (m)."""
MARGIN = 0.012
"""Extra finger opening beyond the part's width (m)."""


def lifted(pose: Pose, height: float) -> Pose:
    """``pose`` raised by ``height`` along the world z axis, same orientation."""
    x, y, z = pose.position
    return Pose(position=(x, y, z + height), quaternion=pose.quaternion)


def main(workcell: Workcell) -> None:
    """Open, come down onto the block, grasp it, lift it out of its slot."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.name != TOOL:
        raise RuntimeError(f"{ROBOT} must carry {TOOL} to pick {PART} (a ChangeTool comes first)")
    grasp = workcell.frame(f"slot:{PART}").compose(workcell.grasp_pose(PART, TOOL))
    # Open no wider than needed, so the fingers do not sweep into the neighbouring parts.
    size = next(p.size for p in workcell.parts() if p.id == PART)
    stroke = next(t.stroke for t in workcell.tools() if t.name == TOOL)
    gripper.open(min(stroke, max(size[0], size[1]) + MARGIN))
    robot.move_to(lifted(grasp, CLEARANCE))
    robot.move_linear(grasp)
    gripper.grasp(PART)
    robot.move_linear(lifted(grasp, CLEARANCE))
