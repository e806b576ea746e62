"""crashlab reproduce: targets file in, table out (met and missed), errors as one line."""

from __future__ import annotations

from pathlib import Path

BASE = Path(__file__).resolve().parents[2] / "scenarios" / "base.yaml"


def _scenarios(tmp_path: Path) -> Path:
    folder = tmp_path / "scen"
    folder.mkdir()
    (folder / "short_rear.yaml").write_text(f"extends: {BASE}\ncollision:\n  duration: 0.3 s\n")
    return folder


def _targets(tmp_path: Path, value: float) -> Path:
    path = tmp_path / "targets.yaml"
    path.write_text(
        "targets:\n"
        "  - id: dv\n    scenario: short_rear\n    quantity: vehicle_1_delta_v\n"
        f"    value: {value}\n    unit: km/h\n    tolerance: {{relative: 0.10}}\n"
        "    source: test\n"
    )
    return path


def test_reproduce_reports_met_and_writes_markdown(invoke, tmp_path):
    out = tmp_path / "table.md"
    # the struck car reaches 18.6 km/h at 33 km/h (README): 18 +-10% is met
    result = invoke(
        "reproduce",
        "--targets",
        _targets(tmp_path, 18),
        "--scenarios",
        _scenarios(tmp_path),
        "--markdown",
        out,
    )
    assert result.exit_code == 0, result.output
    assert "| dv | short_rear | 18 km/h |" in result.stdout
    assert "1 of 1 targets met." in result.stdout
    assert out.read_text().startswith("| target |")


def test_reproduce_reports_a_miss(invoke, tmp_path):
    result = invoke(
        "reproduce", "--targets", _targets(tmp_path, 30), "--scenarios", _scenarios(tmp_path)
    )
    assert result.exit_code == 4  # a missed target, like validate --targets
    assert "**no**" in result.stdout and "0 of 1 targets met." in result.stdout


def test_reproduce_bad_targets_file(invoke, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("targets: 3\n")
    result = invoke("reproduce", "--targets", bad)
    assert result.exit_code == 2
    assert result.stderr.startswith("Error: ") and "bad.yaml" in result.stderr
    assert "Traceback" not in result.output


def test_reproduce_solver_failure_exits_3(invoke, tmp_path):
    scen = _scenarios(tmp_path)
    # explicit RK4 at 5 ms blows up at once (as in the run tests)
    (scen / "short_rear.yaml").write_text(
        f"extends: {BASE}\ncollision:\n  duration: 0.3 s\nsolver:\n  method: rk44\n  step: 5 ms\n"
    )
    result = invoke("reproduce", "--targets", _targets(tmp_path, 18), "--scenarios", scen)
    assert result.exit_code == 3
    last = result.stderr.strip().splitlines()[-1]  # after the "running ..." progress lines
    assert last.startswith("Error: ") and "blew up" in last
