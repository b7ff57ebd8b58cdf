"""From a parsed ``--llm`` spec and the ``[llm]`` settings to a ready provider.

The SDKs (and the built-in planner) are imported only when a provider that needs them is made.
``record=PATH`` wraps any provider in a :class:`~roboasm.llm.replay.Recorder` writing that cassette.
"""

from __future__ import annotations

from pathlib import Path

from roboasm.errors import InputError, valid_names
from roboasm.llm.anthropic_provider import AnthropicProvider
from roboasm.llm.base import Provider
from roboasm.llm.config import LlmConfig
from roboasm.llm.files import FileExchange
from roboasm.llm.openai_provider import OpenAIProvider
from roboasm.llm.replay import Recorder, Replay
from roboasm.llm.spec import KINDS, LlmSpec

__all__ = ["make_provider"]


def make_provider(spec: LlmSpec, config: LlmConfig, *, record: Path | None = None) -> Provider:
    """The provider ``spec`` names, set up from ``config``; recorded to ``record`` when given."""
    provider = _build(spec, config)
    return Recorder(provider, record) if record is not None else provider


def _build(spec: LlmSpec, config: LlmConfig) -> Provider:
    if spec.kind == "builtin":
        return _builtin()
    if spec.kind in ("openai", "openai-compatible"):
        return _openai(spec, config)
    if spec.kind == "anthropic":
        return _anthropic(spec, config)
    if spec.kind == "replay":
        return Replay(Path(spec.model))
    if spec.kind == "files":
        return FileExchange(Path(spec.model))  # a person answers: FileExchange's own (long) timeout
    raise InputError(f"unknown provider kind {spec.kind!r}", "--llm", valid_names(KINDS))


def _builtin() -> Provider:
    from roboasm.planner import BuiltinPlanner  # type: ignore[import-not-found, unused-ignore]

    planner: Provider = BuiltinPlanner()
    return planner


def _openai(spec: LlmSpec, config: LlmConfig) -> Provider:
    return OpenAIProvider(
        spec.model,
        base_url=spec.url or None,
        timeout=config.timeout,
        retries=config.retries,
        api_key_env=config.api_key_env or "OPENAI_API_KEY",
        stream=config.stream,
    )


def _anthropic(spec: LlmSpec, config: LlmConfig) -> Provider:
    return AnthropicProvider(
        spec.model,
        timeout=config.timeout,
        retries=config.retries,
        api_key_env=config.api_key_env or "ANTHROPIC_API_KEY",
        max_tokens=config.max_tokens,
        stream=config.stream,
    )
