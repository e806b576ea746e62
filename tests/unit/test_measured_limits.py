"""Hostile and odd test data: overflowing values, absurd time units, search windows, duplicate
keys, UTF-16 and garbage ISO-MME headers, unit spellings of other writers."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from crashlab.errors import MeasuredDataError, ScenarioError
from crashlab.measured import load_test, read_isomme
from crashlab.measured.testdata import si_factor
from crashlab.scenario import load_scenario

ROOT = Path(__file__).parents[2]
FIXTURE = ROOT / "tests" / "data" / "isomme" / "pyisomme_utf8"
REAR = ROOT / "scenarios" / "rear_33kmh.yaml"
G = 9.80665  # standard gravity [m/s^2], exact by definition


def _folder(tmp_path: Path, value: str = "1.0", **meta) -> Path:
    """A test of one channel, head x in g at 10 kHz, 11 samples of ``value``."""
    folder = tmp_path / "T"
    folder.mkdir(exist_ok=True)
    rows = ["t,ax"] + [f"{0.0001 * i:.4f},{value}" for i in range(11)]
    (folder / "c.csv").write_text("\n".join(rows) + "\n")
    spec = {
        "time_zero": {"mode": "offset", "offset": "0 ms"},
        "channels": {"head_acceleration_x": {"file": "c.csv", "column": "ax", "unit": "g"}},
    }
    spec.update(meta)
    (folder / "test.yaml").write_text(yaml.safe_dump(spec))
    return folder


def _error(folder: Path) -> MeasuredDataError:
    with pytest.raises(MeasuredDataError) as exc:
        load_test(folder)
    return exc.value


def test_values_of_1e300_g_are_refused(tmp_path: Path) -> None:
    err = _error(_folder(tmp_path, "1e300"))
    assert err.field == "head_acceleration_x" and "beyond any crash measurement" in err.detail
    assert err.file is not None and err.file.endswith("c.csv")


def test_a_time_unit_of_1e_300_s_is_refused(tmp_path: Path) -> None:
    folder = _folder(tmp_path)
    meta = yaml.safe_load((folder / "test.yaml").read_text())
    meta["channels"]["head_acceleration_x"]["time_unit"] = "1e-300 s"
    (folder / "test.yaml").write_text(yaml.safe_dump(meta))
    err = _error(folder)
    assert err.field == "channels.head_acceleration_x.time_unit"
    assert err.file is not None and err.file.endswith("test.yaml")


def test_search_window_and_offset_are_bounded(tmp_path: Path) -> None:
    folder = _folder(tmp_path, time_zero={"mode": "search", "search_window": "1e9 s"})
    assert _error(folder).field == "time_zero.search_window"
    folder = _folder(tmp_path, time_zero={"mode": "offset", "offset": "1e7 s"})
    assert _error(folder).field == "time_zero.offset"


def test_duplicate_keys_in_test_yaml(tmp_path: Path) -> None:
    folder = _folder(tmp_path)
    text = (folder / "test.yaml").read_text()
    (folder / "test.yaml").write_text(text + "time_zero: {mode: first_contact}\n")
    assert "duplicate key 'time_zero'" in _error(folder).detail


def test_overrides_errors_name_test_yaml(tmp_path: Path) -> None:
    test = load_test(_folder(tmp_path, overrides=["headrest.force=-1 N"]))
    with pytest.raises(ScenarioError) as exc:
        load_scenario(REAR, test.overrides)
    assert "test.yaml (overrides[0])" in str(exc.value) and "--set" not in str(exc.value)


def test_utf16_and_garbage_isomme_headers_are_refused(tmp_path: Path) -> None:
    copy = tmp_path / "iso"
    shutil.copytree(FIXTURE, copy)
    mme = next(copy.glob("*.mme"))
    text = mme.read_text(encoding="utf-8")
    mme.write_text(text, encoding="utf-16")
    with pytest.raises(MeasuredDataError, match="UTF-16") as exc:
        read_isomme(mme)
    assert exc.value.file == str(mme)
    mme.write_text("this is not an ISO-MME file\n" + text, encoding="utf-8")
    with pytest.raises(MeasuredDataError, match="not an ISO-MME header"):
        read_isomme(mme)
    channel = sorted((copy / "Channel").glob("*.001"))[0]
    mme.write_text(text, encoding="utf-8")
    channel.write_bytes(b"\x00\x01garbage\xff")
    with pytest.raises(MeasuredDataError, match="binary data"):
        read_isomme(mme)


def test_binary_csv_is_refused_unquoted(tmp_path: Path) -> None:
    folder = _folder(tmp_path)
    (folder / "c.csv").write_bytes(b"t,ax\x00SECRET\x01\x02")
    err = _error(folder)
    assert "not a CSV text file" in err.detail and "SECRET" not in str(err)


@pytest.mark.parametrize(
    "unit", ["m / s2", "m/s²", "m·s⁻²", "m s-2", "m/s**2", "meter / second ** 2", "m/s2"]
)
def test_unit_spellings_of_other_writers(unit: str) -> None:
    # pyisomme writes "m / s2"; pint prints "meter / second ** 2": all are 1 m/s^2 exactly
    assert si_factor(unit, "m/s^2", file="f", field="unit") == 1.0


def test_g_spellings_stay_standard_gravity() -> None:
    assert si_factor("g", "m/s^2", file="f", field="unit") == G


def test_nul_in_a_test_name_is_refused(tmp_path: Path) -> None:
    err = _error(_folder(tmp_path, name="a\x00b"))
    assert err.field == "name" and "control character" in err.detail
