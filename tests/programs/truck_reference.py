"""Hand-written reference program for the skateboard truck, using only the public workcell API.

A test oracle only: the agents' few-shot examples must never come from here, or the truck would
be solved by copying. Strategy per part: fetch the right tool, pick the part from its tray slot
from above, bring it to its mate pose backed off against its insertion direction, insert (or
fasten), release, and back away along the tool axis.
"""

from __future__ import annotations

import numpy as np

from roboasm.api import Pose, Workcell

CLEARANCE = 0.1
"""How far above a tray slot the TCP approaches and leaves (m)."""
PARK_TURN = 1.6
"""How far a parked robot's base joint turns from home (rad)."""


def _compose(a: Pose, b: Pose) -> Pose:
    return Pose.from_matrix(a.matrix() @ b.matrix())


def _shift(pose: Pose, offset: np.ndarray) -> Pose:  # type: ignore[type-arg]
    return Pose(position=tuple(np.add(pose.position, offset)), quaternion=pose.quaternion)


def _along_tool(pose: Pose, distance: float) -> Pose:
    """``pose`` moved ``distance`` along its own z axis (negative: back away)."""
    return _compose(pose, Pose(position=(0.0, 0.0, distance)))


def _ids(workcell: Workcell) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for part in workcell.parts():
        out.setdefault(part.name, []).append(part.id)
    return out


def _axis_in_world(workcell: Workcell, part: str) -> np.ndarray:  # type: ignore[type-arg]
    """The part's insertion direction in the world: the assembly frame is the base part's mate frame."""
    info = next(p for p in workcell.parts() if p.id == part)
    base = next(p.id for p in workcell.parts() if p.host is None)
    assert info.insert_axis is not None
    return workcell.frame(f"mate:{base}").rotation_matrix() @ np.asarray(info.insert_axis)


def use_tool(workcell: Workcell, robot: str, tool: str) -> None:
    """Make ``tool`` the robot's mounted tool (fetching it back from the other robot if needed)."""
    arm = workcell.robot(robot)
    if arm.gripper is not None and arm.gripper.name == tool:
        return
    holder = next(t.mounted_on for t in workcell.tools() if t.name == tool)
    if holder is not None:
        other = workcell.robot(holder)
        other.return_tool()
        other.home()
    if arm.gripper is not None:
        arm.return_tool()
    arm.pick_tool(tool)


def pick(workcell: Workcell, robot: str, tool: str, part: str, grasp: Pose | None = None) -> Pose:
    """Pick ``part`` from its tray slot; returns the grasp (TCP relative to the part)."""
    use_tool(workcell, robot, tool)
    arm = workcell.robot(robot)
    grasp = grasp or workcell.grasp_pose(part, tool)
    at = _compose(workcell.frame(f"slot:{part}"), grasp)
    assert arm.gripper is not None
    width = next(p.size for p in workcell.parts() if p.id == part)
    stroke = next(t.stroke for t in workcell.tools() if t.name == tool)
    arm.gripper.open(min(stroke, max(width[0], width[1]) + 0.012))  # no wider than needed
    arm.move_to(_shift(at, np.array([0.0, 0.0, CLEARANCE])))
    arm.move_linear(at)
    assert arm.gripper is not None
    arm.gripper.grasp(part)
    arm.move_linear(_shift(at, np.array([0.0, 0.0, CLEARANCE])))
    return grasp


def mount(
    workcell: Workcell,
    robot: str,
    part: str,
    grasp: Pose,
    backoff: float,
    *,
    fasten: bool = False,
    let_go: bool = True,
) -> None:
    """Bring the held part to ``backoff`` before its mate pose, insert (or start and fasten) it,
    then (``let_go``) release it and back away."""
    arm = workcell.robot(robot)
    host = next(p.host for p in workcell.parts() if p.id == part)
    assert host is not None
    axis = _axis_in_world(workcell, part)
    mated = _compose(workcell.frame(f"mate:{part}"), grasp)
    start = _shift(mated, -backoff * axis)
    arm.move_to(_shift(start, np.array([0.0, 0.0, 0.15])) if axis[2] > -0.5 else start)
    arm.move_linear(start)
    if fasten:
        arm.insert(host, distance=backoff - 0.01)  # onto the end of the thread
        arm.fasten()
    else:
        arm.insert(host)
    if not let_go:
        return
    assert arm.gripper is not None
    arm.gripper.release()
    arm.move_linear(_along_tool(arm.tcp_pose(), -0.1))
    arm.move_linear(_shift(arm.tcp_pose(), np.array([0.0, 0.0, 0.1])))
    arm.home()


