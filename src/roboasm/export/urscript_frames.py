"""The frames a URScript program's linear motions refer to, so they can be re-taught on the real cell.

A ``movel`` target is ``pose_trans(<frame>_frame, p[...])`` relative to a frame that can be
re-taught on the real cell, declared at the top of each program as its pose in *that robot's*
base frame: ``vise_frame`` (vise top), ``tray_frame`` (tray top; ``bin_frame`` in assorted mode),
``rack_frame``. The frame is the one the command's pose names (``slot:``, ``approach:``, ``mate:``,
``rack:``, ``vise``), else by command (tool changes: rack; insert and fasten: vise), else by the
subtask's target (``slot`` -> tray, ``approach``/``mate``/``vise`` -> vise, ``rack`` -> rack), else the
nearest declared frame within :attr:`UrOptions.frame_radius`, else the robot base (plain ``p[...]``).
"""

from __future__ import annotations

import re

import numpy as np
from numpy.typing import NDArray

from roboasm.api.types import LogEntry
from roboasm.export.urscript_text import pose_literal
from roboasm.records import StepRecord
from roboasm.workcell.layout import Layout

__all__ = ["base_frames", "frame_hint", "linear_target", "nearest_frame", "world_frames"]

Mat = NDArray[np.float64]

_FRAME_KINDS = {"slot": "tray", "approach": "vise", "mate": "vise", "vise": "vise", "rack": "rack"}
_POSE_FRAME = re.compile(r"frame='([^']*)'")


def world_frames(layout: Layout) -> dict[str, Mat]:
    """The re-teachable frames in the world: vise top, tray top (or the bin), rack."""
    cfg = layout.config
    frames = {"vise": layout.vise_top.matrix()}
    if layout.tray_top is not None:
        frames["tray"] = layout.tray_top.matrix()
    if cfg.bin is not None:
        frames["bin"] = cfg.bin.pose.pose().matrix()
    frames["rack"] = cfg.rack.pose.pose().matrix()
    return frames


def base_frames(base_inv: Mat, world: dict[str, Mat]) -> dict[str, Mat]:
    """The ``world`` frames in a robot's base frame (``base_inv``: world -> base)."""
    return {name: base_inv @ m for name, m in world.items()}


def frame_hint(entry: LogEntry, step: StepRecord, by_command: str | None, assorted: bool) -> str | None:
    """The frame a motion refers to: its pose's frame, its command's, its subtask target's."""
    found = _POSE_FRAME.search(entry.args.get("pose", ""))
    for name in (found.group(1) if found else None, by_command, step.subtask.target):
        kind = _FRAME_KINDS.get((name or "").partition(":")[0])
        if kind is not None:
            return "bin" if kind == "tray" and assorted else kind
    return None


def nearest_frame(frames: dict[str, Mat], tcp: Mat, hint: str | None, radius: float) -> str | None:
    """The hinted frame if declared, else the nearest within ``radius``, else None (base)."""
    if hint in frames:
        return hint
    near = [(float(np.linalg.norm(m[:3, 3] - tcp[:3, 3])), name) for name, m in frames.items()]
    inside = [d for d in near if d[0] <= radius]
    return min(inside)[1] if inside else None


def linear_target(frames: dict[str, Mat], frame: str | None, tcp: Mat) -> str:
    """The ``movel`` target of ``tcp``: relative to ``frame``, or a plain pose in the base frame."""
    if frame is None:
        return pose_literal(tcp)
    return f"pose_trans({frame}_frame, {pose_literal(np.linalg.inv(frames[frame]) @ tcp)})"
