"""The ``roboasm`` command line: parses arguments, calls one library function, prints.

Heavy libraries (OCP, mujoco, LLM SDKs) are imported inside the library functions, never here.
User errors (:class:`~roboasm.errors.InputError`) print one line on stderr and exit with code 2.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from roboasm import __version__
from roboasm.errors import InputError, RoboasmError

__all__ = ["cli", "main"]


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="roboasm")
def cli() -> None:
    """roboasm: robot assembly programs written by language models, proven in simulation."""


@cli.command()
@click.argument("design", type=click.Path(path_type=Path))
@click.option(
    "-o",
    "--output",
    type=click.Path(path_type=Path),
    help="Where to write assembly.json ('-' for stdout). Default: the design folder's assembly.json.",
)
@click.option(
    "--meshes/--no-meshes",
    default=None,
    help="Write meshes/ and collision/ into the design folder (default: on when DESIGN is a design folder).",
)
@click.option(
    "--derive-sequence/--no-derive-sequence",
    default=True,
    show_default=True,
    help="Derive a sequence by disassembly when none is given.",
)
def extract(design: Path, output: Path | None, meshes: bool | None, derive_sequence: bool) -> None:
    """Extract assembly information from DESIGN: a STEP file, a Fusion 360 Gallery JSON, a mesh
    folder (poses.yaml or ASAP config.json) or a design folder."""
    from roboasm.design.jobs import extract_to_files

    report = extract_to_files(design, output, meshes, derive_sequence)
    for line in report.lines():
        click.echo(line, err=True)


@cli.command()
@click.option(
    "-o",
    "--output",
    type=click.Path(path_type=Path),
    default=None,
    help="Write the schema to a file instead of stdout.",
)
def schema(output: Path | None) -> None:
    """Print the JSON Schema of the assembly information (assembly.json)."""
    from roboasm.design.model import assembly_json_schema

    text = json.dumps(assembly_json_schema(), indent=2) + "\n"
    if output is None:
        click.echo(text, nl=False)
    else:
        output.write_text(text, encoding="utf-8")
        click.echo(f"wrote {output}", err=True)


@cli.command()
@click.argument("design", type=click.Path(path_type=Path), default=Path("examples/skateboard_truck"))
@click.option(
    "--out",
    type=click.Path(path_type=Path),
    default=Path("runs/demo"),
    show_default=True,
    help="Folder for the demo's outputs.",
)
def demo(design: Path, out: Path) -> None:
    """Run the main job on a design folder offline (today: extraction and a picture of the cell)."""
    from roboasm.pipeline.demo import run_demo

    summary = run_demo(design, out)
    from rich.console import Console

    Console().print(summary.table())
    click.echo(f"wrote {summary.assembly_path}")
    if summary.picture is not None:
        click.echo(f"wrote {summary.picture}")


@cli.command()
@click.argument("design", type=click.Path(path_type=Path))
@click.option("-o", "--output", type=click.Path(path_type=Path), default=Path("cell.png"), show_default=True)
@click.option("--camera", default="overview", show_default=True, help="A scene camera or a wrist camera.")
@click.option("--state", type=click.Path(path_type=Path), default=None, help="A cell state JSON file.")
@click.option("--size", default="960x720", show_default=True, help="Image size WIDTHxHEIGHT.")
def render(design: Path, output: Path, camera: str, state: Path | None, size: str) -> None:
    """Render the workcell of design folder DESIGN offscreen to a PNG."""
    from roboasm.workcell.picture import render_design

    render_design(design, output, camera, state, size)
    click.echo(f"wrote {output}", err=True)


@cli.command(name="exec")
@click.argument("script", type=click.Path(path_type=Path))
@click.option("--design", type=click.Path(path_type=Path), required=True, help="The design folder.")
@click.option("--plan", type=click.Path(path_type=Path), required=True, help="A plan: JSON list of subtasks.")
@click.option("--step", required=True, help="The subtask id (s03) or its 1-based number.")
@click.option("--state", type=click.Path(path_type=Path), default=None, help="Start from this cell state.")
@click.option("--out", type=click.Path(path_type=Path), default=Path("runs/exec"), show_default=True)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def exec_command(
    *, script: Path, design: Path, plan: Path, step: str, state: Path | None, out: Path, as_json: bool
) -> None:
    """Run SCRIPT for one subtask of a plan through the static checks, isolated runner and verification."""
    from roboasm.runner.exec import exec_script

    report = exec_script(script, design, plan=plan, step=step, state=state, out=out)
    if as_json:
        click.echo(json.dumps(report.as_json()))
    else:
        click.echo(
            f"{'passed' if report.passed else 'failed'} ({report.stage})"
            + (f": {report.error}" if report.error else "")
        )
        click.echo(f"state: {report.state}", err=True)
    if not report.passed:
        sys.exit(1)


@cli.command()
@click.argument("design", type=click.Path(path_type=Path))
@click.option("--task", required=True, help='The task in plain words, e.g. "Assemble the skateboard truck".')
@click.option(
    "--llm",
    default=None,
    help="builtin, openai:MODEL, anthropic:MODEL, openai-compatible:MODEL@URL, "
    "replay:CASSETTE or files:DIR (default: the design's roboasm.toml, then yours, then builtin).",
)
@click.option("-o", "--output", type=click.Path(path_type=Path), default=Path("plan.json"), show_default=True)
@click.option("--max-attempts", type=click.IntRange(1, 20), default=3, show_default=True)
def plan(design: Path, task: str, llm: str | None, output: Path, max_attempts: int) -> None:
    """Run the Task Decomposition Agent alone: a verified plan for DESIGN, to review before any script."""
    from roboasm.pipeline.plan import plan_to_file

    report = plan_to_file(design, task, llm, output, max_attempts=max_attempts)
    for line in report.lines():
        click.echo(line, err=True)
    if report.result.plan is None:
        sys.exit(1)


LLM_HELP = (
    "builtin, openai:MODEL, anthropic:MODEL, openai-compatible:MODEL@URL, replay:CASSETTE or files:DIR "
    "(default: the design's roboasm.toml, then yours, then builtin)."
)


def _say(line: str) -> None:
    click.echo(line, err=True)


@cli.command()
@click.argument("cad", type=click.Path(path_type=Path))
@click.option(
    "--out", type=click.Path(path_type=Path), default=None, help="Design folder (default: ./<name>)."
)
@click.option(
    "--workcell", type=click.Path(path_type=Path), default=None, help="Start from your workcell.toml."
)
@click.option(
    "--base",
    default=None,
    help="The base part (id, CAD name or instance path); default: sequence.yaml's first step, else init's.",
)
def init(cad: Path, out: Path | None, workcell: Path | None, base: str | None) -> None:
    """Make a design folder for CAD (a STEP assembly, a Fusion 360 Gallery JSON or a mesh folder),
    ready for roboasm run.

    Exit code 0 when it is ready, 1 when it is not (the folder is kept, the summary says why).
    """
    from roboasm.pipeline.init import init_design

    report = init_design(cad, out, workcell, base)
    for line in report.lines():
        _say(line)
    if not report.ready:
        sys.exit(1)


@cli.command()
@click.argument("design", type=click.Path(path_type=Path))
@click.option("--task", required=True, help='The task in plain words, e.g. "Assemble the skateboard truck".')
@click.option("--llm", default=None, help=LLM_HELP)
@click.option("--parallel", type=click.IntRange(1, 64), default=1, show_default=True, help="Calls in flight.")
@click.option("--max-attempts", type=click.IntRange(1, 50), default=5, show_default=True, help="Per subtask.")
@click.option(
    "--max-calls", type=click.IntRange(1), default=500, show_default=True, help="Model calls in all."
)
@click.option("--max-tokens", type=click.IntRange(1), default=None, help="Input + output tokens in all.")
@click.option(
    "--max-cost", type=click.FloatRange(0, min_open=True), default=None, help="Estimated USD in all."
)
@click.option("--max-seconds", type=click.FloatRange(0, min_open=True), default=None, help="Wall time.")
@click.option(
    "--out", type=click.Path(path_type=Path), default=None, help="Run folder (default: runs/<time>-<design>)."
)
@click.option(
    "--record", type=click.Path(path_type=Path), default=None, help="Record every exchange to a cassette."
)
@click.option(
    "--pictures/--no-pictures",
    default=True,
    show_default=True,
    help="Render the cell after each subtask, and write the run's 3D view (view/index.html).",
)
@click.option(
    "--vision",
    is_flag=True,
    help="Send a failed attempt's collision picture to the model with its error (models that can see).",
)
def run(  # noqa: PLR0917
    design: Path,
    task: str,
    llm: str | None,
    parallel: int,
    max_attempts: int,
    max_calls: int,
    max_tokens: int | None,
    max_cost: float | None,
    max_seconds: float | None,
    out: Path | None,
    record: Path | None,
    pictures: bool,
    vision: bool,
) -> None:
    """Plan TASK on DESIGN, write and verify a script per subtask, and leave the verified program."""
    from roboasm.pipeline.budget import RunOptions
    from roboasm.pipeline.jobs import start_run

    options = RunOptions(
        max_attempts=max_attempts,
        max_calls=max_calls,
        max_tokens=max_tokens,
        max_cost_usd=max_cost,
        max_seconds=max_seconds,
        parallel=parallel,
        pictures=pictures,
        vision=vision,
    )
    outcome = start_run(design, task, llm, out, options, record=record, progress=_say)
    for line in outcome.lines():
        _say(line)
    sys.exit(0 if outcome.ok else 1)


@cli.command()
@click.argument("run_", metavar="RUN")
@click.option(
    "--replace", "replace", multiple=True, help="STEP=FILE: put a hand-edited script in place of STEP's."
)
@click.option("--llm", default=None, help="Use another provider from here on. " + LLM_HELP)
@click.option(
    "--max-calls", type=click.IntRange(1), default=None, help="New model-call limit for this resume."
)
@click.option("--max-attempts", type=click.IntRange(1, 50), default=None, help="New per-subtask limit.")
def resume(
    run_: str, replace: tuple[str, ...], llm: str | None, max_calls: int | None, max_attempts: int | None
) -> None:
    """Continue RUN (a run folder or id) where it stopped or was killed; no verified subtask is redone."""
    from roboasm.pipeline.jobs import resume_run

    scripts = {}
    for item in replace:
        step, sep, file = item.partition("=")
        if not sep or not step or not file:
            raise InputError(f"bad --replace {item!r}", "--replace", "STEP=FILE, e.g. s05=my_release.py")
        scripts[step] = Path(file)
    limits = {k: v for k, v in (("max_calls", max_calls), ("max_attempts", max_attempts)) if v is not None}
    outcome = resume_run(run_, replace=scripts, llm=llm, limits=limits, progress=_say)
    for line in outcome.lines():
        _say(line)
    sys.exit(0 if outcome.ok else 1)


@cli.command()
@click.option("--root", type=click.Path(path_type=Path), default=Path("runs"), show_default=True)
def runs(root: Path) -> None:
    """List the runs under ROOT: id, status, subtasks verified, design, task."""
    from roboasm.pipeline.jobs import list_runs

    for line in list_runs(root):
        click.echo(line)


@cli.command()
@click.argument("run_", metavar="RUN")
@click.option("--pictures/--no-pictures", default=True, show_default=True)
def report(run_: str, pictures: bool) -> None:
    """Rebuild RUN's scripts, program, pictures and report (HTML and Markdown)."""
    from roboasm.pipeline.jobs import report_run

    outputs = report_run(run_, pictures=pictures)
    for note in outputs.notes:
        _say(note)
    click.echo(str(outputs.report))


