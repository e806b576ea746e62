"""The ``crashlab`` command line: parses arguments, calls the library, prints, exits.

This is the only module that prints or exits. Heavy imports (the pipeline, Exudyn, pandas,
rich tables) happen inside the command so ``crashlab --help`` and ``--version`` stay quick.

Exit codes:

* 0 -- success
* 1 -- internal error (a bug in crashlab; ``--debug`` shows the traceback)
* 2 -- invalid input: scenario, override, model or export error (and typer's usage errors)
* 3 -- the solver failed; partial results, if any, were written
* 4 -- ``validate``: the comparison ran but missed its pass criterion (or a target)
* 130 -- interrupted (Ctrl-C); a study keeps the runs that finished
"""

from __future__ import annotations

import math
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, NoReturn

import typer

from crashlab import __version__
from crashlab.errors import CrashlabError, ModelError, SolverError

if TYPE_CHECKING:  # pragma: no cover
    from crashlab.result import RunResult

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_INPUT = 2
EXIT_SOLVER = 3
EXIT_NOT_MET = 4
EXIT_INTERRUPTED = 130

REPORT_HINT = (
    "This is a bug in crashlab; please report it with the scenario and the command you ran "
    "(run 'crashlab --debug run ...' for the full traceback)."
)

app = typer.Typer(
    name="crashlab",
    help="Simulate a two-vehicle crash with an occupant and an active headrest (Exudyn).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,  # --debug shows a plain traceback
    context_settings={"help_option_names": ["-h", "--help"]},
)


# --------------------------------------------------------------------------------------------
# Output helpers


def _one_line(text: str) -> str:
    """``text`` on a single line (messages may embed newlines, e.g. from YAML errors)."""
    return " ".join(part.strip() for part in str(text).splitlines() if part.strip())


def _error(message: str) -> None:
    """One ``Error: ...`` line on stderr (plain text: no rich markup, no wrapping)."""
    typer.echo(f"Error: {_one_line(message)}", err=True)


def _fail(
    exc: BaseException,
    debug: bool,
    *,
    scenario: str | None = None,
    solver_suffix: Callable[[SolverError], str] | None = None,
    interrupted: str = "interrupted",
) -> NoReturn:
    """One ``Error:`` line for ``exc`` and the exit code of its kind (``--debug`` re-raises)."""
    if debug:
        raise exc
    if isinstance(exc, KeyboardInterrupt):
        _error(interrupted)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    if isinstance(exc, SolverError):
        _error(f"{exc}{solver_suffix(exc) if solver_suffix else ''}")
        raise typer.Exit(EXIT_SOLVER) from None
    if isinstance(exc, ModelError) and scenario is not None:
        # a model error names the field but not the file it came from: add the scenario
        _error(f"{scenario}: {exc}")
        raise typer.Exit(EXIT_INPUT) from None
    if isinstance(exc, CrashlabError):
        _error(str(exc))
        raise typer.Exit(EXIT_INPUT) from None
    _error(f"internal error: {type(exc).__name__}: {exc}")
    typer.echo(REPORT_HINT, err=True)
    raise typer.Exit(EXIT_INTERNAL) from None


def _fmt(value: float, unit: str, digits: int = 1) -> str:
    if value is None or not math.isfinite(value):
        return "n/a"
    return f"{value:.{digits}f} {unit}"


def _fmt_time(seconds: float | None) -> str:
    if seconds is None or not math.isfinite(seconds):
        return "n/a"
    return f"{1000 * seconds:.1f} ms"


def summary_rows(result: RunResult) -> list[tuple[str, str, str]]:
    """(quantity, value, time) rows of the short table printed after a run."""
    s = result.summary

    def val(key: str) -> float:
        item = s.get(key)
        return item.value if item is not None else float("nan")

    head = val("head_acceleration_resultant_peak")
    head_text = _fmt(head, "m/s²")
    if math.isfinite(head):
        head_text += f" ({head / 9.80665:.1f} g)"
    trigger = result.events.get("trigger_time")
    if trigger is None and "trigger_time" in s:
        trigger = val("trigger_time")
    triggered = trigger is not None and math.isfinite(trigger)
    return [
        (
            "Peak head acceleration (resultant)",
            head_text,
            _fmt_time(val("head_acceleration_resultant_peak_time")),
        ),
        ("Vehicle 1 Δv (struck)", _fmt(val("vehicle_1_delta_v"), "km/h"), ""),
        ("Vehicle 2 Δv (striker)", _fmt(val("vehicle_2_delta_v"), "km/h"), ""),
        ("Headrest sensor peak", _fmt(val("sensor_acceleration_peak"), "m/s²"), ""),
        (
            "Headrest trigger",
            "triggered" if triggered else "not triggered",
            _fmt_time(trigger) if triggered else "",
        ),
        (
            "Head-torso rotation peak",
            _fmt(val("head_torso_rotation_peak"), "deg"),
            _fmt_time(val("head_torso_rotation_peak_time")),
        ),
    ]


