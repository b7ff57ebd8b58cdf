"""The OpenAI provider through the real SDK against a local fake server (no network, no key)."""

from __future__ import annotations

import openai  # noqa: F401  (its import is paid at collection, not inside a test)
import pytest

from roboasm.agents.agent import Agent, History
from roboasm.agents.aliases import Aliases
from roboasm.llm.base import Message, ProviderError, ProviderTimeoutError
from roboasm.llm.openai_provider import OpenAIProvider
from roboasm.llm.pricing import price_of

from .fake_llm_server import FakeLLM


def test_a_completion_with_its_usage() -> None:
    with FakeLLM(["```python\ndef main(workcell):\n    pass\n```"]) as server:
        provider = OpenAIProvider("fake-model", base_url=server.url, retries=0)
        reply = provider.complete(
            [Message(role="system", content="role"), Message(role="user", content="task")]
        )
    assert "def main" in reply.text and reply.model == "fake-model"
    assert (reply.usage.input_tokens, reply.usage.output_tokens, reply.usage.cached_tokens) == (11, 7, 3)
    assert [m["role"] for m in server.log[0]["body"]["messages"]] == ["system", "user"]
    assert provider.name == f"openai-compatible:fake-model@{server.url}"


def test_server_errors_are_retried_then_reported() -> None:
    with FakeLLM([500, "recovered"]) as server:
        assert (
            OpenAIProvider("m", base_url=server.url, retries=1)
            .complete([Message(role="user", content="x")])
            .text
            == "recovered"
        )
    with FakeLLM([429, 429, 429]) as server, pytest.raises(ProviderError, match="RateLimitError"):
        OpenAIProvider("m", base_url=server.url, retries=1).complete([Message(role="user", content="x")])
    assert len(server.log) == 2, "one try plus one retry, as configured"


def test_no_private_term_reaches_the_wire() -> None:
    secrets = {"Aera-Trucks-4140-Axle-+4MM": "Axle-A", "Acme Skate Co": "Customer-1"}
    with FakeLLM(["I will insert Axle-A for customer-1."]) as server:
        history = History(
            system=[Message(role="system", content="Parts: Aera-Trucks-4140-Axle-+4MM for ACME SKATE CO")]
        )
        agent = Agent(OpenAIProvider("m", base_url=server.url, retries=0), history, Aliases(secrets))
        reply = agent.ask(
            "Error: aera-trucks-4140-axle-+4mm is 3.0 mm short of its seat (Acme Skate Co order)"
        )
    wire = str(server.log).lower()
    assert all(term.lower() not in wire for term in secrets) and "axle-a" in wire
    assert reply.text == "I will insert Aera-Trucks-4140-Axle-+4MM for Acme Skate Co."


def test_a_streamed_completion_is_assembled_with_its_usage() -> None:
    text = "```python\ndef main(workcell):\n    workcell.home()\n```"
    with FakeLLM([text]) as server:
        reply = OpenAIProvider("gpt-4o", base_url=server.url, retries=0, stream=True).complete(
            [Message(role="user", content="go")]
        )
    body = server.log[0]["body"]
    assert body["stream"] is True and body["stream_options"] == {"include_usage": True}
    assert reply.text == text and reply.model == "gpt-4o"
    assert (reply.usage.input_tokens, reply.usage.output_tokens, reply.usage.cached_tokens) == (11, 7, 3)


@pytest.mark.parametrize("stream", [False, True])
def test_the_cost_is_estimated_from_the_price_table(stream: bool) -> None:
    with FakeLLM(["ok"]) as server:
        reply = OpenAIProvider("gpt-4o-2024-08-06", base_url=server.url, retries=0, stream=stream).complete(
            [Message(role="user", content="x")]
        )
    assert price_of(reply.model).key == "gpt-4o"
    assert reply.usage.cost_usd == pytest.approx((8 * 2.50 + 3 * 1.25 + 7 * 10.00) / 1e6)


def test_a_local_model_costs_nothing() -> None:
    with FakeLLM(["ok"]) as server:
        reply = OpenAIProvider("llama3:8b", base_url=server.url, retries=0).complete(
            [Message(role="user", content="x")]
        )
    assert reply.usage.cost_usd == 0.0 and not price_of("llama3:8b").priced


@pytest.mark.parametrize("stream", [False, True])
def test_a_refusal_is_a_provider_error(stream: bool) -> None:
    with (
        FakeLLM([{"refusal": "I can't help with that."}]) as server,
        pytest.raises(
            ProviderError, match=r"^openai-compatible:m@.*refused to answer: I can't help with that"
        ),
    ):
        OpenAIProvider("m", base_url=server.url, retries=0, stream=stream).complete(
            [Message(role="user", content="x")]
        )


def test_a_slow_reply_times_out() -> None:
    """The server would answer after 2 s: only the provider's 0.3 s timeout makes this an error."""
    with (
        FakeLLM([{"sleep": 2.0, "text": "late"}]) as server,
        pytest.raises(ProviderTimeoutError, match=r"^openai-compatible:m@http://[\d.:]+/v1: timed out \("),
    ):
        OpenAIProvider("m", base_url=server.url, retries=0, timeout=0.3).complete(
            [Message(role="user", content="x")]
        )


def test_a_missing_key_names_the_variable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    with pytest.raises(ProviderError, match="set OPENAI_API_KEY"):
        OpenAIProvider("gpt-4o")
