"""Relations between parts, for extraction: contacts, joints, holes and shared frames.

A mixin of :class:`roboasm.design.extract._Builder`: it reads the builder's part ids, raw
assembly, reference index and warnings, and returns model objects in the assembly frame.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.design.geometry import CONTACT_TOLERANCE_MM
from roboasm.design.model import Contact, ContactKind, Frame, Hole, Joint, JointKind, Part, SubAssembly
from roboasm.design.raw import RawAssembly
from roboasm.design.sequence import PartIndex
from roboasm.errors import CadError
from roboasm.types import ASSEMBLY_FRAME, Pose

__all__ = ["RelationsMixin", "r3", "rounded"]


_SAME_HOLE_M = CONTACT_TOLERANCE_MM * 1e-3
"""A filed hole is a bore's when axis and diameter agree within the contact tolerance."""


class RelationsMixin:
    """Builds contacts, joints, holes and frames; needs ``ids``, ``raw``, ``index``, ``warnings``."""

    ids: list[str]
    raw: RawAssembly
    cylinders: list[list[Any] | None] | None
    """Per part, cylinders fitted to its mesh (placed in the assembly frame, mm), else None."""
    index: PartIndex
    warnings: list[str]

    # --- contacts and joints --------------------------------------------------------------
    def _contacts(self, shapes: list[Any] | None) -> list[tuple[Contact, tuple[int, int]]]:
        """From the B-rep where there is one (a file's own list is checked against it), else the
        file's list."""
        if shapes is None and self.raw.contacts is not None:
            return [self._raw_contact(c.a, c.b, c.location) for c in self.raw.contacts]
        if shapes is None:
            self.warnings.append("no contacts: the file carries neither contacts nor B-rep geometry")
            return []
        found = self._found_contacts(shapes)
        self._check_file_contacts({frozenset(pair) for _, pair in found})
        return found

    def _check_file_contacts(self, found: set[frozenset[int]]) -> None:
        listed = [self._raw_contact(c.a, c.b, c.location)[1] for c in self.raw.contacts or ()]
        if missed := [pair for pair in listed if frozenset(pair) not in found]:
            names = ", ".join(f"{self._label(i)} - {self._label(j)}" for i, j in missed)
            self.warnings.append(f"contacts the file lists but the B-rep does not show (apart): {names}")

    def _found_contacts(self, shapes: list[Any]) -> list[tuple[Contact, tuple[int, int]]]:
        from roboasm.design.contacts import find_contacts

        out = []
        for hit in find_contacts(shapes):
            kind = ContactKind.INTERPENETRATING if hit.overlap_volume > 0 else ContactKind.TOUCHING
            if kind is ContactKind.INTERPENETRATING:
                self.warnings.append(
                    f"parts {self._label(hit.i)} and {self._label(hit.j)} interpenetrate "
                    f"by {hit.overlap_volume * 1e9:.3f} mm^3"
                )
            contact = Contact(
                a=self.ids[hit.i],
                b=self.ids[hit.j],
                kind=kind,
                distance=rounded(hit.distance, 9),
                location=r3(hit.location),
                overlap_volume=rounded(hit.overlap_volume, 15),
            )
            out.append((contact, (hit.i, hit.j)))
        return out

    def _label(self, k: int) -> str:
        return f"{self.ids[k]} ({self.raw.parts[k].name})"

    def _raw_contact(
        self, a: str, b: str, location: NDArray[np.float64] | None
    ) -> tuple[Contact, tuple[int, int]]:
        i, j = (self.index.resolve(x, self.raw.file) for x in (a, b))
        loc = r3(location) if location is not None else (0.0, 0.0, 0.0)
        return Contact(a=self.ids[i], b=self.ids[j], kind=ContactKind.TOUCHING, distance=0.0, location=loc), (
            i,
            j,
        )

    def _fits(
        self, shapes: list[Any] | None, contacts: Sequence[tuple[Contact, tuple[int, int]]]
    ) -> list[Any]:
        if shapes is None:
            return []
        from roboasm.design.geometry import find_cylinder_fits

        return find_cylinder_fits(shapes, [pair for _, pair in contacts], given=self.cylinders)

    def _joints(self, fits: Sequence[Any], to_asm: NDArray[np.float64]) -> list[Joint]:
        joints = [
            Joint(
                id=f"joint_{k + 1:02d}",
                kind=JointKind.CYLINDRICAL,
                a=self.ids[f.pin],
                b=self.ids[f.bore],
                axis=r3(f.axis),
                origin=r3(f.origin),
                clearance=rounded(f.clearance, 9),
                source="inferred",
            )
            for k, f in enumerate(fits)
        ]
        for rj in self.raw.joints:
            a, b = (self.ids[self.index.resolve(x, self.raw.file)] for x in (rj.a, rj.b))
            axis = r3(to_asm[:3, :3] @ rj.axis) if rj.axis is not None else None
            origin = r3((to_asm @ np.append(rj.origin, 1.0))[:3]) if rj.origin is not None else None
            joints.append(
                Joint(
                    id=f"joint_{len(joints) + 1:02d}",
                    kind=_joint_kind(rj.kind, self.raw.file),
                    a=a,
                    b=b,
                    axis=axis,
                    origin=origin,
                    source="cad",
                    name=rj.name,
                )
            )
        return joints

    def _holes(
        self, shapes: list[Any] | None, fits: Sequence[Any], to_asm: NDArray[np.float64]
    ) -> list[Hole]:
        """Bores found on the B-rep, each with the kind of the file's hole on its axis (Fusion);
        without a B-rep, the holes the file stores."""
        filed = [self._raw_hole(h, to_asm) for h in self.raw.holes or ()]
        if shapes is None:
            return filed
        from roboasm.design.geometry import find_bores

        given = self.cylinders
        holes = [
            self._bore_hole(k, b, fits)
            for k, s in enumerate(shapes)
            for b in find_bores(s, given[k] if given else None)
        ]
        return [_with_kind(h, filed) for h in holes]

    def _raw_hole(self, h: Any, to_asm: NDArray[np.float64]) -> Hole:
        k = self.index.resolve(h.part, self.raw.file)
        origin, direction = (to_asm @ np.append(h.origin, 1.0))[:3], to_asm[:3, :3] @ h.direction
        return Hole(
            part=self.ids[k],
            diameter=rounded(h.diameter, 9),
            depth=None if h.depth is None else rounded(h.depth, 9),
            origin=r3(origin),
            direction=r3(direction),
            kind=h.kind,
            source="cad",
        )

    def _bore_hole(self, k: int, bore: Any, fits: Sequence[Any]) -> Hole:
        filled = [f.pin for f in fits if f.bore == k and _on_axis(f.origin, bore)]
        return Hole(
            part=self.ids[k],
            diameter=rounded(bore.diameter, 9),
            depth=rounded(bore.depth, 9),
            origin=r3(bore.center),
            direction=r3(bore.axis),
            filled_by=self.ids[filled[0]] if filled else None,
        )

    def _frames(self, parts: list[Part], subs: list[SubAssembly]) -> list[Frame]:
        """The assembly frame, each sub-assembly's origin, and origins that parts share."""
        origins = [(ASSEMBLY_FRAME, Pose.identity(ASSEMBLY_FRAME))]
        origins += [(f"origin:{s.id}", s.pose) for s in subs]
        frames = [Frame(name=n, pose=pose, parts=_at_origin(parts, pose)) for n, pose in origins]
        taken = {tuple(round(v, 7) for v in f.pose.position) for f in frames}
        groups: dict[tuple[float, ...], list[str]] = {}
        for p in parts:
            groups.setdefault(tuple(round(v, 7) for v in p.pose.position), []).append(p.id)
        shared = [(pos, ids) for pos, ids in groups.items() if len(ids) > 1 and pos not in taken]
        for k, (pos, ids) in enumerate(sorted(shared, key=lambda item: item[1])):
            pose = Pose(position=(pos[0], pos[1], pos[2]), frame=ASSEMBLY_FRAME)
            frames.append(Frame(name=f"shared_origin_{k + 1:02d}", pose=pose, parts=ids))
        return frames


