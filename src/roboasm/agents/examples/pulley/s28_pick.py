"""Pick the nut from its kit-tray slot with the nut runner.

Subtask: {"id": "s28", "behavior": "Pick", "description": "Pick the nut from its kit-tray slot with the nut runner", "robot": "robot_left", "part": "part_06", "tool": "nut_runner", "target": "slot:part_06"}

The nut runner's socket closes on the nut's flats. The camera saw the nut where the kit tray says,
so the slot frame is used for the grasp (a detection carries noise; the slot is exact).
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_left"
PART = "part_06"  # the nut
TOOL = "nut_runner"
CLEARANCE = 0.1
"""How far above the grasp pose the TCP comes in and leaves (m)."""


def lifted(pose: Pose, height: float) -> Pose:
    """``pose`` raised by ``height`` along the world z axis, same orientation."""
    x, y, z = pose.position
    return Pose(position=(x, y, z + height), quaternion=pose.quaternion)


def main(workcell: Workcell) -> None:
    """Grasp the nut in its slot and lift it out."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.name != TOOL:
        raise RuntimeError(f"{ROBOT} must carry {TOOL} to pick {PART}")
    gripper.open()
    grasp = workcell.frame(f"slot:{PART}").compose(workcell.grasp_pose(PART, TOOL))
    robot.move_to(lifted(grasp, CLEARANCE))
    robot.move_linear(grasp)
    gripper.grasp(PART)
    robot.move_linear(lifted(grasp, CLEARANCE))
