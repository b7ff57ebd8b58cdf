"""--llm specs, record and replay (divergence named), and the file exchange."""

from __future__ import annotations

import errno
import json
import os
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from roboasm.errors import InputError
from roboasm.llm import files
from roboasm.llm.base import Message, ProviderTimeoutError, ReplayDivergenceError, Reply, Usage
from roboasm.llm.files import FileExchange
from roboasm.llm.replay import Recorder, Replay
from roboasm.llm.spec import parse_spec
from roboasm.pipeline.budget import Budget, MeteredProvider, RunOptions, StopConditionError


@pytest.mark.parametrize(
    ("text", "kind", "model", "url"),
    [
        ("builtin", "builtin", "", ""),
        ("openai:gpt-5.1", "openai", "gpt-5.1", ""),
        ("anthropic:claude-sonnet-4-5", "anthropic", "claude-sonnet-4-5", ""),
        (
            "openai-compatible:llama3.1:8b@http://127.0.0.1:11434/v1",
            "openai-compatible",
            "llama3.1:8b",
            "http://127.0.0.1:11434/v1",
        ),
        ("replay:runs/x/cassette.jsonl", "replay", "runs/x/cassette.jsonl", ""),
        ("files:/tmp/exchange", "files", "/tmp/exchange", ""),
    ],
)
def test_specs_parse(text: str, kind: str, model: str, url: str) -> None:
    spec = parse_spec(text)
    assert (spec.kind, spec.model, spec.url) == (kind, model, url)
    assert str(spec) == text


@pytest.mark.parametrize(
    "text", ["gpt-4", "openai:", "openai-compatible:llama3", "openai-compatible:m@ftp://x", "mystery:model"]
)
def test_bad_specs_name_the_valid_forms(text: str) -> None:
    with pytest.raises(InputError, match=r"--llm"):
        parse_spec(text)


class Scripted:
    """A provider with fixed replies, for the recorder (in real runs it is an SDK provider)."""

    name = "scripted:test"

    def __init__(self, replies: list[str]) -> None:
        self.replies = list(replies)

    def complete(self, messages: list[Message]) -> Reply:
        return Reply(
            text=self.replies.pop(0),
            model="scripted",
            usage=Usage(input_tokens=len(messages), output_tokens=3),
        )


def _history(*contents: str) -> list[Message]:
    roles = ["system", "user", "assistant", "user"]
    return [Message(role=roles[k % 4], content=c) for k, c in enumerate(contents)]  # type: ignore[arg-type]


def test_a_recording_replays_exactly_without_the_provider(tmp_path: Path) -> None:
    cassette = tmp_path / "cassette.jsonl"
    recorder = Recorder(Scripted(["plan A", "script B"]), cassette)
    first = recorder.complete(_history("role", "task"))
    second = recorder.complete(_history("role", "task", "plan A", "error: unreachable"))
    replay = Replay(cassette)
    assert replay.complete(_history("role", "task")) == first
    assert replay.complete(_history("role", "task", "plan A", "error: unreachable")) == second
    with pytest.raises(ReplayDivergenceError, match="more calls than the 2 recorded"):
        replay.complete(_history("role"))


def test_a_diverging_request_names_where(tmp_path: Path) -> None:
    cassette = tmp_path / "cassette.jsonl"
    Recorder(Scripted(["ok"]), cassette).complete(_history("role", "Assemble the skateboard truck"))
    with pytest.raises(
        ReplayDivergenceError, match=r"call 1, message 2 \(user\) .* at character 13: recorded 'skateboard"
    ):
        Replay(cassette).complete(_history("role", "Assemble the longboard truck"))


def test_file_exchange_writes_the_request_and_waits_for_the_reply(tmp_path: Path) -> None:
    exchange = FileExchange(tmp_path / "x", timeout=5, poll=0.02)

    def expert() -> None:
        while not (tmp_path / "x" / "request-0001.json").exists():
            time.sleep(0.01)
        (tmp_path / "x" / "reply-0001.txt").write_text("```python\ndef main(workcell):\n    pass\n```")

    threading.Thread(target=expert, daemon=True).start()
    reply = exchange.complete(_history("role", "task"))
    assert "def main" in reply.text
    request = (tmp_path / "x" / "request-0001.json").read_text()
    assert '"content": "task"' in request and '"role": "system"' in request


def test_file_exchange_times_out_clearly(tmp_path: Path) -> None:
    with pytest.raises(ProviderTimeoutError, match=r"no reply-0001.txt .* within 0.1 s"):
        FileExchange(tmp_path, timeout=0.1, poll=0.02).complete(_history("role"))


