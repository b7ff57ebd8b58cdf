"""make_provider: each --llm kind becomes its provider, set up from [llm] and optionally recorded."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from types import ModuleType

import pytest

from roboasm.errors import InputError
from roboasm.llm.anthropic_provider import AnthropicProvider
from roboasm.llm.base import Message, ProviderError
from roboasm.llm.config import LlmConfig
from roboasm.llm.files import FileExchange
from roboasm.llm.openai_provider import OpenAIProvider
from roboasm.llm.registry import make_provider
from roboasm.llm.replay import Recorder, Replay
from roboasm.llm.spec import LlmSpec, parse_spec

from .fake_llm_server import FakeLLM

ASK = [Message(role="system", content="role"), Message(role="user", content="task")]


def test_openai_compatible_gets_the_configured_retries_and_streaming() -> None:
    with FakeLLM([429, "streamed reply"]) as server:
        provider = make_provider(
            parse_spec(f"openai-compatible:m@{server.url}"), LlmConfig(retries=1, stream=True)
        )
        assert isinstance(provider, OpenAIProvider) and provider.name == f"openai-compatible:m@{server.url}"
        assert provider.complete(ASK).text == "streamed reply"
    assert len(server.log) == 2 and server.log[1]["body"]["stream"] is True


def test_openai_reads_the_configured_key_variable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.delenv("TEAM_OPENAI_KEY", raising=False)
    with pytest.raises(ProviderError, match="set TEAM_OPENAI_KEY"):
        make_provider(LlmSpec("openai", "gpt-4o"), LlmConfig(api_key_env="TEAM_OPENAI_KEY"))
    monkeypatch.setenv("TEAM_OPENAI_KEY", "test-key")
    assert (
        make_provider(LlmSpec("openai", "gpt-4o"), LlmConfig(api_key_env="TEAM_OPENAI_KEY")).name
        == "openai:gpt-4o"
    )


def test_anthropic_gets_the_configured_key_tokens_and_streaming(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("ANTHROPIC_API_KEY", raising=False)
    monkeypatch.setenv("TEAM_CLAUDE_KEY", "test-key")
    config = LlmConfig(api_key_env="TEAM_CLAUDE_KEY", max_tokens=1024, stream=True, retries=0)
    with FakeLLM(["hello"]) as server:
        monkeypatch.setenv("ANTHROPIC_BASE_URL", server.root)  # the SDK's own way to point elsewhere
        provider = make_provider(parse_spec("anthropic:claude-haiku-4-5"), config)
        assert isinstance(provider, AnthropicProvider) and provider.complete(ASK).text == "hello"
    body = server.log[0]["body"]
    assert (body["model"], body["max_tokens"], body["stream"]) == ("claude-haiku-4-5", 1024, True)


def test_a_recorded_run_replays_without_the_server(tmp_path: Path) -> None:
    cassette = tmp_path / "runs" / "cassette.jsonl"
    with FakeLLM(["plan A"]) as server:
        recorder = make_provider(
            parse_spec(f"openai-compatible:m@{server.url}"), LlmConfig(), record=cassette
        )
        assert isinstance(recorder, Recorder) and recorder.complete(ASK).text == "plan A"
    assert json.loads(cassette.read_text(encoding="utf-8"))["reply"]["text"] == "plan A"
    replay = make_provider(LlmSpec("replay", str(cassette)), LlmConfig())
    assert isinstance(replay, Replay) and replay.complete(ASK).text == "plan A"


def test_files_and_a_missing_cassette(tmp_path: Path) -> None:
    exchange = make_provider(LlmSpec("files", str(tmp_path / "inbox")), LlmConfig(timeout=5))
    assert isinstance(exchange, FileExchange) and exchange.name == f"files:{tmp_path / 'inbox'}"
    assert exchange.timeout == 3600.0, "a person answers: the [llm] request timeout does not apply"
    with pytest.raises(InputError, match="cassette not found"):
        make_provider(LlmSpec("replay", str(tmp_path / "none.jsonl")), LlmConfig())


def test_builtin_is_the_planner_imported_on_demand(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    class Planner:
        name = "builtin"

        def complete(self, messages: list[Message]) -> object:
            raise NotImplementedError

    fake = ModuleType("roboasm.planner")
    fake.BuiltinPlanner = Planner  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "roboasm.planner", fake)
    assert isinstance(make_provider(LlmSpec("builtin"), LlmConfig()), Planner)
    wrapped = make_provider(LlmSpec("builtin"), LlmConfig(), record=tmp_path / "c.jsonl")
    assert isinstance(wrapped, Recorder) and isinstance(wrapped.inner, Planner)


def test_an_unknown_kind_is_an_input_error() -> None:
    with pytest.raises(InputError, match=r"unknown provider kind 'gemini'.*valid: anthropic, builtin"):
        make_provider(LlmSpec("gemini", "pro"), LlmConfig())
