"""Joints, as-built joints, contacts and holes of a Fusion 360 Gallery assembly JSON file.

Plain functions over the reading state of :mod:`roboasm.design.fusion_reader`, which passes itself
in once its parts are built (anything with the members of :class:`ReaderLike` will do). They turn
the file's occurrence/body references into part paths.

* Joint geometry (``origin``, ``*_axis_vector``, ``axis_line``) and contact ``point_on_entity``
  describe the assembled design and are taken as root-frame values.
* Hole ``origin`` and ``direction`` are in body coordinates: a hole is placed on every instance of
  its body.
"""

from __future__ import annotations

import re
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from roboasm.design.raw import RawContact, RawHole, RawJoint, RawPart
from roboasm.errors import CadError, valid_names

__all__ = ["ReaderLike", "read_contacts", "read_holes", "read_joints"]

_Vec = NDArray[np.float64]
_Frame = tuple[dict[str, Any], str]  # a JSON object carrying a joint frame, and its key path
_KINDS = ("rigid", "revolute", "slider", "cylindrical", "pin_slot", "planar", "ball")
_MOTION_AXIS = dict.fromkeys(("revolute", "cylindrical", "pin_slot"), "rotation_axis") | {
    "slider": "slide_direction",
    "planar": "normal_direction",
}
# Fusion JointDirections name axes of the joint frame: primary is Z, secondary X, third Y.
_DIRECTIONS = {
    "X": ("secondary_axis_vector",),
    "Y": ("tertiary_axis_vector", "third_axis_vector"),
    "Z": ("primary_axis_vector",),
}


class ReaderLike(Protocol):
    """What the relation builders need of the reader: its tables, part indexes and value checks."""

    data: dict[str, Any]
    bodies: dict[str, Any]
    scale: float
    warnings: list[str]
    index: dict[tuple[str | None, str], str]
    by_body: dict[str, list[RawPart]]
    first: dict[str, str]

    def fail(self, what: str, hint: str | None = None) -> CadError:
        """A CadError about the file, to raise."""

    def obj(self, value: Any, key: str) -> dict[str, Any]:
        """``value`` as a JSON object ({} for null/absent); anything else is a CadError."""

    def array(self, value: Any, key: str, noun: str = "an array") -> list[Any] | None:
        """``value`` as a JSON array (None for null/absent); anything else is a CadError."""

    def num(self, value: Any, key: str) -> float:
        """``value`` as a finite float; anything else is a CadError naming ``key``."""

    def vec(self, value: Any, key: str, scale: float = 1.0) -> _Vec:
        """A point/vector ``{x, y, z}`` (or ``[x, y, z]``) times ``scale``."""

    def unit_vec(self, value: Any, key: str) -> _Vec:
        """A direction normalised to length 1; a zero vector is a CadError."""

    def text(self, value: Any) -> str | None:
        """A non-empty string (integers accepted), else None."""

    def occurrence(self, occ_id: Any, key: str) -> dict[str, Any]:
        """The occurrence ``occ_id``; a CadError naming ``key`` if there is none."""


def read_joints(reader: ReaderLike) -> list[RawJoint]:
    """Joints from ``joints`` then ``as_built_joints``."""
    joints: list[RawJoint] = []
    for section in ("joints", "as_built_joints"):
        for joint_id, raw in reader.obj(reader.data.get(section), section).items():
            key = f"{section}.{joint_id}"
            joint = _joint(reader, reader.obj(raw, key), key)
            joints += [joint] if joint is not None else []
    return joints


def _joint(reader: ReaderLike, joint: dict[str, Any], key: str) -> RawJoint | None:
    """One joint between two part paths, or None (and a warning) if a side has no part."""
    name = reader.text(joint.get("name")) or key.rsplit(".", 1)[-1]
    kind, motion = _kind(reader, joint, key)
    a, b = _side(reader, joint, "one", key), _side(reader, joint, "two", key)
    if a is None or b is None or a == b:
        reader.warnings.append(f"{key} ({name}): skipped, not between two visible parts")
        return None
    frame = _joint_frame(reader, joint, key)
    origin = _origin(reader, frame)
    return RawJoint(name, kind, a, b, _axis(reader, kind, (motion, f"{key}.joint_motion"), frame), origin)


