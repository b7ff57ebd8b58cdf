"""The provider interface: a list of messages in, one reply with its usage out.

Every provider (the SDK-backed ones, ``replay:``, ``files:``, the built-in planner) implements
:class:`Provider`; failures outside our control become :class:`ProviderError` subclasses.
"""

from __future__ import annotations

import json
from typing import Any, Literal, Protocol

from pydantic import BaseModel, ConfigDict, Field, SerializerFunctionWrapHandler, model_serializer

from roboasm.errors import RoboasmError

__all__ = [
    "Message",
    "Provider",
    "ProviderError",
    "ProviderTimeoutError",
    "ReplayDivergenceError",
    "Reply",
    "Usage",
    "json_or_none",
]


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class Message(_Frozen):
    """One chat message; ``images``: PNG pictures sent with it (base64), for models that can see."""

    role: Literal["system", "user", "assistant"]
    content: str
    images: tuple[str, ...] = ()

    @model_serializer(mode="wrap")
    def _no_empty_images(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """A message without pictures is written as before they existed: role and content (stored
        runs, recordings and histories compare and read back the same)."""
        data: dict[str, Any] = handler(self)
        if not self.images:
            data.pop("images", None)
        return data


class Usage(_Frozen):
    """Tokens of one call and its estimated cost."""

    input_tokens: int = Field(default=0, ge=0)
    output_tokens: int = Field(default=0, ge=0)
    cached_tokens: int = Field(default=0, ge=0)
    cost_usd: float = Field(default=0.0, ge=0)


class Reply(_Frozen):
    """A provider's answer."""

    text: str
    model: str
    usage: Usage = Usage()


class Provider(Protocol):
    """Anything that answers a message list."""

    @property
    def name(self) -> str:
        """``kind:model`` as given by ``--llm``."""
        ...

    def complete(self, messages: list[Message]) -> Reply:
        """The reply to ``messages`` (the whole history, as sent)."""
        ...


class ProviderError(RoboasmError):
    """The provider failed after its retries (timeout, rate limit, connection, server, refusal)."""


class ProviderTimeoutError(ProviderError):
    """No reply within the time allowed."""


class ReplayDivergenceError(ProviderError):
    """A replayed run sent a request that differs from the recording."""


def json_or_none(text: str) -> Any:
    """The JSON value ``text`` holds (a block cut out of a model's reply), or None if it is not JSON."""
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return None
