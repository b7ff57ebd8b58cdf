"""Pick the shaft, standing upright in its kit-tray slot, near its upper end.

Subtask: {"id": "s09", "behavior": "Pick", "description": "Pick the shaft, standing upright in its kit-tray slot, near its upper end", "robot": "robot_left", "part": "part_02", "tool": "shaft_gripper", "target": "slot:part_02"}

The shaft stands on its end in the tray. Its grasp pose puts the V-jaws around it just above the
collar, TCP pointing down, so it hangs straight below the tool and keeps that attitude all the way
into the block. The fingers come down from above, close, and lift the shaft clear of the tray.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_left"
TOOL = "shaft_gripper"
CLEARANCE = 0.1
"""How far above the grasp pose the TCP comes in and leaves (m)."""


def lifted(pose: Pose, height: float) -> Pose:
    """``pose`` raised by ``height`` along the world z axis, same orientation."""
    x, y, z = pose.position
    return Pose(position=(x, y, z + height), quaternion=pose.quaternion)


def main(workcell: Workcell) -> None:
    """Grasp the shaft in its slot and lift it out."""
    shaft = next(p for p in workcell.parts() if p.name == "Shaft")
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.name != TOOL:
        raise RuntimeError(f"{ROBOT} must carry {TOOL} to pick the shaft")
    grasp = workcell.frame(f"slot:{shaft.id}").compose(workcell.grasp_pose(shaft.id, TOOL))
    gripper.open()  # the V-jaws open only 40 mm: fully open is still close around the shaft
    robot.move_to(lifted(grasp, CLEARANCE))
    robot.move_linear(grasp)
    gripper.grasp(shaft.id)
    robot.move_linear(lifted(grasp, CLEARANCE))