@cli.command("replay")
@click.argument("run_", metavar="RUN")
def replay_command(run_: str) -> None:
    """Replay RUN's verified program in a fresh simulation, each step verified, then the whole assembly."""
    from roboasm.pipeline.jobs import replay_run

    outcome = replay_run(run_)
    for line in outcome.lines():
        click.echo(line)
    sys.exit(0 if outcome.ok else 1)


@cli.command("view")
@click.argument("run_", metavar="RUN")
@click.option("--out", type=click.Path(path_type=Path), default=None, help="Default: RUN/view.")
@click.option("--serve", is_flag=True, help="Then serve it on 127.0.0.1 until interrupted.")
@click.option(
    "--attempts", is_flag=True, help="Each failed attempt too, to where it failed, the colliding pair marked."
)
def view_command(run_: str, out: Path | None, serve: bool, attempts: bool) -> None:
    """Write RUN's 3D view: one self-contained page (index.html) that plays the verified motion."""
    from roboasm.pipeline.jobs import view_run

    page = view_run(run_, out, attempts=attempts)
    click.echo(str(page))
    if serve:
        _serve(page)


def _serve(page: Path) -> None:
    """Serve the page's folder on 127.0.0.1 (a free port) until Ctrl-C."""
    import contextlib
    import functools
    from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer

    handler = functools.partial(SimpleHTTPRequestHandler, directory=str(page.parent))
    with ThreadingHTTPServer(("127.0.0.1", 0), handler) as server:
        click.echo(f"serving http://127.0.0.1:{server.server_address[1]}/{page.name} (Ctrl-C stops)")
        with contextlib.suppress(KeyboardInterrupt):
            server.serve_forever()


