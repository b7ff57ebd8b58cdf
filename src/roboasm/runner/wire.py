"""The messages between the isolated child and the parent: JSON lines over two pipes.

The child asks ``{"ref": R, "get": NAME}`` (a property) or ``{"ref": R, "call": NAME, "args": [...],
"kwargs": {...}}``; the parent answers ``{"ok": VALUE}`` or ``{"error": {"type": T, "message": M}}``.
Values are plain JSON, poses and API models tagged with their type, and remote objects (a robot,
a gripper) as ``{"__ref__": id, "kind": PROTOCOL}``. Nothing the child sends is trusted.
"""

from __future__ import annotations

import json
from typing import Any

from pydantic import BaseModel

from roboasm.api import commands as api_commands
from roboasm.api import types as api_types
from roboasm.types import Pose

__all__ = ["MAX_MESSAGE", "PROTOCOLS", "REPORTED_MESSAGE", "decode", "encode", "from_wire", "to_wire"]

MAX_MESSAGE = 1 << 20
"""Largest message accepted from the child (bytes)."""
REPORTED_MESSAGE = 2000
"""How much of the message of the error that ended ``main`` the child reports (characters)."""

PROTOCOLS: dict[str, type] = {
    "Workcell": api_commands.Workcell,
    "Robot": api_commands.Robot,
    "Gripper": api_commands.Gripper,
    "Camera": api_commands.Camera,
    "Vise": api_commands.Vise,
}
"""The API Protocols a remote object can be, by name; only their public members cross the boundary."""

_MODELS: dict[str, type[BaseModel]] = {
    "Pose": Pose,
    "PartInfo": api_types.PartInfo,
    "ToolInfo": api_types.ToolInfo,
    "Detection": api_types.Detection,
}


def to_wire(value: Any) -> Any:
    """A value as JSON-able data (models tagged by type)."""
    if isinstance(value, BaseModel) and type(value).__name__ in _MODELS:
        return {"__model__": type(value).__name__, "data": value.model_dump(mode="json")}
    if isinstance(value, list | tuple):
        return [to_wire(v) for v in value]
    if isinstance(value, dict):
        return {str(k): to_wire(v) for k, v in value.items()}
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return value.tolist()
    raise TypeError(f"cannot send a {type(value).__name__} across the sandbox boundary")


def from_wire(value: Any) -> Any:
    """Undo :func:`to_wire` (remote references are left for the caller)."""
    if isinstance(value, dict) and "__model__" in value:
        model = _MODELS.get(str(value["__model__"]))
        if model is None:
            raise ValueError(f"unknown model {value['__model__']!r}")
        return model.model_validate(value["data"])
    if isinstance(value, list):
        return [from_wire(v) for v in value]
    if isinstance(value, dict):
        return {k: from_wire(v) for k, v in value.items()}
    return value


def encode(message: dict[str, Any]) -> bytes:
    """One message as a JSON line."""
    return json.dumps(message, separators=(",", ":")).encode() + b"\n"


def decode(line: bytes) -> dict[str, Any]:
    """One JSON line as a message; ValueError if it is not one."""
    if len(line) > MAX_MESSAGE:
        raise ValueError("message too large")
    data = json.loads(line)
    if not isinstance(data, dict):
        raise ValueError("a message must be a JSON object")
    return data
