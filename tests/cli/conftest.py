"""Fixtures for the command-line tests."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from crashlab.cli import app


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture
def invoke(runner: CliRunner, tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    """Run the CLI in-process with tmp_path as working directory, so a default ``results/``
    folder would land there and never in the repository."""
    monkeypatch.chdir(tmp_path)

    def _invoke(*args: object):
        return runner.invoke(app, [str(a) for a in args])

    return _invoke
