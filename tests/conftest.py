"""Shared, expensive fixtures: the truck is extracted once per test session."""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[1]
TRUCK = ROOT / "examples" / "skateboard_truck"

CANARY = "roboasm-canary-7f3a9c"
os.environ["ROBOASM_TEST_SECRET"] = CANARY
"""A secret every process of the session inherits, set before any fork server starts: no isolated
script may see it (``test_runner_isolation`` checks every run's output for it)."""


def load_make_truck() -> ModuleType:
    """Import the truck generator script as a module."""
    spec = importlib.util.spec_from_file_location("make_truck", TRUCK / "make_truck.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["make_truck"] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def make_truck() -> ModuleType:
    return load_make_truck()


@pytest.fixture(scope="session")
def truck_result():  # type: ignore[no-untyped-def]
    from roboasm.design.extract import extract_design

    return extract_design(TRUCK)


@pytest.fixture(scope="session")
def truck(truck_result):  # type: ignore[no-untyped-def]
    return truck_result.assembly


@pytest.fixture(scope="session")
def by_name(truck):  # type: ignore[no-untyped-def]
    """CAD name -> list of part ids, in tree order."""
    out: dict[str, list[str]] = {}
    for p in truck.parts:
        out.setdefault(p.name, []).append(p.id)
    return out


@pytest.fixture(scope="session")
def layout():  # type: ignore[no-untyped-def]
    """The truck's workcell layout (read once)."""
    from roboasm.workcell.layout import load_layout

    return load_layout(TRUCK)


@pytest.fixture
def sim(layout):  # type: ignore[no-untyped-def]
    """A fresh simulated cell for one test."""
    from roboasm.workcell.sim import Simulation

    return Simulation(layout)


@pytest.fixture
def sdk_keys(monkeypatch: pytest.MonkeyPatch) -> None:
    """Dummy API keys, so the real SDK providers start (they talk to the local fake server only)."""
    monkeypatch.setenv("ANTHROPIC_API_KEY", "test-key")
    monkeypatch.setenv("OPENAI_API_KEY", "test-key")