def _answer(folder: Path, stop: threading.Event, seen: dict[int, str]) -> None:
    """A program acting as the model: answers each whole request with ``reply to <its last message>``.

    The reply is written as ``reply-NNNN.txt.tmp`` and renamed into place, as the module asks; an
    empty request (a claim being filled, on filesystems without hard links) is left for the next look.
    """
    while not stop.is_set():
        for request in sorted(folder.glob("request-*.json")):
            number = int(request.stem.split("-")[1])
            text = request.read_text(encoding="utf-8")
            if number in seen or not text:
                continue
            last = json.loads(text)["messages"][-1]["content"]  # a half-written request fails here
            seen[number] = last
            tmp = folder / f"reply-{number:04d}.txt.tmp"
            tmp.write_text(f"reply to {last}", encoding="utf-8")
            tmp.replace(folder / f"reply-{number:04d}.txt")
        time.sleep(0.005)


@pytest.fixture
def answerer(tmp_path: Path) -> Iterator[dict[int, str]]:
    """The requests answered in ``tmp_path / "x"``, by number (the answering thread runs meanwhile)."""
    seen: dict[int, str] = {}
    stop = threading.Event()
    (tmp_path / "x").mkdir()
    thread = threading.Thread(target=_answer, args=(tmp_path / "x", stop, seen), daemon=True)
    thread.start()
    yield seen
    stop.set()
    thread.join(5)


@pytest.fixture(params=["hard links", "no hard links"])
def links(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """Run with the folder's hard links, and as on a filesystem without them (FAT, some shares)."""
    if request.param == "no hard links":

        def refuse(src: object, dst: object) -> None:
            raise OSError(errno.EPERM, "Operation not permitted")

        monkeypatch.setattr(files.os, "link", refuse)
    return str(request.param)


def _together(count: int, ask: Callable[[int], str]) -> list[str]:
    """``ask(k)`` for k < count from as many threads, released at once, switching threads often."""
    results = [""] * count
    start = threading.Barrier(count)

    def one(k: int) -> None:
        start.wait()
        results[k] = ask(k)

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)  # makes an unguarded count race (two threads, one number) likely
    try:
        threads = [threading.Thread(target=one, args=(k,)) for k in range(count)]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join(30)
    finally:
        sys.setswitchinterval(old)
    return results


class PreemptedCount(FileExchange):
    """A FileExchange whose ``count`` lets other threads run on every read and write.

    CPython rarely switches threads inside ``self.count += 1``; here it always does (as free-threaded
    Python or an unlucky switch may), so an unguarded count would hand one number to several threads.
    """

    @property  # type: ignore[override]
    def count(self) -> int:
        value = self._slow_count
        time.sleep(0.002)
        return value

    @count.setter
    def count(self, value: int) -> None:
        time.sleep(0.002)
        self._slow_count = value


@pytest.mark.parametrize("kind", [FileExchange, PreemptedCount], ids=["FileExchange", "preempted count"])
def test_parallel_requests_get_unique_contiguous_numbers_and_their_own_replies(
    tmp_path: Path, answerer: dict[int, str], links: str, kind: type[FileExchange]
) -> None:
    exchange = kind(tmp_path / "x", timeout=20, poll=0.01, settle=0.05)
    replies = _together(8, lambda k: exchange.complete(_history("role", f"task {k}")).text)
    assert replies == [f"reply to task {k}" for k in range(8)]
    assert sorted(answerer) == list(range(1, 9))
    assert sorted(answerer.values()) == sorted(f"task {k}" for k in range(8))
    assert sorted(p.name for p in (tmp_path / "x").glob("request-*")) == [
        f"request-{n:04d}.json" for n in range(1, 9)
    ]
    assert not list((tmp_path / "x").glob("*.tmp"))  # every temporary file is gone


def _wait_for(path: Path, seconds: float = 5.0) -> bool:
    deadline = time.monotonic() + seconds
    while not path.exists():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.01)
    return True


def test_a_second_exchange_on_the_folder_takes_the_next_number(tmp_path: Path, links: str) -> None:
    folder = tmp_path / "x"
    first = FileExchange(folder, timeout=10, poll=0.01, settle=0.05)
    second = FileExchange(folder, timeout=10, poll=0.01, settle=0.05)  # as another process would: no state
    replies: dict[str, str] = {}

    def ask(exchange: FileExchange, task: str) -> None:
        replies[task] = exchange.complete(_history("role", task)).text

    one = threading.Thread(target=ask, args=(first, "first task"), daemon=True)
    one.start()
    assert _wait_for(folder / "request-0001.json")
    two = threading.Thread(target=ask, args=(second, "second task"), daemon=True)
    two.start()
    assert _wait_for(folder / "request-0002.json"), "the second exchange did not take number 2"
    for number in (1, 2):
        last = json.loads((folder / f"request-{number:04d}.json").read_text())["messages"][-1]["content"]
        (folder / f"reply-{number:04d}.txt").write_text(f"reply to {last}")
    one.join(10)
    two.join(10)
    assert replies == {"first task": "reply to first task", "second task": "reply to second task"}
    assert sorted(p.name for p in folder.glob("request-*")) == ["request-0001.json", "request-0002.json"]


