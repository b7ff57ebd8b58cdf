"""A stdlib HTTP server on 127.0.0.1 that speaks OpenAI's and Anthropic's formats, for the real SDKs in tests.

``/v1/chat/completions`` answers in OpenAI's chat completion format and ``/v1/messages`` in Anthropic's
Messages format; either streams Server-Sent Events when the request has ``"stream": true``.

Each request takes the next step of the script:

* a ``str``: the reply text;
* an ``int``: that HTTP error status (with ``retry-after-ms: 1`` so SDK retries are instant);
* a ``dict``: ``{"text": ..., "sleep": seconds}`` (a slow reply) or ``{"refusal": "..."}``.
* a callable: called with the request's messages as ``(role, text)`` pairs (see :func:`wire_messages`),
  it returns one of the above -- a model on the wire that sees exactly what was sent.

Every request is logged as it really arrived (path, every header, JSON body) with the times it
arrived and was answered (``time.monotonic()``), so tests can check exactly what went over the wire
and how many requests were in flight at once (:func:`most_in_flight`; :meth:`FakeLLM.gather` holds
a request until that many are). Point the OpenAI SDK at ``server.url`` (``.../v1``), the Anthropic SDK at
``server.root`` (it adds ``/v1/messages`` itself).
"""

from __future__ import annotations

import json
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

__all__ = ["ANTHROPIC_USAGE", "OPENAI_USAGE", "SDK_PROVIDERS", "FakeLLM", "most_in_flight", "wire_messages"]

OPENAI_USAGE = {
    "prompt_tokens": 11,
    "completion_tokens": 7,
    "total_tokens": 18,
    "prompt_tokens_details": {"cached_tokens": 3},
}
ANTHROPIC_USAGE = {
    "input_tokens": 5,
    "output_tokens": 7,
    "cache_read_input_tokens": 4,
    "cache_creation_input_tokens": 2,
}


class FakeLLM:
    """``with FakeLLM([...]) as server:``: ``server.url`` is the base URL, ``server.log`` the requests."""

    def __init__(self, script: list[Any]) -> None:
        self.script: list[Any] = list(script)
        self.log: list[dict[str, Any]] = []
        self._stopped = threading.Event()
        self._flight = threading.Condition()
        self.in_flight = 0
        self.peak = 0
        """The most requests that were in flight at once so far."""
        self._server = ThreadingHTTPServer(("127.0.0.1", 0), _handler(self))
        self.root = f"http://127.0.0.1:{self._server.server_address[1]}"
        self.url = f"{self.root}/v1"

    def next_step(self) -> Any:
        """The next scripted step (a placeholder text once the script is used up)."""
        return self.script.pop(0) if self.script else "no more scripted replies"

    def gather(self, count: int, timeout: float) -> bool:
        """Hold the calling request until ``count`` requests have been in flight at once; False on timeout.

        Judged on the peak, not the count now: the last of them may be answered and gone before a
        held one wakes up to look."""
        with self._flight:
            return self._flight.wait_for(lambda: self.peak >= count, timeout)

    def _arrive(self, entry: dict[str, Any]) -> None:
        with self._flight:
            entry["arrived"] = time.monotonic()
            self.log.append(entry)
            self.in_flight += 1
            self.peak = max(self.peak, self.in_flight)
            self._flight.notify_all()

    def _leave(self, entry: dict[str, Any]) -> None:
        with self._flight:
            entry["finished"] = time.monotonic()
            self.in_flight -= 1
            self._flight.notify_all()

    def wait(self, seconds: float) -> bool:
        """Sleep up to ``seconds``; False when the server stopped meanwhile."""
        return not self._stopped.wait(seconds)

    def __enter__(self) -> FakeLLM:
        threading.Thread(target=self._server.serve_forever, args=(0.02,), daemon=True).start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stopped.set()
        self._server.shutdown()
        self._server.server_close()


def _handler(owner: FakeLLM) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        def do_POST(self) -> None:
            body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
            headers = {k.lower(): v for k, v in self.headers.items()}
            entry = {"path": self.path, "headers": headers, "body": body}
            owner._arrive(entry)
            try:
                self._answer(body)
            finally:
                owner._leave(entry)

        def _answer(self, body: dict[str, Any]) -> None:
            if not self.path.endswith(("/messages", "/chat/completions")):
                self._json(404, {"error": {"message": f"no route {self.path}", "type": "not_found"}})
                return
            api = "anthropic" if self.path.endswith("/messages") else "openai"
            step = owner.next_step()
            if callable(step):
                step = step(wire_messages(api, body))
            if isinstance(step, int):
                self._json(step, _error(api, step), {"retry-after-ms": "1"})
                return
            step = {"text": step} if isinstance(step, str) else step
            if not owner.wait(float(step.get("sleep", 0))):
                return
            model = str(body.get("model", "fake"))
            if body.get("stream"):
                self._events((_openai_events if api == "openai" else _anthropic_events)(model, step, body))
            else:
                self._json(200, (_openai_reply if api == "openai" else _anthropic_reply)(model, step))

        def _json(self, status: int, payload: dict[str, Any], extra: dict[str, str] | None = None) -> None:
            data = json.dumps(payload).encode()
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            for key, value in (extra or {}).items():
                self.send_header(key, value)
            self.end_headers()
            self._write(data)

        def _events(self, events: list[str]) -> None:
            self.send_response(200)
            self.send_header("Content-Type", "text/event-stream")
            self.send_header("Cache-Control", "no-cache")
            self.end_headers()  # HTTP/1.0: the stream ends when the connection closes
            for event in events:
                if not self._write(event.encode()):
                    return

        def _write(self, data: bytes) -> bool:
            try:
                self.wfile.write(data)
                self.wfile.flush()
            except (BrokenPipeError, ConnectionResetError):
                return False
            return True

        def log_message(self, *args: Any) -> None:
            return

    return Handler


