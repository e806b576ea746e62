"""The optional ``video:`` section of a test folder's ``test.yaml``: the test's camera frames.

::

    video:
      frames: camera/*.png        # a folder of PNG/JPEG frames, a glob, or a video file
      start_time: -10 ms          # time of the first frame, on the test's time axis (file time)
      frame_rate: 1000 Hz         # or frame_times: [-10 ms, -9 ms, ...] (one per frame)
      calibration:
        metres_per_pixel: 0.002   # or reference_points: {a: [x, y], b: [x, y], distance: 0.5 m}
        reference: hpoint         # hpoint | head_cg | origin: a point of the vehicle-1 frame
        reference_pixel: [412, 530]   # where that point is in the image (column, row from top)
        mirrored: false           # true: the camera looks from the other side (+x to the left)

The camera is taken to move with vehicle 1 (an on-board camera, or a sled camera): the image is
the vehicle-1 frame scaled by the calibration. ``hpoint`` is the seat's H-point as designed,
``head_cg`` the head's centre of mass at the start of the run (the scenario's design posture),
``origin`` the frame's origin. Frames are sorted by name; every frame must have the size of the
first. Read and checked here (file, count, size); the overlay is drawn by crashlab.report.video.
"""

from __future__ import annotations

import glob
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from crashlab.errors import MeasuredDataError, ScenarioError
from crashlab.scenario.units import parse_quantity
from crashlab.scenario.yamlsafe import short_repr

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")
VIDEO_SUFFIXES = (".mp4", ".avi", ".mov", ".mkv", ".webm", ".m4v")
REFERENCES = ("hpoint", "head_cg", "origin")
MAX_FRAMES = 2000  # a crash filmed at 1 kHz for 2 s; more is no crash overlay, and slow
MAX_SIDE = 4096  # [px] per image side
MAX_PIXELS = 1920 * 1080  # [px] per frame: the overlay is drawn at the frame's own size
MAX_FRAME_RATE = 1e6  # [Hz]
MAX_START = 1000.0  # [s] either way, as time_zero.offset
METRES_PER_PIXEL_RANGE = (1e-5, 1.0)  # [m/px]: 10 um to 1 m per pixel
VIDEO_KEYS = ("frames", "start_time", "frame_rate", "frame_times", "calibration")
CALIBRATION_KEYS = ("metres_per_pixel", "reference_points", "reference", "reference_pixel",
                    "mirrored")  # fmt: skip


@dataclass(frozen=True)
class VideoSpec:
    """A test's camera frames, their times and the image calibration (SI)."""

    source: Path  # the video file, or the first frame image
    images: tuple[Path, ...]  # the frame images in order (empty for a video file)
    size: tuple[int, int]  # (width, height) [px]
    frame_times: np.ndarray  # [s] on the test's time axis, one per frame
    metres_per_pixel: float  # [m/px]
    reference: str  # a point of REFERENCES
    reference_pixel: tuple[float, float]  # (column, row from the top) [px]
    mirrored: bool  # +x of the vehicle-1 frame points to the image's left

    @property
    def is_video_file(self) -> bool:
        return not self.images


def _fail(detail: str, file: Path, field: str) -> MeasuredDataError:
    return MeasuredDataError(detail, file=file, field=f"video.{field}")


def _quantity(value: Any, unit: str, file: Path, field: str) -> float:
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value == 0:
        return 0.0
    try:
        return parse_quantity(value, unit, file=file, field=f"video.{field}")
    except ScenarioError as exc:
        raise _fail(exc.detail, file, field) from None


def _pixel(value: Any, file: Path, field: str) -> tuple[float, float]:
    ok = (
        isinstance(value, (list, tuple))
        and len(value) == 2
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
        and all(math.isfinite(float(v)) and abs(float(v)) <= 10 * MAX_SIDE for v in value)
    )
    if not ok:
        raise _fail(f"expected [column, row] in pixels, got {short_repr(value)}", file, field)
    return float(value[0]), float(value[1])


def _mapping(value: Any, file: Path, field: str) -> dict:
    if not isinstance(value, Mapping):
        raise _fail(f"expected a mapping, got {short_repr(value)}", file, field)
    return dict(value)


def _keys(spec: Mapping[str, Any], allowed: tuple[str, ...], file: Path, field: str) -> None:
    unknown = set(spec) - set(allowed)
    if unknown:
        raise _fail(
            f"unknown keys {sorted(map(str, unknown))}; expected {', '.join(allowed)}",
            file,
            field,
        )


