"""``crashlab calibrate`` from the command line: a run on local Dask workers, and bad files."""

from __future__ import annotations

from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
BASE = ROOT / "scenarios" / "rear_33kmh.yaml"
FIXED = ["collision.duration=0.25 s", "solver.step=2 ms", "output.kinematics_times=[0.1 s]"]
TARGETS = {
    "targets": [
        {
            "id": "rear_peak",
            "scenario": "rear",
            "quantity": "head_acceleration_resultant_peak",
            "value": 170.0,
            "unit": "m/s^2",
            "tolerance": {"relative": 0.1},
            "source": "a number for this test",
        }
    ]
}
CALIBRATION = f"""name: cli_calibration
cases: {{rear: {BASE}}}
targets_file: targets.yaml
fixed: {FIXED}
parameters:
  contacts.head_headrest.stiffness: {{range: [5 kN/m, 40 kN/m], scale: log}}
objectives:
  peak: {{targets: [rear_peak]}}
optimizer: {{method: tpe, evaluations: 4, batch: 4, seed: 1}}
"""


def test_calibrate_on_dask_writes_its_outputs(invoke, tmp_path):
    (tmp_path / "targets.yaml").write_text(yaml.safe_dump(TARGETS))
    path = tmp_path / "cal.yaml"
    path.write_text(CALIBRATION)
    out = tmp_path / "out"
    result = invoke("calibrate", path, "--workers", "2", "--out", out)
    assert result.exit_code == 0, result.output
    assert "4 evaluations (4 ok), 4 runs computed" in result.output
    folder = out / "cli_calibration"  # --out is the parent of the calibration's own folder
    for name in ("calibration.xlsx", "convergence.png", "study.sqlite", "calibrated/rear.yaml"):
        assert (folder / name).is_file(), name
    again = invoke("calibrate", path, "--scheduler", "serial", "--out", out, "--resume")
    assert again.exit_code == 0, again.output
    assert "0 runs computed, 4 read from the store" in again.output
    # without --resume a finished calibration is refused and its store kept (issue 10)
    before = (folder / "study.sqlite").read_bytes()
    refused = invoke("calibrate", path, "--scheduler", "serial", "--out", out)
    assert refused.exit_code == 2 and "--resume" in refused.stderr
    assert (folder / "study.sqlite").read_bytes() == before
    # --overwrite, which the refusal offers, starts over and moves the old store aside
    fresh = invoke("calibrate", path, "--scheduler", "serial", "--out", out, "--overwrite")
    assert fresh.exit_code == 0, fresh.output
    assert "4 runs computed" in fresh.output
    (aside,) = folder.glob("previous-*")
    assert (aside / "study.sqlite").read_bytes() == before


def test_bad_calibration_file_is_one_error_line_and_exit_2(invoke, tmp_path):
    (tmp_path / "targets.yaml").write_text(yaml.safe_dump(TARGETS))
    path = tmp_path / "cal.yaml"
    path.write_text(CALIBRATION.replace("scale: log", "scale: decibel"))
    result = invoke("calibrate", path, "--scheduler", "serial", "--out", tmp_path / "out")
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), result.output
    assert str(path) in lines[0] and "parameters.contacts.head_headrest.stiffness.scale" in lines[0]
    assert not (tmp_path / "out").exists()  # nothing written for a bad file
