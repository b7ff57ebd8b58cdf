"""Pick the lock washer from its kit-tray slot.

Subtask: {"id": "s22", "behavior": "Pick", "description": "Pick the lock washer from its kit-tray slot", "robot": "robot_right", "part": "part_05", "tool": "parallel_gripper", "target": "slot:part_05"}

Same tool, same way as the flat washer: open, straight down onto the grasp pose, close, straight
up. The part id comes from the subtask; the script confirms it names a lock washer, because the two
washers look alike to the gripper and picking the wrong one would only show at the insertion.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_right"
PART = "part_05"  # the lock washer
TOOL = "parallel_gripper"
CLEARANCE = 0.1
"""How far above the grasp pose the TCP comes in and leaves (m)."""


def lifted(pose: Pose, height: float) -> Pose:
    """``pose`` raised by ``height`` along the world z axis, same orientation."""
    x, y, z = pose.position
    return Pose(position=(x, y, z + height), quaternion=pose.quaternion)


def main(workcell: Workcell) -> None:
    """Grasp the lock washer in its slot and lift it out."""
    info = next(p for p in workcell.parts() if p.id == PART)
    if info.name != "Lock washer":
        raise RuntimeError(f"{PART} is a {info.name}, not the lock washer")
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.name != TOOL:
        raise RuntimeError(f"{ROBOT} must carry {TOOL} to pick {PART}")
    gripper.open(max(info.size[0], info.size[1]) + 0.012)
    grasp = workcell.frame(f"slot:{PART}").compose(workcell.grasp_pose(PART, TOOL))
    robot.move_to(lifted(grasp, CLEARANCE))
    robot.move_linear(grasp)
    gripper.grasp(PART)
    robot.move_linear(lifted(grasp, CLEARANCE))