def place_base(workcell: Workcell, robot: str, tool: str, part: str) -> None:
    """Set the base part into the fixture at its clamp pose and clamp it."""
    grasp = pick(workcell, robot, tool, part)
    arm = workcell.robot(robot)
    at = _compose(workcell.frame(f"mate:{part}"), grasp)
    arm.move_to(_shift(at, np.array([0.0, 0.0, CLEARANCE])))
    arm.move_linear(at)
    assert arm.gripper is not None
    arm.gripper.release()
    arm.move_linear(_shift(at, np.array([0.0, 0.0, CLEARANCE])))
    arm.home()
    workcell.vise.clamp()


def main(workcell: Workcell) -> None:
    """Assemble the whole skateboard truck."""
    ids = _ids(workcell)
    kingpin, plate, hanger, axle = ids["Kingpin"][0], ids["Base"][0], ids["Hanger"][0], ids["Axle"][0]
    place_base(workcell, "robot_left", "kingpin_gripper", kingpin)
    grasp = pick(workcell, "robot_right", "baseplate_gripper", plate)
    mount(workcell, "robot_right", plate, grasp, backoff=0.09)
    grasp = pick(workcell, "robot_left", "all_purpose_gripper", hanger)
    mount(workcell, "robot_left", hanger, grasp, backoff=0.06)
    grasp = pick(workcell, "robot_left", "all_purpose_gripper", axle)  # held near its trailing end
    mount(workcell, "robot_left", axle, grasp, backoff=0.24)
    nut = next(p.id for p in workcell.parts() if p.name == "Nut" and p.host == kingpin)
    grasp = pick(workcell, "robot_right", "ratcheting_gripper", nut)
    mount(workcell, "robot_right", nut, grasp, backoff=0.03, fasten=True)
    wheel_side(workcell, kingpin, axle)


def park(workcell: Workcell, robot: str) -> None:
    """Move ``robot`` out of the other's way: home, then its base turned away from the fixture."""
    arm = workcell.robot(robot)
    arm.home()
    joints = list(arm.joints())
    joints[0] += PARK_TURN
    arm.move_joints(joints)


def wheel_side(workcell: Workcell, kingpin: str, axle: str) -> None:
    """Each wheel onto the axle, its bearing into it, and an axle nut fastened against it.

    robot_left mounts wheels and bearings, robot_right fastens the nuts; the robot not working
    parks, because the outer wheel is reached across the space the other one's home occupies.
    """
    parts = {p.id: p for p in workcell.parts()}
    for wheel in (p for p in parts.values() if p.name == "Wheel"):
        bearing = next(p.id for p in parts.values() if p.name == "Bearing" and p.host == wheel.id)
        nut = next(
            p.id
            for p in parts.values()
            if p.name == "Nut" and p.host == axle and _same_side(workcell, p.id, wheel.id)
        )
        park(workcell, "robot_right")
        mount(
            workcell,
            "robot_left",
            wheel.id,
            pick(workcell, "robot_left", "all_purpose_gripper", wheel.id),
            backoff=0.05,
        )
        mount(
            workcell,
            "robot_left",
            bearing,
            pick(workcell, "robot_left", "all_purpose_gripper", bearing),
            backoff=0.03,
        )
        park(workcell, "robot_left")
        workcell.robot("robot_right").home()
        grasp = pick(workcell, "robot_right", "ratcheting_gripper", nut)
        mount(workcell, "robot_right", nut, grasp, backoff=0.02, fasten=True)
    del kingpin


def _same_side(workcell: Workcell, a: str, b: str) -> bool:
    """True if two parts' mate frames lie on the same side of the kingpin along the axle (y)."""
    base = next(p.id for p in workcell.parts() if p.host is None)
    origin = np.asarray(workcell.frame(f"mate:{base}").position)
    ya = np.asarray(workcell.frame(f"mate:{a}").position) - origin
    yb = np.asarray(workcell.frame(f"mate:{b}").position) - origin
    return bool(ya[1] * yb[1] > 0)