def _print_summary(result: RunResult, out_dir: Path) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"crashlab run: {result.scenario.name}", title_justify="left")
    table.add_column("Quantity")
    table.add_column("Value", justify="right")
    table.add_column("Time", justify="right")
    for quantity, value, when in summary_rows(result):
        table.add_row(quantity, value, when)
    Console(highlight=False).print(table)
    typer.echo(f"Results written to {out_dir}")


def _flush_warnings(caught: list[warnings.WarningMessage]) -> None:
    """Show each distinct warning once, as one plain line on stderr."""
    seen: set[str] = set()
    for w in caught:
        line = f"Warning: {w.category.__name__}: {_one_line(str(w.message))}"
        if line not in seen:
            seen.add(line)
            typer.echo(line, err=True)


# --------------------------------------------------------------------------------------------
# Commands


def _version_callback(value: bool) -> None:
    if value:
        typer.echo(f"crashlab {__version__}")
        raise typer.Exit(EXIT_OK)


SetOption = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        "-s",
        metavar="KEY=VALUE",
        help='Override a scenario value, e.g. --set headrest.force="400 N" (repeatable).',
    ),
]


@app.callback()
def main(
    ctx: typer.Context,
    version: Annotated[
        bool,
        typer.Option(
            "--version",
            callback=_version_callback,
            is_eager=True,
            help="Print the version and exit.",
        ),
    ] = False,
    debug: Annotated[
        bool,
        typer.Option(
            "--debug",
            envvar="CRASHLAB_DEBUG",
            help="Re-raise errors with the full traceback (for developers).",
        ),
    ] = False,
) -> None:
    """Open, scriptable occupant crash simulation (frontal and rear-end, active headrest)."""
    ctx.obj = {"debug": debug}


@app.command()
def run(
    ctx: typer.Context,
    scenario: Annotated[
        str, typer.Argument(metavar="SCENARIO", help="Scenario YAML file to simulate.")
    ],
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            "-o",
            metavar="DIR",
            help="Results go to DIR/<scenario name>/ (default: results/).",
        ),
    ] = None,
    overrides: SetOption = None,
    quiet: Annotated[
        bool,
        typer.Option("--quiet", "-q", help="Print nothing on success (errors still go to stderr)."),
    ] = False,
) -> None:
    """Simulate SCENARIO and write results.xlsx, results.csv, plots and run.json."""
    debug = bool((ctx.obj or {}).get("debug"))
    try:
        with warnings.catch_warnings(record=True) as caught:
            # Shown after a successful run: what concerns the user (RuntimeWarning, matplotlib's
            # UserWarning, ...), not deprecations, which are for developers.
            warnings.simplefilter("default")
            warnings.simplefilter("ignore", DeprecationWarning)
            warnings.simplefilter("ignore", PendingDeprecationWarning)
            from crashlab import pipeline

            result, _files = _run_with_status(pipeline, scenario, out, overrides or [], quiet)
            out_dir = pipeline.default_output_dir(result.scenario, out)
    except (Exception, KeyboardInterrupt) as exc:

        def partial_results(error: SolverError) -> str:
            partial = getattr(error, "partial", None)
            if partial is None or getattr(partial, "scenario", None) is None:
                return " (no results were written)"
            from crashlab import pipeline

            folder = pipeline.default_output_dir(partial.scenario, out)
            return f" (partial results were written to {folder})"

        _fail(
            exc,
            debug,
            scenario=scenario,
            solver_suffix=partial_results,
            interrupted="interrupted; no results were written",
        )
    if quiet:
        return
    _flush_warnings(caught)
    _print_summary(result, out_dir)


def _run_with_status(pipeline, scenario: str, out, overrides: list[str], quiet: bool):
    """``pipeline.run`` with a spinner on an interactive stderr (never in pipes or tests)."""
    if not quiet and sys.stderr.isatty():
        from rich.console import Console

        console = Console(stderr=True)
        with console.status(f"Simulating {scenario} ..."):
            return pipeline.run(scenario, out=out, overrides=overrides)
    return pipeline.run(scenario, out=out, overrides=overrides)


