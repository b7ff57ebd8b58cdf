"""``roboasm eval --ray ADDRESS``: the three-case file of test_eval on a single-node Ray started here.

Ray has no local mode any more, so the module starts a real single-node cluster (2 CPUs) in this
process, runs the cases once in the local process pool and once on the cluster (from the CLI, in a
second process that connects by address, and from this process, which is already connected), and
compares the results trial by trial. Wall times are printed (``pytest -s``).
"""

from __future__ import annotations

import importlib.util
import json
import os
import secrets
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import asdict
from pathlib import Path
from typing import Any

import pytest

from roboasm.cli import main
from roboasm.experiments.evaluate import EvalFile, EvalResult, load_cases, run_eval

from .fake_llm_server import FakeLLM
from .test_eval import PULLEY, three_cases

needs_ray = pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="needs the extra roboasm[ray]")

SAME = [  # the same locally and on Ray (not the wall time)
    "case",
    "provider",
    "trial",
    "ok",
    "status",
    "verified",
    "subtasks",
    "attempts",
    "model_calls",
    "tokens",
]


@pytest.fixture(scope="module")
def cases(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """The three cases of test_eval (one trial each), a working and a failing provider."""
    with FakeLLM([500] * 500) as server:
        yield three_cases(tmp_path_factory.mktemp("cases"), server.url, trials=1)


@pytest.fixture(scope="module")
def local(cases: Path, tmp_path_factory: pytest.TempPathFactory) -> EvalResult:
    """The cases in the local pool (before Ray starts in this process: the pool forks it)."""
    start = time.monotonic()
    result = run_eval(load_cases(cases), tmp_path_factory.mktemp("local"), workers=2)
    print(f"\nlocal pool, 2 workers: {time.monotonic() - start:.1f} s")
    return result


@pytest.fixture(scope="module")
def cluster(local: EvalResult) -> Iterator[str]:
    """A single-node Ray (2 CPUs, no dashboard) in this process; its address. Shut down afterwards."""
    import ray

    with pytest.MonkeyPatch.context() as env:
        env.delenv("RAY_ADDRESS", raising=False)
        env.delenv("RAY_AUTH_TOKEN_PATH", raising=False)
        env.setenv("RAY_AUTH_TOKEN", secrets.token_hex(16))  # else Ray writes one to ~/.ray/auth_token
        start = time.monotonic()
        ray.init(num_cpus=2, include_dashboard=False, object_store_memory=100 * 2**20, log_to_driver=False)
        print(f"\nRay start-up: {time.monotonic() - start:.1f} s")
        try:
            yield ray.get_runtime_context().gcs_address
        finally:
            ray.shutdown()


def _same(result: list[dict[str, Any]]) -> list[tuple[Any, ...]]:
    return [tuple(t[k] for k in SAME) for t in result]


def _rows(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]


def _ray_tasks(ray: Any, name: str, count: int) -> int:
    """How many tasks called ``name`` the cluster's timeline shows (polled: workers flush every second)."""
    seen = 0
    for _ in range(20):
        seen = sum(e.get("cat") == f"task::{name}" for e in ray.timeline())
        if seen >= count:
            break
        time.sleep(0.5)
    return seen


@needs_ray
@pytest.mark.slow  # one test, so that pytest-xdist does not start a second cluster in another worker
def test_three_cases_on_ray_give_the_local_results(cases: Path, local: EvalResult, cluster: str) -> None:
    import ray

    out = cases.parent / "on-ray"
    start = time.monotonic()
    done = subprocess.run(
        [sys.executable, "-m", "roboasm.cli", "eval", str(cases), "--out", str(out), "--ray", cluster],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    print(f"\nroboasm eval --ray (a second process, connecting): {time.monotonic() - start:.1f} s")
    assert done.returncode == 0, done.stderr
    assert "| case | provider |" in done.stdout
    data = json.loads((out / "results.json").read_text())
    assert len(data["trials"]) == 6 and _same(data["trials"]) == _same([asdict(t) for t in local.trials])
    assert sum(t["ok"] for t in data["trials"]) == 3
    assert all("InternalServerError" in t["stop_reason"] for t in data["trials"] if not t["ok"])
    assert _rows(data["summary"]) == _rows(local.rows)
    assert sorted(p.name for p in (out / "runs").iterdir()) == ["c01", "c02", "c03"]
    assert _ray_tasks(ray, "_pid_trial", 6) == 6  # the CLI's trials were tasks on this cluster
    assert ray.get(ray.remote(lambda: 42).remote()) == 42  # and the CLI left the cluster up

    spec = load_cases(cases)
    failing = EvalFile.model_validate(spec.model_dump() | {"providers": spec.providers[1:]})
    start = time.monotonic()
    result = run_eval(failing, cases.parent / "here", ray_address=cluster)
    print(f"run_eval on Ray (this process, connected), 3 failing trials: {time.monotonic() - start:.1f} s")
    assert _same([asdict(t) for t in result.trials]) == _same([asdict(t) for t in local.trials if not t.ok])
    assert len(result.pids) == 3 and not set(result.pids) & {os.getpid(), *local.pids}
    for pid in set(result.pids):  # a worker of our cluster: its title is ray::<task> or ray::IDLE
        assert Path(f"/proc/{pid}/cmdline").read_bytes().startswith(b"ray::")


@needs_ray
def test_a_bad_ray_address_is_one_line(cases: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "roboasm.cli", "eval", str(cases), "--ray", "127.0.0.1:1"],
        capture_output=True,
        text=True,
        timeout=120,  # only so that a hang fails
        check=False,
        cwd=cases.parent,
    )
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.strip().splitlines() == [
        "roboasm: error: 127.0.0.1:1: cannot reach a Ray cluster: Connection refused "
        "(a running cluster's address: auto, HOST:PORT or ray://HOST:10001)"
    ]
    assert not (cases.parent / "runs").exists()


def test_without_ray_installed_the_error_names_the_extra(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now raises ImportError
    (tmp_path / "c.yaml").write_text(f"cases: [{{design: {PULLEY}, task: x}}]\n")
    with pytest.raises(SystemExit) as stop:
        main(["eval", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "out"), "--ray", "auto"])
    err = capsys.readouterr().err
    assert stop.value.code == 2
    assert err == "roboasm: error: --ray auto: Ray is not installed (pip install 'roboasm[ray]')\n"
