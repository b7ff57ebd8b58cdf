"""Model requests in flight: at most N at once, the subtask being validated served first.

The pipeline asks for replies ahead of validation (the first reply of every later subtask) and,
when a script fails, for a revision that validation waits on. Both go through one
:class:`Requests`: ``workers`` threads take the queued request of the *earliest* plan position
first, so a revision of the subtask being validated waits for at most the requests already in
flight, never behind the queue of later subtasks. With one worker the model is still never idle
while a script is validated: the next subtask's reply is generated meanwhile.
"""

from __future__ import annotations

import itertools
import queue
import threading
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any, TypeVar

__all__ = ["Requests"]

T = TypeVar("T")
_Item = tuple[int, int, "Future[Any] | None", "Callable[[], Any] | None"]


class Requests:
    """A priority pool of ``workers`` threads for model calls (lower position served first)."""

    def __init__(self, workers: int) -> None:
        self._queue: queue.PriorityQueue[_Item] = queue.PriorityQueue()
        self._order = itertools.count()
        self._workers = [threading.Thread(target=self._work, daemon=True) for _ in range(workers)]
        self._started = self._closed = False

    def submit(self, position: int, call: Callable[[], T]) -> Future[T]:
        """Queue ``call`` for plan position ``position``; its future holds the result or the error.
        The workers start with the first request; none is taken after :meth:`close`."""
        if self._closed:
            raise RuntimeError("the requests are closed: nothing would run this call")
        if not self._started:
            self._started = True
            for thread in self._workers:
                thread.start()
        future: Future[T] = Future()
        self._queue.put((position, next(self._order), future, call))
        return future

    def close(self) -> None:
        """Cancel what is still queued; calls in flight finish on their own (their threads are
        daemons and hold nothing the run needs)."""
        self._closed = True
        while True:
            try:
                _, _, future, _ = self._queue.get_nowait()
            except queue.Empty:
                break
            if future is not None:
                future.cancel()
        for _ in self._workers:
            self._queue.put((-1, next(self._order), None, None))

    def _work(self) -> None:
        while True:
            _, _, future, call = self._queue.get()
            if future is None or call is None:
                return
            if not future.set_running_or_notify_cancel():
                continue
            try:
                future.set_result(call())
            except BaseException as exc:
                future.set_exception(exc)