def _image_size(path: Path, file: Path) -> tuple[int, int]:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as im:  # the header only: the pixels are read when drawn
            return im.size
    except (OSError, UnidentifiedImageError, ValueError) as exc:
        raise _fail(f"cannot read image {path.name}: {exc}", file, "frames") from None


def _video_meta(path: Path, file: Path) -> tuple[tuple[int, int], int]:
    """(size, frame count) of a video file, read by imageio-ffmpeg's ffmpeg."""
    try:
        import imageio_ffmpeg

        reader = imageio_ffmpeg.read_frames(str(path))
        meta = next(reader)
        reader.close()
    except Exception as exc:  # noqa: BLE001 - ffmpeg's many ways of refusing a file
        raise _fail(f"cannot read video {path.name}: {str(exc)[:200]}", file, "frames") from None
    size = tuple(int(v) for v in meta.get("size", (0, 0)))
    fps, duration = float(meta.get("fps") or 0.0), float(meta.get("duration") or 0.0)
    count = int(round(fps * duration)) if fps > 0 and duration > 0 else 0
    if count < 1:
        raise _fail(f"cannot tell the frame count of video {path.name}", file, "frames")
    return (size[0], size[1]), count


def _frames(raw: Any, base: Path, file: Path) -> tuple[Path, tuple[Path, ...]]:
    if not isinstance(raw, str) or not raw.strip():
        raise _fail(
            f"expected a folder, a glob or a video file, got {short_repr(raw)}", file, "frames"
        )
    path = base / raw
    if path.is_file():
        if path.suffix.lower() in VIDEO_SUFFIXES:
            return path, ()
        if path.suffix.lower() in IMAGE_SUFFIXES:
            return path, (path,)
        raise _fail(
            f"{path.name}: expected a video ({', '.join(VIDEO_SUFFIXES)}) or an image "
            f"({', '.join(IMAGE_SUFFIXES)})",
            file,
            "frames",
        )
    if path.is_dir():
        found = [p for p in path.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES]
    else:
        found = [Path(p) for p in glob.glob(str(path)) if Path(p).suffix.lower() in IMAGE_SUFFIXES]
    images = tuple(sorted(p for p in found if p.is_file()))
    if not images:
        raise _fail(f"no PNG or JPEG frames found at {path}", file, "frames")
    return images[0], images


def read_video_spec(raw: Any, base: Path, file: Path) -> VideoSpec | None:
    """The ``video:`` section (None if absent), checked; paths relative to ``base``.

    Raises MeasuredDataError naming ``file`` and the field (``video.frames``, ...).
    """
    if raw is None:
        return None
    spec = _mapping(raw, file, "")
    _keys(spec, VIDEO_KEYS, file, "")
    if "frames" not in spec:
        raise _fail("missing: a folder, glob or video file of the test's frames", file, "frames")
    source, images = _frames(spec["frames"], base, file)
    if images:
        if len(images) > MAX_FRAMES:
            raise _fail(f"at most {MAX_FRAMES} frames, found {len(images)}", file, "frames")
        sizes = {p: _image_size(p, file) for p in images}
        size = sizes[images[0]]
        other = next((p for p, s in sizes.items() if s != size), None)
        if other is not None:
            raise _fail(
                f"{other.name} is {sizes[other][0]}x{sizes[other][1]} px, the first frame "
                f"{size[0]}x{size[1]} px: every frame must have one size",
                file,
                "frames",
            )
        count = len(images)
    else:
        size, count = _video_meta(source, file)
        count = min(count, MAX_FRAMES + 1)
        if count > MAX_FRAMES:
            raise _fail(f"at most {MAX_FRAMES} frames, the video has more", file, "frames")
    if min(size) < 2 or max(size) > MAX_SIDE or size[0] * size[1] > MAX_PIXELS:
        raise _fail(
            f"frames of {size[0]}x{size[1]} px: expected 2 to {MAX_SIDE} px a side and at most "
            f"{MAX_PIXELS} pixels (1920x1080)",
            file,
            "frames",
        )
    times = _times(spec, count, file)
    mpp, reference, pixel, mirrored = _calibration(spec.get("calibration"), file)
    return VideoSpec(source, images, size, times, mpp, reference, pixel, mirrored)


