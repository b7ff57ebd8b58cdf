"""The options of the URScript export: speeds, blending, IO lines, tool masses and device calls.

:class:`UrOptions` says how the programs move (``movej``/``movel`` speeds and accelerations, the
blend radius), signal (the two handshake lines, the settle time after each IO action) and call the
cell's devices: gripper, tool changer, ratchet and vise actions are URScript templates
(:data:`DEFAULT_CALLS`, overridable one by one). :class:`ExportError` is the error of a run that
cannot be exported or a program that cannot be sent.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from roboasm.errors import InputError, valid_names

__all__ = ["DEFAULT_CALLS", "ExportError", "UrOptions"]

DEFAULT_CALLS: dict[str, str] = {
    "open": "set_tool_digital_out(0, False)",
    "close": "set_tool_digital_out(0, True)",
    "grasp": "set_tool_digital_out(0, True)",
    "release": "set_tool_digital_out(0, False)",
    "tool_lock": "set_standard_digital_out(4, True)",
    "tool_unlock": "set_standard_digital_out(4, False)",
    "fasten_start": "set_standard_digital_out(5, True)",
    "fasten_stop": "set_standard_digital_out(5, False)",
    "clamp": "set_standard_digital_out(6, True)",
    "unclamp": "set_standard_digital_out(6, False)",
    "detect": "",
}
"""URScript for each action (several lines allowed; empty: a comment only). Placeholders:
``{robot}``, ``{tool}``, ``{part}``, ``{camera}``, ``{width}`` (m) and ``{width_mm}``."""

_PLACEHOLDERS: dict[str, Any] = {
    "robot": "",
    "tool": "",
    "part": "",
    "camera": "",
    "width": 0.0,
    "width_mm": 0.0,
}


class ExportError(InputError):
    """A run cannot be exported, or a program cannot be sent: one line, what, where, what would do."""


class UrOptions(BaseModel):
    """How the programs move, signal and call the cell's devices."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    joint_speed: float = Field(default=1.05, gt=0, description="movej speed (rad/s).")
    joint_accel: float = Field(default=1.4, gt=0, description="movej acceleration (rad/s^2).")
    linear_speed: float = Field(default=0.25, gt=0, description="movel speed (m/s).")
    linear_accel: float = Field(default=1.2, gt=0, description="movel acceleration (m/s^2).")
    contact_speed: float = Field(
        default=0.02, gt=0, description="movel speed (m/s) of insert, fasten and rack-slot slides."
    )
    blend_radius: float = Field(
        default=0.0, ge=0, description="r (m) of a motion followed directly by another motion; else 0."
    )
    settle_seconds: float = Field(default=0.3, ge=0, description="sleep() after each IO action.")
    calls: dict[str, str] = Field(default_factory=lambda: dict(DEFAULT_CALLS))
    handoff_io: int = Field(default=0, ge=0, le=7, description="Standard DO/DI of the handoff request.")
    ack_io: int = Field(default=1, ge=0, le=7, description="Standard DO/DI of the acknowledge.")
    tool_masses: dict[str, float] = Field(default_factory=dict, description="Gripper -> mass (kg).")
    default_tool_mass: float = Field(default=1.0, ge=0, description="Mass (kg) of a gripper not listed.")
    frame_radius: float = Field(default=0.35, gt=0, description="Nearest-frame fallback radius (m).")
    start_move: bool = Field(default=True, description="movej to the run's start joints at the first turn.")

    @field_validator("calls", mode="before")
    @classmethod
    def _merge_calls(cls, value: Any) -> dict[str, str]:
        given = dict(value or {})
        unknown = sorted(set(given) - set(DEFAULT_CALLS))
        if unknown:
            raise ValueError(f"unknown call {unknown[0]!r} ({valid_names(DEFAULT_CALLS)})")
        merged = DEFAULT_CALLS | {str(k): str(v) for k, v in given.items()}
        for key, template in merged.items():
            _check_template(key, template)
        return merged

    @model_validator(mode="after")
    def _two_lines(self) -> UrOptions:
        if self.handoff_io == self.ack_io:
            raise ValueError("handoff_io and ack_io must be two different digital lines")
        return self

    def render_call(self, key: str, **values: Any) -> list[str]:
        """The URScript lines of action ``key`` with ``values`` filled in."""
        return [ln for ln in self.calls[key].format(**(_PLACEHOLDERS | values)).splitlines() if ln.strip()]

    def tool_mass(self, tool: str) -> float:
        """The mass (kg) of gripper ``tool``."""
        return self.tool_masses.get(tool, self.default_tool_mass)


def _check_template(key: str, template: str) -> None:
    """ValueError unless ``template`` formats with the known placeholders."""
    try:
        template.format(**_PLACEHOLDERS)
    except (KeyError, IndexError, ValueError) as exc:
        raise ValueError(
            f"call {key!r}: bad placeholder {exc} (valid: {', '.join(sorted(_PLACEHOLDERS))})"
        ) from None
