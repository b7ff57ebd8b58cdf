"""Static checks before a script runs: a first filter, never the boundary (the isolated runner is).

Rejected: code that does not compile; no ``main(workcell)``; imports outside :data:`ALLOWED_IMPORTS`;
a bare ``except:``; an ``except`` around workcell commands that discards the error (its body only
passes, continues, prints or returns); calls of :data:`FORBIDDEN_CALLS` and dunder attribute access
(the classic routes out of a restricted namespace). Lint findings (pyflakes-level, via ruff when it
is installed) are reported as warnings.
"""

from __future__ import annotations

import ast
import functools
import json
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from roboasm.failures import Failure

__all__ = ["ALLOWED_IMPORTS", "FORBIDDEN_CALLS", "CheckReport", "Finding", "static_check"]

ALLOWED_IMPORTS = frozenset(
    {
        "roboasm.api",
        "math",
        "numpy",
        "typing",
        "dataclasses",
        "itertools",
        "functools",
        "collections",
        "__future__",
    }
)
FORBIDDEN_CALLS = frozenset(
    {
        "eval",
        "exec",
        "compile",
        "open",
        "__import__",
        "globals",
        "locals",
        "vars",
        "getattr",
        "setattr",
        "delattr",
        "breakpoint",
        "input",
    }
)
_DISCARD = "discards the error"


@dataclass(frozen=True)
class Finding:
    """One static finding at a line."""

    rule: str
    line: int
    message: str
    severity: Literal["error", "warning"] = "error"


_REMEMBERED = 256
"""Reports kept by :func:`static_check`: more than the replies of one run in flight at once."""


@dataclass(frozen=True)
class CheckReport:
    """All findings; the script may run only if there is no error."""

    findings: tuple[Finding, ...] = ()

    @property
    def ok(self) -> bool:
        """True if nothing blocks the run."""
        return not any(f.severity == "error" for f in self.findings)

    def failure(self, source: str) -> Failure | None:
        """The first blocking finding as feedback (with the number of further ones)."""
        errors = [f for f in self.findings if f.severity == "error"]
        if not errors:
            return None
        first = errors[0]
        more = f" ({len(errors) - 1} more problems)" if len(errors) > 1 else ""
        return Failure.at("static", first.rule, first.message + more, source, first.line)


def static_check(source: str, lint: bool = True) -> CheckReport:
    """Check ``source`` without running it (remembered by text: the pipeline checks a reply as it
    arrives, off the validation path, and the judge then finds the report ready)."""
    return _checked(source, lint)


@functools.lru_cache(maxsize=_REMEMBERED)
def _checked(source: str, lint: bool) -> CheckReport:
    try:
        tree = ast.parse(source)
        compile(tree, "<script>", "exec")
    except SyntaxError as exc:
        return CheckReport((Finding("SyntaxError", exc.lineno or 1, f"does not compile: {exc.msg}"),))
    findings = _main(tree) + _imports(tree) + _handlers(tree) + _escapes(tree)
    if lint:
        findings += _lint(source)
    return CheckReport(tuple(sorted(findings, key=lambda f: (f.severity != "error", f.line))))


def _main(tree: ast.Module) -> list[Finding]:
    mains = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main"]
    if not mains:
        return [Finding("NoMain", 1, "the script must define main(workcell) at module level")]
    args = mains[0].args
    if len(args.args) != 1 or args.vararg or args.kwonlyargs:
        return [Finding("BadMain", mains[0].lineno, "main must take exactly one argument: main(workcell)")]
    return []


def _imports(tree: ast.Module) -> list[Finding]:
    out = []
    allowed = ", ".join(sorted(ALLOWED_IMPORTS - {"__future__"}))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            names = [node.module or ""] if node.level == 0 else ["." * node.level]
        else:
            continue
        for name in names:
            if not any(name == ok or name.startswith(ok + ".") for ok in ALLOWED_IMPORTS):
                out.append(
                    Finding(
                        "ForbiddenImport",
                        node.lineno,
                        f"import of {name!r} is not allowed; allowed: {allowed}",
                    )
                )
    return out


def _handlers(tree: ast.Module) -> list[Finding]:
    out = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Try):
            continue
        guards_calls = any(isinstance(n, ast.Call) for stmt in node.body for n in ast.walk(stmt))
        for handler in node.handlers:
            if handler.type is None:
                out.append(
                    Finding(
                        "BareExcept",
                        handler.lineno,
                        "a bare except: hides every error; catch the specific workcell error and handle it",
                    )
                )
            elif guards_calls and _discards(handler):
                out.append(
                    Finding(
                        "SwallowedError",
                        handler.lineno,
                        f"this except around workcell commands {_DISCARD}: a failed command must stop "
                        "the script or be handled (retry differently, then raise); do not skip it",
                    )
                )
    return out


def _discards(handler: ast.ExceptHandler) -> bool:
    """True if the handler neither raises nor does anything but pass/continue/print/return."""
    if any(isinstance(n, ast.Raise) for n in ast.walk(handler)):
        return False
    return all(_trivial(stmt) for stmt in handler.body)


def _trivial(stmt: ast.stmt) -> bool:
    if isinstance(stmt, ast.Pass | ast.Continue | ast.Break | ast.Return):
        return True
    if isinstance(stmt, ast.Expr):
        value = stmt.value
        is_print = (
            isinstance(value, ast.Call) and isinstance(value.func, ast.Name) and value.func.id == "print"
        )
        return is_print or isinstance(value, ast.Constant)
    return False


def _escapes(tree: ast.Module) -> list[Finding]:
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in FORBIDDEN_CALLS:
            out.append(Finding("ForbiddenCall", node.lineno, f"{node.func.id}() is not available to scripts"))
        if isinstance(node, ast.Attribute) and node.attr.startswith("__") and node.attr.endswith("__"):
            out.append(
                Finding("DunderAccess", node.lineno, f"access to {node.attr} is not allowed in scripts")
            )
    return out


def _ruff_binary() -> str | None:
    """The ruff executable of this environment (beside the interpreter), else one on PATH."""
    beside = Path(sys.executable).with_name("ruff")
    return str(beside) if beside.is_file() else shutil.which("ruff")


def _lint(source: str) -> list[Finding]:
    """Pyflakes-level findings from ruff, as warnings (skipped when ruff is not installed)."""
    ruff = _ruff_binary()
    if ruff is None:
        return []
    cmd = [ruff, "check", "--select", "F", "--output-format", "json", "--no-cache", "--isolated", "-"]
    proc = subprocess.run(cmd, input=source, capture_output=True, text=True, timeout=20, check=False)
    try:
        items = json.loads(proc.stdout or "[]")
    except json.JSONDecodeError:
        return []
    return [
        Finding(f"lint:{item['code']}", int(item["location"]["row"]), item["message"], "warning")
        for item in items
    ]
