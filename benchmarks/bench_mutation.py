"""Mutation testing of the modules that carry the product's promises: do their tests notice a wrong rule?

Run by hand (slow, never in CI): ``.venv/bin/python benchmarks/bench_mutation.py [--module NAME ...]``
with NAME one of the keys of :data:`TARGETS` (or a source path); ``--list`` prints the mutants
without running anything, ``--max-minutes M`` stops starting mutants of a module after M minutes
(the rest are reported as not run). Prints, per module, the mutation score (killed / total) and
each surviving mutant: file, line, the original code and the mutated code.

The mutator is written here on Python's ``ast`` rather than taken from PyPI, and on purpose:

* mutmut 3.10 installs and runs offline here (staged copy with a ``[tool.mutmut]`` section, a
  test subset in ``pytest_add_cli_args_test_selection``), but its operator set makes 209 mutants
  for ``verify/happened.py`` and 788 for ``verify/postconditions.py`` -- most of them removing an
  argument of a call that builds a message, or wrapping a string in ``XX`` -- and each costs
  10-70 s of tests on a 2-core machine: hours per module. It also switches mutants on in the
  pytest process only, so code that runs in the sandboxed child (``runner/child.py``, started with
  ``python -I`` from the installed tree) is never mutated there.
* cosmic-ray (TOML config, a session sqlite file) was not tried: by its documentation it runs a
  whole test command per mutant over a still larger operator set (every comparison replaced by
  every other), so the same cost.

So this file applies a small, chosen set of operators, the ones that break a rule rather than a
wording: comparisons swapped (``<``/``<=``, ``>``/``>=``, ``==``/``!=``, ``is``/``is not``,
``in``/``not in``), ``and``/``or`` swapped, ``not`` removed, numeric constants changed (``x -> x*10``
and ``x -> 0``, ``0 -> 1``; not in subscripts, which only index arrays), ``return None`` put first in
every function annotated to return ``... | None``, and every ``if`` condition (statement or
expression) forced to True and to False, but for ``if TYPE_CHECKING:`` (type-only imports).
``assert`` statements (type narrowing) are left alone.

Each mutant is written over the real source file (so that a sandboxed child started with
``python -I`` from the installed tree runs it too), with a fresh mtime and no stale bytecode, the
module's tests are run with ``pytest -x -q -p no:cacheprovider`` under a timeout, and the original
bytes and mtime are put back in ``finally`` (also on Ctrl-C or SIGTERM). A mutant is *killed* if the
tests fail, *timeout* if they run past 3x the clean run (counted as detected), *survived* if they pass.
Tests that already fail on the clean tree are deselected first, and named. The test files run in the
order given, so the file of the first failing test (printed per mutant, counted per module) is one
that kills the mutant while the files before it let it live.
"""

from __future__ import annotations

import argparse
import ast
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_VERIFY_TESTS = (
    "tests/test_postconditions.py",
    "tests/test_wrong_scripts.py",
    "tests/test_verify.py",
    "tests/test_mutants_verify.py",  # last: what it kills, the others let live
)
TARGETS: dict[str, tuple[str, tuple[str, ...]]] = {
    "happened": ("src/roboasm/verify/happened.py", _VERIFY_TESTS),
    "postconditions": ("src/roboasm/verify/postconditions.py", _VERIFY_TESTS),
    "common": ("src/roboasm/verify/common.py", _VERIFY_TESTS),
    **{
        name: (f"src/roboasm/behaviors/{name}.py", ("tests/test_behaviors.py", *_VERIFY_TESTS))
        for name in (
            "pick",
            "move",
            "place",
            "insert",
            "fasten",
            "release",
            "home",
            "detect",
            "changetool",
            "clamp",
        )
    },
    # verify_plan is called by tests/test_plan.py (and, end to end, tests/test_examples.py: too slow here).
    "plan": ("src/roboasm/verify/plan.py", ("tests/test_plan.py", "tests/test_mutants_verify.py")),
    "checks": ("src/roboasm/runner/checks.py", ("tests/test_runner_static.py",)),
    "host": ("src/roboasm/runner/host.py", ("tests/test_runner_isolation.py",)),
    "child": (
        "src/roboasm/runner/child.py",
        ("tests/test_runner_proxy.py", "tests/test_runner_isolation.py"),
    ),
    "handling": (
        "src/roboasm/workcell/handling.py",
        ("tests/test_handling.py", "tests/test_wrong_scripts.py"),
    ),
}
"""Module key -> (source file, the tests that should kill its mutants), most important first."""