@app.command()
def reproduce(
    ctx: typer.Context,
    targets: Annotated[
        Path,
        typer.Option("--targets", metavar="FILE", help="Targets file (paper's numbers)."),
    ] = Path("validation_data/paper_targets.yaml"),
    scenarios: Annotated[
        Path,
        typer.Option("--scenarios", metavar="DIR", help="Folder of the scenarios they name."),
    ] = Path("scenarios"),
    markdown: Annotated[
        Path | None,
        typer.Option("--markdown", metavar="FILE", help="Also write the table to FILE."),
    ] = None,
) -> None:
    """Run the scenarios the paper's targets name and print paper vs crashlab (met/missed)."""
    debug = bool((ctx.obj or {}).get("debug"))
    try:
        from crashlab import reproduction
        from crashlab.export.atomic import atomic_write_text

        def progress(name: str) -> None:
            typer.echo(f"running {name}", err=True)

        outcomes = reproduction.reproduce(targets, scenarios, progress=progress)
        table = reproduction.markdown_table(outcomes)
        if markdown is not None:
            atomic_write_text(markdown, table + "\n")
    except (Exception, KeyboardInterrupt) as exc:
        _fail(exc, debug)
    typer.echo(table)


@app.command()
def validate(
    ctx: typer.Context,
    scenario: Annotated[
        str | None,
        typer.Argument(
            metavar="[SCENARIO]",
            help="Scenario to validate (default: the one the test's test.yaml names).",
        ),
    ] = None,
    data: Annotated[
        Path | None,
        typer.Option("--data", "-d", metavar="DIR", help="Test folder (test.yaml + curves)."),
    ] = None,
    batch: Annotated[
        Path | None,
        typer.Option("--batch", metavar="ROOT", help="Validate every test folder under ROOT."),
    ] = None,
    targets: Annotated[
        bool,
        typer.Option(
            "--targets",
            help="Compare run summaries with the paper's published numbers (met/missed).",
        ),
    ] = False,
    targets_file: Annotated[
        Path | None,
        typer.Option("--targets-file", metavar="FILE", help="Targets file for --targets."),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            "-o",
            metavar="DIR",
            help="Report folder (default results/validation/<test> or .../batch).",
        ),
    ] = None,
    criterion: Annotated[
        str | None,
        typer.Option(
            "--criterion",
            metavar="RULE",
            help="Pass rule, e.g. 'wape<5' (default), 'nrmse<5', 'mape<5', "
            "'worst:wape<10', 'iso18571>=0.8'.",
        ),
    ] = None,
    overrides: SetOption = None,
    sample_rate: Annotated[
        float | None,
        typer.Option("--sample-rate", metavar="HZ", help="Comparison rate (default 10 kHz)."),
    ] = None,
    scenario_step: Annotated[
        bool,
        typer.Option(
            "--scenario-step",
            help="Keep the scenario's solver step (faster; outputs interpolated) instead of "
            "0.1 ms.",
        ),
    ] = False,
) -> None:
    """Compare a simulation with measured crash-test curves and write a report."""
    debug = bool((ctx.obj or {}).get("debug"))
    chosen = sum(x is not None for x in (data, batch)) + int(targets)
    if chosen != 1:
        _error("give exactly one of --data DIR, --batch ROOT or --targets")
        raise typer.Exit(EXIT_INPUT)
    lines: list[str] = []
    met = True
    try:
        from crashlab import validation, validation_pipeline

        rule = validation.Criterion.parse(criterion) if criterion else None
        step = {} if not scenario_step else {"solver_step": None}
        if targets:
            runs = [scenario] if scenario else []
            check = validation.check_targets(
                *([targets_file] if targets_file else []),
                runs=runs,
                overrides=overrides or [],
                progress=lambda name: typer.echo(f"running {name}", err=True),
            )
            lines, met = check.lines(), check.all_met
        elif batch is not None:
            report = validation_pipeline.validate_batch(
                batch,
                out,
                criterion=rule,
                overrides=overrides or [],
                sample_rate=sample_rate,
                progress=lambda name: typer.echo(f"validating {name}", err=True),
                **step,
            )
            counts = report.counts()
            lines = [
                f"{e.name}: {e.status}" + (f" ({e.error})" if e.error else "")
                for e in report.entries
            ]
            lines.append(", ".join(f"{n} {k}" for k, n in counts.items()))
            lines.append(f"Summary written to {report.files.get('index', out)}")
            met = counts["failed"] == 0 and counts["error"] == 0
        else:
            report = validation_pipeline.validate(
                scenario,
                data,
                out,
                criterion=rule,
                overrides=overrides or [],
                sample_rate=sample_rate,
                **step,
            )
            for channel in report.metrics_frame().to_dict("records"):
                lines.append(
                    f"{channel['channel']}: RMSE {channel['rmse']:.4g} {channel['unit']}, "
                    f"ISO/TS 18571 {channel['iso_overall']:.3f} ({channel['iso_grade']})"
                )
            verdict = "PASS" if report.passed else "FAIL"
            lines.append(f"{verdict}: {report.criterion.text()} -> {report.criterion_value:.3g}")
            lines.append(f"Report written to {report.files.get('html', out)}")
            met = report.passed
    except (Exception, KeyboardInterrupt) as exc:
        _fail(exc, debug, scenario=scenario)
    for line in lines:
        typer.echo(line)
    if not met:
        raise typer.Exit(EXIT_NOT_MET)


