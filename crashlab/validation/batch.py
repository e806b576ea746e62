"""Every test under a folder validated against the scenario it names: ``crashlab validate
--batch ROOT``.

A test that cannot be validated (bad data, missing or invalid scenario, solver failure, no
overlap...) is recorded with its error type and message and the others still run; a test that
names no scenario is recorded as skipped. Only crashlab's own errors are caught: anything else
is a bug and stops the batch with its traceback.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

from crashlab.errors import CrashlabError
from crashlab.validation.compare import (
    DEFAULT_OUT,
    VALIDATION_STEP,
    Criterion,
    ValidationReport,
    validate,
)
from crashlab.validation.corridor import CorridorReport, corridor_reports

DEFAULT_BATCH_OUT = DEFAULT_OUT / "batch"


@dataclass
class BatchEntry:
    """One test folder: its report, or why there is none."""

    folder: Path
    name: str
    scenario: str | None = None
    report: ValidationReport | None = None
    error: str | None = None
    error_type: str | None = None
    link: str | None = None  # relative link from index.html to the report (once written)
    link_path: Path | None = None

    @property
    def status(self) -> str:
        """``passed``, ``failed``, ``skipped`` (names no scenario) or ``error``."""
        if self.report is not None:
            return "passed" if self.report.passed else "failed"
        return "skipped" if self.error_type == "skipped" else "error"


@dataclass
class BatchReport:
    root: Path
    criterion: Criterion
    entries: list[BatchEntry]
    files: dict[str, Path] = field(default_factory=dict)
    # corridor folders (crashlab.validation.corridor), and those that could not be built
    corridors: list[CorridorReport] = field(default_factory=list)
    corridor_errors: list[str] = field(default_factory=list)

    def counts(self) -> dict[str, int]:
        out = {"passed": 0, "failed": 0, "skipped": 0, "error": 0}
        for e in self.entries:
            out[e.status] += 1
        return out

    @property
    def broken(self) -> list[BatchEntry]:
        """Tests that could not be validated (not skipped ones)."""
        return [e for e in self.entries if e.status == "error"]

    @property
    def all_passed(self) -> bool:
        return bool(self.entries) and all(e.status == "passed" for e in self.entries)


def _scenario_hint(folder: Path) -> str | None:
    """The scenario the metadata names, read without validating the rest (for error rows)."""
    try:
        import yaml

        meta = yaml.safe_load((folder / "test.yaml").read_text()) or {}
        value = meta.get("scenario") if isinstance(meta, dict) else None
        return None if value is None else str(value)
    except Exception:  # an unreadable file is reported by load_test itself
        return None


def validate_batch(
    root: str | Path,
    out: str | Path | None = None,
    *,
    criterion: Criterion | None = None,
    overrides: Iterable[str] = (),
    sample_rate: float | None = None,
    solver_step: float | None = VALIDATION_STEP,
    write: bool = True,
    progress: Callable[[str], None] | None = None,
) -> BatchReport:
    """Validate every test folder under ``root`` (crashlab.measured.find_tests) against the
    scenario its metadata names; write ``out`` (default ``results/validation/batch``).

    ``overrides`` apply to every run after the test's own. Raises MeasuredDataError only if
    ``root`` itself cannot be searched.
    """
    from crashlab.measured import find_tests, load_test

    criterion = criterion or Criterion()
    overrides = list(overrides)
    entries: list[BatchEntry] = []
    for folder in find_tests(root):
        folder = Path(folder)
        entry = BatchEntry(folder=folder, name=folder.name, scenario=_scenario_hint(folder))
        entries.append(entry)
        if progress:
            progress(str(folder))
        try:
            test = load_test(folder)
            entry.name = test.name
            if test.scenario is None:
                entry.error_type = "skipped"
                entry.error = f"{test.metadata_file}: names no scenario"
                continue
            entry.scenario = str(test.scenario)
            entry.report = validate(
                None,
                folder,
                criterion=criterion,
                overrides=overrides,
                sample_rate=sample_rate,
                solver_step=solver_step,
                write=False,
            )
        except CrashlabError as error:
            entry.error_type = type(error).__name__
            entry.error = str(error)
    batch = BatchReport(Path(root), criterion, entries)
    batch.corridors, batch.corridor_errors = corridor_reports(Path(root), entries)
    if write:
        from crashlab.report import write_batch

        write_batch(batch, out if out is not None else DEFAULT_BATCH_OUT)
    return batch