def _kind(reader: ReaderLike, joint: dict[str, Any], key: str) -> tuple[str, dict[str, Any]]:
    """Lower-snake joint kind from ``joint_motion.joint_type``, and the motion object."""
    motion = reader.obj(joint.get("joint_motion"), f"{key}.joint_motion")
    raw = motion.get("joint_type", joint.get("joint_type"))
    if raw is None:
        reader.warnings.append(f"{key}: no joint_motion.joint_type; taken as rigid")
        return "rigid", motion
    text = str(raw).removesuffix("JointType").replace("-", "_").replace(" ", "_")
    kind = re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "_", text).lower()
    if kind not in _KINDS:
        what = f"{key}.joint_motion.joint_type {raw!r} is not a known joint type"
        raise reader.fail(what, valid_names(_KINDS))
    return kind, motion


def _side(reader: ReaderLike, joint: dict[str, Any], n: str, key: str) -> str | None:
    """Part of side ``n``: the entity's body in ``occurrence_<n>``, else its first part."""
    occ, entity = joint.get(f"occurrence_{n}"), _side_entity(reader, joint, n, key)
    if occ is None:
        part = _entity_part(reader, entity, f"{key}.geometry_or_origin_{n}.entity_one")
        return part if part is not None or entity.get("body") else _parent_part(reader, joint, key)
    reader.occurrence(occ, f"{key}.occurrence_{n}")
    body = entity.get("body")
    for holder in (entity.get("occurrence"), occ):
        if isinstance(body, str) and (holder, body) in reader.index:
            return reader.index[(holder, body)]
    return reader.first.get(occ)


def _side_entity(reader: ReaderLike, joint: dict[str, Any], n: str, key: str) -> dict[str, Any]:
    """``entity_one`` of ``geometry_or_origin_<n>``, else of an as-built geometry on side n."""
    geom = reader.obj(joint.get(f"geometry_or_origin_{n}"), f"{key}.geometry_or_origin_{n}")
    entity = reader.obj(geom.get("entity_one"), f"{key}.geometry_or_origin_{n}.entity_one")
    if entity or "joint_geometry" not in joint:
        return entity
    shared = reader.obj(joint["joint_geometry"], f"{key}.joint_geometry")
    entity = reader.obj(shared.get("entity_one"), f"{key}.joint_geometry.entity_one")
    return entity if entity.get("occurrence") == joint.get(f"occurrence_{n}") else {}


def _joint_frame(reader: ReaderLike, joint: dict[str, Any], key: str) -> _Frame:
    """The geometry carrying the joint frame: side one, as-built, then side two."""
    for name in ("geometry_or_origin_one", "joint_geometry", "geometry_or_origin_two"):
        geom = reader.obj(joint.get(name), f"{key}.{name}")
        if any(k in geom for k in ("origin", "axis_line", "primary_axis_vector")):
            return geom, f"{key}.{name}"
    return {}, key


def _axis_line(reader: ReaderLike, frame: _Frame) -> _Frame:
    """The frame's ``axis_line`` object ({} if absent), and its key path."""
    geom, gkey = frame
    return reader.obj(geom.get("axis_line"), f"{gkey}.axis_line"), f"{gkey}.axis_line"


def _origin(reader: ReaderLike, frame: _Frame) -> _Vec | None:
    """Joint origin (m): the frame's ``origin``, else its axis line's; None if neither."""
    line = _axis_line(reader, frame)
    found = _pick(*frame, ("origin",)) or _pick(*line, ("origin",))
    return None if found is None else reader.vec(*found, scale=reader.scale)


def _axis(reader: ReaderLike, kind: str, motion: _Frame, frame: _Frame) -> _Vec | None:
    """Unit motion axis of a moving joint: the motion's vector, the named frame axis, the axis line."""
    name_axis = _MOTION_AXIS.get(kind)
    if name_axis is None:
        return None
    letter = str(motion[0].get(name_axis) or "ZAxisJointDirection")[:1].upper()
    found = (
        _pick(*motion, (f"{name_axis}_vector",))
        or _pick(*frame, _DIRECTIONS.get(letter, ()))
        or _pick(*_axis_line(reader, frame), ("direction",))
    )
    return None if found is None else reader.unit_vec(*found)


def read_contacts(reader: ReaderLike) -> list[RawContact] | None:
    """Contacts between part paths, one per part pair; None if the file has no ``contacts``."""
    raw = reader.array(reader.data.get("contacts"), "contacts")
    if raw is None:
        return None
    found: dict[frozenset[str], RawContact] = {}
    for i, item in enumerate(raw):
        contact = _contact(reader, reader.obj(item, f"contacts[{i}]"), f"contacts[{i}]")
        if contact is not None:
            found.setdefault(frozenset((contact.a, contact.b)), contact)
    return list(found.values())


