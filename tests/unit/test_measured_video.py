"""The ``video:`` section of test.yaml (crashlab.measured.video): times, calibration, bounds."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from crashlab.errors import MeasuredDataError
from crashlab.measured import video as vid
from crashlab.measured.video import read_video_spec

CAL = {"metres_per_pixel": 0.002, "reference": "hpoint", "reference_pixel": [10, 20]}


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    (tmp_path / "frames").mkdir()
    for k in range(4):
        Image.new("RGB", (40, 30)).save(tmp_path / "frames" / f"f{k}.png")
    return tmp_path


def spec(folder: Path, **entries):
    raw = {"frames": "frames", "frame_rate": "1 kHz", "calibration": CAL, **entries}
    return read_video_spec(raw, folder, folder / "test.yaml")


def field_of(folder: Path, **entries) -> str:
    with pytest.raises(MeasuredDataError) as err:
        spec(folder, **entries)
    assert str(folder / "test.yaml") in str(err.value)
    return err.value.field


def test_times_from_the_start_and_the_rate(folder):
    s = spec(folder, start_time="-10 ms")
    np.testing.assert_allclose(s.frame_times, [-0.010, -0.009, -0.008, -0.007], atol=1e-12)
    assert s.size == (40, 30) and [p.name for p in s.images] == ["f0.png", "f1.png", "f2.png",
                                                                 "f3.png"]  # fmt: skip


def test_times_stated_per_frame(folder):
    raw = {"frames": "frames/*.png", "frame_times": ["0 ms", "2 ms", "3 ms", "7 ms"],
           "calibration": CAL}  # fmt: skip
    s = read_video_spec(raw, folder, folder / "test.yaml")
    np.testing.assert_allclose(s.frame_times, [0.0, 0.002, 0.003, 0.007])


def test_two_reference_points_give_the_scale(folder):
    cal = {**CAL, "reference_points": {"a": [0, 0], "b": [30, 40], "distance": "100 mm"}}
    del cal["metres_per_pixel"]
    assert spec(folder, calibration=cal).metres_per_pixel == pytest.approx(0.1 / 50)


def test_no_section_is_none(folder):
    assert read_video_spec(None, folder, folder / "test.yaml") is None


@pytest.mark.parametrize(
    ("entries", "field"),
    [
        ({"frame_times": ["0 ms", "1 ms", "2 ms", "3 ms"]}, "video.frame_times"),  # and a rate
        ({"frame_rate": "0 Hz"}, "video.frame_rate"),
        ({"frame_rate": "2 m"}, "video.frame_rate"),  # wrong dimension
        ({"calibration": {**CAL, "metres_per_pixel": 5}}, "video.calibration.metres_per_pixel"),
        ({"calibration": {**CAL, "reference_pixel": [1]}}, "video.calibration.reference_pixel"),
        ({"calibration": {**CAL, "scale": 1}}, "video.calibration"),
        ({"calibration": None}, "video.calibration"),
        ({"frames": 3}, "video.frames"),
        ({"frames": "frames/*.bmp"}, "video.frames"),
    ],
)
def test_bad_entries_name_the_field(folder, entries, field):
    raw = {"frames": "frames", "frame_rate": "1 kHz", "calibration": CAL, **entries}
    with pytest.raises(MeasuredDataError) as err:
        read_video_spec(raw, folder, folder / "test.yaml")
    assert err.value.field == field


def test_frame_times_must_match_the_frames_and_increase(folder):
    raw = {"frames": "frames", "calibration": CAL}
    for times in (["0 ms", "1 ms"], ["0 ms", "2 ms", "1 ms", "3 ms"]):
        with pytest.raises(MeasuredDataError) as err:
            read_video_spec({**raw, "frame_times": times}, folder, folder / "test.yaml")
        assert err.value.field == "video.frame_times"


def test_frames_of_another_size_are_refused(folder):
    Image.new("RGB", (41, 30)).save(folder / "frames" / "f9.png")
    assert field_of(folder) == "video.frames"


def test_frame_count_is_bounded(folder, monkeypatch):
    monkeypatch.setattr(vid, "MAX_FRAMES", 3)
    assert field_of(folder) == "video.frames"


def test_a_broken_image_is_refused(folder):
    (folder / "frames" / "f2.png").write_bytes(b"not a png")
    assert field_of(folder) == "video.frames"