def most_in_flight(log: list[dict[str, Any]]) -> int:
    """The most requests of ``log`` that were in flight at one time (from their arrival and finish times)."""
    events = sorted(
        [(e["arrived"], 1) for e in log] + [(e.get("finished", float("inf")), -1) for e in log],
        key=lambda event: (event[0], event[1]),  # at a tie, one leaving before one arriving
    )
    most = now = 0
    for _, step in events:
        now += step
        most = max(most, now)
    return most


def _error(api: str, status: int) -> dict[str, Any]:
    kind = {429: "rate_limit_error", 529: "overloaded_error"}.get(status, "api_error")
    if api == "anthropic":
        return {"type": "error", "error": {"type": kind, "message": f"scripted {status}"}}
    return {"error": {"message": f"scripted {status}", "type": kind}}


def _pieces(text: str) -> list[str]:
    """``text`` in three deltas (the last may be empty), as a server would stream it."""
    third = max(1, len(text) // 3)
    return [text[:third], text[third : 2 * third], text[2 * third :]]


def _openai_reply(model: str, step: dict[str, Any]) -> dict[str, Any]:
    message = {"role": "assistant", "content": step.get("text"), "refusal": step.get("refusal")}
    return {
        "id": "chatcmpl-1",
        "object": "chat.completion",
        "created": 0,
        "model": model,
        "choices": [{"index": 0, "finish_reason": "stop", "message": message}],
        "usage": OPENAI_USAGE,
    }


def _openai_chunk(model: str, delta: dict[str, Any], finish: str | None = None) -> str:
    chunk = {
        "id": "chatcmpl-1",
        "object": "chat.completion.chunk",
        "created": 0,
        "model": model,
        "choices": [{"index": 0, "delta": delta, "finish_reason": finish}],
    }
    return f"data: {json.dumps(chunk)}\n\n"


def _openai_events(model: str, step: dict[str, Any], body: dict[str, Any]) -> list[str]:
    field, value = ("refusal", step["refusal"]) if "refusal" in step else ("content", step.get("text", ""))
    events = [_openai_chunk(model, {"role": "assistant", "content": ""})]
    events += [_openai_chunk(model, {field: piece}) for piece in _pieces(str(value))]
    events.append(_openai_chunk(model, {}, "stop"))
    if (body.get("stream_options") or {}).get("include_usage"):
        last = {"id": "chatcmpl-1", "object": "chat.completion.chunk", "created": 0, "model": model}
        events.append(f"data: {json.dumps({**last, 'choices': [], 'usage': OPENAI_USAGE})}\n\n")
    return [*events, "data: [DONE]\n\n"]


def _anthropic_reply(model: str, step: dict[str, Any]) -> dict[str, Any]:
    text = step.get("text", "")
    return {
        "id": "msg_1",
        "type": "message",
        "role": "assistant",
        "model": model,
        "content": [{"type": "text", "text": text}] if text else [],
        "stop_reason": "refusal" if "refusal" in step else "end_turn",
        "stop_sequence": None,
        "stop_details": _refusal_details(step),
        "usage": ANTHROPIC_USAGE,
    }


def _refusal_details(step: dict[str, Any]) -> dict[str, Any] | None:
    if "refusal" not in step:
        return None
    return {"type": "refusal", "category": None, "explanation": step["refusal"]}


def _sse(name: str, data: dict[str, Any]) -> str:
    return f"event: {name}\ndata: {json.dumps({'type': name, **data})}\n\n"


def _anthropic_events(model: str, step: dict[str, Any], body: dict[str, Any]) -> list[str]:
    start = {
        **_anthropic_reply(model, {}),
        "stop_reason": None,
        "usage": {**ANTHROPIC_USAGE, "output_tokens": 1},
    }
    events = [_sse("message_start", {"message": start})]
    text = str(step.get("text", ""))
    if text:
        events.append(
            _sse("content_block_start", {"index": 0, "content_block": {"type": "text", "text": ""}})
        )
        events.append(_sse("ping", {}))
        events += [
            _sse("content_block_delta", {"index": 0, "delta": {"type": "text_delta", "text": piece}})
            for piece in _pieces(text)
        ]
        events.append(_sse("content_block_stop", {"index": 0}))
    stop = "refusal" if "refusal" in step else "end_turn"
    stopped = {"stop_reason": stop, "stop_sequence": None, "stop_details": _refusal_details(step)}
    delta = {"delta": stopped, "usage": {"output_tokens": 7}}
    return [*events, _sse("message_delta", delta), _sse("message_stop", {})]


def wire_messages(api: str, body: dict[str, Any]) -> list[tuple[str, str]]:
    """The ``(role, text)`` pairs of a request body in either format (system first)."""
    out: list[tuple[str, str]] = []
    system = body.get("system")
    if system:
        out.append(("system", system if isinstance(system, str) else "".join(b["text"] for b in system)))
    for m in body.get("messages", []):
        content = m["content"]
        text = content if isinstance(content, str) else "".join(b.get("text", "") for b in content)
        out.append((m["role"], text))
    del api
    return out


def _openai(server: FakeLLM) -> Any:
    from roboasm.llm.openai_provider import OpenAIProvider

    return OpenAIProvider("gpt-4o", base_url=server.url, retries=0)


def _anthropic(server: FakeLLM) -> Any:
    from roboasm.llm.anthropic_provider import AnthropicProvider

    return AnthropicProvider("claude-sonnet-4", base_url=server.root, retries=0)


SDK_PROVIDERS = {"openai": _openai, "anthropic": _anthropic}
"""Provider kind -> the real SDK provider pointed at a FakeLLM (needs the ``sdk_keys`` fixture)."""
