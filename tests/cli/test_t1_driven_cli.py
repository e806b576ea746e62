"""Malformed T1 motion of a t1_driven scenario: one Error line naming the file and the field,
exit 2, nothing written."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NBDL = ROOT / "scenarios" / "nbdl_15g_frontal.yaml"
GOOD = "time [ms],ax [g],z [mm],rot [deg]\n0,0,0,0\n1,0,0,0\n2,-1,0,0.5\n3,-1,0.1,1\n4,0,0,1\n"


def _scenario(tmp_path: Path, csv_text: str) -> Path:
    (tmp_path / "t1.csv").write_text(csv_text)
    path = tmp_path / "bad_t1.yaml"
    path.write_text(
        "\n".join(
            [
                f"extends: {NBDL}",
                "name: bad_t1",
                "collision: {duration: 3 ms}",
                "output: {kinematics_times: [0.0], plots: false}",
                "t1:",
                "  motion_file: t1.csv",
                "  x_column: 'ax [g]'",
                "  z_column: 'z [mm]'",
                "  z_input: displacement",
                "  z_unit: mm",
                "  rotation_column: 'rot [deg]'",
                "  sled_x_column: ''",
            ]
        )
        + "\n"
    )
    return path


CASES = {
    "missing-column": (
        GOOD,
        ["t1.rotation_column=pitch [deg]"],
        ["t1.csv", "t1.rotation_column", "'pitch [deg]'"],
    ),
    "not-a-number": (
        GOOD.replace("2,-1,0,0.5", "2,-1,abc,0.5"),
        [],
        ["t1.csv", "t1.z_column", "data row 4", "'abc'"],
    ),
    "time-not-increasing": (
        GOOD.replace("3,-1,0.1,1", "1.5,-1,0.1,1"),
        [],
        ["t1.csv", "t1.time_column", "strictly increasing"],
    ),
    "record-too-short": (
        GOOD,
        ["collision.duration=10 ms"],
        ["t1.csv", "longer than the T1 record"],
    ),
    "wrong-unit": (GOOD, ["t1.x_unit=kg"], ["t1.csv", "t1.x_unit", "kg"]),
    "sign-not-one": (GOOD, ["t1.z_sign=0.5"], ["t1.z_sign", "1 or -1"]),
    "empty-file-name": (GOOD, ["t1.motion_file="], ["t1.motion_file"]),
}


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_malformed_t1_motion(invoke, tmp_path: Path, case: str) -> None:
    from test_cli import error_line

    text, sets, fragments = CASES[case]
    scenario = _scenario(tmp_path, text)
    before = set(tmp_path.iterdir())
    args: list[object] = ["run", scenario, "--out", tmp_path / "out"]
    for s in sets:
        args += ["--set", s]
    result = invoke(*args)
    assert result.exit_code == 2, result.output
    line = error_line(result)
    for fragment in fragments:
        assert fragment in line, line
    assert set(tmp_path.iterdir()) == before


def test_good_hand_made_motion_runs(invoke, tmp_path: Path) -> None:
    scenario = _scenario(tmp_path, GOOD)
    result = invoke("run", scenario, "--out", tmp_path / "out", "--quiet")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "out" / "bad_t1" / "results.csv").is_file()
