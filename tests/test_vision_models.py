"""Pictures for models that can see (``--vision``): on the wire of each provider, and in a run.

The providers go through their real SDKs against the local fake server; the run is a real offline
run of the truck whose first Move script is made to collide, answered through ``files:`` by a
thread that plays the model.
"""

from __future__ import annotations

import base64
import json
import threading
import time
from pathlib import Path

import anthropic  # noqa: F401  (imports paid at collection)
import openai  # noqa: F401
import pytest

from roboasm.llm.anthropic_provider import AnthropicProvider
from roboasm.llm.base import Message
from roboasm.llm.files import FileExchange, image_tokens
from roboasm.llm.openai_provider import OpenAIProvider
from roboasm.workcell.render import png_bytes

from .fake_llm_server import FakeLLM


def _png(width: int = 64, height: int = 48) -> str:
    import numpy as np

    image = np.zeros((height, width, 3), dtype=np.uint8)
    image[:, : width // 2] = (255, 0, 255)
    return base64.b64encode(png_bytes(image)).decode()


def _asked(picture: str) -> list[Message]:
    return [
        Message(role="system", content="You write robot scripts."),
        Message(role="user", content="Attempt 1 failed: collision.", images=(picture,)),
    ]


def test_openai_gets_the_picture_as_an_image_url_part_after_the_text() -> None:
    picture = _png()
    with FakeLLM(["fixed"]) as server:
        OpenAIProvider("gpt-4o", base_url=server.url, retries=0).complete(_asked(picture))
    content = server.log[0]["body"]["messages"][1]["content"]
    assert content[0] == {"type": "text", "text": "Attempt 1 failed: collision."}
    assert content[1] == {"type": "image_url", "image_url": {"url": f"data:image/png;base64,{picture}"}}
    assert server.log[0]["body"]["messages"][0]["content"] == "You write robot scripts."


def test_anthropic_gets_the_picture_as_a_base64_image_block_before_the_text(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv("ANTHROPIC_API_KEY", "test-key")
    picture = _png()
    with FakeLLM(["fixed"]) as server:
        AnthropicProvider("claude-sonnet-4-0", base_url=server.root, retries=0).complete(_asked(picture))
    content = server.log[0]["body"]["messages"][0]["content"]
    assert content[0] == {
        "type": "image",
        "source": {"type": "base64", "media_type": "image/png", "data": picture},
    }
    assert content[1]["type"] == "text" and content[1]["text"] == "Attempt 1 failed: collision."


def test_files_writes_the_picture_beside_the_request_and_counts_its_tokens(tmp_path: Path) -> None:
    """The request names the picture's file (``image-<digest>.png``, its PNG bytes exactly); the
    estimated input tokens include width x height / 750 for it."""
    picture = _png(640, 480)
    exchange = FileExchange(tmp_path, timeout=20, poll=0.05, settle=0.1)

    def model() -> None:
        while not (tmp_path / "request-0001.json").exists():
            time.sleep(0.05)
        (tmp_path / "reply-0001.txt").write_text("fixed")

    thread = threading.Thread(target=model)
    thread.start()
    reply = exchange.complete(_asked(picture))
    thread.join()
    sent = json.loads((tmp_path / "request-0001.json").read_text())["messages"][1]
    assert sent["images"] and (tmp_path / sent["images"][0]).read_bytes() == base64.b64decode(picture)
    assert image_tokens(picture) == 410  # ceil(640 * 480 / 750)
    without = [m.model_copy(update={"images": ()}) for m in _asked(picture)]
    from roboasm.llm.files import estimate_usage

    assert reply.usage.input_tokens == estimate_usage(without, "fixed").input_tokens + 410
