"""The MJCF scene of a workcell: table, robots, tool rack and tools, kit tray, vise, parts.

Built from a :class:`~roboasm.workcell.layout.Layout`. Parts and tools are free bodies (their
poses are set by writing qpos, never as mocap: mocap bodies do not collide with static geoms);
part collision geometry is the design folder's stored convex pieces, one geom per piece.
Fixtures, tools and robots collide and show (group 2); parts collide with their convex pieces
(group 3, hidden in pictures) and show their visual mesh (group 1, ``contype=0``).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence
from importlib import resources

import numpy as np
from numpy.typing import NDArray

from roboasm.types import Pose
from roboasm.workcell.config import CradleConfig, GripperConfig
from roboasm.workcell.layout import Layout

__all__ = ["CLASS_COLOURS", "build_scene_xml", "part_body", "tool_body"]

CLASS_COLOURS = {
    "baseplate": "0.75 0.76 0.78 1",
    "hanger": "0.70 0.72 0.75 1",
    "bolt": "0.80 0.78 0.55 1",
    "axle": "0.55 0.56 0.60 1",
    "wheel": "0.95 0.93 0.85 1",
    "bearing": "0.15 0.15 0.17 1",
    "nut": "0.35 0.36 0.40 1",
}
_DEFAULT_COLOUR = "0.6 0.5 0.4 1"
_FIXTURE = {
    "table": "0.45 0.33 0.22 1",
    "rack": "0.2 0.2 0.22 1",
    "tray": "0.75 0.12 0.10 1",
    "vise": "0.08 0.08 0.09 1",
}
_JAW = (0.02, 0.1, 0.012)


def part_body(part_id: str) -> str:
    """MuJoCo body name of a part."""
    return f"part/{part_id}"


def tool_body(tool: str) -> str:
    """MuJoCo body name of a tool."""
    return f"tool/{tool}"


def _fmt(values: Sequence[float] | NDArray[np.float64]) -> str:
    return " ".join(f"{float(v):.9g}" for v in values)


def _placed(parent: ET.Element, tag: str, pose: Pose, **attrs: str) -> ET.Element:
    return ET.SubElement(parent, tag, {"pos": _fmt(pose.position), "quat": _fmt(pose.quaternion), **attrs})


def _cradle(tray: ET.Element, part: str, cradle: CradleConfig, top: float) -> None:
    """The two rails of a part's V-slot, on the tray top (``top`` above the tray's frame)."""
    length, gap, height = cradle.size
    pose = Pose(position=(0.0, 0.0, top)).compose(cradle.pose.pose())
    w, q = cradle.rail_width, pose.quaternion
    for side, sign in (("a", 1.0), ("b", -1.0)):
        centre = pose.compose(Pose(position=(0.0, sign * (gap + w) / 2, height / 2))).position
        _box(tray, f"tray/cradle/{part}/{side}", centre, (length, w, height), _FIXTURE["tray"], quat=_fmt(q))


def _box(
    parent: ET.Element, name: str, center: Sequence[float], size: Sequence[float], rgba: str, **attrs: str
) -> ET.Element:
    half = [s / 2 for s in size]
    attrib = {
        "name": name,
        "type": "box",
        "pos": _fmt(center),
        "size": _fmt(half),
        "rgba": rgba,
        "group": "2",
    }
    return ET.SubElement(parent, "geom", {**attrib, **attrs})


def build_scene_xml(layout: Layout, with_robots: bool = True) -> str:
    """The whole cell as an MJCF document (a string; mesh paths are absolute)."""
    root = ET.fromstring(resources.files("roboasm.workcell").joinpath("scene_base.xml").read_text())
    asset, world = root.find("asset"), root.find("worldbody")
    assert asset is not None and world is not None
    excludes: list[tuple[str, str]] = []
    _fixtures(world, layout)
    for tool in layout.config.grippers:
        _tool(world, tool, layout.tool_slots[tool.name] if tool.name in layout.tool_slots else Pose())
    for part in layout.assembly.parts:
        _part(world, asset, layout, part.id)
    if with_robots:
        excludes += _robots(world, layout)
    contact = ET.SubElement(root, "contact")
    for a, b in excludes:
        ET.SubElement(contact, "exclude", body1=a, body2=b)
    if not len(contact):
        root.remove(contact)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode")


def _fixtures(world: ET.Element, layout: Layout) -> None:
    cfg = layout.config
    tx, ty, tz = cfg.table.size
    _box(world, "table", (0, 0, -tz / 2), (tx, ty, tz), _FIXTURE["table"])
    _rack(world, layout)
    if cfg.tray is not None:
        tray = _placed(world, "body", cfg.tray.pose.pose(), name="tray")
        sx, sy, sz = cfg.tray.size
        _box(tray, "tray", (0, 0, sz / 2), (sx, sy, sz), _FIXTURE["tray"])
        for part, cradle in cfg.tray.cradles.items():
            _cradle(tray, part, cradle, sz)
    if cfg.bin is not None:
        _bin(world, layout)
    vise = _placed(world, "body", cfg.vise.pose.pose(), name="vise")
    vx, vy, vz = cfg.vise.size
    _vise_body(vise, (vx, vy, vz), cfg.vise.pocket)
    if cfg.vise.riser is not None:
        rx, ry, rz = cfg.vise.riser
        _box(vise, "vise/riser", (0, 0, vz + rz / 2), (rx, ry, rz), _FIXTURE["vise"])
    for side in (-1, 1):
        jaw = ET.SubElement(
            vise,
            "body",
            name=f"vise/jaw{'+' if side > 0 else '-'}",
            pos=_fmt((side * (cfg.vise.jaw_opening + _JAW[0]) / 2, 0, vz + _JAW[2] / 2)),
        )
        ET.SubElement(
            jaw,
            "joint",
            name=f"vise/jaw{'+' if side > 0 else '-'}",
            type="slide",
            axis=_fmt((side, 0, 0)),
            range="-0.1 0.05",
        )
        ET.SubElement(jaw, "inertial", pos="0 0 0", mass="0.5", diaginertia="1e-4 1e-4 1e-4")
        _box(jaw, f"vise/jaw{'+' if side > 0 else '-'}", (0, 0, 0), _JAW, "0.25 0.25 0.28 1")


def _vise_body(
    vise: ET.Element, size: tuple[float, float, float], pocket: tuple[float, float, float] | None
) -> None:
    """The vise block; with a pocket, its top layer is four boxes around a square hole."""
    vx, vy, vz = size
    if pocket is None:
        _box(vise, "vise/base", (0, 0, vz / 2), (vx, vy, vz), _FIXTURE["vise"])
        return
    px, py, depth = pocket
    _box(vise, "vise/base", (0, 0, (vz - depth) / 2), (vx, vy, vz - depth), _FIXTURE["vise"])
    z = vz - depth / 2
    for k, (cx, cy, sx, sy) in enumerate(
        (
            ((vx + px) / 4, 0, (vx - px) / 2, vy),
            (-(vx + px) / 4, 0, (vx - px) / 2, vy),
            (0, (vy + py) / 4, px, (vy - py) / 2),
            (0, -(vy + py) / 4, px, (vy - py) / 2),
        )
    ):
        _box(vise, f"vise/rim{k}", (cx, cy, z), (sx, sy, depth), _FIXTURE["vise"])


def _rack(world: ET.Element, layout: Layout) -> None:
    """A bar behind the slots with a shelf per slot touching the back of the hanging tool's body."""
    rack = _placed(world, "body", layout.config.rack.pose.pose(), name="rack")
    slots = [s.position for s in layout.config.rack.slots.values()]
    xs = [p[0] for p in slots] or [0.0]
    length, mid = max(xs) - min(xs) + 1.2, (max(xs) + min(xs)) / 2  # posts well outside the robots
    back = max(g.body[1] for g in layout.config.grippers) / 2
    _box(rack, "rack/bar", (mid, back + 0.035, -0.06), (length, 0.03, 0.03), _FIXTURE["rack"])
    for k, p in enumerate(slots):
        _box(rack, f"rack/shelf{k}", (p[0], back + 0.01, p[2] - 0.06), (0.06, 0.02, 0.02), _FIXTURE["rack"])
    height = float(layout.config.rack.pose.position[2])
    for k, x in enumerate((mid - length / 2, mid + length / 2)):
        _box(
            rack,
            f"rack/post{k}",
            (x, back + 0.035, -0.06 - (height - 0.06) / 2 - 0.05),
            (0.03, 0.03, height + 0.04),
            _FIXTURE["rack"],
        )


