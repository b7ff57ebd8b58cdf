"""Anthropic's Messages API (``anthropic:MODEL``) through the official SDK, with prompt caching.

The SDK is imported when a provider is made, not at start-up. Timeouts and retries are explicit;
the SDK's failures and the model's refusals become :class:`~roboasm.llm.base.ProviderError`
subclasses naming the provider. System messages go into the ``system`` parameter, one text block
each; user and assistant messages are sent as they are, in order. With ``stream=True`` the reply is
streamed and assembled, its usage taken from the final message.

Prompt caching. A roboasm agent's messages begin with a prefix that every agent of a run shares
(system + task context), followed by that agent's runtime turns. Two cache breakpoints
(``cache_control: {"type": "ephemeral"}``) are placed by one deterministic rule:

1. on the last system block;
2. on the message right before the last user message, when there is one.

On an agent's first call (system, context..., prompt) rule 2 marks the last context message, so
all agents of a run read the shared prefix from the cache. On a later call (..., prompt, reply,
feedback) it marks the previous reply, so the conversation so far is read from the cache and only
the newest feedback is new input. Prefixes below the model's minimum cacheable length are simply
not cached by the API.

Usage: ``input_tokens`` counts all input tokens (uncached + cache reads + cache writes, as OpenAI's
``prompt_tokens`` does), ``cached_tokens`` the cache reads; cache writes are priced at their own
rate and summed in :attr:`AnthropicProvider.cache_write_tokens`.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

from roboasm.llm.base import Message, ProviderError, ProviderTimeoutError, Reply, Usage
from roboasm.llm.pricing import estimate_cost

if TYPE_CHECKING:
    from anthropic.types import Message as WireMessage

__all__ = ["AnthropicProvider", "to_wire"]


class AnthropicProvider:
    """``anthropic:MODEL``; ``base_url`` points at a proxy or a test server."""

    def __init__(
        self,
        model: str,
        *,
        base_url: str | None = None,
        timeout: float = 120.0,
        retries: int = 2,
        api_key_env: str = "ANTHROPIC_API_KEY",
        max_tokens: int = 8192,
        stream: bool = False,
    ) -> None:
        self.model, self.max_tokens, self.stream = model, max_tokens, stream
        self.timeout, self.retries = timeout, retries
        self.cache_write_tokens = 0  # input tokens written to the prompt cache, over all calls
        key = os.environ.get(api_key_env)
        if not key:
            raise ProviderError(f"{self.name}: no API key: set {api_key_env} in the environment")
        import anthropic

        self._anthropic = anthropic
        self._client = anthropic.Anthropic(
            api_key=key, base_url=base_url, timeout=timeout, max_retries=retries
        )

    @property
    def name(self) -> str:
        """The ``--llm`` spec of this provider."""
        return f"anthropic:{self.model}"

    def complete(self, messages: list[Message]) -> Reply:
        """One Messages call; SDK failures and refusals become ProviderError."""
        system, chat = to_wire(messages)
        try:
            reply = self._streamed(system, chat) if self.stream else self._whole(system, chat)
        except self._anthropic.AnthropicError as exc:
            raise self._error(exc) from None
        if reply.stop_reason == "refusal":
            raise ProviderError(_one_line(f"{self.name}: the model refused to answer{_explanation(reply)}"))
        text = "".join(block.text for block in reply.content if block.type == "text")
        return Reply(text=text, model=reply.model or self.model, usage=self._usage(reply))

    def _whole(self, system: Any, chat: Any) -> WireMessage:
        """The reply of one plain (unstreamed) call."""
        return self._client.messages.create(
            model=self.model, max_tokens=self.max_tokens, system=system or self._anthropic.omit, messages=chat
        )

    def _streamed(self, system: Any, chat: Any) -> WireMessage:
        """The final message of a streamed reply (the SDK assembles the text deltas and the usage)."""
        with self._client.messages.stream(
            model=self.model, max_tokens=self.max_tokens, system=system or self._anthropic.omit, messages=chat
        ) as stream:
            return stream.get_final_message()

    def _usage(self, reply: WireMessage) -> Usage:
        """Usage and estimated cost of ``reply``; cache writes are added to :attr:`cache_write_tokens`."""
        read = reply.usage.cache_read_input_tokens or 0
        written = reply.usage.cache_creation_input_tokens or 0
        self.cache_write_tokens += written
        usage = Usage(
            input_tokens=reply.usage.input_tokens + read + written,
            output_tokens=reply.usage.output_tokens,
            cached_tokens=read,
        )
        cost = estimate_cost(reply.model or self.model, usage, cache_write_tokens=written)
        return usage.model_copy(update={"cost_usd": cost})

    def _error(self, exc: Exception) -> ProviderError:
        """The one-line ProviderError for an SDK failure."""
        sdk = self._anthropic
        if isinstance(exc, sdk.APITimeoutError):
            return ProviderTimeoutError(f"{self.name}: timed out after {self.timeout:g} s")
        retried = isinstance(exc, sdk.RateLimitError | sdk.InternalServerError | sdk.APIConnectionError)
        after = f" (after {self.retries} retries)" if retried else ""
        if isinstance(exc, sdk.APIStatusError):
            detail = f"{type(exc).__name__} (HTTP {exc.status_code}): {exc.api_message or exc.message}"
        else:
            detail = f"{type(exc).__name__}: {exc}"
        return ProviderError(_one_line(f"{self.name}: {detail}{after}"))


def to_wire(messages: list[Message]) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The ``system`` blocks and the ``messages`` of a request, with the cache breakpoints set.

    Breakpoints go on the last system block and on the message right before the last user
    message (see the module docstring).
    """
    system: list[dict[str, Any]] = [
        {"type": "text", "text": m.content} for m in messages if m.role == "system"
    ]
    if system:
        system[-1]["cache_control"] = {"type": "ephemeral"}
    chat = [m for m in messages if m.role != "system"]
    users = [k for k, m in enumerate(chat) if m.role == "user"]
    marked = users[-1] - 1 if users else -1
    sent = [_wire_message(m, cached=k == marked) for k, m in enumerate(chat)]
    return system, sent


def _wire_message(message: Message, *, cached: bool) -> dict[str, Any]:
    """A message as the Messages API takes it: its pictures (base64 PNG image blocks) before its
    text, as Anthropic advises; the cache breakpoint on the last block."""
    if not cached and not message.images:
        return {"role": message.role, "content": message.content}
    pictures: list[dict[str, Any]] = [
        {"type": "image", "source": {"type": "base64", "media_type": "image/png", "data": b}}
        for b in message.images
    ]
    blocks = [*pictures, {"type": "text", "text": message.content}]
    if cached:
        blocks[-1]["cache_control"] = {"type": "ephemeral"}
    return {"role": message.role, "content": blocks}


def _explanation(reply: WireMessage) -> str:
    details = getattr(reply, "stop_details", None)
    explanation = getattr(details, "explanation", None)
    return f": {explanation}" if explanation else ""


def _one_line(text: str) -> str:
    return " ".join(text.split())
