"""The Anthropic provider through the real SDK against a local fake server (no network, no key)."""

from __future__ import annotations

from typing import Any

import anthropic  # noqa: F401  (its ~1.5 s import is paid at collection, not inside a test)
import pytest

from roboasm.agents.agent import Agent, History
from roboasm.llm.anthropic_provider import AnthropicProvider, to_wire
from roboasm.llm.base import Message, ProviderError, ProviderTimeoutError

from .fake_llm_server import ANTHROPIC_USAGE, FakeLLM

MODEL = "claude-sonnet-4-5"
SYSTEM = [
    Message(role="system", content="You write robot scripts."),
    Message(role="system", content="Rules."),
]
CONTEXT = [
    Message(role="user", content="The design: a truck."),
    Message(role="user", content="API reference."),
]


@pytest.fixture(autouse=True)
def _dummy_key(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ANTHROPIC_API_KEY", "test-key")


def _provider(server: FakeLLM, **options: Any) -> AnthropicProvider:
    return AnthropicProvider(MODEL, base_url=server.root, **{"retries": 0, **options})


def _marked(body: dict[str, Any]) -> list[int]:
    """Indexes of the messages that carry a cache breakpoint."""
    return [
        k
        for k, m in enumerate(body["messages"])
        if isinstance(m["content"], list) and any("cache_control" in block for block in m["content"])
    ]


def test_a_completion_with_system_parameter_usage_and_cost() -> None:
    with FakeLLM(["def main(workcell):\n    pass"]) as server:
        provider = _provider(server)
        reply = provider.complete([*SYSTEM, *CONTEXT, Message(role="user", content="Plan it.")])
    assert reply.text == "def main(workcell):\n    pass" and reply.model == MODEL
    read, written = ANTHROPIC_USAGE["cache_read_input_tokens"], ANTHROPIC_USAGE["cache_creation_input_tokens"]
    assert (reply.usage.input_tokens, reply.usage.output_tokens, reply.usage.cached_tokens) == (11, 7, read)
    assert provider.cache_write_tokens == written
    expected = (5 * 3.00 + read * 0.30 + written * 3.75 + 7 * 15.00) / 1e6  # claude-sonnet-4 prices
    assert reply.usage.cost_usd == pytest.approx(expected)
    request = server.log[0]
    assert request["path"] == "/v1/messages"
    credentials = {k: v for k, v in request["headers"].items() if "test-key" in v}
    assert credentials == {"authorization": "Bearer test-key"}, "the key from ANTHROPIC_API_KEY, sent once"
    body = request["body"]
    assert [block["text"] for block in body["system"]] == ["You write robot scripts.", "Rules."]
    assert [m["role"] for m in body["messages"]] == ["user", "user", "user"]
    assert body["model"] == MODEL and body["max_tokens"] == 8192 and "stream" not in body
    assert provider.name == f"anthropic:{MODEL}"


def test_cache_breakpoints_on_the_wire() -> None:
    with FakeLLM(["plan A", "plan B", "plan C"]) as server:
        first = Agent(_provider(server), History(system=list(SYSTEM), context=list(CONTEXT)))
        first.ask("Plan the truck.")
        first.ask("Error: the axle is 3 mm short.")
        Agent(_provider(server), History(system=list(SYSTEM), context=list(CONTEXT))).ask("Plan the deck.")
    bodies = [entry["body"] for entry in server.log]
    ephemeral = {"type": "ephemeral"}
    assert all("cache_control" not in b["system"][0] for b in bodies), "only the last system block"
    assert all(b["system"][1]["cache_control"] == ephemeral for b in bodies)
    assert _marked(bodies[0]) == [1], "first call: the last context message ends the shared prefix"
    assert _marked(bodies[1]) == [3], "later call: the previous reply ends the cached conversation"
    assert bodies[1]["messages"][3]["role"] == "assistant"
    assert bodies[2]["messages"][:2] == bodies[0]["messages"][:2], "two agents send one identical prefix"
    assert [_marked(b) for b in bodies] == [[1], [3], [1]]


def test_the_rule_without_system_or_context() -> None:
    system, chat = to_wire([Message(role="user", content="only a prompt")])
    assert system == [] and chat == [{"role": "user", "content": "only a prompt"}]
    system, chat = to_wire([SYSTEM[0], Message(role="user", content="prompt")])
    assert system[0]["cache_control"] == {"type": "ephemeral"} and chat[0]["content"] == "prompt"


def test_no_system_messages_sends_no_system_parameter() -> None:
    with FakeLLM(["ok"]) as server:
        _provider(server).complete([Message(role="user", content="x")])
    assert "system" not in server.log[0]["body"]


def test_streaming_assembles_the_text_and_the_usage() -> None:
    text = "```python\ndef main(workcell):\n    workcell.home()\n```"
    with FakeLLM([text]) as server:
        provider = _provider(server, stream=True)
        reply = provider.complete([*SYSTEM, Message(role="user", content="go")])
    assert server.log[0]["body"]["stream"] is True
    assert reply.text == text and reply.model == MODEL
    assert (reply.usage.input_tokens, reply.usage.output_tokens, reply.usage.cached_tokens) == (11, 7, 4)
    assert reply.usage.cost_usd > 0 and provider.cache_write_tokens == 2


def test_a_server_error_is_retried_then_recovers() -> None:
    with FakeLLM([500, "recovered"]) as server:
        assert _provider(server, retries=1).complete([Message(role="user", content="x")]).text == "recovered"
    assert len(server.log) == 2


def test_rate_limits_are_reported_after_exactly_the_retries() -> None:
    with FakeLLM([429, 429, 429, 429]) as server, pytest.raises(ProviderError) as caught:
        _provider(server, retries=2).complete([Message(role="user", content="x")])
    assert len(server.log) == 3, "one try plus two retries, as configured"
    message = str(caught.value)
    assert (
        message.startswith(f"anthropic:{MODEL}: RateLimitError (HTTP 429)") and "after 2 retries" in message
    )
    assert "\n" not in message


@pytest.mark.parametrize("stream", [False, True])
def test_a_slow_reply_times_out(stream: bool) -> None:
    """The server would answer after 2 s: only the provider's 0.3 s timeout makes this an error."""
    with (
        FakeLLM([{"sleep": 2.0, "text": "late"}]) as server,
        pytest.raises(ProviderTimeoutError, match=r"anthropic:.*timed out after 0.3 s"),
    ):
        _provider(server, timeout=0.3, stream=stream).complete([Message(role="user", content="x")])


@pytest.mark.parametrize("stream", [False, True])
def test_a_refusal_is_a_provider_error(stream: bool) -> None:
    with (
        FakeLLM([{"refusal": "policy violation"}]) as server,
        pytest.raises(ProviderError, match=r"anthropic:.*refused to answer: policy violation"),
    ):
        _provider(server, stream=stream).complete([Message(role="user", content="x")])


def test_a_missing_key_names_the_variable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("ANTHROPIC_API_KEY")
    with pytest.raises(ProviderError, match="set ANTHROPIC_API_KEY"):
        AnthropicProvider(MODEL)
    with pytest.raises(ProviderError, match="set TEAM_CLAUDE_KEY"):
        AnthropicProvider(MODEL, api_key_env="TEAM_CLAUDE_KEY")