def _bin(world: ET.Element, layout: Layout) -> None:
    cfg = layout.config.bin
    assert cfg is not None
    body = _placed(world, "body", cfg.pose.pose(), name="bin")
    sx, sy, sz = cfg.size
    _box(body, "bin/floor", (0, 0, 0.005), (sx, sy, 0.01), _FIXTURE["tray"])
    for k, (cx, cy, lx, ly) in enumerate(
        ((sx / 2, 0, 0.01, sy), (-sx / 2, 0, 0.01, sy), (0, sy / 2, sx, 0.01), (0, -sy / 2, sx, 0.01))
    ):
        _box(body, f"bin/wall{k}", (cx, cy, sz / 2), (lx, ly, sz), _FIXTURE["tray"])


def _tool(world: ET.Element, tool: GripperConfig, pose: Pose) -> None:
    """A gripper: tool plate at its frame origin, body along +z, two fingers at the TCP."""
    body = _placed(world, "body", pose, name=tool_body(tool.name))
    ET.SubElement(body, "freejoint", name=tool_body(tool.name))
    ET.SubElement(body, "inertial", pos="0 0 0.05", mass="1", diaginertia="0.002 0.002 0.002")
    tcp_z = float(tool.tcp.position[2])
    bx, by, _ = tool.body
    colour = "0.85 0.55 0.10 1" if tool.ratcheting else "0.25 0.45 0.75 1"
    ET.SubElement(
        body,
        "geom",
        name=f"{tool_body(tool.name)}/plate",
        type="cylinder",
        size="0.04 0.006",
        pos="0 0 0.006",
        rgba="0.3 0.3 0.3 1",
        group="2",
    )
    palm = tcp_z - tool.finger_length + 0.005
    _box(
        body,
        f"{tool_body(tool.name)}/body",
        (0, 0, 0.012 + (palm - 0.012) / 2),
        (bx, by, palm - 0.012),
        colour,
    )
    for side in (-1, 1):
        tag = "+" if side > 0 else "-"
        finger = ET.SubElement(
            body,
            "body",
            name=f"{tool_body(tool.name)}/finger{tag}",
            pos=_fmt((side * tool.stroke / 2, 0, tcp_z - tool.finger_length / 2)),
        )
        ET.SubElement(
            finger,
            "joint",
            name=f"{tool_body(tool.name)}/finger{tag}",
            type="slide",
            axis=_fmt((-side, 0, 0)),
            range=f"0 {tool.stroke / 2:.6g}",
        )
        ET.SubElement(finger, "inertial", pos="0 0 0", mass="0.05", diaginertia="1e-5 1e-5 1e-5")
        _box(
            finger,
            f"{tool_body(tool.name)}/finger{tag}",
            (side * tool.finger_size[0] / 2, 0, 0),
            (tool.finger_size[0], tool.finger_size[1], tool.finger_length),
            "0.2 0.2 0.2 1",
        )


