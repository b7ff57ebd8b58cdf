"""The facts about one design in one cell that every agent's prompt states, as plain data.

Built once per run from the assembly information and the workcell configuration (by
``roboasm.pipeline.context``), rendered into the prompts as readable text *and* as one JSON block,
so that a language model and the built-in planner read exactly the same thing. Nothing here
imports the workcell: the agents see these facts, the API reference and the feedback, no more.
"""

from __future__ import annotations

import functools
import json
import re

from pydantic import BaseModel, ConfigDict, Field

from roboasm.types import PartId, Vec3

__all__ = ["FACTS_HEADING", "CellFacts", "FrameFact", "PartFact", "RobotFact", "ToolFact", "facts_from_text"]

Quaternion = tuple[float, float, float, float]

FACTS_HEADING = "## Design and cell facts (JSON)"
"""The heading line directly above the facts' JSON block in a prompt."""

_BLOCK = re.compile(re.escape(FACTS_HEADING) + r"\s*\n```json\n(.*?)\n```", re.DOTALL)


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class PartFact(_Frozen):
    """One part instance as the agents know it."""

    id: PartId
    name: str = Field(description="The CAD name (privacy aliases apply on the wire).")
    description: str = Field(description="General language description, e.g. 'hex nut'.")
    part_class: str
    mass: float = Field(description="kg")
    size: Vec3 = Field(description="Bounding-box extents in the part's frame (m).")
    centre: Vec3 = Field(
        default=(0.0, 0.0, 0.0),
        description="Centre of its bounding box in the part's frame (m). The part's frame is its CAD "
        "product frame: its origin is the CAD model's origin, which need not be the part's middle.",
    )
    host: PartId | None = Field(default=None, description="Part it goes onto or into; None for the base.")
    relation: str = Field(description="base, onto, into or against.")
    insert_axis: Vec3 | None = Field(default=None, description="Insertion direction, assembly frame.")
    threaded: bool = Field(default=False, description="Run down a thread: needs a ratcheting tool.")
    grasp_tools: tuple[str, ...] = Field(
        default=(), description="Tools with a grasp frame for it (``grasp_pose(part, tool)``)."
    )
    bores: tuple[float, ...] = Field(
        default=(), description="Diameters (m) of its round holes, widest first: where an inside grip opens."
    )
    push: float | None = Field(
        default=None,
        description="Pushed home: inserted held to this far (m) short of its seat, let go, pushed on.",
    )


class ToolFact(_Frozen):
    """One gripper or tool in the rack."""

    name: str
    title: str
    description: str
    holds: tuple[str, ...] = Field(description="Part classes it can hold.")
    min_width: float
    max_width: float
    max_mass: float
    stroke: float
    ratcheting: bool = Field(description="Can run nuts and screws down a thread (``fasten()``).")
    grips: str = Field(
        default="outside",
        description="'outside': closes on the part; 'inside': goes closed into a bore and opens against it; "
        "'bit': a driver bit that engages a screw's socket.",
    )
    rack_position: Vec3 | None = Field(default=None, description="Its rack slot in the world (m).")
    rack_side: str | None = Field(
        default=None, description="The robot on whose side of the rack it hangs (nearest base); None: both."
    )
    finger_length: float = Field(default=0.05, description="Fingers reach this far behind the TCP (m).")
    wrist_to_tcp: float = Field(
        default=0.0,
        description="Distance (m) from the arm's wrist centre to this tool's TCP when mounted: what a TCP "
        "target adds to the wrist's reach.",
    )
    finger_size: tuple[float, float] = Field(
        default=(0.01, 0.02),
        description="A finger's thickness along the closing direction (TCP x) and width across (TCP y), m.",
    )


class RobotFact(_Frozen):
    """One robot and the tool mounted on it when the run starts."""

    name: str
    mounted: str | None = None
    camera: str | None = None
    base_position: Vec3 = Field(default=(0.0, 0.0, 0.0), description="Its base in the world (m).")
    base_quaternion: Quaternion = Field(default=(1.0, 0.0, 0.0, 0.0), description="Its base's (w, x, y, z).")
    reach: float = Field(default=0.0, description="Farthest its wrist centre gets from its shoulder (m).")
    shoulder_height: float = Field(default=0.0, description="Its shoulder above its base (m).")
    camera_noise_position: float | None = Field(
        default=None, description="Std. dev. of its camera's detected position, per axis (m)."
    )
    camera_noise_angle_deg: float | None = Field(
        default=None, description="Std. dev. of its camera's detected rotation (degrees)."
    )
    camera_fov_deg: float | None = Field(default=None, description="Its camera's vertical field of view.")


class FrameFact(_Frozen):
    """A named frame (``workcell.frame(name)``) in the world frame at the start of a run."""

    name: str
    position: Vec3 = Field(description="m")
    quaternion: Quaternion = Field(description="(w, x, y, z)")


class CellFacts(_Frozen):
    """Everything an agent is told about the design and the workcell."""

    design: str
    base_part: PartId
    mode: str = Field(description="kitted (parts in known tray slots) or assorted (find them by camera).")
    parts: tuple[PartFact, ...] = Field(description="In assembly-sequence order, base part first.")
    tools: tuple[ToolFact, ...]
    robots: tuple[RobotFact, ...]
    cameras: tuple[str, ...] = ()
    frames: tuple[FrameFact, ...] = Field(
        default=(), description="slot:<part> (kitted mode), vise, rack:<tool>, home:<robot>."
    )

    def part(self, part: str) -> PartFact:
        """The part with id ``part`` (KeyError if unknown)."""
        for fact in self.parts:
            if fact.id == part:
                return fact
        raise KeyError(part)

    def frame(self, name: str) -> FrameFact:
        """The frame called ``name`` (KeyError if the facts do not give it)."""
        for fact in self.frames:
            if fact.name == name:
                return fact
        raise KeyError(name)

    def block(self) -> str:
        """The facts as the JSON block the prompts carry (heading included)."""
        return f"{FACTS_HEADING}\n```json\n{self.model_dump_json(indent=1)}\n```"


def facts_from_text(text: str) -> CellFacts | None:
    """The facts block in ``text`` (a prompt), or None if there is none."""
    match = _BLOCK.search(text)
    return None if match is None else _parsed(match.group(1))


@functools.lru_cache(maxsize=8)
def _parsed(block: str) -> CellFacts:
    """One facts block read (kept: every prompt of a run carries the same block)."""
    return CellFacts.model_validate(json.loads(block))
