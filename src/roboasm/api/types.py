"""Plain-data types a generated script sees: what the workcell tells it and what it records.

Poses are :class:`roboasm.types.Pose` (metres, unit quaternion w, x, y, z, a named frame).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from roboasm.types import PartId, Pose

__all__ = ["Detection", "Joints", "LogEntry", "PartInfo", "ToolInfo", "Via"]

Joints = tuple[float, float, float, float, float, float]
"""Six joint angles in radians: base, shoulder, elbow, wrist 1, wrist 2, wrist 3."""


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class PartInfo(_Frozen):
    """A part of the design as the workcell knows it (read-only)."""

    id: PartId
    name: str = Field(description="Public name: the description, or an alias; never a secret CAD name.")
    part_class: str
    mass: float = Field(description="kg")
    size: tuple[float, float, float] = Field(description="Bounding-box extents (m) in the part frame.")
    centre: tuple[float, float, float] = Field(
        default=(0.0, 0.0, 0.0),
        description="Bounding-box centre (m) in the part frame (the CAD origin need not be its middle).",
    )
    host: PartId | None = Field(default=None, description="Part it goes onto or into.")
    insert_axis: tuple[float, float, float] | None = Field(
        default=None,
        description="Unit insertion direction in the assembly frame, which moves with the base part: "
        'in the world, workcell.frame("assembly").rotate(insert_axis).',
    )
    push: float | None = Field(
        default=None,
        description="Pushed home: it sits flush in its host, where fingers cannot hold it. Held by its "
        "grasp, it goes in to this far (m) short of its seat (insert(host, stop_short=push)); then "
        "release(), back away along TCP z, close() and push(part, host). None: inserted held.",
    )


class ToolInfo(_Frozen):
    """A gripper or tool: what it is for, and where it is now."""

    name: str
    description: str
    holds: list[str] = Field(description="Part classes it can hold.")
    mounted_on: str | None = Field(default=None, description="Robot it is mounted on, or None (in the rack).")
    stroke: float = Field(description="Finger opening (m).")
    ratcheting: bool = Field(
        description="True if it ratchets: it runs nuts and screws down a thread (fasten())."
    )
    grips: str = Field(
        default="outside",
        description="'outside': grasp() closes the fingers on the part; 'inside': the fingers go closed "
        "into a bore of the part (close() them first) and grasp() opens them against it; 'bit': a driver "
        "bit, no fingers (open() and close() raise ToolError), grasp() engages the screw it stands on.",
    )


class Detection(_Frozen):
    """A camera's estimate of a part's pose (with the camera's noise), in the world frame."""

    part: PartId
    pose: Pose
    camera: str
    confidence: float = Field(ge=0, le=1)


class Via(_Frozen):
    """A corner of a planned joint path: the joints there and the blend radius (m) checked free."""

    joints: tuple[float, ...]
    blend: float = Field(default=0.0, ge=0, description="0: the arm stops at the via point.")


class LogEntry(_Frozen):
    """One command in the motion log: verification, reports and export read it."""

    index: int
    robot: str | None
    command: str
    args: dict[str, str] = Field(default_factory=dict)
    joint_path: list[tuple[float, ...]] = Field(default_factory=list, description="Waypoints actually run.")
    via: list[Via] = Field(
        default_factory=list,
        description="The corners of a planned joint move (around an obstacle), in order; empty when the "
        "move was one straight joint (or TCP) line.",
    )
    result: Literal["ok", "error"]
    error: str | None = None
    effects: dict[str, str] = Field(
        default_factory=dict,
        description="What the command did to parts: grasped, released (and rest: mated, placed or "
        "dropped), seated.",
    )
