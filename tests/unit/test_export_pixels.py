"""The animation's pixel helpers where issue 24 made them faster: the same numbers as before.

Panel.px maps data points to pixels with one array expression and checks the bounds once;
Panel.point maps a single point in plain floats; scene._polygon_depth skips a polygon clear of
the face. Each must give exactly (==, not approximately) what the per-point formula and the
former full computation give: Pillow rounds the coordinates, so a last-bit change could move
a pixel.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

from crashlab.export.pixels import Panel
from crashlab.export.scene import _polygon_depth


@pytest.fixture(scope="module")
def panel() -> Panel:
    fig = Figure(figsize=(6.4, 3.6), dpi=100)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.set_xlim(-0.73, 1.21)
    ax.set_ylim(-0.2, 1.8)
    ax.set_aspect("equal", adjustable="box")
    canvas.draw()
    width, height = canvas.get_width_height()
    return Panel(ax, height, Image.new("RGB", (width, height)))


def _reference(panel: Panel, x: float, z: float) -> tuple[float, float]:
    """The map written out for one point, with the former bounds: NaN at 0, else within
    +-1e5 (as np.nan_to_num and the clip did)."""
    a, b, c, d, e, f = (float(v) for v in panel._affine)
    out = []
    for v in (a * x + b * z + c, d * x + e * z + f):
        out.append(0.0 if math.isnan(v) else min(max(v, -1e5), 1e5))
    return out[0], out[1]


def test_px_and_point_are_the_map_of_each_point(panel: Panel) -> None:
    rng = np.random.default_rng(24)
    inside = rng.uniform(-1.0, 2.0, size=(500, 2))  # the usual case: every point in bounds
    specials = np.array([[np.nan, 0.3], [0.2, np.nan], [np.inf, 0.0], [0.0, -np.inf],
                         [1e9, -1e9], [-1e4, 3e3], [0.0, 0.0], [-0.0, 1.0]])  # fmt: skip
    for points in (inside, specials, np.vstack([inside[:7], specials[:1]]), inside[:1]):
        expected = [_reference(panel, float(x), float(z)) for x, z in points]
        with np.errstate(invalid="ignore"):  # 0 x inf in the map's zero terms: NaN, drawn at 0
            assert panel.px(points) == expected
        assert [panel.point(float(x), float(z)) for x, z in points] == expected
    assert panel.px(np.zeros((0, 2))) == []


def _former_polygon_depth(s: np.ndarray, poly_s: np.ndarray, poly_n: np.ndarray) -> np.ndarray:
    """scene._polygon_depth before issue 24 (np.roll, every polygon computed)."""
    s0, n0 = poly_s, poly_n
    s1, n1 = np.roll(poly_s, -1), np.roll(poly_n, -1)
    lo, hi = np.minimum(s0, s1), np.maximum(s0, s1)
    span = np.where(hi > lo, s1 - s0, 1.0)
    t = (s[:, None] - s0[None, :]) / span[None, :]
    n = n0[None, :] + t * (n1 - n0)[None, :]
    on = (s[:, None] >= lo[None, :]) & (s[:, None] <= hi[None, :]) & (hi > lo)[None, :]
    lowest = np.where(on, n, np.inf).min(axis=1)
    return np.where(lowest < 0.0, -lowest, 0.0)


def test_polygon_depth_is_the_former_computation() -> None:
    rng = np.random.default_rng(7)
    s = np.linspace(0.0, 0.3, 25)
    angles = np.linspace(0.0, 2 * np.pi, 40, endpoint=False)
    pressed = 0
    for centre_n in [*rng.uniform(-0.05, 0.2, size=300), 0.1 + 1e-9, 0.1 + 2e-9, 0.1]:
        # a head-sized outline (radius 0.1 m, a little irregular) at a height over the face
        radius = 0.1 * (1.0 + 0.05 * np.sin(3 * angles))
        ps = rng.uniform(0.0, 0.3) + radius * np.cos(angles)
        pn = centre_n + radius * np.sin(angles)
        depth = _polygon_depth(s, ps, pn)
        assert np.array_equal(depth, _former_polygon_depth(s, ps, pn))
        pressed += bool(depth.any())
    assert 50 < pressed < 300  # both branches: polygons clear of the face and pressed into it
