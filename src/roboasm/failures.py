"""One shape for every failure: where (stage, line), what (kind, message) and its facts as data.

Every stage (extraction, static checks, the run, verification, plan checks) reports a
:class:`Failure`. Its ``kind`` (``CollisionError``, ``InsertNotDone``...) and ``fields`` (the
colliding bodies, a depth, a distance in mm) are what programs branch on -- the verifier, the
feedback templates, the report, the run store, the rollback rule and the built-in planner; the
``message`` says the same in words for people and models. Rewording a message changes nothing a
program decides.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal, cast

__all__ = ["MAX_FEEDBACK", "Failure", "Stage", "failures_in"]

Stage = Literal["extract", "static", "run", "timeout", "limit", "verify"]
MAX_FEEDBACK = 1200
"""Longest feedback text (characters) sent back to a model."""
_STAGES = ("extract", "static", "run", "timeout", "limit", "verify")
_BLOCK = "```json\n"


@dataclass(frozen=True)
class Failure:
    """Why an attempt failed: ``stage``, ``kind``, ``message``, the script ``line`` and ``fields``."""

    stage: Stage
    kind: str
    message: str
    line: int | None = None
    code: str | None = None
    fields: Mapping[str, Any] = field(default_factory=dict)

    def feedback(self) -> str:
        """The text fed back to the model: the message, the offending line, the facts."""
        head = f"[{self.stage}] {self.kind}: {self.message}"
        where = f"\nline {self.line}: {self.code.strip()}" if self.line is not None and self.code else ""
        facts = ", ".join(f"{k} = {_plain(v)}" for k, v in self.fields.items())
        text = head + where + (f"\nfacts: {facts}" if facts else "")
        return text if len(text) <= MAX_FEEDBACK else text[: MAX_FEEDBACK - 3] + "..."

    def data(self) -> dict[str, Any]:
        """The failure as JSON-able data (what crosses the prompt and the run store)."""
        return {
            "stage": self.stage,
            "kind": self.kind,
            "message": self.message,
            "line": self.line,
            "fields": dict(self.fields),
        }

    def block(self) -> str:
        """The failure as a fenced JSON block ``{"failure": {...}}`` for a prompt (no message: the
        feedback beside it says it in words)."""
        data = {k: v for k, v in self.data().items() if k != "message"}
        return _BLOCK + json.dumps({"failure": data}, sort_keys=True) + "\n```"

    @staticmethod
    def from_data(data: Mapping[str, Any]) -> Failure:
        """Undo :meth:`data`; ValueError if ``data`` is not a failure."""
        stage, kind = data.get("stage"), data.get("kind")
        if stage not in _STAGES or not isinstance(kind, str):
            raise ValueError(f"not a failure: stage {stage!r}, kind {kind!r}")
        line = data.get("line")
        fields = data.get("fields") or {}
        return Failure(
            cast(Stage, stage),
            kind,
            str(data.get("message", "")),
            line if isinstance(line, int) else None,
            fields=dict(fields) if isinstance(fields, Mapping) else {},
        )

    @staticmethod
    def at(
        stage: Stage,
        kind: str,
        message: str,
        source: str,
        line: int | None,
        *,
        fields: Mapping[str, Any] | None = None,
    ) -> Failure:
        """A failure that quotes ``line`` of ``source``."""
        lines = source.splitlines()
        code = lines[line - 1] if line is not None and 1 <= line <= len(lines) else None
        return Failure(stage, kind, message, line, code, dict(fields or {}))


def failures_in(text: str) -> list[Failure]:
    """Every failure block (:meth:`Failure.block`) in ``text``, in order."""
    found: list[Failure] = []
    for chunk in text.split(_BLOCK)[1:]:
        body = chunk.split("\n```", 1)[0]
        try:
            data = json.loads(body)
            found.append(Failure.from_data(data["failure"]))
        except (ValueError, KeyError, TypeError):
            continue
    return found


def _plain(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_plain(v) for v in value) + "]"
    return str(value)
