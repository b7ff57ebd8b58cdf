"""Output for the experiments: Markdown tables for printing, CSV and JSON files for keeping."""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["markdown_table", "percent", "provider_label", "write_csv", "write_json"]


def percent(count: int, total: int) -> float:
    """``count`` of ``total`` in percent, rounded to one decimal (0 when ``total`` is 0)."""
    return round(100.0 * count / total, 1) if total else 0.0


def _cell(value: object) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    return str(value).replace("|", "\\|")


def markdown_table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> list[str]:
    """A Markdown table, one line per element."""
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    return lines + ["| " + " | ".join(_cell(v) for v in row) + " |" for row in rows]


def provider_label(name: str) -> str:
    """How a provider is named in a result; the built-in planner says what it is."""
    if name != "builtin":
        return name
    from roboasm.planner.provider import NOTICE

    return f"builtin: {NOTICE}"


def write_csv(path: Path, headers: Sequence[str], rows: Sequence[Sequence[object]]) -> Path:
    """Write a CSV file with a header row; returns ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(headers)
        writer.writerows(rows)
    return path


def write_json(path: Path, data: Any) -> Path:
    """Write ``data`` as indented JSON; returns ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    return path
