"""Few-shot examples, shipped as package data: a demonstration plan and one script per plan step.

Each folder under ``agents/examples/`` holds one design's examples (today only ``pulley``: the
pulley block of the repository's ``examples/pulley_block``):

* ``plan.json`` -- the Task Decomposition Agent's demonstration, a JSON list of subtasks;
* ``sNN_<behavior>.py`` -- one script per plan step (``s03_pick.py``), each defining
  ``main(workcell)`` and importing only ``roboasm.api``, ``math`` and ``numpy``.

A script's module docstring starts with a one-line title; a line ``Subtask: {json}`` holds its
subtask as one-line JSON. A main-line script's subtask is the plan step with the same id. An extra
example (another way to do a step, or a behavior the main line has only once) has its own id, not
in the plan, and a line ``After: sNN`` naming the main-line step after which it runs. Scripts are
read as text, never imported; a malformed one raises :class:`ExampleError` naming the file.
"""

from __future__ import annotations

import ast
import json
import re
from dataclasses import dataclass
from functools import cache
from importlib import resources
from importlib.resources.abc import Traversable

from pydantic import ValidationError

from roboasm.errors import InputError
from roboasm.types import Behavior, Subtask

__all__ = [
    "DEMONSTRATION",
    "DEMONSTRATION_TASK",
    "Example",
    "ExampleError",
    "demonstration",
    "load_examples",
    "read_examples",
    "read_plan",
]

DEMONSTRATION = "pulley"
"""The example folder whose plan is the Task Decomposition Agent's demonstration."""
DEMONSTRATION_TASK = "Assemble the pulley block"
"""The task the demonstration plan carries out (the pulley block's ``design.toml`` task)."""

SCRIPT_IMPORTS = frozenset({"roboasm.api", "math", "numpy"})
"""What an example script may import."""

_FILE = re.compile(r"^(?P<id>s\d{2,})_(?P<behavior>[a-z]+)\.py$")
_STEP_ID = re.compile(r"^s\d{2,}$")


class ExampleError(InputError):
    """A few-shot example file (a script or ``plan.json``) is malformed."""


@dataclass(frozen=True)
class Example:
    """One example script: ``name`` is ``<folder>/<file stem>``, ``after`` set for extra examples."""

    name: str
    title: str
    subtask: Subtask
    after: str | None
    source: str

    @property
    def main_line(self) -> bool:
        """True for a plan step's script, False for an extra example."""
        return self.after is None

    @property
    def subtask_json(self) -> str:
        """The subtask as one-line JSON, unset fields left out (as in the docstring)."""
        return json.dumps(self.subtask.model_dump(mode="json", exclude_none=True))


def _root() -> Traversable:
    return resources.files("roboasm.agents").joinpath("examples")


def read_plan(folder: Traversable) -> list[Subtask]:
    """The subtasks of ``folder``'s ``plan.json``, in order."""
    path = folder.joinpath("plan.json")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ExampleError("file not found", str(path), "every example folder needs a plan.json") from None
    except json.JSONDecodeError as exc:
        raise ExampleError(f"malformed JSON: {exc}", str(path)) from None
    if not isinstance(data, list):
        raise ExampleError("must hold a JSON list of subtasks", str(path))
    plan = []
    for k, item in enumerate(data):
        try:
            plan.append(Subtask.model_validate(item))
        except ValidationError as exc:
            raise ExampleError(f"step {k + 1} is not a subtask: {_first(exc)}", str(path)) from None
    ids = [s.id for s in plan]
    if len(set(ids)) != len(ids) or ids != sorted(ids, key=_number):
        raise ExampleError("step ids must be unique and ascending (s01, s02, ...)", str(path))
    return plan


def read_examples(folder: Traversable) -> list[Example]:
    """Every script of one example folder, checked against its plan, in step-id order."""
    plan = {s.id: s for s in read_plan(folder)}
    scripts = sorted((f for f in folder.iterdir() if f.name.endswith(".py")), key=lambda f: f.name)
    examples = [_parse(f, f"{folder.name}/{f.name[:-3]}") for f in scripts]
    for script, example in zip(scripts, examples, strict=True):
        _check_against_plan(example, plan, str(script))
    main_line = {e.subtask.id for e in examples if e.main_line}
    missing = [sid for sid in plan if sid not in main_line]
    if missing:
        raise ExampleError(
            f"plan steps without a script: {', '.join(missing)}",
            str(folder.joinpath("plan.json")),
            "add one sNN_<behavior>.py per step",
        )
    return sorted(examples, key=lambda e: _number(e.subtask.id))