def _contact(reader: ReaderLike, contact: dict[str, Any], key: str) -> RawContact | None:
    """One contact at entity one's ``point_on_entity``; None (and a warning) if a side has no part."""
    ka, kb = f"{key}.entity_one", f"{key}.entity_two"
    one, two = reader.obj(contact.get("entity_one"), ka), reader.obj(contact.get("entity_two"), kb)
    a, b = _entity_part(reader, one, ka), _entity_part(reader, two, kb)
    if a is None or b is None or a == b:
        reader.warnings.append(f"{key}: skipped, not between two visible parts")
        return None
    point = one.get("point_on_entity")
    loc = None if point is None else reader.vec(point, f"{ka}.point_on_entity", reader.scale)
    return RawContact(a, b, loc)


def read_holes(reader: ReaderLike) -> list[RawHole] | None:
    """Holes (origin and direction in body coordinates) for every instance of their body."""
    holes = reader.array(reader.data.get("holes"), "holes", "a list")
    if holes is None:
        return None
    return [h for k, hole in enumerate(holes) for h in _hole(reader, hole, f"holes[{k}]")]


def _hole(reader: ReaderLike, value: Any, key: str) -> list[RawHole]:
    """One hole of the file, placed in the root frame on each instance of its body."""
    hole = reader.obj(value, key)
    body_id = str(hole.get("body"))
    if body_id not in reader.bodies:
        raise reader.fail(f"{key}.body refers to unknown body {body_id!r}", valid_names(reader.bodies))
    diameter = reader.num(hole.get("diameter"), f"{key}.diameter") * reader.scale
    length = hole.get("length")
    depth = None if length is None else reader.num(length, f"{key}.length") * reader.scale
    origin = reader.vec(hole.get("origin"), f"{key}.origin", reader.scale)
    direction = reader.unit_vec(hole.get("direction"), f"{key}.direction")
    kind = reader.text(hole.get("type")) or "hole"
    return [
        RawHole(p.path, diameter, depth, _apply(p.placement, origin), p.placement[:3, :3] @ direction, kind)
        for p in reader.by_body.get(body_id, [])
    ]


def _entity_part(reader: ReaderLike, entity: dict[str, Any], key: str) -> str | None:
    """Part path of a B-Rep entity ``{body, occurrence?}``; None if absent or hidden."""
    occ, body = entity.get("occurrence"), entity.get("body")
    if occ is not None:
        reader.occurrence(occ, f"{key}.occurrence")
    if body is None:
        return None
    if not isinstance(body, str) or (reader.bodies and body not in reader.bodies):
        raise reader.fail(f"{key}.body refers to unknown body {body!r}", valid_names(reader.bodies))
    return reader.index.get((occ, body))


def _parent_part(reader: ReaderLike, joint: dict[str, Any], key: str) -> str | None:
    """A side with neither occurrence nor entity (the Fusion API's ``occurrenceTwo`` is null for a
    joint to the root component): the first visible body of ``parent_component``, the root's where
    it names the root, else that of the one occurrence of that component; None if there is none."""
    comp = joint.get("parent_component")
    root = reader.obj(reader.data.get("root"), "root")
    if comp is None or comp == root.get("component"):
        bodies = root.get("bodies")
        ids = list(bodies) if isinstance(bodies, (dict, list)) else []
        return next((reader.index[(None, b)] for b in ids if (None, b) in reader.index), None)
    occurrences = reader.obj(reader.data.get("occurrences"), "occurrences")
    owners = [o for o, v in occurrences.items() if isinstance(v, dict) and v.get("component") == comp]
    if len(owners) != 1:
        reader.warnings.append(f"{key}.parent_component {comp!r}: {len(owners)} occurrences, not one")
        return None
    return reader.first.get(owners[0])


def _apply(m: _Vec, point: _Vec) -> _Vec:
    """``point`` moved by the 4x4 placement ``m``."""
    return np.asarray(m[:3, :3] @ point + m[:3, 3], dtype=float)


def _pick(holder: dict[str, Any], key: str, names: tuple[str, ...]) -> tuple[Any, str] | None:
    """The first present value among ``names``, with its key path."""
    return next(((holder[n], f"{key}.{n}") for n in names if holder.get(n) is not None), None)
