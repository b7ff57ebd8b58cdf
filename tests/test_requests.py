"""Model requests: at most N in flight, the earliest plan position served first, errors handed back."""

from __future__ import annotations

import threading

import pytest

from roboasm.pipeline.requests import Requests


def test_the_subtask_being_validated_is_served_before_later_ones() -> None:
    requests, gate, order = Requests(1), threading.Event(), []
    busy = requests.submit(0, lambda: gate.wait(10))
    later = [requests.submit(k, lambda k=k: order.append(k)) for k in (5, 6, 7)]
    revision = requests.submit(1, lambda: order.append(1))
    gate.set()
    for future in (busy, revision, *later):
        future.result(timeout=10)
    assert order == [1, 5, 6, 7]
    requests.close()


def test_workers_run_side_by_side_and_no_more() -> None:
    requests, both = Requests(2), threading.Barrier(2, timeout=10)
    running, peak, lock = [0], [0], threading.Lock()

    def call() -> None:
        with lock:
            running[0] += 1
            peak[0] = max(peak[0], running[0])
        both.wait()  # breaks (and raises) unless two calls are in flight together
        with lock:
            running[0] -= 1

    futures = [requests.submit(k, call) for k in range(6)]
    for future in futures:
        future.result(timeout=20)
    assert peak[0] == 2
    requests.close()


def test_an_error_reaches_the_waiting_thread_and_close_cancels_the_queue() -> None:
    requests, gate, started = Requests(1), threading.Event(), threading.Event()

    def fail() -> None:
        raise RuntimeError("model down")

    def hold() -> bool:
        started.set()
        return gate.wait(10)

    with pytest.raises(RuntimeError, match="model down"):
        requests.submit(0, fail).result(timeout=10)
    busy = requests.submit(0, hold)
    assert started.wait(10)
    queued = requests.submit(3, lambda: None)
    requests.close()
    gate.set()
    assert busy.result(timeout=10) is True
    assert queued.cancelled()


def test_nothing_is_taken_after_close() -> None:
    requests = Requests(1)
    requests.close()
    with pytest.raises(RuntimeError, match="closed"):
        requests.submit(0, lambda: None)