@cli.command("export")
@click.argument("run_", metavar="RUN")
@click.option("--format", "fmt", type=click.Choice(["urscript"]), default="urscript", show_default=True)
@click.option("--out", type=click.Path(path_type=Path), default=None, help="Default: RUN/urscript.")
def export_command(run_: str, fmt: str, out: Path | None) -> None:
    """Export RUN's verified program for the real cell: one URScript program per UR-10e."""
    from roboasm.pipeline.jobs import export_run

    for line in export_run(run_, fmt, out):
        click.echo(line)


@cli.command()
@click.argument("name", type=click.Choice(["gripper-selection", "debugging", "assembly"]))
@click.option(
    "--design", type=click.Path(path_type=Path), default=Path("examples/skateboard_truck"), show_default=True
)
@click.option("--llm", default=None, help=LLM_HELP)
@click.option(
    "--trials", type=click.IntRange(1, 1000), default=5, show_default=True, help="Gripper selection."
)
@click.option(
    "--mode",
    type=click.Choice(["language", "classes"]),
    default="language",
    show_default=True,
    help="Gripper selection: grippers in words only (the paper's), or with the classes they hold.",
)
@click.option("--out", type=click.Path(path_type=Path), default=None, help="Default: runs/experiments/NAME.")
def experiment(  # noqa: PLR0917 - click passes the options by name
    name: str, design: Path, llm: str | None, trials: int, mode: str, out: Path | None
) -> None:
    """Run one of the paper's experiments (its table is printed and saved as CSV, JSON and Markdown)."""
    from roboasm.experiments.jobs import run_experiment

    folder = out or Path("runs/experiments") / name
    for line in run_experiment(name, design, llm, folder, trials=trials, mode=mode):
        click.echo(line)


