"""One way to render the template files shipped as package data: strictly (a missing variable is an error).

Used by the agents' prompts, the built-in planner's scripts, the experiments and the reports.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from importlib import resources
from typing import Any

__all__ = ["strict_environment"]


def strict_environment(
    package: str,
    folder: str,
    *,
    filters: Mapping[str, Callable[..., Any]] | None = None,
    autoescape: bool = False,
    **options: Any,
) -> Any:
    """A Jinja2 environment over ``package``/``folder`` with StrictUndefined and trailing newlines kept."""
    import jinja2

    root = resources.files(package).joinpath(folder)
    env = jinja2.Environment(
        loader=jinja2.FunctionLoader(lambda name: root.joinpath(name).read_text(encoding="utf-8")),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        autoescape=autoescape,
        **options,
    )
    env.filters.update(filters or {})
    return env
