"""Prompts are template files in ``agents/prompts/`` rendered strictly: a missing variable is an error."""

from __future__ import annotations

from functools import cache
from importlib import resources
from typing import Any

from roboasm.templating import strict_environment

__all__ = ["render", "template_names"]


@cache
def _environment() -> Any:
    return strict_environment("roboasm.agents", "prompts")


def template_names() -> list[str]:
    """The shipped prompt templates."""
    folder = resources.files("roboasm.agents").joinpath("prompts")
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".j2"))


def render(name: str, **values: Any) -> str:
    """Render template ``name`` with ``values``; an undefined variable raises ``jinja2.UndefinedError``."""
    return str(_environment().get_template(name).render(**values))
