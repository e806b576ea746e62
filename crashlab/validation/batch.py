"""The result of validating every test under a folder (``crashlab validate --batch ROOT``;
run by ``crashlab.validation_pipeline.validate_batch``).

A test that cannot be validated (bad data, missing or invalid scenario, solver failure, no
overlap...) is recorded with its error type and message and the others still run; a test that
names no scenario is recorded as skipped. Only crashlab's own errors are caught: anything else
is a bug and stops the batch with its traceback.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from crashlab.validation.compare import DEFAULT_OUT, Criterion, ValidationReport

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


def scenario_hint(folder: Path) -> str | None:
    """The scenario the metadata names, read without validating the rest (for error rows)."""
    try:
        import yaml

        meta = yaml.safe_load((folder / "test.yaml").read_text()) or {}
        value = meta.get("scenario") if isinstance(meta, dict) else None
        return None if value is None else str(value)
    except Exception:  # an unreadable file is reported by load_test itself
        return None