def _check_against_plan(example: Example, plan: dict[str, Subtask], where: str) -> None:
    """A main-line script matches its plan step; an extra one follows a plan step and is not one."""
    sid = example.subtask.id
    if example.after is None:
        if sid not in plan:
            raise ExampleError(f"{sid} is not a step of plan.json", where, "extra examples need 'After: sNN'")
        if example.subtask != plan[sid]:
            raise ExampleError(
                f"the subtask differs from plan step {sid}", where, plan[sid].model_dump_json()
            )
        return
    if sid in plan:
        raise ExampleError(
            f"extra example reuses the plan's step id {sid}", where, "give it an id of its own"
        )
    if example.after not in plan:
        raise ExampleError(f"'After: {example.after}' names no step of plan.json", where)


def _parse(file: Traversable, name: str) -> Example:
    """Read one script: file name, docstring (title, subtask, after), main(), imports."""
    where = str(file)
    match = _FILE.match(file.name)
    if match is None:
        raise ExampleError("file name must be sNN_<behavior>.py, e.g. s03_pick.py", where)
    source = file.read_text(encoding="utf-8")
    try:
        tree = ast.parse(source)
    except SyntaxError as exc:
        raise ExampleError(f"does not parse: {exc.msg} (line {exc.lineno})", where) from None
    title, subtask, after = _docstring(ast.get_docstring(tree), where)
    if (subtask.id, subtask.behavior.value.lower()) != (match["id"], match["behavior"]):
        raise ExampleError(
            f"file name does not match its subtask {subtask.id} ({subtask.behavior.value})",
            where,
            f"call it {subtask.id}_{subtask.behavior.value.lower()}.py",
        )
    _check_code(tree, where)
    return Example(name=name, title=title, subtask=subtask, after=after, source=source)


def _docstring(doc: str | None, where: str) -> tuple[str, Subtask, str | None]:
    """Title, subtask and ``After`` step of a script's module docstring."""
    if not doc:
        raise ExampleError("no module docstring", where, "start with a one-line title and 'Subtask: {json}'")
    title = doc.split("\n\n", maxsplit=1)[0].strip()
    if "\n" in title:
        raise ExampleError("the docstring's first paragraph (the title) must be one line", where)
    lines = doc.splitlines()
    specs = [line.removeprefix("Subtask:").strip() for line in lines if line.startswith("Subtask:")]
    afters = [line.removeprefix("After:").strip() for line in lines if line.startswith("After:")]
    if len(specs) != 1 or len(afters) > 1:
        raise ExampleError("the docstring needs one 'Subtask: {json}' line and at most one 'After:'", where)
    try:
        subtask = Subtask.model_validate_json(specs[0])
    except ValidationError as exc:
        raise ExampleError(f"the Subtask line is not a subtask: {_first(exc)}", where) from None
    after = afters[0] if afters else None
    if after is not None and not _STEP_ID.match(after):
        raise ExampleError(f"'After: {after}' is not a step id", where, "write e.g. After: s06")
    return title, subtask, after


def _check_code(tree: ast.Module, where: str) -> None:
    """``main(workcell)`` at module level; imports only from :data:`SCRIPT_IMPORTS`."""
    mains = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main"]
    if len(mains) != 1 or len(mains[0].args.args) != 1:
        raise ExampleError("must define main(workcell) at module level", where)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            names = [node.module or "."]
        else:
            continue
        bad = [n for n in names if n.split(".")[0] not in {m.split(".")[0] for m in SCRIPT_IMPORTS}]
        bad += [n for n in names if n.startswith("roboasm") and n != "roboasm.api"]
        if bad:
            raise ExampleError(
                f"imports {', '.join(bad)} (line {node.lineno})",
                where,
                f"allowed: {', '.join(sorted(SCRIPT_IMPORTS))}",
            )


def _first(exc: ValidationError) -> str:
    err = exc.errors()[0]
    return f"{'.'.join(str(p) for p in err['loc']) or '<root>'}: {err['msg']}"


def _number(step_id: str) -> int:
    return int(step_id[1:])


@cache
def _packaged() -> tuple[Example, ...]:
    """Every shipped example, folder by folder (sorted), each folder in step-id order."""
    folders = sorted(
        (f for f in _root().iterdir() if f.is_dir() and not f.name.startswith(("_", "."))),
        key=lambda f: f.name,
    )
    return tuple(e for f in folders for e in read_examples(f))


def load_examples(behavior: Behavior | None = None) -> list[Example]:
    """The shipped examples, all of them or those of one ``behavior``, in a fixed order."""
    return [e for e in _packaged() if behavior is None or e.subtask.behavior == behavior]


def demonstration() -> tuple[str, list[Subtask]]:
    """The Task Decomposition Agent's demonstration: the task text and its plan."""
    return DEMONSTRATION_TASK, read_plan(_root().joinpath(DEMONSTRATION))