_CHILD = """
import sys
from pathlib import Path
from roboasm.llm.base import Message
from roboasm.llm.files import FileExchange
exchange = FileExchange(Path(sys.argv[1]), timeout=10, poll=0.01, settle=0.05)
print("ready", flush=True)
sys.stdin.readline()  # asks only once the parent's request is there, which it did not see at start
print(exchange.complete([Message(role="user", content="from the child")]).text, end="")
"""


def test_another_process_on_the_folder_takes_the_next_number(tmp_path: Path) -> None:
    folder = tmp_path / "x"
    ours = FileExchange(folder, timeout=20, poll=0.01, settle=0.05)
    child = subprocess.Popen(
        [sys.executable, "-c", _CHILD, str(folder)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    assert child.stdin is not None and child.stdout is not None
    replies: list[str] = []
    try:
        assert child.stdout.readline() == "ready\n"
        mine = threading.Thread(
            target=lambda: replies.append(ours.complete(_history("ours")).text), daemon=True
        )
        mine.start()
        assert _wait_for(folder / "request-0001.json")
        child.stdin.write("go\n")
        child.stdin.flush()
        assert _wait_for(folder / "request-0002.json", 15), "the other process did not take number 2"
        for number in (1, 2):
            last = json.loads((folder / f"request-{number:04d}.json").read_text())["messages"][-1]["content"]
            (folder / f"reply-{number:04d}.txt").write_text(f"reply to {last}")
        out, _ = child.communicate(timeout=15)
        mine.join(10)
    finally:
        child.kill()
    assert (out, replies) == ("reply to from the child", ["reply to ours"])


def test_a_left_over_reply_is_not_taken_for_a_new_request(tmp_path: Path) -> None:
    folder = tmp_path / "x"
    folder.mkdir()
    (folder / "reply-0001.txt").write_text("an old answer")  # its request was cleared away
    exchange = FileExchange(folder, timeout=3, poll=0.01, settle=0.05)

    def expert() -> None:
        if _wait_for(folder / "request-0002.json"):
            (folder / "reply-0002.txt").write_text("the new answer")

    threading.Thread(target=expert, daemon=True).start()
    assert exchange.complete(_history("role", "new task")).text == "the new answer"
    assert not (folder / "request-0001.json").exists()


def test_a_reply_written_in_place_in_two_chunks_is_read_whole(tmp_path: Path) -> None:
    folder = tmp_path / "x"
    exchange = FileExchange(folder, timeout=20, poll=0.02, settle=3.0)  # 10x the writer's pause: loaded CI
    whole = "```python\ndef main(workcell):\n    workcell.home()\n```\n"

    def slow_writer() -> None:
        assert _wait_for(folder / "request-0001.json")
        with (folder / "reply-0001.txt").open("w", encoding="utf-8") as out:
            out.write(whole[:20])
            out.flush()
            os.fsync(out.fileno())
            time.sleep(0.3)  # fifteen polls: a reader that takes whatever exists gets the first half
            out.write(whole[20:])

    writer = threading.Thread(target=slow_writer, daemon=True)
    writer.start()
    assert exchange.complete(_history("role", "task")).text == whole
    writer.join(5)


def test_usage_is_estimated_from_characters(tmp_path: Path) -> None:
    folder = tmp_path / "x"
    exchange = FileExchange(folder, timeout=10, poll=0.01, settle=0.05)
    messages = _history("You plan.", "Assemble the truck", "x" * 13)  # 9 + 18 + 13 = 40 characters

    def expert() -> None:
        assert _wait_for(folder / "request-0001.json")
        (folder / "reply-0001.txt.tmp").write_text("def main(): pass")  # 16 characters
        (folder / "reply-0001.txt.tmp").replace(folder / "reply-0001.txt")

    threading.Thread(target=expert, daemon=True).start()
    reply = exchange.complete(messages)
    assert reply.usage == Usage(input_tokens=10, output_tokens=4, cost_usd=0.0)
    assert reply.model == "files (tokens estimated)"
    assert files.estimate_usage(_history("abcde"), "") == Usage(input_tokens=2, output_tokens=0)
    assert files.CHARS_PER_TOKEN == 4.0


def test_estimated_tokens_count_against_max_tokens(tmp_path: Path, answerer: dict[int, str]) -> None:
    budget = Budget(RunOptions(max_tokens=8))
    metered = MeteredProvider(FileExchange(tmp_path / "x", timeout=10, poll=0.01, settle=0.05), budget)
    metered.complete(_history("a" * 12, "b" * 8))  # 20 characters: 5 tokens; "reply to bbbbbbbb": 5 tokens
    assert budget.tokens == 10
    with pytest.raises(StopConditionError, match=r"token limit reached \(10 of 8\)"):
        metered.complete(_history("more"))
