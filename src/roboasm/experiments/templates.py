"""The experiments' prompts and scripts are template files in ``experiments/prompts/``, rendered strictly."""

from __future__ import annotations

from functools import cache
from typing import Any

from roboasm.templating import strict_environment

__all__ = ["render"]


@cache
def _environment() -> Any:
    return strict_environment("roboasm.experiments", "prompts", filters={"py": repr})


def render(name: str, **values: Any) -> str:
    """Render template ``name`` with ``values``; an undefined variable raises ``jinja2.UndefinedError``."""
    return str(_environment().get_template(name).render(**values))
