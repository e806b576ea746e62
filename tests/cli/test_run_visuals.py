"""`crashlab run` from a terminal returns before its visuals are drawn.

From a pipe (or CliRunner) it waits: tests/cli/test_cli.py finds every figure, the animation
and the page (RESULT_FILES) in the folder as soon as the command has returned.
"""

from __future__ import annotations

import json
import os
import pty
import subprocess
import sys
import time
from pathlib import Path

import pytest

from crashlab.export.visuals import can_detach, visuals_status

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "rear_33kmh.yaml"
# short and without the animation: the figures are what is drawn in the background
FAST = ["--set", "collision.duration=0.3 s", "--set", "output.animation=false"]
CRASHLAB = [sys.executable, "-m", "crashlab", "run", str(SCENARIO), "--name", "r"]
WAIT = 60.0  # s: the figures take about 1 s; a hang is a failure, not a slow machine

pytestmark = pytest.mark.skipif(not can_detach(), reason="detached drawing needs Linux /proc")


def _run_in_terminal(args: list[str], cwd: Path) -> str:
    """Run ``args`` with stdout and stderr on a pseudo-terminal; return what it printed."""
    master, slave = pty.openpty()
    process = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=slave, stderr=slave, cwd=cwd)
    os.close(slave)
    chunks = []
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # EIO: every writer of the terminal is gone
            break
        if not chunk:
            break
        chunks.append(chunk)
    os.close(master)
    assert process.wait(timeout=WAIT) == 0
    return b"".join(chunks).decode(errors="replace")


def test_from_a_terminal_the_figures_come_after(tmp_path: Path) -> None:
    text = _run_in_terminal([*CRASHLAB, "--out", str(tmp_path), *FAST], tmp_path)
    assert "being drawn in the background" in text
    folder = tmp_path / "r"
    assert (folder / "results.csv").is_file() and (folder / "results.xlsx").is_file()
    deadline = time.monotonic() + WAIT
    while visuals_status(folder) == "pending" and time.monotonic() < deadline:
        time.sleep(0.05)
    assert visuals_status(folder) == "complete"
    info = json.loads((folder / "run.json").read_text())
    assert "kinematics.png" in info["files"] and (folder / "kinematics.png").is_file()
    assert not (folder / "visuals.pending").exists()
