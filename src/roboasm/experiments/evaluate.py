"""``roboasm eval CASES``: (design, task) cases x providers x trials, in a local process pool or on Ray.

Each trial is a whole ``roboasm run`` in its own run folder (so every trial keeps its store and
report). Reported per case and provider: assemblies verified, subtasks verified, pass@k (the
unbiased estimator over the trials), attempts per verified subtask, model calls, tokens, cost and
wall time; written as CSV, JSON and Markdown, and a bar chart (PNG).

With ``ray_address`` (``roboasm eval --ray ADDRESS``, the optional extra ``roboasm[ray]``) the
trials are Ray tasks of one CPU each on an existing cluster; the results are the same as locally,
in the same order. The Ray workers write the run folders under ``out`` themselves: on a cluster of
several machines ``out`` (and the design folders) must be on a filesystem all of them share, and
every node needs roboasm installed.
"""

from __future__ import annotations

import csv
import json
import logging
import math
import os
import socket
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, TypeAlias

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from roboasm.errors import InputError, RoboasmError

__all__ = ["Case", "EvalFile", "EvalResult", "Job", "TrialResult", "load_cases", "pass_at_k", "run_eval"]


class Case(BaseModel):
    """One (design, task) pair."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    design: str
    task: str
    name: str = ""


class EvalFile(BaseModel):
    """A cases file: the cases, the providers (``--llm`` specs) and the trials of each."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    cases: list[Case] = Field(min_length=1)
    providers: list[str] = Field(default_factory=lambda: ["builtin"], min_length=1)
    trials: int = Field(default=1, ge=1, le=100)
    max_attempts: int = Field(default=5, ge=1)


@dataclass(frozen=True)
class TrialResult:
    """One run of one case with one provider."""

    case: str
    provider: str
    trial: int
    ok: bool
    status: str
    verified: int
    subtasks: int
    attempts: int
    model_calls: int
    tokens: int
    cost_usd: float
    seconds: float
    stop_reason: str


def load_cases(path: Path) -> EvalFile:
    """Read a cases file (YAML or JSON); bad content is a one-line error naming the field."""
    if not path.is_file():
        raise InputError(
            "cases file not found", str(path), "a YAML or JSON file with cases:, providers:, trials:"
        )
    try:
        return EvalFile.model_validate(yaml.safe_load(path.read_text(encoding="utf-8")))
    except yaml.YAMLError as exc:
        raise InputError(f"not YAML/JSON: {str(exc).splitlines()[0]}", str(path)) from None
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        raise InputError(
            f"{where}: {first['msg']}", str(path), "see roboasm.experiments.evaluate.EvalFile"
        ) from None


Job: TypeAlias = tuple[Case, str, int, str, int]
"""One trial: the case, the provider, the trial number, its run folder and the attempts per subtask."""

_RAY_HINT = "a running cluster's address: auto, HOST:PORT or ray://HOST:10001"


def _trial(job: Job) -> TrialResult:
    """Run one trial (in a worker process)."""
    from roboasm.pipeline.budget import RunOptions
    from roboasm.pipeline.jobs import start_run

    case, provider, trial, out, attempts = job
    start = time.monotonic()
    outcome = start_run(
        Path(case.design), case.task, provider, Path(out), RunOptions(max_attempts=attempts, pictures=False)
    )
    r = outcome.record
    totals = r.totals()
    return TrialResult(
        case=case.name or case.design,
        provider=provider,
        trial=trial,
        ok=outcome.ok,
        status=r.status,
        verified=len(r.verified()),
        subtasks=len(r.plan),
        attempts=sum(len(s.attempts) for s in r.steps),
        model_calls=int(totals["model_calls"]),
        tokens=int(totals["input_tokens"] + totals["output_tokens"]),
        cost_usd=totals["cost_usd"],
        seconds=round(time.monotonic() - start, 2),
        stop_reason=r.stop_reason,
    )


def pass_at_k(n: int, c: int, k: int) -> float:
    """Probability that at least one of k trials drawn from n (c of them successes) succeeds."""
    if n - c < k:
        return 1.0
    return 1.0 - math.comb(n - c, k) / math.comb(n, k)


@dataclass(frozen=True)
class EvalResult:
    """Every trial and the summary rows (and the process id that ran each trial, which is not saved)."""

    trials: list[TrialResult]
    rows: list[dict[str, Any]]
    pids: list[int] = field(default_factory=list)

    def lines(self) -> list[str]:
        """The summary as a Markdown table."""
        return _markdown(self.rows).splitlines()

    def save(self, folder: Path) -> list[Path]:
        """``trials.csv``, ``summary.csv``, ``results.json``, ``results.md`` and ``success.png``."""
        folder.mkdir(parents=True, exist_ok=True)
        paths = [
            _csv(folder / "trials.csv", [asdict(t) for t in self.trials]),
            _csv(folder / "summary.csv", self.rows),
        ]
        data = {"trials": [asdict(t) for t in self.trials], "summary": self.rows}
        (folder / "results.json").write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
        (folder / "results.md").write_text(_markdown(self.rows) + "\n", encoding="utf-8")
        return [
            *paths,
            folder / "results.json",
            folder / "results.md",
            _plot(folder / "success.png", self.rows),
        ]


