"""OpenAI and any OpenAI-compatible server (Ollama, vLLM, llama.cpp) through the official SDK.

The SDK is imported here, not at start-up. Timeouts and retries are explicit; the SDK's failures
and the model's refusals become :class:`~roboasm.llm.base.ProviderError` subclasses; usage (with
cached prompt tokens) and its estimated cost are recorded for every call. With ``stream=True`` the
reply is streamed and assembled (usage from the stream's last chunk). The API key comes from the
environment only.
"""

from __future__ import annotations

import os
from typing import Any

from roboasm.llm.base import Message, ProviderError, ProviderTimeoutError, Reply, Usage
from roboasm.llm.pricing import estimate_cost

__all__ = ["OpenAIProvider"]


class OpenAIProvider:
    """``openai:MODEL`` or ``openai-compatible:MODEL@URL``."""

    def __init__(
        self,
        model: str,
        *,
        base_url: str | None = None,
        timeout: float = 120.0,
        retries: int = 2,
        api_key_env: str = "OPENAI_API_KEY",
        stream: bool = False,
    ) -> None:
        self._name = f"openai-compatible:{model}@{base_url}" if base_url else f"openai:{model}"
        key = os.environ.get(api_key_env) or ("local" if base_url else None)
        if key is None:
            raise ProviderError(f"{self._name}: no API key: set {api_key_env} in the environment")
        import openai

        self.model, self.stream, self._openai = model, stream, openai
        self._client = openai.OpenAI(api_key=key, base_url=base_url, timeout=timeout, max_retries=retries)

    @property
    def name(self) -> str:
        """The ``--llm`` spec of this provider."""
        return self._name

    def complete(self, messages: list[Message]) -> Reply:
        """One chat completion; SDK failures and refusals become ProviderError."""
        sent: Any = [_wire(m) for m in messages]
        try:
            text, refusal, model, usage = self._streamed(sent) if self.stream else self._whole(sent)
        except self._openai.APITimeoutError as exc:
            raise ProviderTimeoutError(_one_line(f"{self.name}: timed out ({exc})")) from None
        except self._openai.APIError as exc:
            raise ProviderError(_one_line(f"{self.name}: {type(exc).__name__}: {exc}")) from None
        if refusal:
            raise ProviderError(_one_line(f"{self.name}: the model refused to answer: {refusal}"))
        tokens = _usage(usage)
        cost = estimate_cost(model, tokens)
        return Reply(text=text, model=model, usage=tokens.model_copy(update={"cost_usd": cost}))

    def _whole(self, sent: Any) -> tuple[str, str, str, Any]:
        """Text, refusal, model and usage of one plain completion."""
        response = self._client.chat.completions.create(model=self.model, messages=sent)
        message = response.choices[0].message if response.choices else None
        text = (message.content or "") if message is not None else ""
        refusal = (getattr(message, "refusal", None) or "") if message is not None else ""
        return text, refusal, response.model or self.model, response.usage

    def _streamed(self, sent: Any) -> tuple[str, str, str, Any]:
        """Text, refusal, model and usage assembled from a streamed completion."""
        chunks = self._client.chat.completions.create(
            model=self.model, messages=sent, stream=True, stream_options={"include_usage": True}
        )
        text: list[str] = []
        refusal: list[str] = []
        model, usage = self.model, None
        for chunk in chunks:
            model, usage = chunk.model or model, chunk.usage or usage
            if chunk.choices:
                delta = chunk.choices[0].delta
                text.append(delta.content or "")
                refusal.append(delta.refusal or "")
        return "".join(text), "".join(refusal), model, usage


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _usage(usage: Any) -> Usage:
    if usage is None:
        return Usage()
    details = getattr(usage, "prompt_tokens_details", None)
    cached = int(getattr(details, "cached_tokens", 0) or 0) if details is not None else 0
    return Usage(
        input_tokens=int(usage.prompt_tokens or 0),
        output_tokens=int(usage.completion_tokens or 0),
        cached_tokens=cached,
    )


def _wire(message: Message) -> dict[str, Any]:
    """A chat message in the Chat Completions format; one with pictures as content parts, the
    text first, each picture a ``data:`` URL."""
    if not message.images:
        return {"role": message.role, "content": message.content}
    pictures = [
        {"type": "image_url", "image_url": {"url": f"data:image/png;base64,{b}"}} for b in message.images
    ]
    return {"role": message.role, "content": [{"type": "text", "text": message.content}, *pictures]}