_SWAP_CMP: dict[type[ast.cmpop], type[ast.cmpop]] = {
    ast.Lt: ast.LtE,
    ast.LtE: ast.Lt,
    ast.Gt: ast.GtE,
    ast.GtE: ast.Gt,
    ast.Eq: ast.NotEq,
    ast.NotEq: ast.Eq,
    ast.Is: ast.IsNot,
    ast.IsNot: ast.Is,
    ast.In: ast.NotIn,
    ast.NotIn: ast.In,
}


@dataclass(frozen=True)
class Mutant:
    index: int
    """Position of the mutated node in ``ast.walk`` order of the original tree."""
    kind: str
    arg: str
    line: int
    original: str
    mutated: str


@dataclass
class Outcome:
    mutant: Mutant
    status: str  # killed, survived, timeout
    seconds: float
    killer: str = ""
    """The test file of the first failing test (with ``-x``, the files before it let the mutant live)."""


def _parents(tree: ast.AST) -> dict[ast.AST, ast.AST]:
    return {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}


def _inside(node: ast.AST, parents: dict[ast.AST, ast.AST], kinds: tuple[type[ast.AST], ...]) -> bool:
    while node in parents:
        parent = parents[node]
        if isinstance(parent, kinds):
            return True
        if isinstance(parent, ast.Subscript) and node is parent.slice and ast.Subscript in kinds:
            return True
        node = parent
    return False


