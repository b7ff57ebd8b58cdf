"""The run report: ``report.md`` and a self-contained ``report.html`` from a :class:`RunRecord`.

Both are rendered from one view of the record (plain strings and lists, formatted here) by Jinja2
templates shipped in ``export/templates/`` (StrictUndefined; the HTML one autoescaped, so every text
from the record -- scripts, feedback, descriptions -- is escaped). The HTML embeds its pictures as
``data:`` URIs and carries its CSS inline: one file, no external assets, no JavaScript. The
Markdown links the pictures by their path relative to the report folder.
"""

from __future__ import annotations

import base64
import json
import os
import re
from dataclasses import dataclass
from datetime import datetime
from functools import cache
from pathlib import Path
from typing import Any
from urllib.parse import quote

from roboasm.api.types import LogEntry
from roboasm.llm.pricing import price_of
from roboasm.planner import NOTICE
from roboasm.records import AttemptRecord, RunRecord, StepRecord
from roboasm.templating import strict_environment
from roboasm.types import Subtask

__all__ = [
    "BUILTIN_SENTENCE",
    "HTML_NAME",
    "MARKDOWN_NAME",
    "WALL_KEYS",
    "ReportPaths",
    "report_view",
    "write_report",
]

MARKDOWN_NAME = "report.md"
HTML_NAME = "report.html"
WALL_KEYS = ("wall_seconds", "elapsed_seconds")
"""Keys of ``RunRecord.options`` that may carry the run's wall time (s), first found wins."""

BUILTIN_SENTENCE = (
    f"Written by the {NOTICE}: the plan and every script of this run come from roboasm's "
    "rule-based backend, no language model was used."
)
"""What the report says when ``record.llm == "builtin"``."""

_PNG = b"\x89PNG\r\n\x1a\n"
_INITIAL = "initial"
_CLOSE_UP = "-close"
"""The picture keys :mod:`roboasm.export.pictures` writes (``INITIAL``, step id + ``CLOSE_UP``,
``failure_key``: ``s03-a1``): the report reads them without importing the simulation."""


@dataclass(frozen=True)
class ReportPaths:
    """The files :func:`write_report` wrote."""

    markdown: Path
    html: Path


def write_report(
    record: RunRecord,
    folder: Path,
    pictures: dict[str, Path] | None = None,
    *,
    pictures_error: str = "",
    extra: list[tuple[str, str]] | None = None,
) -> ReportPaths:
    """Write ``report.md`` and ``report.html`` of ``record`` into ``folder``.

    ``pictures`` maps a step id (and ``initial``) to its PNG, as
    :func:`roboasm.export.pictures.render_steps` returns it; None means there are none, and the
    report says so (with ``pictures_error``, e.g. the :class:`PictureError` message, if given).
    ``extra`` rows join the summary (e.g. the estimated cycle time per robot).
    """
    folder.mkdir(parents=True, exist_ok=True)
    view = report_view(record, folder, pictures, pictures_error)
    view["summary"] = [*view["summary"], *(extra or [])]
    paths = ReportPaths(folder / MARKDOWN_NAME, folder / HTML_NAME)
    paths.markdown.write_text(_render(False, "report.md.j2", view), encoding="utf-8")
    paths.html.write_text(_render(True, "report.html.j2", view), encoding="utf-8")
    return paths


def report_view(
    record: RunRecord, folder: Path, pictures: dict[str, Path] | None = None, pictures_error: str = ""
) -> dict[str, Any]:
    """Everything the templates show, as strings and lists (raw text: the templates escape it)."""
    builtin = record.llm == "builtin"
    by_id = {s.subtask.id: s for s in record.steps}
    return {
        "title": f"Run report: {Path(record.design).name or record.design}",
        "record": _header(record),
        "provider": f"builtin — {NOTICE}" if builtin else record.llm,
        "builtin": BUILTIN_SENTENCE if builtin else "",
        "summary": _summary(record),
        "settings": [(k, json.dumps(v, sort_keys=True)) for k, v in sorted(record.options.items())],
        "plan": [_plan_row(s, by_id.get(s.id)) for s in _plan(record)],
        "steps": [_step_view(s, by_id.get(s.id), folder, pictures) for s in _plan(record)],
        "initial": _picture(_INITIAL, folder, pictures, "the cell before the first subtask"),
        "pictures_note": _pictures_note(pictures, pictures_error),
    }


