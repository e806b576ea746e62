"""Pillow drawing helpers of the animation and the video overlay: inks, fonts, panels.

Colours are matplotlib's names turned into Pillow fills, in RGB or in the BT.601 limited-range
YCbCr of the MP4 frames (crashlab.export.animation); text is drawn glyph by glyph from masks
rendered once; a panel maps a matplotlib axes' data coordinates to the pixels of its box.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any

import numpy as np

# RGB (0-255) to BT.601 limited-range Y, Cb, Cr: what ffmpeg's rgb24 -> yuv420p gives
_YCBCR = (
    np.array([[65.481, 128.553, 24.966], [-37.797, -74.203, 112.0], [112.0, -93.786, -18.214]])
    / 255.0
)
_YCBCR_OFFSET = np.array([16.0, 128.0, 128.0])
Ink = Callable[..., tuple[int, int, int, int]]  # (colour, alpha=1) -> a Pillow RGBA fill


@functools.lru_cache(maxsize=256)  # a few colours, asked for ~50 times a frame
def rgba(colour: str, alpha: float = 1.0) -> tuple[int, int, int, int]:
    """A matplotlib colour and opacity as a Pillow RGBA fill."""
    from matplotlib.colors import to_rgb

    r, g, b = to_rgb(colour)
    return (round(255 * r), round(255 * g), round(255 * b), round(255 * alpha))


@functools.lru_cache(maxsize=256)
def ycbcra(colour: str, alpha: float = 1.0) -> tuple[int, int, int, int]:
    """As :func:`rgba`, the colour in the frames' YCbCr (:func:`to_ycbcr`)."""
    y, cb, cr = to_ycbcr(np.array(rgba(colour)[:3], dtype=np.uint8))
    return (int(y), int(cb), int(cr), round(255 * alpha))


def to_ycbcr(rgb: np.ndarray) -> np.ndarray:
    """RGB (..., 3) uint8 as BT.601 limited-range Y, Cb, Cr (..., 3) uint8."""
    values = rgb.astype(np.float32) @ _YCBCR.T.astype(np.float32) + _YCBCR_OFFSET
    return np.clip(np.rint(values), 0, 255).astype(np.uint8)


def font(size: float, family: str = "DejaVu Sans", weight: str = "normal") -> Any:
    """Pillow's FreeType font of ``size`` px, the file matplotlib finds for the family."""
    from matplotlib import font_manager
    from PIL import ImageFont

    path = font_manager.findfont(font_manager.FontProperties(family=family, weight=weight))
    return ImageFont.truetype(path, round(size))


class Glyphs:
    """A font's text drawn glyph by glyph from masks rendered once: FreeType renders every
    string anew (about 0.3 ms each, 4-6 strings a frame), while a frame's labels are a few
    dozen glyphs of a small set. Kerning is not applied and a glyph starts on a whole pixel:
    next to Pillow's own rendering of the labels, glyphs move by at most about a pixel."""

    def __init__(self, font: Any) -> None:
        from PIL import ImageDraw

        self.font = font
        self._draw = ImageDraw
        self._masks: dict[str, tuple[Any, int, int, float]] = {}
        # Pillow's line spacing of multiline text (its default 4 px between lines)
        self.line_height = font.getbbox("A", anchor="la")[3] + 4

    def _glyph(self, char: str) -> tuple[Any, int, int, float]:
        glyph = self._masks.get(char)
        if glyph is None:
            from PIL import Image

            left, top, right, bottom = self.font.getbbox(char, anchor="la")
            mask = None
            if right > left and bottom > top:
                mask = Image.new("L", (right - left, bottom - top), 0)
                self._draw.Draw(mask).text((-left, -top), char, fill=255, font=self.font,
                                           anchor="la")  # fmt: skip
            glyph = self._masks[char] = (mask, left, top, self.font.getlength(char))
        return glyph

    def width(self, text: str) -> float:
        return sum(self._glyph(c)[3] for c in text)

    def text(self, draw: Any, xy: tuple[float, float], text: str, fill: Any,
             anchor: str = "la") -> None:  # fmt: skip
        """As ``draw.text`` with this font, for anchors ``la``, ``ma`` and ``ra``; lines
        split at newlines as ``draw.multiline_text`` spaces them."""
        # what draw.bitmap does per glyph, its ink resolved once per text (a frame's labels
        # are about 50 glyphs); Pillow's own bitmap() where its internals differ
        try:
            ink, paint = draw._getink(fill)[0], draw.draw.draw_bitmap
        except AttributeError:
            ink = paint = None
        for k, line in enumerate(text.split("\n")):
            x = xy[0] - {"l": 0.0, "m": 0.5, "r": 1.0}[anchor[0]] * self.width(line)
            y = xy[1] + k * self.line_height
            for char in line:
                mask, left, top, advance = self._glyph(char)
                if mask is not None:
                    at = (round(x + left), round(y + top))
                    if paint is not None and ink is not None:
                        paint(at, mask.im, ink)
                    else:
                        draw.bitmap(at, mask, fill=fill)
                x += advance


