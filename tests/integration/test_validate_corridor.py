"""validate --batch on two NBDL subjects with a corridor.yaml: the corridor report, its files
and its numbers against the per-test reports."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd

from crashlab.validation_pipeline import validate_batch

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "validation_data" / "nbdl_15g"


def test_batch_builds_the_corridor_of_the_repeats(tmp_path):
    tests = tmp_path / "tests"
    for subject in ("1636", "1641"):
        folder = tests / f"subject_{subject}"
        shutil.copytree(DATA / f"subject_{subject}", folder)
        meta = folder / "test.yaml"
        text = meta.read_text().replace(
            "scenario: ../../../scenarios/", f"scenario: {ROOT / 'scenarios'}/"
        )
        # two channels keep the test short; the corridor takes every channel of the tests
        keep = [
            line
            for line in text.splitlines()
            if not line.startswith("  head_")
            or "acceleration_sled_x" in line
            or "rotation_deg" in line
        ]
        meta.write_text("\n".join(keep) + "\n")
    shutil.copy(DATA / "corridor.yaml", tests / "corridor.yaml")
    batch = validate_batch(tests, tmp_path / "out", solver_step=None)
    assert [e.status for e in batch.entries] == ["failed", "failed"]  # wape<5 is not met
    assert batch.corridor_errors == []
    (corridor,) = batch.corridors
    assert {c.quantity for c in corridor.channels} == {
        "head_acceleration_sled_x",
        "head_rotation_deg",
    }
    for channel in corridor.channels:
        refs = [
            c for e in batch.entries for c in e.report.channels if c.quantity == channel.quantity
        ]
        # the corridor of two curves on their common grid: mean and |difference| / sqrt(2)
        a, b = (np.interp(channel.corridor.time, c.aligned.time, c.aligned.reference) for c in refs)
        assert np.allclose(channel.corridor.mean, 0.5 * (a + b))
        assert np.allclose(channel.corridor.sd, np.abs(a - b) / np.sqrt(2.0))
        sims = [
            np.interp(channel.corridor.time, c.aligned.time, c.aligned.simulation) for c in refs
        ]
        assert np.allclose(channel.simulation, 0.5 * (sims[0] + sims[1]))
        assert 0.0 <= channel.inclusion <= 1.0
        assert set(channel.subject_iso) == {"nbdl_15g_1636", "nbdl_15g_1641"}
    folder = tmp_path / "out" / "corridor_nbdl_15g"
    summary = pd.read_csv(folder / "corridor_summary.csv")
    assert list(summary["channel"]) == [c.quantity for c in corridor.channels]
    assert (folder / "overlay_head_rotation_deg.png").stat().st_size > 10_000
    assert "corridor_nbdl_15g/index.html" in (tmp_path / "out" / "index.html").read_text()