def _header(record: RunRecord) -> dict[str, str]:
    """The record's identifying fields, as text."""
    keys = ("run_id", "design", "task", "llm", "status", "stop_reason", "created", "finished")
    return {k: str(getattr(record, k)) for k in keys}


def _plan(record: RunRecord) -> list[Subtask]:
    """The plan; a record without one lists its steps' subtasks."""
    return record.plan or [s.subtask for s in record.steps]


# --- summary -----------------------------------------------------------------------------------
def _summary(record: RunRecord) -> list[tuple[str, str]]:
    """Label -> value rows: progress, calls, tokens, cost and time."""
    totals = record.totals()
    attempts = [a for s in record.steps for a in s.attempts]
    failed = sum(not a.passed for a in attempts)
    rows = [
        ("Subtasks verified", f"{len(record.verified())} / {len(_plan(record))}"),
        ("Script attempts", f"{len(attempts)} ({failed} failed)"),
        ("Plan attempts", str(record.plan_attempts)),
        ("Model calls", _count(totals["model_calls"])),
        ("Input tokens", _count(totals["input_tokens"])),
        ("Cached input tokens", _count(sum(a.cached_tokens for a in attempts))),
        ("Output tokens", _count(totals["output_tokens"])),
        ("Estimated cost", f"{_usd(totals['cost_usd'])}{_price_note(record, attempts)}"),
        ("Model time", _seconds(totals["model_seconds"])),
        ("Validation time", _seconds(totals["judge_seconds"])),
    ]
    return rows + _wall(record)


def _price_note(record: RunRecord, attempts: list[AttemptRecord]) -> str:
    """Where the cost comes from, naming the models the price table does not know."""
    if record.llm == "builtin":
        return " (the built-in planner costs nothing)"
    models = sorted({a.model for a in attempts if a.model})
    unpriced = [m for m in models if not price_of(m).priced]
    note = " (from list prices"
    return note + (f"; not in the price table, counted as 0: {', '.join(unpriced)})" if unpriced else ")")


def _wall(record: RunRecord) -> list[tuple[str, str]]:
    """The run's wall time from its options, else from its created and finished times (if both are)."""
    for key in WALL_KEYS:
        value = record.options.get(key)
        if isinstance(value, int | float) and not isinstance(value, bool):
            return [("Wall time", _seconds(float(value)))]
    try:
        span = (
            datetime.fromisoformat(record.finished) - datetime.fromisoformat(record.created)
        ).total_seconds()
    except (ValueError, TypeError):
        return []
    return [("Wall time (created to finished)", _seconds(span))] if span >= 0 else []


def _count(value: float) -> str:
    """A count with thousands separators."""
    return f"{int(value):,}"


def _usd(value: float) -> str:
    """US dollars, four decimals."""
    return f"${value:.4f}"


def _seconds(value: float) -> str:
    """Seconds, two decimals."""
    return f"{value:.2f} s"


# --- plan and steps ----------------------------------------------------------------------------
def _status(step: StepRecord | None) -> str:
    """A step's status (``pending`` if the run never got to it), marking scripts put in by hand."""
    if step is None:
        return "pending"
    return f"{step.status} (by hand)" if step.replaced else step.status


def _plan_row(subtask: Subtask, step: StepRecord | None) -> dict[str, str]:
    """One row of the plan table (``-`` for a field the subtask leaves empty)."""
    fields = ("robot", "part", "host", "tool", "target")
    row = {f: str(getattr(subtask, f) or "-") for f in fields}
    return row | {
        "id": subtask.id,
        "behavior": subtask.behavior.value,
        "description": subtask.description,
        "status": _status(step),
        "attempts": str(len(step.attempts) if step else 0),
    }


def _step_view(
    subtask: Subtask, step: StepRecord | None, folder: Path, pictures: dict[str, Path] | None
) -> dict[str, Any]:
    """One subtask's section: its attempts, the verified script, the motion log and the picture."""
    verified = step is not None and step.status == "verified"
    log = step.log if step is not None else []
    return {
        "id": subtask.id,
        "behavior": subtask.behavior.value,
        "description": subtask.description,
        "status": _status(step),
        "attempts": [
            _attempt_view(a, _picture(f"{subtask.id}-a{a.attempt}", folder, pictures, _collided(a)))
            for a in (step.attempts if step else [])
        ],
        "script": step.script if step is not None and step.script else "",
        "log": _log_summary(log),
        "picture": _picture(subtask.id, folder, pictures, f"the cell after {subtask.id}")
        if verified
        else None,
        "close_up": _picture(
            subtask.id + _CLOSE_UP, folder, pictures, f"where {subtask.id} happened, close up"
        )
        if verified
        else None,
        "wants_picture": verified,
    }


