"""Carry the pulley to its approach pose above the shaft.

Subtask: {"id": "s15", "behavior": "Move", "description": "Carry the pulley to its approach pose above the shaft", "robot": "robot_right", "part": "part_03", "target": "approach:part_03"}

The part's insertion direction comes from ``workcell.parts()`` in the assembly frame; the
``assembly`` frame turns it into the world. The TCP is brought to a point
farther back along that direction by a joint move, then slides straight onto the approach pose, so
the pulley arrives on the shaft's axis.
"""  # noqa: E501

from roboasm.api import Pose, Workcell

ROBOT = "robot_right"
PART = "part_03"  # the pulley
LEAD = 0.05
"""How much farther back along the insertion axis the straight final approach starts (m)."""


def backed_off(pose: Pose, direction: tuple[float, float, float], distance: float) -> Pose:
    """``pose`` moved ``distance`` against the unit world ``direction``, same orientation."""
    x, y, z = pose.position
    dx, dy, dz = direction
    return Pose(
        position=(x - distance * dx, y - distance * dy, z - distance * dz), quaternion=pose.quaternion
    )


def main(workcell: Workcell) -> None:
    """Bring the held pulley onto the shaft's axis, then to its approach frame."""
    robot = workcell.robot(ROBOT)
    gripper = robot.gripper
    if gripper is None or gripper.holding != PART:
        raise RuntimeError(f"{ROBOT} must hold {PART} before carrying it")
    parts = workcell.parts()
    info = next(p for p in parts if p.id == PART)
    if info.insert_axis is None:
        raise RuntimeError(f"{PART} has no insertion direction")
    direction = workcell.frame("assembly").rotate(info.insert_axis)
    tcp = workcell.frame(f"approach:{PART}").compose(workcell.grasp_pose(PART, gripper.name))
    robot.move_to(backed_off(tcp, direction, LEAD))
    robot.move_linear(tcp)
