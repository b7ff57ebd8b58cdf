"""Take the script out of a model's reply, and keep every attempt as a module on disk.

The reply should hold one fenced ``python`` block defining ``main(workcell)``. Several blocks are
accepted only when exactly one of them defines ``main``; a reply without fences is accepted only
if all of it is Python that defines ``main``. Anything else is a :class:`Failure` fed back.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from pathlib import Path

from roboasm.failures import Failure

__all__ = ["Extracted", "extract_script", "save_attempt"]

_FENCE = re.compile(r"```[ \t]*([A-Za-z0-9_+-]*)[^\n]*\n(.*?)```", re.S)
_PYTHON = {"", "python", "py", "python3"}


@dataclass(frozen=True)
class Extracted:
    """The script's source, or why none could be taken."""

    source: str | None
    failure: Failure | None = None


def _defines_main(source: str) -> bool:
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return "def main(" in source
    return any(isinstance(n, ast.FunctionDef) and n.name == "main" for n in tree.body)


def extract_script(reply: str) -> Extracted:
    """The one script in ``reply``."""
    blocks = [body for lang, body in _FENCE.findall(reply) if lang.lower() in _PYTHON]
    if not blocks:
        if _defines_main(reply) and "```" not in reply:
            return Extracted(reply.strip() + "\n")
        return Extracted(None, Failure("extract", "NoCode", "the reply holds no ```python code block"))
    if len(blocks) == 1:
        return Extracted(blocks[0])
    with_main = [b for b in blocks if _defines_main(b)]
    if len(with_main) == 1:
        return Extracted(with_main[0])
    what = f"{len(blocks)} code blocks, {len(with_main)} of them define main()"
    return Extracted(
        None,
        Failure("extract", "AmbiguousCode", f"{what}; send exactly one ```python block with main(workcell)"),
    )


def save_attempt(folder: Path, step: str, attempt: int, source: str) -> Path:
    """Write attempt ``attempt`` of ``step``'s script as a module ``<step>_attempt<N>.py``."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{step}_attempt{attempt}.py"
    path.write_text(source, encoding="utf-8")
    return path
