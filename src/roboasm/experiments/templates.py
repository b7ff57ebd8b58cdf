"""The experiments' prompts and scripts are template files in ``experiments/prompts/``, rendered strictly."""

from __future__ import annotations

from functools import cache
from importlib import resources
from typing import Any

__all__ = ["render"]


@cache
def _environment() -> Any:
    import jinja2

    folder = resources.files("roboasm.experiments").joinpath("prompts")
    env = jinja2.Environment(
        loader=jinja2.FunctionLoader(lambda name: folder.joinpath(name).read_text(encoding="utf-8")),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        autoescape=False,
    )
    env.filters["py"] = repr
    return env


def render(name: str, **values: Any) -> str:
    """Render template ``name`` with ``values``; an undefined variable raises ``jinja2.UndefinedError``."""
    return str(_environment().get_template(name).render(**values))