def _with_kind(hole: Hole, filed: list[Hole]) -> Hole:
    """``hole`` with the CAD kind of a filed hole of its part on its axis and of its size."""
    for f in filed:
        offset = np.subtract(f.origin, hole.origin)
        off_axis = np.linalg.norm(offset - (offset @ hole.direction) * np.asarray(hole.direction))
        if f.part == hole.part and off_axis < _SAME_HOLE_M and abs(f.diameter - hole.diameter) < _SAME_HOLE_M:
            return hole.model_copy(update={"kind": f.kind, "source": "cad"})
    return hole


def _at_origin(parts: list[Part], pose: Pose) -> list[str]:
    return [p.id for p in parts if p.pose.distance_to(pose)[0] < 1e-9]


def _on_axis(point: NDArray[np.float64], bore: Any) -> bool:
    """True if ``point`` (m) lies on the bore's axis within its depth."""
    offset = point - bore.center
    along = float(offset @ bore.axis)
    return bool(np.linalg.norm(offset - along * bore.axis) < 5e-5 and abs(along) <= bore.depth / 2 + 1e-9)


def _joint_kind(kind: str, where: str) -> JointKind:
    try:
        return JointKind(kind.lower())
    except ValueError:
        raise CadError(
            f"unknown joint type {kind!r}", where, f"valid: {', '.join(k.value for k in JointKind)}"
        ) from None


def rounded(x: float, digits: int) -> float:
    """``x`` rounded, with -0.0 made 0.0, for stable JSON."""
    return round(float(x), digits) + 0.0


def r3(v: Any) -> tuple[float, float, float]:
    """A 3-vector as a tuple of floats rounded to 1e-9."""
    return (rounded(v[0], 9), rounded(v[1], 9), rounded(v[2], 9))
