"""``roboasm eval``: a three-case file run in a local process pool, with a provider that fails."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from roboasm.cli import main
from roboasm.errors import InputError
from roboasm.experiments.evaluate import load_cases, pass_at_k

from .conftest import ROOT
from .fake_llm_server import FakeLLM
from .renamed import renamed_copy

PULLEY = ROOT / "examples" / "pulley_block"


def test_pass_at_k_is_the_unbiased_estimator() -> None:
    assert pass_at_k(5, 0, 1) == 0.0 and pass_at_k(5, 5, 3) == 1.0
    assert pass_at_k(4, 1, 1) == pytest.approx(0.25) and pass_at_k(4, 1, 2) == pytest.approx(0.5)


def three_cases(folder: Path, server_url: str, trials: int) -> Path:
    """``folder/cases.yaml``: the pulley, a renamed copy and the pulley with another task, with the
    built-in planner and a provider whose server always fails."""
    renamed_copy(PULLEY, folder / "renamed")
    cases = {
        "cases": [
            {"design": str(PULLEY), "task": "Assemble the pulley block", "name": "pulley"},
            {"design": str(folder / "renamed"), "task": "Assemble it", "name": "renamed"},
            {"design": str(PULLEY), "task": "Put the pulley on", "name": "pulley-2"},
        ],
        "providers": ["builtin", f"openai-compatible:down@{server_url}"],
        "trials": trials,
        "max_attempts": 2,
    }
    (folder / "cases.yaml").write_text(json.dumps(cases))
    return folder / "cases.yaml"


def test_three_cases_locally(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with FakeLLM([500] * 50) as server:
        three_cases(tmp_path, server.url, trials=2)
        main(["eval", str(tmp_path / "cases.yaml"), "--out", str(tmp_path / "eval"), "--workers", "2"])
    rows = list(csv.DictReader((tmp_path / "eval" / "summary.csv").open()))
    assert len(rows) == 6
    for row in rows:
        working = row["provider"] == "builtin"
        assert float(row["assembly_success"]) == (1.0 if working else 0.0)
        assert float(row["pass@2"]) == (1.0 if working else 0.0)
    trials = json.loads((tmp_path / "eval" / "results.json").read_text())["trials"]
    assert len(trials) == 12 and all("InternalServerError" in t["stop_reason"] for t in trials if not t["ok"])
    assert (tmp_path / "eval" / "success.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "| case | provider |" in capsys.readouterr().out


def test_a_bad_cases_file_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "c.yaml").write_text("cases: []\n")
    with pytest.raises(SystemExit) as stop:
        main(["eval", str(tmp_path / "c.yaml")])
    assert stop.value.code == 2 and "cases: List should have at least 1 item" in capsys.readouterr().err
    (tmp_path / "d.yaml").write_text("cases: [{design: x, task: y}]\ntrials: 0\n")
    with pytest.raises(InputError, match="trials: Input should be greater than or equal to 1"):
        load_cases(tmp_path / "d.yaml")
