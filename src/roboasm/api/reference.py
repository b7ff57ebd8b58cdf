"""The workcell API reference for prompts, generated from the API's signatures and docstrings.

Nothing here is written by hand: change a docstring or a type hint in :mod:`roboasm.api` and the
Script Generation Agent's reference changes with it.
"""

from __future__ import annotations

import functools
import inspect
import json
import types as pytypes
import typing
from typing import Any

import numpy as np
from pydantic import BaseModel

from roboasm.api import commands, errors, types
from roboasm.types import PART_ID_PATTERN, PartId, Pose, part_id

__all__ = ["render_reference", "type_name"]

_ALIASES: tuple[tuple[Any, str], ...] = ((PartId, "PartId"),)
"""Types the reference writes by their name; its header says what each is."""

_PROTOCOLS = (commands.Workcell, commands.Robot, commands.Gripper, commands.Camera, commands.Vise)
_MODELS = (types.PartInfo, types.ToolInfo, types.Detection)
_POSE_METHODS = (
    "identity",
    "from_matrix",
    "from_axis_angle",
    "matrix",
    "rotation_matrix",
    "compose",
    "inverse",
    "apply",
    "rotate",
    "distance_to",
)


def type_name(annotation: Any) -> str:
    """A type as a reader writes it: ``str``, ``PartId``, ``list[PartInfo]``, ``str | None``."""
    for alias, name in _ALIASES:
        if annotation == alias:
            return name
    if isinstance(annotation, str):
        return annotation
    if annotation is None or annotation is type(None):
        return "None"
    if annotation is Ellipsis:
        return "..."
    if annotation is Any:
        return "Any"
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is typing.Annotated:
        return type_name(args[0])
    if origin in (typing.Union, pytypes.UnionType):
        return " | ".join(type_name(a) for a in args)
    if origin is typing.Literal:
        return f"Literal[{', '.join(json.dumps(a) for a in args)}]"
    if origin is np.ndarray:
        dtype = typing.get_args(args[1]) if len(args) > 1 else ()
        return f"NDArray[np.{dtype[0].__name__}]" if dtype and isinstance(dtype[0], type) else "NDArray"
    if origin is not None:
        return f"{type_name(origin)}[{', '.join(type_name(a) for a in args)}]"
    if isinstance(annotation, type):
        return annotation.__name__
    return str(annotation).replace("typing.", "")


def _default(value: Any) -> str:
    return json.dumps(value) if isinstance(value, str) else repr(value)


def _parameter(p: inspect.Parameter) -> str:
    text = p.name if p.annotation is inspect.Parameter.empty else f"{p.name}: {type_name(p.annotation)}"
    return text if p.default is inspect.Parameter.empty else f"{text} = {_default(p.default)}"


def _signature(name: str, member: Any) -> str:
    func = member.fget if isinstance(member, property) else member
    assert callable(func)
    sig = inspect.signature(func, eval_str=True)
    params = [_parameter(p) for p in sig.parameters.values() if p.name not in ("self", "cls")]
    returns = sig.return_annotation
    tail = "" if returns is inspect.Signature.empty else f" -> {type_name(returns)}"
    return (name if isinstance(member, property) else f"{name}({', '.join(params)})") + tail


def _doc(member: Any) -> str:
    func = member.fget if isinstance(member, property) else member
    return " ".join((inspect.getdoc(func) or "").split())


def _protocol(cls: type) -> list[str]:
    lines = [f"class {cls.__name__}:", f"    # {_doc(cls)}"]
    for name, member in vars(cls).items():
        if not name.startswith("_") and (callable(member) or isinstance(member, property)):
            lines += [f"    {_signature(name, member)}", f"        # {_doc(member)}"]
    return lines


def _model(cls: type[BaseModel]) -> list[str]:
    lines = [f"class {cls.__name__}:  # {_doc(cls)}"]
    for name, field in cls.model_fields.items():
        note = f"  # {field.description}" if field.description else ""
        lines.append(f"    {name}: {type_name(field.rebuild_annotation())}{note}")
    return lines


def _pose() -> list[str]:
    """Pose's constructor (from its fields), its attributes and its methods."""
    fields = Pose.model_fields
    example = {"position": "(x, y, z)", "quaternion": "(w, x, y, z)"}
    call = ", ".join(f"{n}={example.get(n, _default(f.default))}" for n, f in fields.items())
    lines = [f"class Pose:  # {_doc(Pose)}", f"    Pose({call})"]
    for name, field in fields.items():
        note = f"  # {field.description}" if field.description else ""
        lines.append(f"    {name}: {type_name(field.rebuild_annotation())} = {_default(field.default)}{note}")
    for n in _POSE_METHODS:
        lines += [f"    {_signature(n, getattr(Pose, n))}", f"        # {_doc(getattr(Pose, n))}"]
    return lines


def _errors() -> list[str]:
    lines = []
    for name in errors.__all__:
        cls = getattr(errors, name)
        if isinstance(cls, type) and name != "MotionException":
            base = cls.__mro__[1].__name__
            lines.append(f"class {name}({base}):  # {_doc(cls)}")
    return [*lines, "MotionException = MotionError  # the paper's name"]


@functools.cache
def render_reference() -> str:
    """The whole reference as Python-like text: commands, data types, Pose, errors (rendered once
    per process: it follows from the code alone)."""
    parts = [
        "# Workcell API reference (from roboasm.api: `from roboasm.api import ...`)",
        f"# {_doc(commands)}",
        f"PartId = str  # a part id: matches {PART_ID_PATTERN}, e.g. {part_id(7)}",
        "",
    ]
    for cls in _PROTOCOLS:
        parts += [*_protocol(cls), ""]
    parts += [*_pose(), ""]
    for model in _MODELS:
        parts += [*_model(model), ""]
    parts += _errors()
    return "\n".join(parts) + "\n"