def _returns_optional(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> bool:
    text = ast.unparse(fn.returns) if fn.returns is not None else ""
    return bool(re.search(r"\|\s*None\b|\bNone\s*\||Optional\[", text))


def _sites(tree: ast.AST) -> Iterator[tuple[int, ast.AST, str, str]]:
    """(walk index, node, kind, argument) for every mutation this file applies."""
    parents = _parents(tree)
    for index, node in enumerate(ast.walk(tree)):
        if _inside(node, parents, (ast.Assert,)):
            continue
        if isinstance(node, ast.Compare):
            for k, op in enumerate(node.ops):
                if type(op) in _SWAP_CMP:
                    yield index, node, "compare", str(k)
        elif isinstance(node, ast.BoolOp):
            yield index, node, "boolop", ""
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
            yield index, node, "not", ""
        elif (
            isinstance(node, ast.Constant)
            and type(node.value) in (int, float)
            and not _inside(node, parents, (ast.Subscript, ast.JoinedStr))
        ):
            if node.value == 0:
                yield index, node, "number", "1"
            else:
                yield index, node, "number", "x10"
                yield index, node, "number", "0"
        elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and _returns_optional(node):
            yield index, node, "return_none", ""
        elif isinstance(node, ast.If | ast.IfExp) and not _type_checking(node):
            yield index, node, "if", "True"
            yield index, node, "if", "False"


def _type_checking(node: ast.If | ast.IfExp) -> bool:
    """``if TYPE_CHECKING:`` guards imports for the type checker only: its mutants are equivalent."""
    return isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING"


def _replace(parents: dict[ast.AST, ast.AST], old: ast.AST, new: ast.AST) -> None:
    parent = parents[old]
    for name, value in ast.iter_fields(parent):
        if value is old:
            setattr(parent, name, new)
            return
        if isinstance(value, list) and any(v is old for v in value):
            value[next(i for i, v in enumerate(value) if v is old)] = new
            return
    raise ValueError("node not found in its parent")


def _apply(source: str, index: int, kind: str, arg: str) -> tuple[str, str, str, int]:
    """(mutated module source, original snippet, mutated snippet, line) for one mutant."""
    tree = ast.parse(source)
    parents = _parents(tree)
    node = list(ast.walk(tree))[index]
    line = getattr(node, "lineno", 0)
    before = ast.unparse(node) if kind != "return_none" else f"def {node.name}(...)"  # type: ignore[attr-defined]
    shown: ast.AST
    if kind == "compare":
        assert isinstance(node, ast.Compare)
        k = int(arg)
        node.ops[k] = _SWAP_CMP[type(node.ops[k])]()
        shown = node
    elif kind == "boolop":
        assert isinstance(node, ast.BoolOp)
        node.op = ast.Or() if isinstance(node.op, ast.And) else ast.And()
        shown = node
    elif kind == "not":
        assert isinstance(node, ast.UnaryOp)
        _replace(parents, node, node.operand)
        shown = node.operand
    elif kind == "number":
        assert isinstance(node, ast.Constant)
        value = {"1": 1, "0": 0, "x10": node.value * 10}[arg]
        new = ast.Constant(type(node.value)(value))
        context = parents[node]  # shown with the expression around it, to tell which constant
        while isinstance(context, ast.UnaryOp | ast.keyword | ast.arg) and context in parents:
            context = parents[context]
        if isinstance(context, ast.expr):
            before = ast.unparse(context)
        _replace(parents, node, new)
        shown = context if isinstance(context, ast.expr) else new
    elif kind == "return_none":
        assert isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
        doc = ast.get_docstring(node, clean=False) is not None
        node.body.insert(1 if doc else 0, ast.Return(ast.Constant(None)))
        after = f"return None first in {node.name}()"
        return ast.unparse(ast.fix_missing_locations(tree)), before, after, line
    elif kind == "if":
        assert isinstance(node, ast.If | ast.IfExp)
        before = ast.unparse(node.test)
        node.test = ast.Constant(arg == "True")
        return ast.unparse(ast.fix_missing_locations(tree)), f"if {before}", f"if {arg}", line
    else:
        raise ValueError(kind)
    return ast.unparse(ast.fix_missing_locations(tree)), before, ast.unparse(shown), line


def mutants(path: Path) -> list[Mutant]:
    source = path.read_text()
    out = []
    for index, _node, kind, arg in _sites(ast.parse(source)):
        _, before, after, line = _apply(source, index, kind, arg)
        out.append(Mutant(index, kind, arg, line, before, after))
    return sorted(out, key=lambda m: (m.line, m.index, m.kind, m.arg))


def _short(text: str, width: int = 100) -> str:
    text = " ".join(text.split())
    return text if len(text) <= width else text[: width - 3] + "..."


def _pytest(tests: tuple[str, ...], extra: list[str], timeout: float) -> tuple[int | None, str, float]:
    """(exit code or None on timeout, output, seconds) of one pytest run in its own process group."""
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-p", "no:xdist", *tests]
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    t0 = time.perf_counter()
    pipe, merged = subprocess.PIPE, subprocess.STDOUT
    proc = subprocess.Popen(
        [*cmd, *extra], cwd=ROOT, env=env, stdout=pipe, stderr=merged, text=True, start_new_session=True
    )
    try:
        out, _ = proc.communicate(timeout=timeout)
        return proc.returncode, out, time.perf_counter() - t0
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        return None, "", time.perf_counter() - t0
    except BaseException:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise


def _drop_bytecode(path: Path) -> None:
    for pyc in (path.parent / "__pycache__").glob(f"{path.stem}.*.pyc"):
        pyc.unlink(missing_ok=True)


def _on_signal(signum: int, _frame: object) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def run_module(
    key: str,
    max_minutes: float | None,
    sample: int | None = None,
    lines: set[int] | None = None,
    only_tests: tuple[str, ...] | None = None,
) -> tuple[list[Outcome], int]:
    """Outcomes of the mutants of one target (all, those on ``lines``, or ``sample`` of them evenly
    spread over the file), and how many were left out (sampled out, or not run for lack of time)."""
    rel, tests = TARGETS[key]
    tests = only_tests or tests
    path = ROOT / rel
    original = path.read_bytes()
    stat = path.stat()
    source = original.decode()
    every = [m for m in mutants(path) if lines is None or m.line in lines]
    found = every
    if sample is not None and sample < len(every):
        found = [every[round(i * len(every) / sample)] for i in range(sample)]
    left_out = len(every) - len(found)
    print(f"\n== {key}: {rel}, {len(found)} of {len(every)} mutants, tests: {' '.join(tests)}", flush=True)

    code, out, clean = _pytest(tests, ["-rf", "--continue-on-collection-errors", "--maxfail=1000"], 1800)
    failing = sorted(set(re.findall(r"^FAILED (\S+?::\S+)", out, re.MULTILINE)))
    deselect = [arg for test in failing for arg in ("--deselect", test)]
    if failing:
        print(f"   already failing on the clean tree, deselected: {', '.join(failing)}")
    if code not in (0, 1) or (code == 1 and not failing):
        raise SystemExit(f"the clean run of {key}'s tests failed (exit {code}):\n{out[-3000:]}")
    timeout = max(60.0, 3 * clean)
    print(f"   clean run {clean:.0f} s; timeout per mutant {timeout:.0f} s", flush=True)

    outcomes: list[Outcome] = []
    start = time.perf_counter()
    for n, mutant in enumerate(found):
        if max_minutes is not None and time.perf_counter() - start > 60 * max_minutes:
            print(f"   stopped after {max_minutes:g} minutes: {len(found) - n} mutants not run")
            return outcomes, left_out + len(found) - n
        text, *_ = _apply(source, mutant.index, mutant.kind, mutant.arg)
        try:
            path.write_text(text)
            fresh = stat.st_mtime + 1000 + n
            os.utime(path, (fresh, fresh))
            _drop_bytecode(path)
            code, out, seconds = _pytest(tests, [*deselect, "-rfE"], timeout)
        finally:
            path.write_bytes(original)
            os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
            _drop_bytecode(path)
        status = "timeout" if code is None else "survived" if code == 0 else "killed"
        if code == 5:
            raise SystemExit(f"no test ran for {key}: check TARGETS")
        first = re.search(r"^(?:FAILED|ERROR) (tests/[^:\s]+)", out, re.MULTILINE)
        killer = first.group(1) if first and status == "killed" else ""
        outcomes.append(Outcome(mutant, status, seconds, killer))
        where = f"{rel}:{mutant.line}"
        print(
            f"   [{n + 1}/{len(found)}] {status:8} {seconds:5.1f} s  {where}  {_short(mutant.mutated, 60)}"
            + (f"  ({Path(killer).name})" if killer else ""),
            flush=True,
        )
    return outcomes, left_out


def report(key: str, outcomes: list[Outcome], not_run: int) -> str:
    rel = TARGETS[key][0]
    killed = sum(o.status == "killed" for o in outcomes)
    timeout = sum(o.status == "timeout" for o in outcomes)
    lines = [
        f"{key} ({rel}): score {killed + timeout}/{len(outcomes)}"
        + (f" ({100 * (killed + timeout) / len(outcomes):.0f} %)" if outcomes else "")
        + f", killed {killed}, timeout {timeout}, survived {len(outcomes) - killed - timeout}"
        + (f", not run {not_run} (sampled out or out of time)" if not_run else "")
    ]
    by_file: dict[str, int] = {}
    for o in outcomes:
        if o.killer:
            by_file[o.killer] = by_file.get(o.killer, 0) + 1
    if by_file:
        lines.append(
            "  first failing test file: " + ", ".join(f"{Path(f).name} {n}" for f, n in by_file.items())
        )
    for o in outcomes:
        if o.status == "survived":
            m = o.mutant
            lines.append(
                f"  survived {rel}:{m.line} [{m.kind}] {_short(m.original)}  ->  {_short(m.mutated)}"
            )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--module", action="append", help="a key of TARGETS or a source path (repeatable)")
    parser.add_argument("--list", action="store_true", help="print the mutants, run nothing")
    parser.add_argument("--max-minutes", type=float, help="stop starting mutants of a module after this")
    parser.add_argument(
        "--sample", type=int, help="run only N mutants per module, evenly spread over the file"
    )
    parser.add_argument("--lines", help="only the mutants on these source lines: 46,52")
    parser.add_argument("--tests", nargs="+", help="run these test files instead of the module's own")
    args = parser.parse_args(argv)
    lines = {int(n) for n in args.lines.split(",")} if args.lines else None
    by_path = {rel: key for key, (rel, _) in TARGETS.items()}
    keys = [by_path.get(m, m) for m in args.module] if args.module else list(TARGETS)
    unknown = [k for k in keys if k not in TARGETS]
    if unknown:
        parser.error(f"unknown module {unknown}; choose from {', '.join(TARGETS)}")
    if args.list:
        for key in keys:
            rel = TARGETS[key][0]
            found = [m for m in mutants(ROOT / rel) if lines is None or m.line in lines]
            print(f"== {key}: {rel}, {len(found)} mutants")
            for m in found:
                print(f"  {rel}:{m.line} [{m.kind}] {_short(m.original, 60)}  ->  {_short(m.mutated, 60)}")
        return
    signal.signal(signal.SIGTERM, _on_signal)
    signal.signal(signal.SIGHUP, _on_signal)
    summaries = []
    for key in keys:
        outcomes, not_run = run_module(key, args.max_minutes, args.sample, lines, tuple(args.tests or ()))
        summaries.append(report(key, outcomes, not_run))
        print("\n" + summaries[-1], flush=True)
    print("\n== summary\n" + "\n".join(summaries))


if __name__ == "__main__":
    main()