@cli.command("eval")
@click.argument("cases", type=click.Path(path_type=Path))
@click.option("--out", type=click.Path(path_type=Path), default=Path("runs/eval"), show_default=True)
@click.option("--workers", type=click.IntRange(1, 64), default=2, show_default=True, help="Local processes.")
@click.option(
    "--ray",
    "ray_address",
    metavar="ADDRESS",
    default=None,
    help="Run the trials on this Ray cluster, e.g. auto or ray://host:10001 (needs roboasm[ray]). "
    "Default: a local process pool.",
)
def eval_command(cases: Path, out: Path, workers: int, ray_address: str | None) -> None:
    """Run a CASES file (design, task) x providers x trials and report success, pass@k, tokens, cost, time."""
    from roboasm.experiments.evaluate import load_cases, run_eval

    result = run_eval(load_cases(cases), out, workers=workers, ray_address=ray_address)
    for line in result.lines():
        click.echo(line)
    for path in result.save(out):
        _say(f"wrote {path}")


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the CLI; user errors become one line on stderr and exit code 2."""
    try:
        cli.main(args=argv, prog_name="roboasm", standalone_mode=False)
    except InputError as exc:
        click.echo(f"roboasm: error: {exc.one_line()}", err=True)
        sys.exit(exc.exit_code)
    except RoboasmError as exc:  # outside our control (a provider failed after its retries)
        click.echo(f"roboasm: error: {exc}", err=True)
        sys.exit(1)
    except click.exceptions.Abort:
        click.echo("roboasm: aborted", err=True)
        sys.exit(130)
    except click.ClickException as exc:
        exc.show()
        sys.exit(exc.exit_code)
    except OSError as exc:
        click.echo(f"roboasm: error: {exc.filename or ''}: {exc.strerror or exc}", err=True)
        sys.exit(2)


if __name__ == "__main__":
    main()