def _part(world: ET.Element, asset: ET.Element, layout: Layout, pid: str) -> None:
    part = layout.assembly.part(pid)
    body = _placed(world, "body", layout.part_start.get(pid, Pose()), name=part_body(pid))
    ET.SubElement(body, "freejoint", name=part_body(pid))
    com = np.asarray(part.pose.inverse().apply(part.center_of_mass))
    ET.SubElement(
        body, "inertial", pos=_fmt(com), mass=f"{max(part.mass, 1e-4):.6g}", diaginertia="1e-5 1e-5 1e-5"
    )
    rgba = CLASS_COLOURS.get(part.part_class, _DEFAULT_COLOUR)
    for k, piece in enumerate(part.collision):
        mesh = f"{pid}_c{k}"
        ET.SubElement(asset, "mesh", name=mesh, file=str((layout.folder / piece).resolve()))
        ET.SubElement(
            body, "geom", name=f"{part_body(pid)}/c{k}", type="mesh", mesh=mesh, rgba=rgba, group="3"
        )
    if part.mesh:
        ET.SubElement(asset, "mesh", name=f"{pid}_v", file=str((layout.folder / part.mesh).resolve()))
        ET.SubElement(
            body,
            "geom",
            name=f"{part_body(pid)}/visual",
            type="mesh",
            mesh=f"{pid}_v",
            rgba=rgba,
            group="1",
            contype="0",
            conaffinity="0",
        )


def _robots(world: ET.Element, layout: Layout) -> list[tuple[str, str]]:
    from roboasm.workcell.ur_model import CameraSpec, arm_element, arm_excludes

    excludes = []
    for robot in layout.config.robots:
        cam = robot.camera
        spec = None
        if cam is not None:
            p = cam.pose.pose()
            spec = CameraSpec(cam.name, p.position, p.quaternion, cam.fov_deg)
        world.append(arm_element(robot.name, robot.base.pose().matrix(), camera=spec))
        excludes += arm_excludes(robot.name)
        excludes.append(("world", f"{robot.name}/base"))  # the base stands on the table
    return excludes