def _times(spec: Mapping[str, Any], count: int, file: Path) -> np.ndarray:
    if "frame_times" in spec:
        if "frame_rate" in spec or "start_time" in spec:
            raise _fail("give frame_times or start_time and frame_rate, not both", file,
                        "frame_times")  # fmt: skip
        raw = spec["frame_times"]
        if not isinstance(raw, list) or len(raw) != count:
            raise _fail(f"expected a list of {count} times (one per frame), got "
                        f"{short_repr(raw)}", file, "frame_times")  # fmt: skip
        times = np.array([_quantity(v, "s", file, f"frame_times[{k}]") for k, v in enumerate(raw)])
        if np.any(np.diff(times) <= 0):
            raise _fail("expected strictly increasing times", file, "frame_times")
    else:
        if "frame_rate" not in spec:
            raise _fail("missing: the frames' rate (e.g. '1000 Hz'), or give frame_times",
                        file, "frame_rate")  # fmt: skip
        rate = _quantity(spec["frame_rate"], "Hz", file, "frame_rate")
        if not 0 < rate <= MAX_FRAME_RATE:
            raise _fail(f"expected 0 < rate <= {MAX_FRAME_RATE:g} Hz, got {rate:g} Hz", file,
                        "frame_rate")  # fmt: skip
        start = _quantity(spec.get("start_time", 0), "s", file, "start_time")
        times = start + np.arange(count) / rate
    if not np.all(np.abs(times) <= MAX_START):
        raise _fail(f"times at most {MAX_START:g} s either way", file,
                    "frame_times" if "frame_times" in spec else "start_time")  # fmt: skip
    return times


def _calibration(raw: Any, file: Path) -> tuple[float, str, tuple[float, float], bool]:
    if raw is None:
        raise _fail("missing: metres_per_pixel (or reference_points), reference and "
                    "reference_pixel", file, "calibration")  # fmt: skip
    cal = _mapping(raw, file, "calibration")
    _keys(cal, CALIBRATION_KEYS, file, "calibration")
    if ("metres_per_pixel" in cal) == ("reference_points" in cal):
        raise _fail("give exactly one of metres_per_pixel and reference_points", file,
                    "calibration")  # fmt: skip
    if "metres_per_pixel" in cal:
        raw_mpp = cal["metres_per_pixel"]
        # a bare number is metres (the key says so); a length ('2 mm') is per pixel as well
        if isinstance(raw_mpp, (int, float)) and not isinstance(raw_mpp, bool):
            mpp = float(raw_mpp)
        else:
            mpp = _quantity(raw_mpp, "m", file, "calibration.metres_per_pixel")
    else:
        field = "calibration.reference_points"
        points = _mapping(cal["reference_points"], file, field)
        _keys(points, ("a", "b", "distance"), file, field)
        for key in ("a", "b", "distance"):
            if key not in points:
                raise _fail(f"missing '{key}' (points a, b in pixels, their distance)", file,
                            field)  # fmt: skip
        a, b = _pixel(points["a"], file, f"{field}.a"), _pixel(points["b"], file, f"{field}.b")
        pixels = math.dist(a, b)
        if pixels < 1.0:
            raise _fail("points a and b must be at least one pixel apart", file, field)
        mpp = _quantity(points["distance"], "m", file, f"{field}.distance") / pixels
    lo, hi = METRES_PER_PIXEL_RANGE
    if not lo <= mpp <= hi:
        raise _fail(f"{mpp:g} m per pixel: expected {lo:g} to {hi:g}", file,
                    "calibration.metres_per_pixel")  # fmt: skip
    reference = cal.get("reference")
    if reference not in REFERENCES:
        raise _fail(f"expected one of {', '.join(REFERENCES)}, got {short_repr(reference)}",
                    file, "calibration.reference")  # fmt: skip
    if "reference_pixel" not in cal:
        raise _fail("missing: [column, row] of the reference point in the image", file,
                    "calibration.reference_pixel")  # fmt: skip
    pixel = _pixel(cal["reference_pixel"], file, "calibration.reference_pixel")
    mirrored = cal.get("mirrored", False)
    if not isinstance(mirrored, bool):
        raise _fail(f"expected true or false, got {short_repr(mirrored)}", file,
                    "calibration.mirrored")  # fmt: skip
    return float(mpp), str(reference), pixel, mirrored


__all__ = ["VideoSpec", "read_video_spec"]
