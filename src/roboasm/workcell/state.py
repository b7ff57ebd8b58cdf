"""The whole cell state as data: it serialises to JSON and restores exactly.

Part and tool poses are not stored per body but as an attachment tree: every part hangs off a
parent (the world, a tool's TCP, the vise, or its host part once mated) at a fixed relative
pose; mounted tools hang off their robot's flange. Joint values plus this tree decide every
body's pose, so a restore is exact and a rolled-back command leaves no trace.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Literal, cast

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field, field_validator

from roboasm.types import Pose

__all__ = ["Attachment", "CellState", "Detected", "ParentKind", "ToolPlace"]

Mat = NDArray[np.float64]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


ParentKind = Literal["world", "tcp", "vise", "part"]
"""What a part can hang off: the world, a tool's TCP (held), the vise (clamped), its host (mated)."""
_PARENT = re.compile(r"^(world|vise)$|^(tcp|part):[A-Za-z0-9_.\-]+$")


class Attachment(_Model):
    """A part's parent and its pose relative to that parent's frame.

    ``parent`` is ``world``, ``tcp:<tool>``, ``vise`` or ``part:<id>`` (the stored form); read it
    through :attr:`kind` and :attr:`ref`, and make one with :meth:`held`, :meth:`mated`,
    :meth:`clamped` or :meth:`resting`. ``reason`` says why it is there (``start``, ``held``,
    ``placed``, ``mated``, ``clamped``, ``dropped``).
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    parent: str
    pose: Pose
    reason: Literal["start", "held", "placed", "mated", "clamped", "dropped"] = "start"

    @field_validator("parent")
    @classmethod
    def _known_parent(cls, value: str) -> str:
        if not _PARENT.match(value):
            raise ValueError(f"parent {value!r} is not one of world, vise, tcp:<tool>, part:<id>")
        return value

    @property
    def kind(self) -> ParentKind:
        """What the part hangs off."""
        return cast(ParentKind, self.parent.partition(":")[0])  # the validator allows no other

    @property
    def ref(self) -> str | None:
        """The tool (``tcp``) or host part (``part``) it hangs off; None for the world and the vise."""
        return self.parent.partition(":")[2] or None

    def held_by(self, tool: str) -> bool:
        """True if ``tool``'s fingers carry the part."""
        return self.kind == "tcp" and self.ref == tool

    @classmethod
    def held(cls, tool: str, rel: Mat) -> Attachment:
        """Carried by ``tool`` at ``rel`` (the part in the TCP frame)."""
        return cls(parent=f"tcp:{tool}", pose=Pose.from_matrix(rel, frame=f"tcp:{tool}"), reason="held")

    @classmethod
    def mated(cls, host: str, rel: Mat) -> Attachment:
        """Mated to ``host`` at ``rel`` (the part in the host's frame)."""
        return cls(parent=f"part:{host}", pose=Pose.from_matrix(rel, frame=f"part:{host}"), reason="mated")

    @classmethod
    def clamped(cls, rel: Mat) -> Attachment:
        """Clamped in the vise at ``rel`` (the part in the vise's top frame)."""
        return cls(parent="vise", pose=Pose.from_matrix(rel, frame="vise"), reason="clamped")

    @classmethod
    def resting(cls, world: Mat, reason: Literal["start", "placed", "dropped"] = "placed") -> Attachment:
        """Lying free at the world pose ``world``."""
        return cls(parent="world", pose=Pose.from_matrix(world), reason=reason)


class ToolPlace(_Model):
    """Where a tool is: mounted on a robot's flange, or resting at a world pose (its rack slot)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    robot: str | None = None
    pose: Pose | None = None


class Detected(_Model):
    """The last detection of a part: estimated pose and the camera that saw it."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    pose: Pose
    camera: str


class CellState(_Model):
    """Everything that changes while scripts run; everything else is configuration.

    Frozen, and its dicts and lists are never changed in place: every change is a new state
    (``model_copy(update=...)`` with new containers), so a state can be kept as it is for a rollback.
    """

    joints: dict[str, tuple[float, float, float, float, float, float]]
    tools: dict[str, ToolPlace]
    fingers: dict[str, float] = Field(description="Tool -> finger opening (m).")
    parts: dict[str, Attachment]
    vise_clamped: str | None = None
    vise_opening: float = 0.12
    detections: dict[str, Detected] = Field(default_factory=dict)
    dropped: list[str] = Field(default_factory=list)
    gripping: dict[str, str] = Field(
        default_factory=dict, description="Tool -> mated part still between its fingers."
    )
    seed: int = Field(default=0, description="Seeds detection noise (with the command count).")

    def to_json(self) -> str:
        """Serialise (stable key order)."""
        return self.model_dump_json(indent=2) + "\n"

    @classmethod
    def read(cls, path: Path) -> CellState:
        """Read a state file written by :meth:`to_json`."""
        return cls.model_validate_json(path.read_text(encoding="utf-8"))

    def copy_deep(self) -> CellState:
        """An independent copy, dumped and validated again (3x faster than ``deepcopy``); a rollback
        needs none (states are frozen), tests that change one in place do."""
        return CellState.model_validate(self.model_dump())
