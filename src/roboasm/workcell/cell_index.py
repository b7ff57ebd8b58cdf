"""The names behind a compiled cell: which qpos, geoms and objects belong to which robot, tool and part.

:class:`CellIndex` is built once per MuJoCo model: robot bases and tool changers, the qpos
addresses of arms, fingers, vise jaws and free bodies, each geom's *object* (``robot_left/link3``,
``tool/<tool>``, ``part/<id>``, ``table``, ...) and the pairs of parts that touch in the design.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.workcell.layout import Layout

__all__ = ["FIXTURES", "CellIndex"]

Mat = NDArray[np.float64]
FIXTURES = ("table", "rack", "tray", "bin", "vise")
"""The fixed objects of the cell (each one object, whatever its geoms)."""


class CellIndex:
    """Name -> address tables of the compiled model."""

    def __init__(self, model: Any, layout: Layout) -> None:
        import mujoco

        cfg = layout.config

        def jnt(name: str) -> int:
            return int(model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)])

        self.arm_qpos = {
            r.name: np.array([jnt(f"{r.name}/joint{k}") for k in range(1, 7)]) for r in cfg.robots
        }
        self.bases = {r.name: r.base.pose().matrix() for r in cfg.robots}
        self.changer = {r.name: _tz(r.tool_changer_length) for r in cfg.robots}
        self.tool_qpos = {g.name: jnt(f"tool/{g.name}") for g in cfg.grippers}
        self.finger_qpos = {
            g.name: np.array([jnt(f"tool/{g.name}/finger+"), jnt(f"tool/{g.name}/finger-")])
            for g in cfg.grippers
        }
        self.stroke = {g.name: g.stroke for g in cfg.grippers}
        self.tcp = {g.name: g.tcp.pose().matrix() for g in cfg.grippers}
        self.part_qpos = {p.id: jnt(f"part/{p.id}") for p in layout.assembly.parts}
        self.jaw_qpos = np.array([jnt("vise/jaw+"), jnt("vise/jaw-")])
        self.objects, self.geom_object = _objects(model)
        self.geom_objects: list[int] = self.geom_object.tolist()
        """:attr:`geom_object` as a list, for lookups one contact at a time."""
        self.object_id = {name: k for k, name in enumerate(self.objects)}
        self.design_contacts: dict[str, set[str]] = {}
        pairs = {(c.a, c.b) for c in layout.assembly.contacts}
        pairs |= _overlapping_at_design(model, layout, self.part_qpos, self.objects, self.geom_object)
        for a, b in pairs:
            self.design_contacts.setdefault(a, set()).add(b)
            self.design_contacts.setdefault(b, set()).add(a)

    @cached_property
    def robot_geoms(self) -> dict[str, NDArray[np.bool_]]:
        """Per robot, the mask of its own geoms (links and base)."""
        return {robot: self.geoms_of([f"{robot}/"]) for robot in self.bases}

    def geoms_of(self, prefixes: Sequence[str]) -> NDArray[np.bool_]:
        """Mask of the geoms whose object is named ``p`` or starts with ``p`` for any prefix."""
        named = [any(n == p or n.startswith(p) for p in prefixes) for n in self.objects]
        return np.array(named, dtype=bool)[self.geom_object]

    def allowed_matrix(self, pairs: Iterable[frozenset[str]]) -> NDArray[np.bool_]:
        n = len(self.objects)
        allowed = np.eye(n, dtype=bool)
        for pair in pairs:
            ids = [self.object_id[x] for x in pair if x in self.object_id]
            if len(ids) == 2:
                allowed[ids[0], ids[1]] = allowed[ids[1], ids[0]] = True
        return allowed


def _objects(model: Any) -> tuple[list[str], NDArray[np.int64]]:
    """Collision objects: each robot link, each tool, each part, each fixture; geom -> object."""
    import mujoco

    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or "world" for b in range(model.nbody)]
    objects: list[str] = []
    geom_object = np.zeros(model.ngeom, dtype=np.int64)
    for g in range(model.ngeom):
        body = names[int(model.geom_bodyid[g])]
        geom = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
        obj = _object_name(body, geom)
        if obj not in objects:
            objects.append(obj)
        geom_object[g] = objects.index(obj)
    return objects, geom_object


def _object_name(body: str, geom: str) -> str:
    if body == "world":
        return geom.split("/", maxsplit=1)[0] or "world"
    head = body.split("/")
    if head[0] in ("part", "tool"):
        return "/".join(head[:2])
    if head[0] in FIXTURES:
        return head[0]
    return body


def _tz(z: float) -> Mat:
    m = np.eye(4)
    m[2, 3] = z
    return m


def _overlapping_at_design(
    model: Any, layout: Layout, part_qpos: dict[str, int], objects: list[str], geom_object: NDArray[np.int64]
) -> set[tuple[str, str]]:
    """Part pairs whose convex pieces overlap with every part at its design pose.

    Convex pieces approximate the parts (a bore's pieces may reach into the clearance around a
    shank), so two parts designed to fit can overlap there; such pairs may touch like design contacts.
    """
    import mujoco

    data = mujoco.MjData(model)
    quat = np.empty(4)
    for part, adr in part_qpos.items():
        m = layout.part_mate[part].matrix()
        data.qpos[adr : adr + 3] = m[:3, 3]
        mujoco.mju_mat2Quat(quat, m[:3, :3].ravel())
        data.qpos[adr + 3 : adr + 7] = quat
    mujoco.mj_kinematics(model, data)
    mujoco.mj_collision(model, data)
    out = set()
    for k in range(data.ncon):
        a, b = (objects[geom_object[g]] for g in data.contact.geom[k])
        if a != b and a.startswith("part/") and b.startswith("part/") and data.contact.dist[k] < 0:
            out.add((a[5:], b[5:]))
    return out
