"""Validation of a scenario against measured crash-test data (``crashlab validate``).

* ``crashlab.validation_pipeline.validate`` -- one scenario against one test folder, end to
  end: simulates and writes a report folder (``validate_batch``: every test under a folder).
* :func:`check_targets` -- run summaries against the paper's published numbers.
* :func:`compare` -- the pure comparison of a MeasuredTest with a RunResult.

Alignment, filtering and resampling: crashlab.validation.align; metrics and the pass/fail
criterion: crashlab.validation.compare; report files: crashlab.report.
"""

from crashlab.validation.batch import BatchEntry, BatchReport
from crashlab.validation.compare import (
    ChannelComparison,
    Criterion,
    ValidationReport,
    compare,
)
from crashlab.validation.errors import ValidationError
from crashlab.validation.targets import TargetCheck, check_targets

__all__ = [
    "BatchEntry",
    "BatchReport",
    "ChannelComparison",
    "Criterion",
    "TargetCheck",
    "ValidationError",
    "ValidationReport",
    "check_targets",
    "compare",
]