def _log_summary(log: list[LogEntry]) -> str:
    """``12 commands (0 errors; planned around obstacles: move_to through 1 via point)``, or ""."""
    if not log:
        return ""
    planned = [f"{e.command} through {len(e.via)} via point{'s' * (len(e.via) > 1)}" for e in log if e.via]
    around = f"; planned around obstacles: {', '.join(planned)}" if planned else ""
    return f"{len(log)} commands ({sum(e.result == 'error' for e in log)} errors{around})"


def _collided(a: AttemptRecord) -> str:
    fields = (a.failure or {}).get("fields") or {}
    return f"attempt {a.attempt}: {fields.get('body_a')} against {fields.get('body_b')}, in magenta"


def _attempt_view(a: AttemptRecord, picture: dict[str, str] | None = None) -> dict[str, Any]:
    """One attempt: its verdict, feedback, tokens, cost and seconds (and its script and the
    picture of its collision if it failed)."""
    return {
        "picture": picture,
        "number": a.attempt,
        "verdict": "passed" if a.passed else f"failed at {a.stage}" + _kind(a),
        "stage": a.stage,
        "passed": a.passed,
        "feedback": a.feedback,
        "model": a.model or "-",
        "tokens": f"{a.input_tokens:,} in ({a.cached_tokens:,} cached), {a.output_tokens:,} out",
        "cost": _usd(a.cost_usd),
        "seconds": f"model {_seconds(a.model_seconds)}, validation {_seconds(a.judge_seconds)}",
        "script": "" if a.passed else a.script or "",
        "created": a.created,
    }


def _kind(a: AttemptRecord) -> str:
    """`` (CollisionError)``: the kind of the attempt's failure, when the record has it as data."""
    kind = (a.failure or {}).get("kind")
    return f" ({kind})" if kind else ""


# --- pictures ----------------------------------------------------------------------------------
def _picture(key: str, folder: Path, pictures: dict[str, Path] | None, alt: str) -> dict[str, str] | None:
    """The picture ``key``: its Markdown link and its ``data:`` URI, or None if there is none."""
    path = None if pictures is None else pictures.get(key)
    if path is None or not path.is_file():
        return None
    data = path.read_bytes()
    if not data.startswith(_PNG):
        return None
    relative = Path(os.path.relpath(path.resolve(), folder.resolve())).as_posix()
    encoded = base64.b64encode(data).decode("ascii")
    return {
        "link": quote(relative),
        "uri": f"data:image/png;base64,{encoded}",
        "alt": alt,
    }


def _pictures_note(pictures: dict[str, Path] | None, error: str) -> str:
    """What the report says when it has no pictures (empty if it has them)."""
    if pictures is not None:
        return ""
    return "Pictures are missing" + (f": {error}" if error else " (they were not rendered).")


# --- templates ---------------------------------------------------------------------------------
@cache
def _environment(html: bool) -> Any:
    """The Jinja2 environment of the shipped templates: strict; autoescaped for HTML."""
    filters = {"md": _md_text, "cell": _md_cell, "fence": _fence}
    return strict_environment(
        "roboasm.export", "templates", filters=filters, autoescape=html, trim_blocks=True, lstrip_blocks=True
    )


def _render(html: bool, name: str, view: dict[str, Any]) -> str:
    """Render template ``name`` with ``view``."""
    return str(_environment(html).get_template(name).render(**view))


def _md_text(text: str) -> str:
    """Inline Markdown text: HTML special characters as entities, so none becomes markup."""
    return str(text).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _md_cell(text: str) -> str:
    """Text in a Markdown table cell: one line, pipes escaped."""
    return " ".join(_md_text(text).split()).replace("|", "\\|")


def _fence(text: str, language: str = "") -> str:
    """``text`` as a fenced block whose fence is longer than any backtick run inside it."""
    runs = [len(m) for m in re.findall(r"`+", text)]
    fence = "`" * max(3, max(runs, default=0) + 1)
    body = text if text.endswith("\n") else text + "\n"
    return f"{fence}{language}\n{body}{fence}"