def _study_command(
    ctx: typer.Context,
    kind: str,
    study: Path,
    out,
    scheduler,
    workers,
    resume: bool,
    retry_failed: bool,
    plots: bool,
    quiet: bool,
) -> None:
    """``crashlab study`` / ``crashlab sweep``: run a study file with a progress bar."""
    debug = bool((ctx.obj or {}).get("debug"))
    if workers is not None and workers < 1:
        _error(f"--workers must be at least 1, got {workers}")
        raise typer.Exit(EXIT_INPUT)
    try:
        from crashlab import study as studies

        runner = studies.run_study if kind == "study" else studies.run_sweep
        kwargs = dict(
            scheduler=scheduler,
            resume=resume,
            retry_failed=retry_failed,
            n_workers=workers,
            plots=plots,
        )
        if quiet or not sys.stderr.isatty():
            result = runner(study, out, **kwargs)
        else:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
            )

            with Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("{task.fields[failed]} failed"),
                TextColumn("{task.fields[eta]}"),
                TimeElapsedColumn(),
                console=Console(stderr=True),
            ) as bar:
                task = bar.add_task(f"{kind} {study.stem}", total=None, failed=0, eta="")

                def on_progress(done: int, failed: int, total: int, eta: float | None) -> None:
                    left = "" if eta is None else f"about {eta:.0f} s left"
                    bar.update(task, completed=done, total=total, failed=failed, eta=left)

                result = runner(study, out, on_progress=on_progress, **kwargs)
    except (Exception, KeyboardInterrupt) as exc:
        _fail(
            exc,
            debug,
            interrupted=f"interrupted; finished runs are kept (rerun with --resume): {out or ''}",
        )
    if quiet:
        return
    frame = result.frame
    failed = int((frame["status"] != "ok").sum()) if "status" in frame else 0
    typer.echo(f"{len(frame)} runs, {failed} not ok; results written to {result.folder}")


StudyArgument = Annotated[Path, typer.Argument(metavar="STUDY", help="Study YAML file.")]
OutOption = Annotated[
    Path | None,
    typer.Option("--out", "-o", metavar="DIR", help="Output folder (default results/<study>)."),
]
SchedulerOption = Annotated[
    str | None,
    typer.Option(
        "--scheduler",
        metavar="ADDRESS",
        help="Dask scheduler (tcp://host:8786), or 'serial' to run in this process "
        "(default: a local cluster on all cores).",
    ),
]
WorkersOption = Annotated[
    int | None, typer.Option("--workers", "-j", metavar="N", help="Local Dask workers.")
]
ResumeOption = Annotated[
    bool, typer.Option("--resume", help="Keep finished runs from the study's store.")
]
RetryOption = Annotated[
    bool, typer.Option("--retry-failed", help="With --resume: rerun failed runs too.")
]
PlotsOption = Annotated[bool, typer.Option("--plots/--no-plots", help="Write the plots.")]
QuietOption = Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar or summary.")]


def _study_cli(kind: str, doc: str) -> Callable[..., None]:
    """The ``study`` or ``sweep`` command: the same options, different outputs."""

    def command(
        ctx: typer.Context,
        study_file: StudyArgument,
        out: OutOption = None,
        scheduler: SchedulerOption = None,
        workers: WorkersOption = None,
        resume: ResumeOption = False,
        retry_failed: RetryOption = False,
        plots: PlotsOption = True,
        quiet: QuietOption = False,
    ) -> None:
        _study_command(
            ctx, kind, study_file, out, scheduler, workers, resume, retry_failed, plots, quiet
        )

    command.__doc__ = doc
    return command


app.command("study")(
    _study_cli(
        "study", "Run a study (e.g. passive vs active headrest): study.xlsx, reductions, overlays."
    )
)
app.command("sweep")(
    _study_cli("sweep", "Run a parameter sweep on Dask: sweep.xlsx, best runs, sensitivity, plots.")
)


def cli() -> None:
    """Entry point for ``python -m crashlab``."""
    app(prog_name="crashlab")


if __name__ == "__main__":  # pragma: no cover
    cli()
