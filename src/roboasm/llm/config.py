"""Provider defaults: the ``[llm]`` table of the design folder's ``roboasm.toml`` and the user's file.

::

    [llm]
    spec = "anthropic:claude-sonnet-4-5"   # an --llm value
    timeout = 120.0                        # seconds per request to an SDK provider
    retries = 2                            # SDK retries on 429, 5xx and connection errors
    stream = false                         # stream replies (SDK providers)
    max_tokens = 8192                      # reply limit (Anthropic)
    api_key_env = "ANTHROPIC_API_KEY"      # variable holding the key; default: the provider's own

The user's file is ``$XDG_CONFIG_HOME/roboasm/config.toml`` (``~/.config/roboasm/config.toml``
when that is unset). The model is chosen by ``--llm``, else the design folder's file, else the
user's file, else ``builtin``. The other keys are merged key by key in the same order: a value in
the design folder's file overrides the user's, which overrides the defaults below. Either file may
be missing; other tables in them are left to their own readers.
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from roboasm.errors import ConfigError, InputError, valid_names
from roboasm.llm.spec import LlmSpec, parse_spec

__all__ = [
    "BUILTIN_SOURCE",
    "DESIGN_CONFIG",
    "LlmConfig",
    "load_llm_config",
    "resolve_spec",
    "user_config_path",
]

DESIGN_CONFIG = "roboasm.toml"
BUILTIN_SOURCE = "default (builtin)"


class LlmConfig(BaseModel):
    """The ``[llm]`` table; every key is optional."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    spec: str | None = Field(default=None, description="An --llm value.")
    timeout: float = Field(default=120.0, gt=0, description="Seconds per request to an SDK provider.")
    retries: int = Field(default=2, ge=0, description="SDK retries on rate limits, 5xx, connection errors.")
    stream: bool = False
    max_tokens: int = Field(default=8192, gt=0, description="Reply limit (Anthropic).")
    api_key_env: str | None = Field(default=None, min_length=1, description="Default: the provider's own.")


def user_config_path() -> Path:
    """``$XDG_CONFIG_HOME/roboasm/config.toml``, or ``~/.config/roboasm/config.toml``."""
    xdg = os.environ.get("XDG_CONFIG_HOME", "")
    base = Path(xdg) if xdg and Path(xdg).is_absolute() else Path.home() / ".config"
    return base / "roboasm" / "config.toml"


def load_llm_config(path: Path) -> LlmConfig:
    """The ``[llm]`` table of ``path`` (empty when the file or the table is missing)."""
    if not path.is_file():
        return LlmConfig()
    table = _read_toml(path).get("llm", {})
    if not isinstance(table, dict):
        raise ConfigError("[llm] must be a table", str(path))
    try:
        return LlmConfig.model_validate(table)
    except ValidationError as exc:
        raise _config_error(exc, path) from None


def resolve_spec(
    cli_value: str | None, design_dir: Path | None, user_config: Path | None = None
) -> tuple[LlmSpec, LlmConfig, str]:
    """The provider spec, the merged settings and where the spec came from.

    The source is ``"--llm"``, the path of the file that named the spec, or ``"default (builtin)"``.
    """
    files = [
        path
        for path in (design_dir and design_dir / DESIGN_CONFIG, user_config or user_config_path())
        if path
    ]
    configs = [(path, load_llm_config(path)) for path in files]
    merged: dict[str, Any] = {}
    for _, config in reversed(configs):
        merged.update(config.model_dump(exclude_unset=True))
    settings = LlmConfig.model_validate(merged)
    if cli_value is not None:
        return parse_spec(cli_value), settings, "--llm"
    for path, config in configs:
        if config.spec is not None:
            return _file_spec(config.spec, path), settings, str(path)
    return LlmSpec("builtin"), settings, BUILTIN_SOURCE


def _file_spec(text: str, path: Path) -> LlmSpec:
    try:
        return parse_spec(text)
    except InputError as exc:
        raise ConfigError(f"key llm.spec: {exc.what}", str(path), exc.hint) from None


def _read_toml(path: Path) -> dict[str, Any]:
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"malformed TOML: {exc}", str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read the file: {exc}", str(path)) from None


def _config_error(exc: ValidationError, path: Path) -> ConfigError:
    err = exc.errors()[0]
    key = ".".join(str(part) for part in err["loc"])
    if err["type"] == "extra_forbidden":
        return ConfigError(f"unknown key {key!r} in [llm]", str(path), valid_names(LlmConfig.model_fields))
    return ConfigError(f"key llm.{key}: {err['msg']}", str(path))
