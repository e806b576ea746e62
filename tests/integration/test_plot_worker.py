"""The forked plotting worker: results, errors and shutdown."""

from __future__ import annotations

from pathlib import Path

import pytest

import crashlab
from crashlab.errors import ExportError
from crashlab.export import ExportWorker, plots

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


@pytest.fixture(scope="module")
def result():
    # the figures only: the animation and the page are tested in test_animation/test_report_page
    overrides = ["collision.duration=0.3 s", "output.animation=false", "output.report=false"]
    sc = crashlab.load_scenario(SCENARIOS / "rear_33kmh.yaml", overrides)
    return crashlab.simulate(sc)


def test_worker_writes_the_pngs(result, tmp_path):
    worker = ExportWorker()
    assert worker._process is not None  # Linux: a real child process
    worker.submit(result, tmp_path)
    paths = worker.wait()
    assert sorted(p.name for p in paths) == sorted(plots.PLOT_FILES)
    assert all(p.stat().st_size > 1000 for p in paths)
    assert not worker._process.is_alive()


def test_error_in_the_child_is_raised_in_the_parent(result, tmp_path, monkeypatch):
    def broken(result, folder):
        raise RuntimeError("no ink")

    # the fork copies the patched module: the child plots with `broken`
    monkeypatch.setattr(plots, "write_plots", broken)
    worker = ExportWorker()
    worker.submit(result, tmp_path)
    with pytest.raises(RuntimeError, match="no ink"):
        worker.wait()


def test_unused_worker_leaves_at_close():
    worker = ExportWorker()
    worker.close()
    assert not worker._process.is_alive()
    # it saw end-of-file and returned by itself (terminate() would leave exit code -15)
    assert worker._process.exitcode == 0


def test_serial_fallback(result, tmp_path, monkeypatch):
    monkeypatch.setenv("CRASHLAB_SERIAL_EXPORT", "1")
    worker = ExportWorker()
    assert worker._process is None
    worker.submit(result, tmp_path)
    assert len(worker.wait()) == len(plots.PLOT_FILES)


def test_wait_without_submit_is_an_error():
    worker = ExportWorker()
    try:
        with pytest.raises(ExportError):
            worker.wait()
    finally:
        worker.close()


def _folder_bytes(folder: Path) -> dict[str, bytes]:
    # the .mme's "Timestamp" line is the writing time (to the second): left out
    return {
        str(p.relative_to(folder)): b"".join(
            line for line in p.read_bytes().splitlines(True) if not line.startswith(b"Timestamp")
        )
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.name not in ("run.json", "results.xlsx")
    }


def test_export_process_writes_what_the_serial_export_writes(result, tmp_path, monkeypatch):
    # the spreadsheet and the ISO-MME test from the forked worker against the same writers run
    # in-process (CRASHLAB_SERIAL_EXPORT=1): the same files, byte for byte (run.json differs
    # in its wall times, the workbook in its creation time stamp: its sheets are compared; the
    # .mme's time stamp line too)
    import pandas as pd

    from crashlab.export import write_results

    forked = write_results(result, tmp_path / "forked", plots_enabled=False)
    monkeypatch.setenv("CRASHLAB_SERIAL_EXPORT", "1")
    serial = write_results(result, tmp_path / "serial", plots_enabled=False)
    assert list(forked) == list(serial)  # the same files in the same order
    assert _folder_bytes(tmp_path / "forked") == _folder_bytes(tmp_path / "serial")
    sheets = [pd.read_excel(f["results.xlsx"], sheet_name=None) for f in (forked, serial)]
    assert sheets[0].keys() == sheets[1].keys()
    for name in ("time_history", "summary", "parameters"):
        pd.testing.assert_frame_equal(sheets[0][name], sheets[1][name])