def run_eval(spec: EvalFile, out: Path, *, workers: int = 2, ray_address: str | None = None) -> EvalResult:
    """Run every (case, provider, trial); trials' run folders go under ``out``.

    Locally in a pool of ``workers`` processes, or, with ``ray_address``, as Ray tasks on that cluster
    (an existing connection of this process is reused; the cluster is never shut down).
    """
    jobs = [
        (
            _absolute(case),
            provider,
            t,
            str(out.absolute() / "runs" / f"c{k:02d}" / _safe(provider) / f"t{t:02d}"),
            spec.max_attempts,
        )
        for k, case in enumerate(spec.cases, 1)
        for provider in spec.providers
        for t in range(1, spec.trials + 1)
    ]
    done = _in_pool(jobs, workers) if ray_address is None else _on_ray(jobs, ray_address)
    trials = [t for t, _ in done]
    return EvalResult(trials, _summary(trials), pids=[pid for _, pid in done])


def _absolute(case: Case) -> Case:
    """The case with its design as an absolute path (Ray workers do not start in our folder), same name."""
    return case.model_copy(
        update={"name": case.name or case.design, "design": str(Path(case.design).absolute())}
    )


def _pid_trial(job: Job) -> tuple[TrialResult, int]:
    """Run one trial; also say which process ran it."""
    return _trial(job), os.getpid()


def _in_pool(jobs: list[Job], workers: int) -> list[tuple[TrialResult, int]]:
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(_pid_trial, jobs))


def _on_ray(jobs: list[Job], address: str) -> list[tuple[TrialResult, int]]:
    """Each trial a Ray task of one CPU (no retries, as locally); results in job order."""
    ray = _ray(address)
    task = ray.remote(num_cpus=1, max_retries=0)(_pid_trial)
    refs = [task.remote(job) for job in jobs]
    try:
        done: list[tuple[TrialResult, int]] = ray.get(refs)
    except KeyboardInterrupt:  # do not leave our trials running on the cluster
        for ref in refs:
            ray.cancel(ref, force=True)
        raise
    except ray.exceptions.RayTaskError as exc:  # a trial raised: ours as our one line, else as is
        raise (exc.cause if isinstance(exc.cause, RoboasmError) else exc) from None
    except ray.exceptions.RayError as exc:  # the cluster failed (a worker or node died, ...)
        raise RoboasmError(f"Ray cluster at {address}: {_first_line(exc)}") from None
    return done


def _ray(address: str) -> Any:
    """The ``ray`` module, connected to the cluster at ``address`` unless this process already is."""
    try:
        import ray
    except ImportError:
        raise InputError("Ray is not installed", f"--ray {address}", "pip install 'roboasm[ray]'") from None
    if not ray.is_initialized():
        _reachable(address)
        try:
            ray.init(
                address=address, ignore_reinit_error=True, log_to_driver=False, logging_level=logging.WARNING
            )
        except (ConnectionError, RuntimeError, ValueError) as exc:
            raise InputError(f"cannot connect to Ray: {_first_line(exc)}", address, _RAY_HINT) from None
    return ray


def _reachable(address: str, timeout: float = 5.0) -> None:
    """Fail fast on a HOST:PORT nobody listens on (Ray itself retries for minutes)."""
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        return  # "auto" or a malformed address: Ray's own message says more
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout).close()
    except OSError as exc:
        raise InputError(f"cannot reach a Ray cluster: {exc.strerror or exc}", address, _RAY_HINT) from None


def _first_line(exc: BaseException) -> str:
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0]


def _safe(text: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in text)


def _summary(trials: list[TrialResult]) -> list[dict[str, Any]]:
    groups: dict[tuple[str, str], list[TrialResult]] = {}
    for t in trials:
        groups.setdefault((t.case, t.provider), []).append(t)
    return [_row(case, provider, group) for (case, provider), group in groups.items()]


def _row(case: str, provider: str, group: list[TrialResult]) -> dict[str, Any]:
    n, c = len(group), sum(t.ok for t in group)
    subtasks = sum(t.subtasks for t in group) or 1
    verified = sum(t.verified for t in group)
    row: dict[str, Any] = {
        "case": case,
        "provider": provider,
        "trials": n,
        "assembly_success": round(c / n, 4),
        "subtask_success": round(verified / subtasks, 4),
        "attempts_per_verified": round(sum(t.attempts for t in group) / max(verified, 1), 3),
        "model_calls": sum(t.model_calls for t in group) / n,
        "tokens": sum(t.tokens for t in group) / n,
        "cost_usd": round(sum(t.cost_usd for t in group) / n, 6),
        "seconds": round(sum(t.seconds for t in group) / n, 2),
    }
    row |= {f"pass@{k}": round(pass_at_k(n, c, k), 4) for k in range(1, n + 1)}
    return row


def _csv(path: Path, rows: list[dict[str, Any]]) -> Path:
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with path.open("w", newline="", encoding="utf-8") as out:
        writer = csv.DictWriter(out, fieldnames=keys)
        writer.writeheader()
        writer.writerows(rows)
    return path


def _markdown(rows: list[dict[str, Any]]) -> str:
    keys = list(dict.fromkeys(k for r in rows for k in r))
    head = "| " + " | ".join(keys) + " |\n|" + "---|" * len(keys)
    body = ["| " + " | ".join(str(r.get(k, "")) for k in keys) + " |" for r in rows]
    return "\n".join([head, *body])


def _plot(path: Path, rows: list[dict[str, Any]]) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = [f"{r['case']}\n{r['provider']}" for r in rows]
    fig, ax = plt.subplots(figsize=(max(4.0, 1.6 * len(rows)), 3.2))
    ax.bar(range(len(rows)), [r["assembly_success"] for r in rows], label="assembly")
    ax.plot(range(len(rows)), [r["subtask_success"] for r in rows], "o", color="black", label="subtasks")
    ax.set_xticks(range(len(rows)), labels, fontsize=7)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