class Panel:
    """A matplotlib axes whose moving parts are drawn with Pillow: data -> pixel mapping and
    the axes' pixel box (drawing is clipped to it)."""

    def __init__(self, ax: Any, height: int, background: Any) -> None:
        self.matrix = ax.transData.get_matrix().copy()  # linear axes: an affine map
        x0, y0, x1, y1 = ax.bbox.extents
        # inside the spines; rows count from the top in an image
        self.box = (math.ceil(x0) + 1, math.ceil(height - y1) + 1, math.floor(x1),
                    math.floor(height - y0))  # fmt: skip
        self.height = height
        self.background = background.crop(self.box)
        m = self.matrix  # px's map, relative to the box
        self._affine = (m[0, 0], m[0, 1], m[0, 2] - self.box[0], -m[1, 0], -m[1, 1],
                        height - m[1, 2] - self.box[1])  # fmt: skip
        a, b, c, d, e, f = self._affine
        # the same map as rows: x, y = (a X + b Z) + c, (d X + e Z) + f in that order of
        # operations, so that px's pixels are the doubles of the map written out per point
        self._rows = (np.array([[a, d]]), np.array([[b, e]]), np.array([[c, f]]))
        self._floats = tuple(float(v) for v in self._affine)  # point()'s, as Python floats

    def canvas(self) -> Any:
        """A copy of the panel's picture without moving parts (drawing on it is clipped to
        the panel); paste it back into the frame at ``box[:2]``."""
        return self.background.copy()

    def px(self, xz: np.ndarray) -> list[tuple[float, float]]:
        """Data points (N, 2) as pixel coordinates relative to the panel's box."""
        xz = np.asarray(xz, dtype=float).reshape(-1, 2)
        along_x, along_z, offset = self._rows
        out = xz[:, :1] * along_x + xz[:, 1:] * along_z + offset
        # far outside the picture (a part thrown out of view) Pillow needs bounded numbers;
        # NaN is drawn at 0 (as np.nan_to_num; ufuncs in place: np.clip costs 3 times more).
        # Checked first on the whole (NaN fails the test): nearly every frame is in bounds
        if out.size and not (out.min() >= -1e5 and out.max() <= 1e5):
            out = np.minimum(np.maximum(out, -1e5), 1e5)
            out[np.isnan(out)] = 0.0
        return list(map(tuple, out.tolist()))

    def point(self, x: float, z: float) -> tuple[float, float]:
        """One data point as :meth:`px` maps it (the same doubles), without arrays."""
        a, b, c, d, e, f = self._floats
        u, v = a * x + b * z + c, d * x + e * z + f
        return _bounded(u), _bounded(v)

    def scale(self) -> float:
        """Pixels per data unit along x."""
        return float(self.matrix[0, 0])


def _bounded(value: float) -> float:
    """:meth:`Panel.px`'s bounds and NaN for one coordinate."""
    if value != value:  # NaN
        return 0.0
    return min(max(value, -1e5), 1e5)


def dotted(draw: Any, points: list[tuple[float, float]], fill: Any, dash: float = 4.0) -> None:
    """A dotted line between two pixel points (Pillow has no dash styles): dashes and gaps of
    ``dash`` px, one pixel per step along the line's major axis (as a 1 px line), drawn in
    one call."""
    pixels = _dots(*points[0], *points[1], dash)
    if pixels:
        draw.point(pixels, fill=fill)


@functools.lru_cache(maxsize=64)  # a fixed pad's plane is the same line every frame
def _dots(x0: float, y0: float, x1: float, y1: float, dash: float) -> list[tuple[float, float]]:
    """:func:`dotted`'s pixels."""
    length = math.hypot(x1 - x0, y1 - y0)
    if not math.isfinite(length) or length < 1.0:
        return []
    n = max(1, int(length // (2 * dash)))
    steps = max(abs(x1 - x0), abs(y1 - y0))
    u = np.arange(int(steps) + 1) / steps
    along = u * length
    on = (along <= (2 * n - 1) * dash) & (np.floor(along / dash) % 2 == 0)
    pixels = np.rint(np.column_stack([x0 + u[on] * (x1 - x0), y0 + u[on] * (y1 - y0)]))
    return list(map(tuple, pixels.tolist()))
